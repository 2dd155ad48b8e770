//! Serialisable report types shared by the subcommands.

use std::sync::atomic::{AtomicBool, Ordering};

use detector::{Estimate, Quadrature};
use serde::Serialize;

/// Whether progress output is silenced (the global `--quiet` flag).
static QUIET: AtomicBool = AtomicBool::new(false);

/// Silences (or restores) progress output for the rest of the process.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether progress output is silenced.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A Monte Carlo estimate as printed in JSON.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct EstimateJson {
    /// Mean run length.
    pub mean: f64,
    /// Standard error.
    pub stderr: f64,
    /// Runs censored at the maximum length.
    pub censored: usize,
}

impl From<Estimate> for EstimateJson {
    fn from(e: Estimate) -> Self {
        Self {
            mean: e.mean,
            stderr: e.stderr,
            censored: e.censored,
        }
    }
}

/// A number computed by quadrature, with its error bound, as printed in JSON.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct QuadratureJson {
    /// The value.
    pub value: f64,
    /// Its estimated absolute error.
    pub error: f64,
}

impl From<Quadrature> for QuadratureJson {
    fn from(q: Quadrature) -> Self {
        Self {
            value: q.value,
            error: q.error,
        }
    }
}

/// Formats an estimate for text output: `mean ± stderr (n censored)`.
pub fn estimate_text(e: &Estimate) -> String {
    format!("{:.2} ± {:.2} ({} censored)", e.mean, e.stderr, e.censored)
}

/// Prints `value` as pretty JSON on stdout.
pub fn print_json<T: Serialize>(value: &T) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
