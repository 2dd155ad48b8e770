//! The batch figure of paired outcomes: per group of closed-loop runs, the share
//! of runs with a collision under each handover policy, the paired differences
//! against no handover, false handovers per hour of listening, the share of runs
//! whose time-to-collision with the leader fell below 1.5 s, and the same share
//! and its paired change for the nearest follower (rear-end conflicts), each with
//! its 95 % interval.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{Figure, legend, plot_err};
use super::figures::{category_label, colour, span};

/// A value and its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The estimate.
    pub value: f64,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// One group's measures.
pub struct OutcomeGroup {
    /// The group (point, scenario, predictor, handover detector).
    pub label: String,
    /// Share of runs with a collision: monitor, never, oracle (Wilson intervals).
    pub collisions: [Interval; 3],
    /// Paired change of that share: monitor − never, oracle − never (bootstrap).
    pub differences: [Interval; 2],
    /// False handovers per hour of listening (exact Poisson), if it listened.
    pub false_per_hour: Option<Interval>,
    /// Share of runs with a time-to-collision below 1.5 s, per policy (Wilson).
    pub severe_ttc: [Interval; 3],
    /// Share of runs with a follower's time-to-collision below 1.5 s, per policy
    /// (Wilson).
    pub rear_conflicts: [Interval; 3],
    /// Paired change of that share: monitor − never, oracle − never (bootstrap).
    pub rear_differences: [Interval; 2],
}

/// The figure: six panels, the groups along x.
pub struct OutcomesFigure {
    /// One per group, in order.
    pub groups: Vec<OutcomeGroup>,
}

const POLICIES: [&str; 3] = ["monitor", "never", "oracle"];
const DIFFERENCES: [&str; 2] = ["monitor − never", "oracle − never"];

/// The share of a panel's data range added above it for the legend.
const LEGEND_ROOM: f64 = 0.35;

impl OutcomesFigure {
    /// One panel: for each series (policy), a point and its interval per group,
    /// side by side; `zero` draws the line y = 0.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        y_desc: &str,
        series: &[&str],
        value: &dyn Fn(&OutcomeGroup, usize) -> Option<Interval>,
        zero: bool,
    ) -> anyhow::Result<()> {
        let all = self.groups.iter().flat_map(|g| {
            (0..series.len())
                .filter_map(move |s| value(g, s))
                .flat_map(|i| [i.lo, i.hi, i.value])
        });
        let (lo, hi) = span(all.chain([0.0]));
        // Room above the data for the legend, which would hide points there.
        let hi = hi + LEGEND_ROOM * (hi - lo);
        let n = self.groups.len().max(1);
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(-0.5..n as f64 - 0.5, lo..hi)
            .map_err(plot_err)?;
        let labels: Vec<String> = self.groups.iter().map(|g| g.label.clone()).collect();
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_labels(n)
            .x_label_formatter(&|x| category_label(&labels, *x))
            .y_desc(y_desc)
            .draw()
            .map_err(plot_err)?;
        if zero {
            chart
                .draw_series([PathElement::new(
                    [(-0.5, 0.0), (n as f64 - 0.5, 0.0)],
                    BLACK.stroke_width(1),
                )])
                .map_err(plot_err)?;
        }
        let width = 0.6 / series.len() as f64;
        for (s, name) in series.iter().enumerate() {
            let c = colour(s);
            let offset = (s as f64 - (series.len() - 1) as f64 / 2.0) * width;
            let points: Vec<(f64, Interval)> = self
                .groups
                .iter()
                .enumerate()
                .filter_map(|(i, g)| value(g, s).map(|v| (i as f64 + offset, v)))
                .collect();
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&(x, v)| PathElement::new([(x, v.lo), (x, v.hi)], c.stroke_width(2))),
                )
                .map_err(plot_err)?;
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&(x, v)| Circle::new((x, v.value), 4, c.filled())),
                )
                .map_err(plot_err)?
                .label(*name)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

impl Figure for OutcomesFigure {
    fn size(&self) -> (u32, u32) {
        (2000, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                "Paired outcomes per group (points: estimates; bars: 95 % intervals)",
                ("sans-serif", 20),
            )
            .map_err(plot_err)?;
        let areas = root.split_evenly((2, 3));
        self.panel(
            &areas[0],
            "runs with a collision, per handover policy (Wilson)",
            "share of runs",
            &POLICIES,
            &|g, s| Some(g.collisions[s]),
            false,
        )?;
        self.panel(
            &areas[1],
            "change in that share against no handover, paired (bootstrap)",
            "difference of shares",
            &DIFFERENCES,
            &|g, s| Some(g.differences[s]),
            true,
        )?;
        self.panel(
            &areas[2],
            "false handovers (exact Poisson)",
            "per hour of listening",
            &["monitor"],
            &|g, _| g.false_per_hour,
            false,
        )?;
        self.panel(
            &areas[3],
            "runs with a time-to-collision below 1.5 s (Wilson)",
            "share of runs",
            &POLICIES,
            &|g, s| Some(g.severe_ttc[s]),
            false,
        )?;
        self.panel(
            &areas[4],
            "runs with a follower's time-to-collision below 1.5 s (Wilson)",
            "share of runs",
            &POLICIES,
            &|g, s| Some(g.rear_conflicts[s]),
            false,
        )?;
        self.panel(
            &areas[5],
            "change in that share against no handover, paired (bootstrap)",
            "difference of shares",
            &DIFFERENCES,
            &|g, s| Some(g.rear_differences[s]),
            true,
        )
    }
}
