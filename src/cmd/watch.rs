//! `oodwatch watch`: a detector on a user's error stream, online.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use detector::{AnyDetector, Detector};
use serde::Serialize;

use super::detector_args::{DetectorArgs, McArgs};
use crate::output::{estimate_text, quiet};
use crate::stream::Numbers;

/// Arguments of `watch`.
#[derive(Debug, Args)]
pub struct WatchArgs {
    /// The stream: a file, or `-` for standard input. Read line by line as it
    /// arrives, so `tail -f errors.csv | oodwatch watch --input - …` watches live.
    #[arg(long, value_name = "FILE|-")]
    input: PathBuf,
    /// Read this column of a CSV stream whose first line is its header. Without it,
    /// one number per line. Blank lines and `#` comments are skipped either way.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    #[command(flatten)]
    detector: DetectorArgs,
    /// Alarm threshold b.
    #[arg(
        long,
        value_name = "B",
        allow_hyphen_values = true,
        required_unless_present = "mtfa",
        conflicts_with = "mtfa"
    )]
    threshold: Option<f64>,
    /// Calibrate the threshold to this mean time to false alarm, in samples, by
    /// Monte Carlo under the pre-change law (--actual-pre, default --pre).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    mtfa: Option<f64>,
    #[command(flatten)]
    mc: McArgs,
    /// Output on stdout: one line per alarm, as text or as JSON objects (`index`,
    /// the 0-based sample; `line`; `value`; `statistic`; `threshold`; `detector`).
    #[arg(long, value_enum, default_value_t = WatchFormat::Text)]
    format: WatchFormat,
    /// Count lines without a number and go on, instead of stopping at the first.
    #[arg(long)]
    skip_bad: bool,
}

/// Output format of `watch`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WatchFormat {
    /// One line of text per alarm.
    Text,
    /// One JSON object per line per alarm.
    Jsonl,
}

/// An alarm, as a `jsonl` line.
#[derive(Serialize)]
struct Alarm<'a> {
    index: u64,
    line: usize,
    value: f64,
    statistic: f64,
    threshold: f64,
    detector: &'a str,
}

/// What a stream gave.
#[derive(Debug, Default)]
struct Counts {
    samples: u64,
    alarms: u64,
    bad_lines: u64,
    first_bad_line: Option<usize>,
}

/// Runs `watch`.
pub fn execute(args: WatchArgs) -> anyhow::Result<()> {
    let detector = build(&args)?;
    let name = if args.input.as_os_str() == "-" {
        "standard input".to_owned()
    } else {
        args.input.display().to_string()
    };
    let reader: Box<dyn BufRead> = if args.input.as_os_str() == "-" {
        Box::new(BufReader::with_capacity(1 << 16, io::stdin()))
    } else {
        let file = File::open(&args.input).with_context(|| format!("cannot read {name}"))?;
        Box::new(BufReader::with_capacity(1 << 16, file))
    };
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let watched = watch(
        reader,
        &name,
        args.column.as_deref(),
        detector,
        args.format,
        args.skip_bad,
        &mut out,
    )
    .and_then(|counts| out.flush().map(|()| counts).map_err(Into::into));
    let counts = match watched {
        // `oodwatch watch … | head`: the reader is gone; stop as a shell stops a
        // process on SIGPIPE.
        Err(e) if closed_pipe(&e) => std::process::exit(141),
        other => other?,
    };
    if !quiet() {
        let mut summary = format!(
            "watch: {} samples, {} alarms",
            counts.samples, counts.alarms
        );
        if counts.bad_lines > 0 {
            summary += &format!(
                ", {} lines without a number skipped (the first: line {})",
                counts.bad_lines,
                counts.first_bad_line.unwrap_or_default()
            );
        }
        eprintln!("{summary}");
    }
    Ok(())
}

/// Whether `e` is a write to a closed pipe.
fn closed_pipe(e: &anyhow::Error) -> bool {
    let kind = e
        .downcast_ref::<io::Error>()
        .map(io::Error::kind)
        .or_else(|| {
            e.downcast_ref::<serde_json::Error>()
                .and_then(serde_json::Error::io_error_kind)
        });
    kind == Some(io::ErrorKind::BrokenPipe)
}

/// The detector at the given threshold, or at the one calibrated to `--mtfa`.
fn build(args: &WatchArgs) -> anyhow::Result<AnyDetector> {
    let threshold = match (args.threshold, args.mtfa) {
        (Some(b), _) => {
            if !b.is_finite() {
                bail!("--threshold must be a finite number, got {b}");
            }
            b
        }
        (None, Some(mtfa)) => {
            let unset = args.detector.build(0.0)?;
            let pre = args.detector.pre_law()?;
            let cal = detector::calibrate(&unset, &pre, mtfa, &args.mc.options())?;
            if !quiet() {
                eprintln!(
                    "watch: {} threshold {:.6} for an MTFA of {mtfa} samples (Monte Carlo \
                     MTFA {})",
                    args.detector.detector,
                    cal.threshold,
                    estimate_text(&cal.mtfa)
                );
            }
            cal.threshold
        }
        (None, None) => bail!("give --threshold B or --mtfa N"),
    };
    args.detector.build(threshold)
}

/// Feeds the numbers of `reader` to `detector`, writing one line per alarm to
/// `out` (flushed at once) and restarting the detector after each.
fn watch(
    reader: impl BufRead,
    name: &str,
    column: Option<&str>,
    mut detector: AnyDetector,
    format: WatchFormat,
    skip_bad: bool,
    out: &mut impl Write,
) -> anyhow::Result<Counts> {
    let mut numbers = Numbers::new(reader, column);
    let mut counts = Counts::default();
    let detector_name = detector.name();
    let threshold = detector.threshold();
    while let Some(item) = numbers
        .next_item()
        .with_context(|| format!("reading {name}"))?
    {
        let value = match item {
            Ok(v) => v,
            Err(bad) if skip_bad => {
                counts.bad_lines += 1;
                counts.first_bad_line.get_or_insert(bad.line);
                continue;
            }
            Err(bad) => bail!(
                "{name}:{}: {} (--skip-bad counts such lines and goes on)",
                bad.line,
                bad.reason
            ),
        };
        let index = counts.samples;
        counts.samples += 1;
        let step = detector.update(value);
        if !step.alarm {
            continue;
        }
        counts.alarms += 1;
        let line = numbers.line();
        match format {
            WatchFormat::Text => writeln!(
                out,
                "alarm at sample {index} (line {line}): value {value}, {detector_name} \
                 statistic {:.6}, threshold {threshold:.6}",
                step.statistic
            )?,
            WatchFormat::Jsonl => {
                let alarm = Alarm {
                    index,
                    line,
                    value,
                    statistic: step.statistic,
                    threshold,
                    detector: detector_name,
                };
                serde_json::to_writer(&mut *out, &alarm)?;
                out.write_all(b"\n")?;
            }
        }
        out.flush()?;
        detector.reset();
    }
    if numbers.header_missing() {
        bail!(
            "{name}: no header line with column '{}'",
            column.unwrap_or_default()
        );
    }
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use detector::{DetectorKind, DetectorOptions, Gaussian, Gmm};

    fn single(threshold: f64) -> AnyDetector {
        let f = Gmm::single(Gaussian::new(0.0, 1.0).unwrap());
        let g = Gmm::single(Gaussian::new(2.0, 1.0).unwrap());
        AnyDetector::build(
            DetectorKind::Single,
            &f,
            &g,
            &DetectorOptions::default(),
            threshold,
        )
        .unwrap()
    }

    fn run(text: &str, column: Option<&str>, skip_bad: bool) -> anyhow::Result<(Counts, String)> {
        let mut out = Vec::new();
        let counts = watch(
            text.as_bytes(),
            "s",
            column,
            single(5.0),
            WatchFormat::Jsonl,
            skip_bad,
            &mut out,
        )?;
        Ok((counts, String::from_utf8(out).unwrap()))
    }

    #[test]
    fn alarms_restart_the_detector_and_match_a_plain_loop() {
        let values: Vec<f64> = (0..400)
            .map(|i| if (i / 50) % 2 == 1 { 3.0 } else { -0.5 })
            .collect();
        let text: String = values.iter().map(|v| format!("{v}\n")).collect();
        let (counts, out) = run(&text, None, false).unwrap();
        let mut expected = Vec::new();
        let mut d = single(5.0);
        for (i, &v) in values.iter().enumerate() {
            if d.update(v).alarm {
                expected.push(i as u64);
                d.reset();
            }
        }
        let got: Vec<u64> = out
            .lines()
            .map(|l| {
                serde_json::from_str::<serde_json::Value>(l).unwrap()["index"]
                    .as_u64()
                    .unwrap()
            })
            .collect();
        assert!(expected.len() >= 4);
        assert_eq!(got, expected);
        assert_eq!(counts.alarms, expected.len() as u64);
        assert_eq!(counts.samples, 400);
        let first: serde_json::Value = serde_json::from_str(out.lines().next().unwrap()).unwrap();
        assert_eq!(first["detector"], "single");
        assert_eq!(first["value"], 3.0);
        assert_eq!(first["line"], first["index"].as_u64().unwrap() + 1);
    }

    #[test]
    fn a_bad_line_stops_the_watch_unless_skipped() {
        let text = "ade\n1\noops\n2\n";
        let e = run(text, Some("ade"), false).unwrap_err().to_string();
        assert!(
            e.starts_with("s:3: column 'ade': 'oops' is not a number"),
            "{e}"
        );
        let (counts, _) = run(text, Some("ade"), true).unwrap();
        assert_eq!(
            (counts.samples, counts.bad_lines, counts.first_bad_line),
            (2, 1, Some(3))
        );
    }

    #[test]
    fn a_stream_without_its_header_is_an_error() {
        let e = run("", Some("ade"), false).unwrap_err().to_string();
        assert_eq!(e, "s: no header line with column 'ade'");
    }
}
