//! Figures of the reproduction that a single run does not have: delays of every
//! detector at one MTFA (the paper's Fig. 9) and delay against MTFA (Fig. 10).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{Figure, legend, plot_err};
use super::figures::{colour, span};

/// Grouped bars: one group per metric, one bar per detector (Fig. 9).
pub struct DelayBarsFigure {
    /// Title.
    pub title: String,
    /// Group labels (metrics).
    pub groups: Vec<String>,
    /// `(detector, [WADD per group])`.
    pub series: Vec<(String, Vec<f64>)>,
}

impl Figure for DelayBarsFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let groups = self.groups.len().max(1);
        let bars = self.series.len().max(1);
        let top = self
            .series
            .iter()
            .flat_map(|(_, v)| v.iter().copied())
            .filter(|v| v.is_finite())
            .fold(1.0, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..groups as f64, 0.0..top)
            .map_err(plot_err)?;
        let names = self.groups.clone();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(groups * 2 + 1)
            .x_label_formatter(&|x| {
                let i = x.floor() as usize;
                let centred = (x - x.floor() - 0.5).abs() < 0.26;
                match names.get(i) {
                    Some(n) if centred => n.clone(),
                    _ => String::new(),
                }
            })
            .y_desc("WADD (samples)")
            .draw()
            .map_err(plot_err)?;
        let width = 0.8 / bars as f64;
        for (j, (name, values)) in self.series.iter().enumerate() {
            let c = colour(j);
            chart
                .draw_series(values.iter().enumerate().map(|(i, &v)| {
                    let x = i as f64 + 0.1 + j as f64 * width;
                    Rectangle::new([(x, 0.0), (x + width * 0.9, v.min(top))], c.filled())
                }))
                .map_err(plot_err)?
                .label(name.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        Ok(())
    }
}

/// Delay against MTFA, one line per detector, MTFA on a log axis (Fig. 10).
pub struct TradeOffFigure {
    /// Title.
    pub title: String,
    /// `(detector, [(MTFA, WADD)])`.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

impl Figure for TradeOffFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let points = || self.series.iter().flat_map(|(_, v)| v.iter().copied());
        // Both axes are logarithmic: delays span from one sample to thousands.
        let log = |v: f64| v.max(1.0).log10();
        let (x0, x1) = span(points().map(|p| log(p.0)));
        let (_, y1) = span(points().map(|p| log(p.1)).chain([0.0, 1.0]));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            // A little room below one sample keeps those lines off the axis.
            .build_cartesian_2d(x0..x1, -0.04 * y1..y1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("MTFA (samples, log scale)")
            .x_label_formatter(&|x| significant(10f64.powf(*x)))
            .y_desc("WADD (samples, log scale)")
            .y_label_formatter(&|y| significant(10f64.powf(*y)))
            .draw()
            .map_err(plot_err)?;
        for (j, (name, values)) in self.series.iter().enumerate() {
            let c = colour(j);
            let line: Vec<(f64, f64)> = values.iter().map(|&(m, w)| (log(m), log(w))).collect();
            chart
                .draw_series(LineSeries::new(line.iter().copied(), c.stroke_width(2)))
                .map_err(plot_err)?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart
                .draw_series(line.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(plot_err)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        Ok(())
    }
}

/// `v` to two significant digits, for log-axis labels.
fn significant(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = v.log10().floor() as i32;
    let unit = 10f64.powi(digits - 1);
    let rounded = (v / unit).round() * unit;
    if digits >= 1 {
        format!("{rounded:.0}")
    } else {
        format!("{rounded:.*}", (1 - digits) as usize)
    }
}
