//! Validation of the scenario header, sampling, road and traffic.

use crate::check::{Check, absent, count, non_negative, one_of, positive, required, within};
use crate::error::Invalid;
use crate::scenario::{
    IntersectionRoad, Normal, Preset, Range, Road, Sampling, StraightRoad, StraightToIntersection,
    Traffic, TurnRatios,
};
use crate::spec::{DriverSpec, HeaderSpec, RoadSpec, SamplingSpec, TrafficSpec};

/// Relative tolerance when checking that one duration is a multiple of another.
const MULTIPLE_TOLERANCE: f64 = 1e-6;

/// The largest inflow accepted at one entry: well above any road's capacity.
const MAX_INFLOW_VPH: f64 = 20_000.0;

/// The largest simulation step accepted, for the stability of car following.
pub(crate) const MAX_STEP_S: f64 = 1.0;

/// The smallest simulation step accepted: a finer one only multiplies the work.
pub(crate) const MIN_STEP_S: f64 = 0.001;

/// The longest run accepted: one day of traffic (at most 86.4 million steps), so
/// that no valid file asks for a run that never ends.
pub(crate) const MAX_DURATION_S: f64 = 86_400.0;

/// The name, the description and the step, if given.
pub(crate) fn header(h: &HeaderSpec) -> Check<Option<f64>> {
    if h.name.trim().is_empty() || h.name.chars().any(char::is_whitespace) {
        return Err(Invalid::new(
            "scenario.name",
            "must be a non-empty name without spaces",
        ));
    }
    if h.description.trim().is_empty() || h.description.contains('\n') {
        return Err(Invalid::new(
            "scenario.description",
            "must be one non-empty line",
        ));
    }
    h.step_s.map(|s| positive("scenario.step_s", s)).transpose()
}

/// The step of a replay, when given: at least [`MIN_STEP_S`] (it may exceed
/// [`MAX_STEP_S`]: no car following is integrated).
pub(crate) fn replay_step(step_s: Option<f64>) -> Check<Option<f64>> {
    match step_s {
        Some(s) if s < MIN_STEP_S => Err(Invalid::new(
            "scenario.step_s",
            format!("must be at least {MIN_STEP_S} s (got {s})"),
        )),
        other => Ok(other),
    }
}

/// The duration and step of a simulated scenario.
pub(crate) fn simulated_timing(h: &HeaderSpec, step_s: Option<f64>) -> Check<(f64, f64)> {
    let duration_s = required("scenario.duration_s", h.duration_s, "a simulated scenario")?;
    let duration_s = positive("scenario.duration_s", duration_s)?;
    let step_s = step_s.unwrap_or(0.1);
    if !(MIN_STEP_S..=MAX_STEP_S).contains(&step_s) {
        return Err(Invalid::new(
            "scenario.step_s",
            format!("must be between {MIN_STEP_S} s and {MAX_STEP_S} s (got {step_s:?})"),
        ));
    }
    if duration_s > MAX_DURATION_S {
        return Err(Invalid::new(
            "scenario.duration_s",
            format!("must be at most {MAX_DURATION_S} s (one day), got {duration_s:?}"),
        ));
    }
    if duration_s < step_s {
        return Err(Invalid::new(
            "scenario.duration_s",
            format!("must be at least one step ({step_s} s), got {duration_s}"),
        ));
    }
    Ok((duration_s, step_s))
}

/// The sampling, and the simulation step: `step_s`, or the frame step when it is
/// `None` (a replay steps from frame to frame unless told otherwise).
/// `duration_field` names the field that sets the run's length.
pub(crate) fn sampling(
    s: &SamplingSpec,
    step_s: Option<f64>,
    duration_s: f64,
    duration_field: &str,
) -> Check<(Sampling, f64)> {
    let presets: Vec<(&str, Preset)> = Preset::ALL.iter().map(|p| (p.name(), *p)).collect();
    let preset = match &s.preset {
        Some(name) => Some(one_of("sampling.preset", name, &presets)?),
        None => None,
    };
    let defaults = preset.map(Preset::values);
    let what = "sampling without a preset";
    let frame_step_s = match (s.frame_step_s, defaults) {
        (Some(v), _) => positive("sampling.frame_step_s", v)?,
        (None, Some((v, _, _))) => v,
        (None, None) => required("sampling.frame_step_s", None, what)?,
    };
    let history = match (s.history_frames, defaults) {
        (Some(v), _) => count("sampling.history_frames", v, 1, 10_000)? as usize,
        (None, Some((_, v, _))) => v,
        (None, None) => required("sampling.history_frames", None, what)?,
    };
    let future = match (s.future_frames, defaults) {
        (Some(v), _) => count("sampling.future_frames", v, 1, 10_000)? as usize,
        (None, Some((_, _, v))) => v,
        (None, None) => required("sampling.future_frames", None, what)?,
    };
    let step_s = step_s.unwrap_or(frame_step_s);
    let ratio = frame_step_s / step_s;
    if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > MULTIPLE_TOLERANCE * ratio {
        return Err(Invalid::new(
            "sampling.frame_step_s",
            format!("must be a multiple of the simulation step {step_s} s (got {frame_step_s})"),
        ));
    }
    let window_s = (history + future) as f64 * frame_step_s;
    // A span given by two recording times may fall short of the window by rounding.
    if !crate::time::reached(duration_s, window_s) {
        return Err(Invalid::new(
            duration_field,
            format!(
                "must make the run cover at least one history and future window ({window_s} s), got {duration_s} s"
            ),
        ));
    }
    let sampling = Sampling {
        preset,
        frame_step_s,
        history_frames: history,
        future_frames: future,
    };
    Ok((sampling, step_s))
}

#[derive(Clone, Copy)]
enum Layout {
    Straight,
    Intersection,
    StraightToIntersection,
}

pub(crate) fn road(r: &RoadSpec) -> Check<Road> {
    let layout = one_of(
        "road.layout",
        &r.layout,
        &[
            ("straight", Layout::Straight),
            ("intersection", Layout::Intersection),
            ("straight-to-intersection", Layout::StraightToIntersection),
        ],
    )?;
    let what = format!("layout `{}`", r.layout);
    let lanes = count("road.lanes", r.lanes, 1, 8)?;
    let lane_width_m = within("road.lane_width_m", r.lane_width_m.unwrap_or(3.5), 2.0, 6.0)?;
    let default_limit = if matches!(layout, Layout::Intersection) {
        14.0
    } else {
        30.0
    };
    let speed_limit_mps = within(
        "road.speed_limit_mps",
        r.speed_limit_mps.unwrap_or(default_limit),
        1.0,
        70.0,
    )?;
    let arm = |r: &RoadSpec| -> Check<f64> {
        let v = required("road.arm_length_m", r.arm_length_m, &what)?;
        within("road.arm_length_m", v, 20.0, 5_000.0)
    };
    Ok(match layout {
        Layout::Straight => {
            absent("road.arm_length_m", &r.arm_length_m, &what)?;
            absent("road.approach_length_m", &r.approach_length_m, &what)?;
            let length_m = required("road.length_m", r.length_m, &what)?;
            let length_m = within("road.length_m", length_m, 50.0, 100_000.0)?;
            let periodic = r.periodic.unwrap_or(false);
            Road::Straight(StraightRoad {
                lanes,
                lane_width_m,
                length_m,
                periodic,
                speed_limit_mps,
            })
        }
        Layout::Intersection => {
            absent("road.length_m", &r.length_m, &what)?;
            absent("road.periodic", &r.periodic, &what)?;
            absent("road.approach_length_m", &r.approach_length_m, &what)?;
            let arm_length_m = arm(r)?;
            Road::Intersection(IntersectionRoad {
                lanes,
                lane_width_m,
                arm_length_m,
                speed_limit_mps,
            })
        }
        Layout::StraightToIntersection => {
            absent("road.length_m", &r.length_m, &what)?;
            absent("road.periodic", &r.periodic, &what)?;
            let approach = required("road.approach_length_m", r.approach_length_m, &what)?;
            let approach_length_m = within("road.approach_length_m", approach, 20.0, 100_000.0)?;
            let arm_length_m = arm(r)?;
            Road::StraightToIntersection(StraightToIntersection {
                lanes,
                lane_width_m,
                approach_length_m,
                arm_length_m,
                speed_limit_mps,
            })
        }
    })
}

fn range(field: &str, r: Range, lo: f64, hi: f64) -> Check<Range> {
    within(&format!("{field}.min"), r.min, lo, hi)?;
    within(&format!("{field}.max"), r.max, lo, hi)?;
    if r.min > r.max {
        return Err(Invalid::new(
            format!("{field}.max"),
            format!("must be at least min ({}), got {}", r.min, r.max),
        ));
    }
    Ok(r)
}

pub(crate) fn traffic(t: &TrafficSpec, road: &Road) -> Check<Traffic> {
    let vehicles = count("traffic.vehicles", t.vehicles.unwrap_or(0), 0, 100_000)?;
    let inflow_vph = within(
        "traffic.inflow_vph",
        t.inflow_vph.unwrap_or(0.0),
        0.0,
        MAX_INFLOW_VPH,
    )?;
    if inflow_vph > 0.0 && matches!(road, Road::Straight(StraightRoad { periodic: true, .. })) {
        return Err(Invalid::new(
            "traffic.inflow_vph",
            "must be 0 on a periodic road (it has no entry); set `traffic.vehicles` instead",
        ));
    }
    let limit = match road {
        Road::Straight(r) => r.speed_limit_mps,
        Road::Intersection(r) => r.speed_limit_mps,
        Road::StraightToIntersection(r) => r.speed_limit_mps,
    };
    let speed = match t.desired_speed_mps {
        Some(n) => Normal {
            mean: positive("traffic.desired_speed_mps.mean", n.mean)?,
            std: non_negative("traffic.desired_speed_mps.std", n.std)?,
        },
        None => Normal {
            mean: 0.9 * limit,
            std: 0.05 * limit,
        },
    };
    if speed.mean - 2.0 * speed.std <= 0.0 {
        return Err(Invalid::new(
            "traffic.desired_speed_mps.std",
            format!(
                "must be below half the mean ({}) so speeds stay positive",
                speed.mean
            ),
        ));
    }
    let length_m = range(
        "traffic.length_m",
        t.length_m.map_or(Range { min: 4.2, max: 5.0 }, Range::from),
        2.0,
        20.0,
    )?;
    let width_m = range(
        "traffic.width_m",
        t.width_m.map_or(Range { min: 1.7, max: 1.9 }, Range::from),
        1.0,
        3.0,
    )?;
    if width_m.max >= road.lane_width_m() {
        return Err(Invalid::new(
            "traffic.width_m.max",
            format!("must be narrower than a lane ({} m)", road.lane_width_m()),
        ));
    }
    let turns = match (road, t.turns) {
        (Road::Straight(_), turns) => {
            absent("traffic.turns", &turns, "layout `straight`")?;
            TurnRatios {
                left: 0.0,
                straight: 1.0,
                right: 0.0,
            }
        }
        (_, None) => TurnRatios {
            left: 0.2,
            straight: 0.6,
            right: 0.2,
        },
        (_, Some(w)) => {
            let left = non_negative("traffic.turns.left", w.left)?;
            let straight = non_negative("traffic.turns.straight", w.straight)?;
            let right = non_negative("traffic.turns.right", w.right)?;
            let total = left + straight + right;
            if total <= 0.0 {
                return Err(Invalid::new(
                    "traffic.turns",
                    "weights must not all be zero",
                ));
            }
            TurnRatios {
                left: left / total,
                straight: straight / total,
                right: right / total,
            }
        }
    };
    let drivers = crate::drivers::drivers(t.driver.as_ref().unwrap_or(&DriverSpec::default()))?;
    let traffic = Traffic {
        vehicles,
        inflow_vph,
        desired_speed_mps: speed,
        length_m,
        width_m,
        turns,
        driver: drivers.central(),
        drivers,
    };
    fits(&traffic, road)?;
    Ok(traffic)
}

impl From<crate::spec::RangeSpec> for Range {
    fn from(r: crate::spec::RangeSpec) -> Self {
        Range {
            min: r.min,
            max: r.max,
        }
    }
}

/// The initial vehicles must fit on the lanes they are spread over.
fn fits(t: &Traffic, road: &Road) -> Check<()> {
    if t.vehicles == 0 {
        return Ok(());
    }
    let (lane_count, lane_length_m) = initial_lanes(road);
    let per_lane = t.vehicles.div_ceil(lane_count);
    let spacing_m = lane_length_m / f64::from(per_lane);
    let needed_m = t.length_m.max + t.drivers.min_gap_m.bounds().1 + 1.0;
    if spacing_m < needed_m {
        return Err(Invalid::new(
            "traffic.vehicles",
            format!(
                "{} vehicles do not fit: {lane_count} lane(s) of {lane_length_m} m leave {spacing_m:.1} m \
                 per vehicle, {needed_m:.1} m are needed",
                t.vehicles
            ),
        ));
    }
    Ok(())
}

/// The lanes over which the initial vehicles are spread, and their length: the whole
/// road, the four incoming arms, or the straight road before the intersection.
pub(crate) fn initial_lanes(road: &Road) -> (u32, f64) {
    match road {
        Road::Straight(r) => (r.lanes, r.length_m),
        Road::Intersection(r) => (4 * r.lanes, r.arm_length_m),
        Road::StraightToIntersection(r) => (r.lanes, r.approach_length_m),
    }
}
