//! Post-encroachment time at an intersection: how close in time the ego and
//! another road user came to occupying the same spot of the box, on paths that
//! cross (not one behind the other, which time-to-collision measures).
//!
//! Both are sampled on every step while inside the box. The conflict zone of a
//! spot both passed is the circle of radius [`CONFLICT_M`] around it: the time
//! between one road user's centre leaving it and the other's entering it is the
//! smallest time between a sample of one and a sample of the other less than
//! [`CONFLICT_M`] apart, and the run's post-encroachment time is the smallest over
//! every such pair and every other road user. (For two road users crossing at
//! right angles at speed `v`, that is the time between their passing the crossing
//! point less about `√2 · CONFLICT_M / v`.) Pairs heading within [`SAME_WAY_RAD`]
//! of each other are left out (following, not crossing).

use sim::frame::AgentState;
use sim::network::in_junction_box;

/// Samples closer than this count as the same spot (a vehicle's half width and
/// the distance covered in one step at urban speeds).
pub const CONFLICT_M: f64 = 1.5;

/// Paths whose headings differ by less than this (30°) at a shared spot follow
/// each other rather than cross.
pub const SAME_WAY_RAD: f64 = std::f64::consts::PI / 6.0;

/// A road user in the box at a step: time, position and heading.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sample {
    time_s: f64,
    x_m: f64,
    y_m: f64,
    heading_rad: f64,
}

impl Sample {
    fn of(time_s: f64, a: &AgentState) -> Self {
        Self {
            time_s,
            x_m: a.x_m,
            y_m: a.y_m,
            heading_rad: a.heading_rad,
        }
    }
}

/// The box's passages so far: the ego's and every other road user's.
#[derive(Debug, Clone, Default)]
pub(super) struct Encroachments {
    /// Half the side of the box centred at the origin; `None`: no intersection.
    half_size_m: Option<f64>,
    ego: Vec<Sample>,
    others: Vec<Sample>,
}

impl Encroachments {
    /// Watches the box of half side `half_size_m` (none: nothing is measured).
    pub(super) fn new(half_size_m: Option<f64>) -> Self {
        Self {
            half_size_m,
            ..Self::default()
        }
    }

    /// Records who is in the box at `time_s`.
    pub(super) fn observe<'a>(
        &mut self,
        time_s: f64,
        ego: &AgentState,
        others: impl Iterator<Item = &'a AgentState>,
    ) {
        let Some(h) = self.half_size_m else { return };
        let inside = |a: &AgentState| in_junction_box(a.x_m, a.y_m, h);
        if inside(ego) {
            self.ego.push(Sample::of(time_s, ego));
        }
        self.others
            .extend(others.filter(|a| inside(a)).map(|a| Sample::of(time_s, a)));
    }

    /// When the ego was first inside the box (`None`: no box, or not yet).
    pub(super) fn ego_entry_s(&self) -> Option<f64> {
        self.ego.first().map(|s| s.time_s)
    }

    /// The smallest post-encroachment time of the ego with a crossing road user
    /// so far, if their paths shared a spot of the box.
    pub(super) fn min_pet_s(&self) -> Option<f64> {
        let mut best: Option<f64> = None;
        for e in &self.ego {
            for o in &self.others {
                let near = (e.x_m - o.x_m).hypot(e.y_m - o.y_m) < CONFLICT_M;
                if near && !same_way(e.heading_rad, o.heading_rad) {
                    let pet = (e.time_s - o.time_s).abs();
                    best = Some(best.map_or(pet, |b| b.min(pet)));
                }
            }
        }
        best
    }
}

/// Whether two headings differ by less than [`SAME_WAY_RAD`].
pub(super) fn same_way(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d) < SAME_WAY_RAD
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::frame::AgentId;
    use std::f64::consts::FRAC_PI_2;

    fn at(id: AgentId, x_m: f64, y_m: f64, heading_rad: f64) -> AgentState {
        AgentState {
            id,
            x_m,
            y_m,
            heading_rad,
            speed_mps: 10.0,
            lane: sim::LaneId(0),
        }
    }

    /// The ego eastward along y = 0 and another road user northward along x = 0,
    /// both at 10 m/s through a box of half side 10 m, the other `lag_s` later.
    fn crossing(lag_s: f64, heading_rad: f64) -> Encroachments {
        let mut e = Encroachments::new(Some(10.0));
        for step in 0..=60 {
            let t = f64::from(step) * 0.1;
            let ego = at(0, -10.0 + 10.0 * t, 0.0, 0.0);
            let s = t - lag_s;
            let other = if heading_rad == 0.0 {
                at(5, -10.0 + 10.0 * s, 0.0, 0.0)
            } else {
                at(5, 0.0, -10.0 + 10.0 * s, heading_rad)
            };
            e.observe(t, &ego, std::iter::once(&other));
        }
        e
    }

    #[test]
    fn crossing_paths_give_the_time_between_leaving_and_entering_the_zone() {
        // At right angles and 10 m/s: the lag at the crossing point less
        // √2 · 1.5 m / 10 m/s ≈ 0.21 s, to within a step.
        let zone_s = std::f64::consts::SQRT_2 * CONFLICT_M / 10.0;
        let pet = crossing(1.3, FRAC_PI_2).min_pet_s().unwrap();
        assert!((pet - (1.3 - zone_s)).abs() < 0.11, "{pet}");
        let pet = crossing(-0.6, FRAC_PI_2).min_pet_s().unwrap();
        assert!((pet - (0.6 - zone_s)).abs() < 0.11, "{pet}");
        // Both in the zone at once: no time between them.
        assert_eq!(crossing(0.0, FRAC_PI_2).min_pet_s(), Some(0.0));
    }

    #[test]
    fn following_on_the_same_path_and_a_road_without_a_box_measure_nothing() {
        assert_eq!(crossing(1.0, 0.0).min_pet_s(), None);
        let mut e = Encroachments::new(None);
        e.observe(
            0.0,
            &at(0, 0.0, 0.0, 0.0),
            std::iter::once(&at(5, 0.0, 0.0, 1.0)),
        );
        assert_eq!(e.min_pet_s(), None);
        assert!(same_way(3.1, -3.1), "headings either side of ±π");
    }
}
