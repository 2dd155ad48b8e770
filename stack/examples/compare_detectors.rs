//! The Rust half of `scripts/bench-compare.sh`: writes the streams that both sides
//! read, and measures oodwatch's own detectors on them.
//!
//! `cargo run --release -p sim --example compare_detectors -- OUT_DIR [PRE_STREAMS CHANGE_STREAMS]`
//!
//! 1. **Models.** Constant-velocity ADE errors are collected from the native
//!    simulator as `oodwatch run` collects them for calibration (three runs each):
//!    on `straight-id` (pre-change), and after the onset of each of [`CHANGES`]
//!    (post-change); a mixture is fitted to each pool (EM, K ≤ 3 by BIC).
//! 2. **Streams.** Every stream is drawn i.i.d. from those fitted mixtures with a
//!    fixed seed and written as little-endian `f64`: `speed.f64` (200,000
//!    pre-change samples), `pre.f64` (PRE_STREAMS pre-change streams of
//!    10 × MTFA_TARGET samples) and, per change, `change-NAME.f64` (CHANGE_STREAMS
//!    streams of CHANGE_AT − 1 pre-change samples, then post-change ones).
//! 3. **Ours.** Each detector is calibrated with `detector::calibrate` on the fitted
//!    pre-change mixture to MTFA_TARGET; its MTFA is then measured on `pre.f64`, its
//!    delay on each `change-NAME.f64` (streams with an alarm before the change left
//!    out and counted), and its `update` is timed on `speed.f64`.
//!
//! Writes `models.tsv` (what the Python side needs: the Single CUSUM's quadratic,
//! thresholds, sizes) and `ours.tsv` (the measurements), and prints both.

use std::error::Error;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use detector::{
    AnyDetector, Detector, DetectorKind, DetectorOptions, FitOptions, Gmm, Law, LogLikelihoodRatio,
    McOptions, calibrate, select_k,
};
use predict::{ConstantVelocity, Metric};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use sim::NativeBackend;
use stack::calibration::collect_pools;
use stack::monitor::{MonitorConfig, Watch};

/// Samples of the stream every detector is timed on.
const SPEED_SAMPLES: usize = 200_000;
/// The false-alarm rate every detector is brought to: mean samples to a false alarm.
const MTFA_TARGET: f64 = 1000.0;
/// Pre-change streams are this many times the target long (longer runs are censored).
const PRE_LEN_FACTOR: usize = 10;
/// Index (from 1) of the first post-change sample of a change stream.
const CHANGE_AT: usize = 101;
/// Post-change samples in a change stream.
const POST_LEN: usize = 2000;
/// Timed passes over the speed stream; the fastest counts.
const PASSES: usize = 7;
/// The post-change laws: a scenario's errors after its OOD onset. `intersection-ood`
/// is what `oodwatch run` calibrates on when a scenario has no onset (a large
/// change); in `straight-deceptive` the target drifts slowly towards the ego (a
/// subtle one).
const CHANGES: [&str; 2] = ["intersection-ood", "straight-deceptive"];
/// Detectors measured on the Rust side.
const KINDS: [DetectorKind; 4] = [
    DetectorKind::Single,
    DetectorKind::Mix,
    DetectorKind::ZScore,
    DetectorKind::ChiSquare,
];

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .ok_or("usage: compare_detectors OUT_DIR [PRE_STREAMS CHANGE_STREAMS]")?;
    let pre_streams: usize = args.next().map_or(Ok(400), |s| s.parse())?;
    let change_streams: usize = args.next().map_or(Ok(1000), |s| s.parse())?;
    let out = Path::new(&out);
    std::fs::create_dir_all(out)?;

    let (f, errors) = fitted_pre()?;
    let mut rng = Pcg64Mcg::seed_from_u64(20_240_601);
    let speed: Vec<f64> = (0..SPEED_SAMPLES).map(|_| f.sample(&mut rng)).collect();
    let pre_len = PRE_LEN_FACTOR * MTFA_TARGET as usize;
    let pre: Vec<Vec<f64>> = (0..pre_streams)
        .map(|_| (0..pre_len).map(|_| f.sample(&mut rng)).collect())
        .collect();
    write_f64(&out.join("speed.f64"), std::slice::from_ref(&speed))?;
    write_f64(&out.join("pre.f64"), &pre)?;

    let mut models = String::new();
    writeln!(models, "mtfa_target\t{MTFA_TARGET}")?;
    writeln!(models, "speed_samples\t{SPEED_SAMPLES}")?;
    writeln!(models, "pre_streams\t{pre_streams}\t{pre_len}")?;
    writeln!(models, "change_at\t{CHANGE_AT}")?;
    writeln!(models, "{}", mixture_row("pre", "straight-id", errors, &f))?;
    let mut ours = String::new();
    let options = DetectorOptions::default();
    let mc = McOptions {
        trials: 10_000,
        seed: 42,
        max_len: pre_len as u64,
    };
    for (index, name) in CHANGES.into_iter().enumerate() {
        let (g, errors) = fitted_post(name)?;
        writeln!(models, "{}", mixture_row("post", name, errors, &g))?;
        let change: Vec<Vec<f64>> = (0..change_streams)
            .map(|_| {
                let mut s: Vec<f64> = (1..CHANGE_AT).map(|_| f.sample(&mut rng)).collect();
                s.extend((0..POST_LEN).map(|_| g.sample(&mut rng)));
                s
            })
            .collect();
        write_f64(&out.join(format!("change-{name}.f64")), &change)?;
        writeln!(
            models,
            "change_streams\t{name}\t{change_streams}\t{}",
            CHANGE_AT - 1 + POST_LEN
        )?;
        for kind in KINDS {
            let uncalibrated = AnyDetector::build(kind, &f, &g, &options, 0.0)?;
            let cal = calibrate(&uncalibrated, &Law::Mixture(f.clone()), MTFA_TARGET, &mc)?;
            let mut det = AnyDetector::build(kind, &f, &g, &options, cal.threshold)?;
            if let (DetectorKind::Single, AnyDetector::Cusum(c)) = (kind, &det)
                && let LogLikelihoodRatio::Quadratic { a, b, c } = c.log_likelihood_ratio()
            {
                writeln!(
                    models,
                    "single_llr\t{name}\t{a}\t{b}\t{c}\t{}",
                    cal.threshold
                )?;
            }
            let (mtfa, mtfa_se, censored) = first_alarms(&mut det, &pre);
            let delay = delays(&mut det, &change);
            // Timed on the first change's models, those of `oodwatch run`'s default OOD.
            let ns = if index == 0 {
                time_updates_ns(&mut det, &speed)
            } else {
                f64::NAN
            };
            writeln!(
                ours,
                "{name}\t{kind}\t{}\t{mtfa}\t{mtfa_se}\t{censored}\t{}\t{}\t{}\t{}\t{ns}",
                cal.threshold, delay.mean, delay.stderr, delay.false_alarms, delay.censored
            )?;
        }
    }
    std::fs::write(out.join("models.tsv"), &models)?;
    std::fs::write(out.join("ours.tsv"), &ours)?;
    print!("{models}{ours}");
    Ok(())
}

/// `side  scenario  errors  mean  sd  w,mean,sd;…`
fn mixture_row(side: &str, scenario: &str, errors: usize, m: &Gmm) -> String {
    let parts: Vec<String> = m
        .components()
        .iter()
        .map(|c| format!("{},{},{}", c.weight, c.gaussian.mean(), c.gaussian.sd()))
        .collect();
    format!(
        "{side}\t{scenario}\t{errors}\t{}\t{}\t{}",
        m.mean(),
        m.variance().sqrt(),
        parts.join(";")
    )
}

/// The monitor set-up that collects the errors `oodwatch run` calibrates on.
fn pool_config(sc: &scenarios::Scenario) -> MonitorConfig {
    MonitorConfig::scoring(Watch::from(sc.monitor()), 10.0)
}

/// Fits `side` of the errors of the constant-velocity predictor on `name`
/// (runs with seeds 1–3) and says how many errors there were.
fn fitted(name: &str, post: bool) -> Result<(Gmm, usize), Box<dyn Error>> {
    let sc = stack::sources::resolve(name)?;
    let s = sc.sampling();
    let cv = ConstantVelocity::new(s.history_frames, s.future_frames)?;
    let pools = collect_pools(&mut NativeBackend::new(), &sc, 1..4, &cv, &pool_config(&sc))?;
    let (pre, after) = pools.values(Metric::Ade);
    let values = if post { after } else { pre };
    let fit = select_k(&values, 3, &FitOptions::default())?;
    Ok((fit.best.gmm, values.len()))
}

/// The pre-change mixture: errors on `straight-id`.
fn fitted_pre() -> Result<(Gmm, usize), Box<dyn Error>> {
    fitted("straight-id", false)
}

/// A post-change mixture: errors on `name` from its OOD onset.
fn fitted_post(name: &str) -> Result<(Gmm, usize), Box<dyn Error>> {
    fitted(name, true)
}

/// Mean (± standard error) index of the first alarm over `streams`, and how many had
/// none (counted at their length).
fn first_alarms(det: &mut AnyDetector, streams: &[Vec<f64>]) -> (f64, f64, usize) {
    let mut censored = 0;
    let times: Vec<f64> = streams
        .iter()
        .map(|s| {
            det.reset();
            match s.iter().position(|&x| det.update(x).alarm) {
                Some(i) => (i + 1) as f64,
                None => {
                    censored += 1;
                    s.len() as f64
                }
            }
        })
        .collect();
    let (mean, se) = mean_se(&times);
    (mean, se, censored)
}

/// Delays on the change streams without an alarm before the change.
struct Delays {
    mean: f64,
    stderr: f64,
    false_alarms: usize,
    censored: usize,
}

fn delays(det: &mut AnyDetector, streams: &[Vec<f64>]) -> Delays {
    let (mut false_alarms, mut censored) = (0, 0);
    let mut delays = Vec::new();
    for s in streams {
        det.reset();
        match s.iter().position(|&x| det.update(x).alarm) {
            Some(i) if i + 1 < CHANGE_AT => false_alarms += 1,
            Some(i) => delays.push((i + 2 - CHANGE_AT) as f64),
            None => {
                censored += 1;
                delays.push((s.len() + 1 - CHANGE_AT) as f64);
            }
        }
    }
    let (mean, stderr) = mean_se(&delays);
    Delays {
        mean,
        stderr,
        false_alarms,
        censored,
    }
}

/// Nanoseconds per `update` over `xs`: the fastest of [`PASSES`] passes.
fn time_updates_ns(det: &mut AnyDetector, xs: &[f64]) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..PASSES {
        det.reset();
        let started = Instant::now();
        let mut alarms = 0u64;
        for &x in xs {
            alarms += u64::from(black_box(det.update(black_box(x))).alarm);
        }
        black_box(alarms);
        best = best.min(started.elapsed().as_secs_f64());
    }
    best * 1e9 / xs.len() as f64
}

fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

/// Streams of equal length, one after the other, as little-endian `f64`.
fn write_f64(path: &Path, streams: &[Vec<f64>]) -> std::io::Result<()> {
    let bytes: Vec<u8> = streams
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    std::fs::write(path, bytes)
}
