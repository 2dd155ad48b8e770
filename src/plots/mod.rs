//! Figures, each written as PNG and SVG (plotters): of a run, the trajectories, the
//! error stream with every detector's statistic against its threshold (the paper's
//! Fig. 8) and error histograms with the fitted mixtures (Fig. 5); of the
//! reproduction, delays at one MTFA (Fig. 9) and delay against MTFA (Fig. 10).

mod figure;
mod figures;
mod paper;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{Context, anyhow};
use plotters::prelude::*;

pub use figure::Figure;
use figure::plot_err;
pub use figures::{HistogramFigure, StreamFigure, TrajectoryFigure};
pub use paper::{DelayBarsFigure, TradeOffFigure};

/// Where the PNG text font is looked for, first match wins; `OODWATCH_FONT` overrides.
const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

fn register_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let candidates: Vec<PathBuf> = std::env::var_os("OODWATCH_FONT")
            .map(PathBuf::from)
            .into_iter()
            .chain(FONT_PATHS.iter().map(PathBuf::from))
            .collect();
        let path = candidates.iter().find(|p| p.is_file()).ok_or_else(|| {
            format!(
                "no TrueType font found for PNG text (set OODWATCH_FONT; looked in {})",
                FONT_PATHS.join(", ")
            )
        })?;
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| format!("{} is not a usable font", path.display()))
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
