//! The figure of one swept parameter: detection rate, delay, false handovers and
//! runs with a collision per handover policy, each against the parameter's
//! values (evenly spaced, labelled with the values), one line per group of runs.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{Figure, legend, plot_err};
use super::figures::{category_label, colour, span};

/// One group's measures at each of the parameter's values (`None`: no run, or
/// nothing to measure there).
pub struct SweepSeries {
    /// The group (scenario, predictor, handover detector).
    pub label: String,
    /// Share of runs with an onset whose handover came at or after it.
    pub detection: Vec<Option<f64>>,
    /// Delay p10, median and p90 (s).
    pub delay: Vec<Option<(f64, f64, f64)>>,
    /// False handovers per hour of listening.
    pub false_per_hour: Vec<Option<f64>>,
    /// Share of runs with a collision: monitor, never, oracle.
    pub collisions: [Vec<Option<f64>>; 3],
}

/// The figure of one parameter.
pub struct SweepFigure {
    /// The parameter's name.
    pub parameter: String,
    /// Its values, as written.
    pub values: Vec<String>,
    /// One per group.
    pub series: Vec<SweepSeries>,
}

/// A p10–p90 interval per value.
type Band = Vec<Option<(f64, f64)>>;

/// The axis of the panels that show shares of runs (drawn from 0 to 1).
const SHARE: &str = "share of runs";

/// The policies of the collision panel.
const POLICIES: [&str; 3] = ["monitor", "never", "oracle"];

impl SweepFigure {
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        y_desc: &str,
        lines: &[(String, usize, Vec<Option<f64>>)],
        bands: &[(usize, Band)],
    ) -> anyhow::Result<()> {
        let shares = y_desc == SHARE;
        let all = lines
            .iter()
            .flat_map(|(_, _, v)| v.iter().flatten().copied())
            .chain(
                bands
                    .iter()
                    .flat_map(|(_, b)| b.iter().flatten().flat_map(|&(a, b)| [a, b])),
            );
        let (lo, hi) = if shares {
            (0.0, 1.05)
        } else {
            span(all.chain([0.0]))
        };
        let n = self.values.len().max(1);
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(-0.5..n as f64 - 0.5, lo..hi)
            .map_err(plot_err)?;
        let values = self.values.clone();
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_labels(n)
            .x_label_formatter(&|x| category_label(&values, *x))
            .x_desc(self.parameter.as_str())
            .y_desc(y_desc)
            .draw()
            .map_err(plot_err)?;
        for (c, band) in bands {
            let colour = colour(*c).mix(0.25);
            for (i, b) in band.iter().enumerate() {
                if let Some((a, b)) = b {
                    let x = i as f64;
                    chart
                        .draw_series([Rectangle::new(
                            [(x - 0.08, *a), (x + 0.08, *b)],
                            colour.filled(),
                        )])
                        .map_err(plot_err)?;
                }
            }
        }
        for (label, c, v) in lines {
            let colour = colour(*c);
            let points: Vec<(f64, f64)> = v
                .iter()
                .enumerate()
                .filter_map(|(i, y)| y.map(|y| (i as f64, y)))
                .collect();
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                .map_err(plot_err)?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(plot_err)?;
        }
        if !lines.is_empty() {
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }
}

impl Figure for SweepFigure {
    fn size(&self) -> (u32, u32) {
        (1400, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(&format!("Against {}", self.parameter), ("sans-serif", 20))
            .map_err(plot_err)?;
        let areas = root.split_evenly((2, 2));
        let per_group = |f: &dyn Fn(&SweepSeries) -> Vec<Option<f64>>| -> Vec<(String, usize, Vec<Option<f64>>)> {
            self.series
                .iter()
                .enumerate()
                .map(|(i, s)| (s.label.clone(), i, f(s)))
                .collect()
        };
        self.panel(
            &areas[0],
            "detection rate (handover at or after the onset)",
            SHARE,
            &per_group(&|s| s.detection.clone()),
            &[],
        )?;
        let bands: Vec<(usize, Band)> = self
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                (
                    i,
                    s.delay.iter().map(|d| d.map(|(a, _, b)| (a, b))).collect(),
                )
            })
            .collect();
        self.panel(
            &areas[1],
            "delay: median, p10–p90",
            "alarm − onset (s)",
            &per_group(&|s| s.delay.iter().map(|d| d.map(|(_, m, _)| m)).collect()),
            &bands,
        )?;
        self.panel(
            &areas[2],
            "false handovers",
            "per hour of listening",
            &per_group(&|s| s.false_per_hour.clone()),
            &[],
        )?;
        let collisions: Vec<(String, usize, Vec<Option<f64>>)> = self
            .series
            .iter()
            .enumerate()
            .flat_map(|(i, s)| {
                POLICIES.iter().enumerate().map(move |(j, p)| {
                    (
                        format!("{} · {p}", s.label),
                        i * POLICIES.len() + j,
                        s.collisions[j].clone(),
                    )
                })
            })
            .collect();
        self.panel(
            &areas[3],
            "runs with a collision, per handover policy",
            SHARE,
            &collisions,
            &[],
        )?;
        Ok(())
    }
}
