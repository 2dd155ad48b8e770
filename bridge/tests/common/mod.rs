//! Checks every Python backend passes: runs of the built-in scenarios, continuity,
//! staying on the road, turning at the intersection, injected deviations showing at
//! their time, ego commands, and prediction errors that differ between the
//! in-distribution and the out-of-distribution scenario.

#![allow(dead_code)]

use scenarios::{Deviation, DeviationKind, EGO_ID, Road, Scenario, Side};
use sim::{AgentState, EgoCommand, Frame, TrafficBackend};

/// Every frame of a run, frame 0 included.
pub struct Run {
    /// The scenario.
    pub scenario: Scenario,
    /// Frames, one per step.
    pub frames: Vec<Frame>,
}

impl Run {
    /// The agent's states over time, with the frame time.
    pub fn track(&self, id: u32) -> Vec<(f64, AgentState)> {
        self.frames
            .iter()
            .filter_map(|f| f.agent(id).map(|a| (f.time_s, *a)))
            .collect()
    }

    /// The agent's state at (the first frame at or after) `t`.
    pub fn at(&self, id: u32, t: f64) -> AgentState {
        self.track(id)
            .into_iter()
            .find(|(ft, _)| *ft >= t - 1e-9)
            .unwrap_or_else(|| panic!("agent {id} is not there at {t} s"))
            .1
    }
}

/// A built-in scenario.
pub fn builtin(name: &str) -> Scenario {
    scenarios::builtin(name).unwrap().load().unwrap()
}

/// Runs `seconds` of `scenario`, calling `before_step` with the backend and the
/// time of the current frame before each step.
pub fn run(
    backend: &mut dyn TrafficBackend,
    scenario: &Scenario,
    seconds: f64,
    mut before_step: impl FnMut(&mut dyn TrafficBackend, f64),
) -> Run {
    backend.reset(scenario).unwrap();
    let steps = (seconds / scenario.step_s()).round() as usize;
    let mut frames = Vec::with_capacity(steps + 1);
    frames.push(backend.frame().clone());
    for _ in 0..steps {
        let t = backend.frame().time_s;
        before_step(backend, t);
        backend.step().unwrap();
        frames.push(backend.frame().clone());
    }
    Run {
        scenario: scenario.clone(),
        frames,
    }
}

fn speed_limit_mps(road: &Road) -> f64 {
    match road {
        Road::Straight(r) => r.speed_limit_mps,
        Road::Intersection(r) => r.speed_limit_mps,
        Road::StraightToIntersection(r) => r.speed_limit_mps,
    }
}

/// Frames are at `index × step_s`, sorted by id, the ego always there.
pub fn check_frames(run: &Run) {
    let step = run.scenario.step_s();
    for (i, f) in run.frames.iter().enumerate() {
        assert_eq!(f.index, i as u64);
        assert!((f.time_s - i as f64 * step).abs() < 1e-9, "{}", f.time_s);
        assert!(f.agents.windows(2).all(|w| w[0].id < w[1].id));
        assert!(f.agent(EGO_ID).is_some(), "no ego at {} s", f.time_s);
        for a in &f.agents {
            assert!(
                a.x_m.is_finite() && a.y_m.is_finite() && a.speed_mps >= 0.0,
                "{a:?}"
            );
            assert!(a.heading_rad > -std::f64::consts::PI - 1e-9);
            assert!(a.heading_rad <= std::f64::consts::PI + 1e-9);
        }
    }
    let agents: usize = run.frames.iter().map(|f| f.agents.len()).sum();
    assert!(agents > run.frames.len() * 5, "too few vehicles: {agents}");
}

/// No agent moves farther in one step than the speed limit allows (10% slack).
pub fn check_continuity(run: &Run) {
    let max_m =
        speed_limit_mps(&run.scenario.simulated().unwrap().road) * run.scenario.step_s() * 1.1;
    for w in run.frames.windows(2) {
        for b in &w[1].agents {
            if let Some(a) = w[0].agent(b.id) {
                let d = (b.x_m - a.x_m).hypot(b.y_m - a.y_m);
                assert!(
                    d <= max_m,
                    "agent {} jumps {d:.2} m at {:.1} s (limit {max_m:.2})",
                    b.id,
                    w[1].time_s
                );
            }
        }
    }
}

/// The vehicle centre lies on the road surface (with `tol_m` slack), in the native
/// simulator's coordinates. Roads count as going on past their ends, where the ego
/// keeps driving when the scenario outlasts its route.
pub fn on_road(road: &Road, x: f64, y: f64, tol_m: f64) -> bool {
    let (n, w) = (f64::from(road.lanes()), road.lane_width_m());
    match road {
        Road::Straight(r) => {
            let _ = r;
            (-tol_m..=n * w + tol_m).contains(&y) && x >= -tol_m
        }
        Road::Intersection(r) => {
            let _ = r;
            let h = n * w + 6.0;
            let half = n * w + tol_m;
            let in_box = x.abs() <= h + tol_m && y.abs() <= h + tol_m;
            in_box || y.abs() <= half || x.abs() <= half
        }
        Road::StraightToIntersection(r) => {
            let h = n * w + 6.0;
            let start = -(h + r.arm_length_m + r.approach_length_m) - tol_m;
            let on_approach = x >= start && x <= 0.0 && y <= tol_m && y >= -n * w - tol_m;
            let half = n * w + tol_m;
            on_approach
                || (x.abs() <= h + tol_m && y.abs() <= h + tol_m)
                || (y.abs() <= half && x >= -(h + r.arm_length_m) - tol_m)
                || x.abs() <= half
        }
    }
}

/// Every agent of every frame is on the road.
pub fn check_on_road(run: &Run, tol_m: f64) {
    for f in &run.frames {
        for a in &f.agents {
            assert!(
                on_road(&run.scenario.simulated().unwrap().road, a.x_m, a.y_m, tol_m),
                "agent {} off the road at ({:.2}, {:.2}), {:.1} s",
                a.id,
                a.x_m,
                a.y_m,
                f.time_s
            );
        }
    }
}

/// Net heading change of each agent from its first to its last frame.
pub fn heading_changes(run: &Run) -> Vec<(u32, f64)> {
    let mut ids: Vec<u32> = run
        .frames
        .iter()
        .flat_map(|f| f.agents.iter().map(|a| a.id))
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids.into_iter()
        .filter_map(|id| {
            let t = run.track(id);
            let (first, last) = (t.first()?.1, t.last()?.1);
            let mut d = last.heading_rad - first.heading_rad;
            while d > std::f64::consts::PI {
                d -= 2.0 * std::f64::consts::PI;
            }
            while d <= -std::f64::consts::PI {
                d += 2.0 * std::f64::consts::PI;
            }
            Some((id, d))
        })
        .collect()
}

/// At the intersection some vehicles turn left and some right, and the ego (turning
/// left from the west) leaves northwards.
pub fn check_turns(run: &Run) {
    let changes = heading_changes(run);
    let near = |d: f64, target: f64| (d - target).abs() < 0.3;
    let left = changes
        .iter()
        .filter(|c| near(c.1, std::f64::consts::FRAC_PI_2))
        .count();
    let right = changes
        .iter()
        .filter(|c| near(c.1, -std::f64::consts::FRAC_PI_2))
        .count();
    assert!(
        left >= 1 && right >= 1,
        "left {left}, right {right}: {changes:?}"
    );
    let ego = run.track(EGO_ID);
    let (_, end) = ego.last().unwrap();
    assert!(
        near(end.heading_rad, std::f64::consts::FRAC_PI_2) && end.y_m > 0.0,
        "the ego does not leave northwards: {end:?}"
    );
}

/// Offset of `y` from the centre of the straight-road lane it is in.
pub fn lane_offset_m(road: &Road, y: f64) -> f64 {
    let w = road.lane_width_m();
    let lane = (y / w).floor().clamp(0.0, f64::from(road.lanes() - 1));
    y - (lane + 0.5) * w
}

/// The deviations [`deviation_schedule`] injects on `straight-id`.
pub const DRIFT_AT_S: f64 = 12.0;
/// Braking of agent 1 starts here.
pub const BRAKE_AT_S: f64 = 24.0;
/// The late lane change of agent 1 starts here.
pub const LANE_CHANGE_AT_S: f64 = 36.0;

/// Injects a drift of agent 1 at 12 s, braking of agent 1 at 24 s, a late lane
/// change of agent 1 at 36 s, an ego speed command from 48 s, and checks what can
/// only be checked at the time (unknown agents, observation-level kinds).
pub fn deviation_schedule(backend: &mut dyn TrafficBackend, t: f64, lanes: u32) {
    let at = |s: f64| (t - s).abs() < 1e-6;
    if at(DRIFT_AT_S) {
        let d = Deviation {
            time_s: t,
            agent: Some(1),
            duration_s: 3.0,
            kind: DeviationKind::LateralDrift { offset_m: 0.7 },
        };
        backend.inject(&d).unwrap();
        let ghost = Deviation {
            agent: Some(99_999),
            ..d
        };
        assert!(matches!(
            backend.inject(&ghost),
            Err(sim::BackendError::UnknownAgent(99_999))
        ));
        let perturb = Deviation {
            kind: DeviationKind::HistoryPerturbation { magnitude_m: 1.0 },
            ..d
        };
        assert!(matches!(
            backend.inject(&perturb),
            Err(sim::BackendError::NotBehavioural(_))
        ));
    }
    if at(BRAKE_AT_S) {
        backend
            .inject(&Deviation {
                time_s: t,
                agent: Some(1),
                duration_s: 2.0,
                kind: DeviationKind::Braking { decel_mps2: 3.0 },
            })
            .unwrap();
    }
    if at(LANE_CHANGE_AT_S) {
        let lane = backend.frame().agent(1).map(|a| a.y_m).unwrap();
        let w = 3.5;
        let index = (lane / w).floor() as u32;
        let direction = if index + 1 < lanes {
            Side::Left
        } else {
            Side::Right
        };
        backend
            .inject(&Deviation {
                time_s: t,
                agent: Some(1),
                duration_s: 2.0,
                kind: DeviationKind::LateLaneChange { direction },
            })
            .unwrap();
    }
    if at(48.0) {
        assert!(
            backend
                .command_ego(EgoCommand::Speed { speed_mps: -1.0 })
                .is_err()
        );
        backend
            .command_ego(EgoCommand::Speed { speed_mps: 15.0 })
            .unwrap();
    }
    if at(54.0) {
        backend.command_ego(EgoCommand::Auto).unwrap();
    }
}

/// What [`deviation_schedule`] did shows in the trajectory at its time.
pub fn check_deviations(run: &Run) {
    let road = &run.scenario.simulated().unwrap().road;
    let before = run.at(1, DRIFT_AT_S);
    let after = run.at(1, DRIFT_AT_S + 3.5);
    let w = road.lane_width_m();
    let moved = lane_offset_m(road, after.y_m) - lane_offset_m(road, before.y_m);
    // A lane change of the driver model in the meantime shifts the lane, not the offset.
    let moved = moved - w * (moved / w).round();
    assert!(
        (moved - 0.7).abs() < 0.15,
        "drift of {moved:.2} m instead of 0.7 m ({before:?} → {after:?})"
    );
    let early = run.at(1, DRIFT_AT_S - 1.0);
    assert!(
        lane_offset_m(road, early.y_m).abs() < 0.1,
        "drift before its time: {early:?}"
    );

    let v0 = run.at(1, BRAKE_AT_S).speed_mps;
    let v1 = run.at(1, BRAKE_AT_S + 2.0).speed_mps;
    assert!(v0 - v1 > 4.0, "braking: {v0:.2} → {v1:.2} m/s");

    let y0 = run.at(1, LANE_CHANGE_AT_S).y_m;
    let y1 = run.at(1, LANE_CHANGE_AT_S + 2.5).y_m;
    assert!(
        ((y1 - y0).abs() - w).abs() < 0.5,
        "lane change moved {:.2} m sideways",
        y1 - y0
    );
    let y_mid = run.at(1, LANE_CHANGE_AT_S + 1.0).y_m;
    let progress = (y_mid - y0) / (y1 - y0);
    assert!(
        (0.3..0.7).contains(&progress),
        "half way after 1 s of 2: {progress:.2}"
    );

    let ego = run.at(EGO_ID, 49.5);
    assert!(
        (ego.speed_mps - 15.0).abs() < 0.3,
        "commanded 15 m/s: {ego:?}"
    );
}

/// Mean displacement error of a constant-velocity forecast over `horizon_s`, for
/// agents within `radius_m` of the ego, sampled every `every_s`.
pub fn cv_error_m(run: &Run, horizon_s: f64, every_s: f64, radius_m: f64) -> f64 {
    let step = run.scenario.step_s();
    let k = (horizon_s / step).round() as usize;
    let every = (every_s / step).round() as usize;
    let (mut sum, mut n) = (0.0, 0usize);
    for i in (0..run.frames.len().saturating_sub(k)).step_by(every) {
        let (now, later) = (&run.frames[i], &run.frames[i + k]);
        let ego = now.agent(EGO_ID).unwrap();
        for a in &now.agents {
            if (a.x_m - ego.x_m).hypot(a.y_m - ego.y_m) > radius_m {
                continue;
            }
            let Some(b) = later.agent(a.id) else { continue };
            let px = a.x_m + a.speed_mps * a.heading_rad.cos() * horizon_s;
            let py = a.y_m + a.speed_mps * a.heading_rad.sin() * horizon_s;
            sum += (b.x_m - px).hypot(b.y_m - py);
            n += 1;
        }
    }
    assert!(n > 50, "only {n} forecasts");
    sum / n as f64
}

/// The error and its sources, as the command line prints them (`a: b: c`).
pub fn chain(err: &dyn std::error::Error) -> String {
    let mut text = err.to_string();
    let mut next = err.source();
    while let Some(e) = next {
        text = format!("{text}: {e}");
        next = e.source();
    }
    text
}
