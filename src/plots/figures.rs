//! The three figures of a run.

use detector::Gmm;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{Figure, legend, plot_err};

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

pub(super) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A range of values narrower than this is drawn as one unit around its values.
const FLAT_SPAN: f64 = 1e-9;

/// The label of category axis position `x` (categories at 0, 1, …): the
/// category's own at a whole position, nothing between.
pub(super) fn category_label(labels: &[String], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() < 1e-6 && i >= 0.0 {
        labels.get(i as usize).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

pub(super) fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        (0.0, 1.0)
    } else if hi - lo < FLAT_SPAN {
        (lo - 0.5, hi + 0.5)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// Paths of the ego and of the monitored agents, with where the onset and the alarm
/// happened.
pub struct TrajectoryFigure {
    /// Title.
    pub title: String,
    /// `(label, path)`, the ego first.
    pub paths: Vec<(String, Vec<(f64, f64)>)>,
    /// `(label, position)` markers.
    pub markers: Vec<(String, (f64, f64))>,
}

impl Figure for TrajectoryFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let all = || self.paths.iter().flat_map(|(_, p)| p.iter().copied());
        let (x0, x1) = span(all().map(|p| p.0));
        let (y0, y1) = span(all().map(|p| p.1));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .draw()
            .map_err(plot_err)?;
        for (i, (label, path)) in self.paths.iter().enumerate() {
            let c = colour(i);
            chart
                .draw_series(LineSeries::new(path.iter().copied(), c.stroke_width(2)))
                .map_err(plot_err)?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        for (i, (label, at)) in self.markers.iter().enumerate() {
            let c = colour(self.paths.len() + i);
            chart
                .draw_series(std::iter::once(Circle::new(*at, 6, c.filled())))
                .map_err(plot_err)?
                .label(label.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
        Ok(())
    }
}

/// The error stream over time and each detector's statistic over its threshold.
pub struct StreamFigure {
    /// Title.
    pub title: String,
    /// Metric name for the axis.
    pub metric: String,
    /// `(time, error)`.
    pub errors: Vec<(f64, f64)>,
    /// `(detector, [(time, statistic / threshold)])`.
    pub statistics: Vec<(String, Vec<(f64, f64)>)>,
    /// OOD onset.
    pub onset_s: Option<f64>,
    /// Handover alarm.
    pub alarm_s: Option<f64>,
}

impl StreamFigure {
    fn marks<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<
            '_,
            DB,
            Cartesian2d<
                plotters::coord::types::RangedCoordf64,
                plotters::coord::types::RangedCoordf64,
            >,
        >,
        y: (f64, f64),
    ) -> anyhow::Result<()> {
        for (label, t, c) in [
            ("OOD onset", self.onset_s, BLACK),
            ("alarm", self.alarm_s, RED),
        ] {
            if let Some(t) = t {
                chart
                    .draw_series(LineSeries::new([(t, y.0), (t, y.1)], c.stroke_width(1)))
                    .map_err(plot_err)?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
            }
        }
        Ok(())
    }
}

impl Figure for StreamFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let (upper, lower) = root.split_vertically(330);
        let times = self
            .errors
            .iter()
            .map(|p| p.0)
            .chain(self.onset_s)
            .chain(self.alarm_s);
        let (t0, t1) = span(times);
        let (e0, e1) = span(self.errors.iter().map(|p| p.1).chain([0.0]));
        let mut top = ChartBuilder::on(&upper)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(56)
            .build_cartesian_2d(t0..t1, e0..e1)
            .map_err(plot_err)?;
        top.configure_mesh()
            .y_desc(format!("{} (m)", self.metric))
            .draw()
            .map_err(plot_err)?;
        top.draw_series(LineSeries::new(
            self.errors.iter().copied(),
            colour(0).stroke_width(1),
        ))
        .map_err(plot_err)?
        .label(format!("{} of the watched agents", self.metric))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour(0)));
        self.marks(&mut top, (e0, e1))?;
        legend(&mut top, SeriesLabelPosition::MiddleRight)?;

        let (s0, s1) = span(
            self.statistics
                .iter()
                .flat_map(|(_, v)| v.iter().map(|p| p.1.min(3.0)))
                .chain([0.0, 1.2]),
        );
        let mut bottom = ChartBuilder::on(&lower)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(t0..t1, s0..s1)
            .map_err(plot_err)?;
        bottom
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("statistic / threshold")
            .draw()
            .map_err(plot_err)?;
        for (i, (name, points)) in self.statistics.iter().enumerate() {
            let c = colour(i + 1);
            bottom
                .draw_series(LineSeries::new(
                    points.iter().map(|&(t, v)| (t, v.min(3.0))),
                    c.stroke_width(2),
                ))
                .map_err(plot_err)?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        bottom
            .draw_series(LineSeries::new(
                [(t0, 1.0), (t1, 1.0)],
                BLACK.stroke_width(1),
            ))
            .map_err(plot_err)?
            .label("threshold b")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        self.marks(&mut bottom, (s0, s1))?;
        legend(&mut bottom, SeriesLabelPosition::MiddleRight)?;
        Ok(())
    }
}

/// Histograms of the pre- and post-change errors with their fitted mixtures.
pub struct HistogramFigure {
    /// Title.
    pub title: String,
    /// Metric name.
    pub metric: String,
    /// Pre-change errors and their mixture.
    pub pre: (Vec<f64>, Gmm),
    /// Post-change errors and their mixture.
    pub post: (Vec<f64>, Gmm),
}

impl Figure for HistogramFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut all: Vec<f64> = self.pre.0.iter().chain(&self.post.0).copied().collect();
        all.sort_by(f64::total_cmp);
        // The top 1 % would stretch the axis over an empty tail.
        let hi = all
            .get(((all.len() as f64) * 0.99) as usize)
            .copied()
            .unwrap_or(1.0)
            .max(1e-3);
        let bins = 40;
        let width = hi / bins as f64;
        let density = |v: &[f64]| -> Vec<f64> {
            let mut h = vec![0.0; bins];
            for &x in v {
                let i = (x / width).floor();
                if i >= 0.0 && (i as usize) < bins {
                    h[i as usize] += 1.0;
                }
            }
            let n = v.len().max(1) as f64;
            h.into_iter().map(|c| c / (n * width)).collect()
        };
        let (dp, dq) = (density(&self.pre.0), density(&self.post.0));
        let curve = |g: &Gmm| {
            (0..=200)
                .map(|i| hi * i as f64 / 200.0)
                .map(|x| (x, g.pdf(x)))
                .collect::<Vec<_>>()
        };
        let (cp, cq) = (curve(&self.pre.1), curve(&self.post.1));
        let top = dp
            .iter()
            .chain(&dq)
            .copied()
            .chain(cp.iter().chain(&cq).map(|p| p.1))
            .fold(0.0, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..hi, 0.0..top.max(1e-6))
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc(format!("{} (m)", self.metric))
            .y_desc("density")
            .draw()
            .map_err(plot_err)?;
        for (i, (label, h, c)) in [
            ("pre-change (ID)", &dp, &cp),
            ("post-change (OOD)", &dq, &cq),
        ]
        .into_iter()
        .enumerate()
        {
            let colour = colour(i);
            chart
                .draw_series(h.iter().enumerate().map(|(b, &d)| {
                    let x = b as f64 * width;
                    Rectangle::new([(x, 0.0), (x + width, d)], colour.mix(0.35).filled())
                }))
                .map_err(plot_err)?
                .label(format!("{label} errors"))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour.mix(0.35).filled())
                });
            chart
                .draw_series(LineSeries::new(c.iter().copied(), colour.stroke_width(2)))
                .map_err(plot_err)?
                .label(format!("{label} fitted mixture"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
        Ok(())
    }
}
