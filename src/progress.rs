//! Progress of a long command on stderr, stage by stage: a bar with a spinner on a
//! terminal, timed lines otherwise (`[   3.2 s] calibrating for straight-deceptive`),
//! nothing at all with `--quiet` ([`crate::output::quiet`]).
//!
//! Progress never goes to stdout: what a command prints there (its tables, where its
//! files went) goes through [`Progress::say`], which keeps the bar out of the way.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressFinish, ProgressStyle};
use sim::{BackendError, BackendKind, Frame, TrafficBackend};
use stack::BackendFactory;
use stack::record::Recorder;

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// A bar redrawn in place (stderr is a terminal).
    Bar,
    /// One timed line per stage (stderr is a file or a pipe).
    Lines,
    /// Nothing (`--quiet`).
    Quiet,
}

/// The stages of one command, shown as each starts.
pub struct Progress {
    bar: ProgressBar,
    mode: Mode,
    started: Instant,
    /// Stages started so far; starting one completes the one before.
    stages: AtomicU64,
}

impl Progress {
    /// Progress over `stages` stages, drawn on stderr (hidden with `--quiet`).
    pub fn new(stages: u64) -> Self {
        let quiet = crate::output::quiet();
        let target = if quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        };
        let bar = ProgressBar::with_draw_target(Some(stages), target)
            .with_finish(ProgressFinish::AndClear);
        let mode = match (quiet, bar.is_hidden()) {
            (true, _) => Mode::Quiet,
            (false, true) => Mode::Lines,
            (false, false) => Mode::Bar,
        };
        if mode == Mode::Bar {
            if let Ok(style) = ProgressStyle::with_template(
                "{spinner} {elapsed:>4} [{bar:20}] {pos}/{len} {wide_msg}",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.enable_steady_tick(Duration::from_millis(120));
        }
        Self {
            bar,
            mode,
            started: Instant::now(),
            stages: AtomicU64::new(0),
        }
    }

    /// Starts a stage (and so completes the one before): its name on the bar, or a
    /// line on stderr with the seconds since the start.
    pub fn stage(&self, message: impl Into<String>) {
        let message = message.into();
        if self.stages.fetch_add(1, Ordering::Relaxed) > 0 {
            self.bar.inc(1);
        }
        if self.mode == Mode::Lines {
            eprintln!(
                "[{:>6.1} s] {message}",
                self.started.elapsed().as_secs_f64()
            );
        }
        self.bar.set_message(message);
    }

    /// Prints `line` on stdout, with the bar cleared while it does.
    pub fn say(&self, line: &str) {
        self.bar.suspend(|| println!("{line}"));
    }

    /// Completes the last stage and clears the bar (dropping the progress clears it
    /// too, on the way out of an error).
    pub fn finish(&self) {
        if let Some(len) = self.bar.length() {
            self.bar.set_position(len);
        }
        self.bar.finish_and_clear();
    }

    /// A recorder that shows how far the run it watches has gone, before the stage
    /// on the bar: `sim 12/90 s: …` (nothing without a terminal: a line a second
    /// would drown the stages).
    pub fn run_clock(&self, duration_s: f64) -> RunClock<'_> {
        RunClock {
            progress: self,
            stage: None,
            duration_s,
            shown_s: None,
        }
    }

    /// `backends`, with the `n`-th backend made starting the stage `stages[n]`: how a
    /// pipeline that makes one backend per run (the monitored run, then its
    /// comparisons) shows which run it is on, without being told about progress.
    pub fn per_backend<'p>(
        &'p self,
        backends: &'p dyn BackendFactory,
        stages: Vec<String>,
    ) -> StagedBackends<'p> {
        StagedBackends {
            progress: self,
            backends,
            stages,
            made: AtomicU64::new(0),
        }
    }
}

/// See [`Progress::run_clock`].
pub struct RunClock<'p> {
    progress: &'p Progress,
    /// The stage the run belongs to, as shown when its first frame came.
    stage: Option<String>,
    duration_s: f64,
    /// The whole second last shown.
    shown_s: Option<u64>,
}

impl Recorder for RunClock<'_> {
    fn frame(&mut self, frame: &Frame) {
        if self.progress.mode != Mode::Bar {
            return;
        }
        // Whole seconds of simulated time only: the cast saturates, and a negative
        // or NaN time shows as 0.
        let second = frame.time_s.max(0.0).floor() as u64;
        if self.shown_s != Some(second) {
            self.shown_s = Some(second);
            let bar = &self.progress.bar;
            let stage = self.stage.get_or_insert_with(|| bar.message());
            bar.set_message(format!("sim {second}/{:.0} s: {stage}", self.duration_s));
        }
    }
}

/// See [`Progress::per_backend`].
pub struct StagedBackends<'p> {
    progress: &'p Progress,
    backends: &'p dyn BackendFactory,
    stages: Vec<String>,
    made: AtomicU64,
}

impl BackendFactory for StagedBackends<'_> {
    fn make(&self, kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> {
        let n = self.made.fetch_add(1, Ordering::Relaxed);
        if let Some(stage) = usize::try_from(n).ok().and_then(|n| self.stages.get(n)) {
            self.progress.stage(stage.clone());
        }
        self.backends.make(kind)
    }
}

/// The stages of one experiment of `scenario`, one per backend it makes (see
/// [`Progress::per_backend`]): the monitored run, then the comparisons without
/// handover, with the oracle's and, when `tiered`, with tiered alarms (a replay
/// runs once, open loop).
pub fn experiment_stages(scenario: &scenarios::Scenario, tiered: bool) -> Vec<String> {
    let name = scenario.name();
    if scenario.replay().is_some() {
        return vec![format!("replaying {name} open loop")];
    }
    let mut stages = vec![
        format!("running {name}: the monitored closed loop"),
        format!("running {name}: comparison without handover"),
        format!("running {name}: comparison with the oracle's handover"),
    ];
    if tiered {
        stages.push(format!(
            "running {name}: comparison with tiered alarms (cautious from the warning)"
        ));
    }
    stages
}
