//! `oodwatch batch`: many closed-loop runs from a batch file.

use std::path::PathBuf;

use anyhow::bail;
use clap::Args;

use crate::batch::{BatchRun, BatchSpec, ShardSpec, run_batch};

/// Arguments of `batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// The batch file (TOML, a `[batch]` table; see docs/formats.md).
    file: PathBuf,
    /// Parallel runs (default: one per core).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Output folder: runs/…/result.json per run, batch.json (what the runs share),
    /// summary.csv and summary.md.
    #[arg(long, value_name = "DIR", default_value = "out/batch")]
    out: PathBuf,
    /// Continue a batch in --out: finished runs are kept and skipped.
    #[arg(long)]
    resume: bool,
    /// Also write a Rerun recording of each monitored run (recording.rrd in its
    /// folder).
    #[arg(long)]
    record: bool,
    /// Run one part of the batch into the shared --out: K/N (shard K of N, in
    /// contiguous blocks of the runs), slurm (from SLURM_ARRAY_TASK_ID,
    /// SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT), k8s/N or k8s (from
    /// JOB_COMPLETION_INDEX, and N or OODWATCH_SHARD_COUNT). Shards write no
    /// summary: once all have finished, `--resume` writes it.
    #[arg(long, value_name = "K/N|slurm|k8s[/N]")]
    shard: Option<ShardSpec>,
}

/// Runs `batch`.
pub fn execute(args: BatchArgs) -> anyhow::Result<()> {
    let spec = BatchSpec::load(&args.file)?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        bail!("--jobs must be at least 1");
    }
    if args.record {
        // Refused before any calibration when this build cannot record.
        crate::recording::file(args.out.join("recording.rrd"))?;
    }
    let shard = args
        .shard
        .map(|s| s.resolve(&|name| std::env::var(name).ok()))
        .transpose()?;
    let how = BatchRun {
        jobs,
        resume: args.resume,
        record: args.record,
        shard,
    };
    let report = run_batch(&spec, &args.out, how)?;
    let count = match report.shard {
        Some(s) => format!("shard {s}: {} of {}", report.total, report.batch_total),
        None => report.total.to_string(),
    };
    println!(
        "{count} runs: {} finished now, {} already done, {} failed -> {}",
        report.finished,
        report.skipped,
        report.failed.len(),
        args.out.display()
    );
    for f in &report.files {
        println!("wrote {}", f.display());
    }
    for (run, why) in &report.failed {
        eprintln!("failed {run}: {why}");
    }
    if report.shard.is_some() && report.failed.is_empty() {
        println!(
            "once every shard has finished: oodwatch batch {} --out {} --resume (writes the summary)",
            args.file.display(),
            args.out.display()
        );
    }
    let failed = (!report.failed.is_empty()).then(|| {
        format!(
            "{} of {} runs failed (the others are saved; rerun with --resume)",
            report.failed.len(),
            report.total
        )
    });
    match (failed, &report.summary_error) {
        (None, None) => {}
        (Some(failed), None) => bail!("{failed}"),
        (None, Some(why)) => bail!("the runs are saved, but not the summary: {why}"),
        (Some(failed), Some(why)) => bail!("{failed}; the summary was not written either: {why}"),
    }
    Ok(())
}
