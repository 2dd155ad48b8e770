//! The realism figure: quantile–quantile panels of a scenario against recordings.

use plotters::coord::Shift;
use plotters::prelude::*;
use predict::Metric;
use stack::realism::{Profile, Sorted};

use super::figure::{Figure, plot_err};
use super::figures::{colour, span};

/// Quantiles drawn per panel: 1 % to 99 %.
const LEVELS: usize = 99;

/// Panels per row.
const COLUMNS: usize = 4;

/// One panel: the scenario's quantiles (y) against the recordings' (x).
pub struct QqPanel {
    /// What is compared, with its unit.
    pub label: String,
    /// `(recordings, scenario)` quantile pairs.
    pub points: Vec<(f64, f64)>,
}

/// Quantile–quantile panels of every compared quantity; points on the diagonal
/// mean the scenario matches the recordings there.
pub struct QqFigure {
    /// Title.
    pub title: String,
    /// Panels, in order.
    pub panels: Vec<QqPanel>,
}

impl QqFigure {
    /// The panels of `a` (scenario) against `b` (recordings): the first
    /// predictor's ADE and FDE, then speed, acceleration, jerk, gap and headway.
    pub fn of(a: &Profile, b: &Profile) -> Self {
        let mut pairs: Vec<(String, &[f64], &[f64])> = Vec::new();
        if let (Some(pa), Some(pb)) = (a.errors.first(), b.errors.first()) {
            for m in [Metric::Ade, Metric::Fde] {
                pairs.push((format!("{} {} (m)", pa.label, m.name()), pa.of(m), pb.of(m)));
            }
        }
        let (ka, kb) = (&a.kinematics, &b.kinematics);
        pairs.extend([
            (
                "speed (m/s)".to_owned(),
                &ka.speed_mps[..],
                &kb.speed_mps[..],
            ),
            (
                "acceleration (m/s²)".to_owned(),
                &ka.accel_mps2,
                &kb.accel_mps2,
            ),
            ("jerk (m/s³)".to_owned(), &ka.jerk_mps3, &kb.jerk_mps3),
            ("gap ahead (m)".to_owned(), &ka.gap_m, &kb.gap_m),
            ("time headway (s)".to_owned(), &ka.headway_s, &kb.headway_s),
        ]);
        let panels = pairs
            .into_iter()
            .filter_map(|(label, x, y)| {
                let (sx, sy) = (Sorted::new(x.to_vec()), Sorted::new(y.to_vec()));
                let points = (1..=LEVELS)
                    .map(|k| k as f64 / (LEVELS + 1) as f64)
                    .map(|q| Some((sy.quantile(q)?, sx.quantile(q)?)))
                    .collect::<Option<Vec<_>>>()?;
                Some(QqPanel { label, points })
            })
            .collect();
        QqFigure {
            title: format!(
                "{} (y) against {} (x): quantiles 1–99 %",
                a.source, b.source
            ),
            panels,
        }
    }
}

impl Figure for QqFigure {
    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(COLUMNS).max(1) as u32;
        (1400, 60 + 320 * rows)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(&self.title, ("sans-serif", 20))
            .map_err(plot_err)?;
        let rows = self.panels.len().div_ceil(COLUMNS).max(1);
        let areas = root.split_evenly((rows, COLUMNS));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let both = || panel.points.iter().flat_map(|&(x, y)| [x, y]);
            let (lo, hi) = span(both());
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.label, ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(lo..hi, lo..hi)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .x_desc("recordings")
                .y_desc("scenario")
                .draw()
                .map_err(plot_err)?;
            chart
                .draw_series(LineSeries::new([(lo, lo), (hi, hi)], BLACK.mix(0.4)))
                .map_err(plot_err)?;
            let c = colour(0);
            chart
                .draw_series(panel.points.iter().map(|&p| Circle::new(p, 2, c.filled())))
                .map_err(plot_err)?;
        }
        Ok(())
    }
}
