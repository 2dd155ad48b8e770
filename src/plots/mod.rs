//! Figures, each written as PNG and SVG (plotters): of a run, the trajectories, the
//! error stream with every detector's statistic against its threshold (the paper's
//! Fig. 8) and error histograms with the fitted mixtures (Fig. 5); of the
//! reproduction, delays at one MTFA (Fig. 9) and delay against MTFA (Fig. 10); of
//! `realism`, quantile–quantile panels of a scenario against recordings; of a
//! batch, its paired outcomes per group and its measures against each swept
//! parameter.

mod figure;
mod figures;
mod outcomes;
mod paper;
mod realism;
mod sweep;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{Context, anyhow};
use plotters::prelude::*;

pub use figure::Figure;
use figure::plot_err;
pub use figures::{HistogramFigure, StreamFigure, TrajectoryFigure};
pub use outcomes::{Interval, OutcomeGroup, OutcomesFigure};
pub use paper::{DelayBarsFigure, TradeOffFigure};
pub use realism::QqFigure;
pub use sweep::{SweepFigure, SweepSeries};

/// The font of every figure's text, shipped with the program: DejaVu Sans
/// (Bitstream Vera licence, see `assets/fonts/DejaVuSans-LICENSE.txt`), so that
/// plotting never depends on the fonts a machine has.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "the embedded font is not usable".to_owned())
        })
        .clone()
}

/// Writes `figure` to `dir/stem.svg` and `dir/stem.png`; returns the files written.
pub fn save(dir: &Path, stem: &str, figure: &impl Figure) -> anyhow::Result<Vec<PathBuf>> {
    // Both backends lay text out with the registered font.
    register_font().map_err(|e| anyhow!("{e}"))?;
    let size = figure.size();
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        figure
            .draw(&root)
            .with_context(|| format!("drawing {}", svg.display()))?;
        root.present().map_err(plot_err)?;
    }
    let png = dir.join(format!("{stem}.png"));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        figure
            .draw(&root)
            .with_context(|| format!("drawing {}", png.display()))?;
        root.present().map_err(plot_err)?;
    }
    Ok(vec![svg, png])
}
