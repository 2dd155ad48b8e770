//! Helpers shared by the simulator tests: body overlap checks and run loops.

#![allow(dead_code)]

use scenarios::Scenario;
use sim::{AgentId, Frame, NativeBackend, Size, TrafficBackend};

/// Bodies are shrunk by this much on each side before the overlap test, so that
/// touching within rounding does not count as a collision.
pub const CONTACT_TOLERANCE_M: f64 = 0.05;

/// A scenario from TOML text, panicking with the error.
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "test").unwrap_or_else(|e| panic!("{e}"))
}

/// A single-lane road with the ego at 15 m/s and one placed follower, agent 1,
/// 25 m behind it at the same speed; seed `seed`, and `driver` (lines of TOML)
/// in its `[traffic.driver]` table.
pub fn ego_and_follower_with(seed: u64, driver: &str) -> String {
    format!(
        r#"
[scenario]
name = "follower"
description = "a follower behind the ego"
seed = {seed}
duration_s = 60.0
[sampling]
preset = "apolloscape"
[road]
layout = "straight"
lanes = 1
length_m = 2000.0
[traffic]
vehicles = 0
[traffic.driver]
{driver}
[ego]
lane = 0
position_m = 200.0
speed_mps = 15.0
desired_speed_mps = 15.0
[[agents]]
id = 1
lane = 0
position_m = 175.0
speed_mps = 15.0
desired_speed_mps = 15.0
[monitor]
target = 1
"#
    )
}

/// The corners of a body.
type Corners = [(f64, f64); 4];

fn corners(x: f64, y: f64, h: f64, s: Size) -> Corners {
    let (c, si) = (h.cos(), h.sin());
    let (l, w) = (
        s.length_m / 2.0 - CONTACT_TOLERANCE_M,
        s.width_m / 2.0 - CONTACT_TOLERANCE_M,
    );
    [(l, w), (l, -w), (-l, -w), (-l, w)].map(|(a, b)| (x + a * c - b * si, y + a * si + b * c))
}

fn separated(p: &Corners, q: &Corners) -> bool {
    for poly in [p, q] {
        for k in 0..4 {
            let (a, b) = (poly[k], poly[(k + 1) % 4]);
            let axis = (b.1 - a.1, a.0 - b.0);
            let proj = |pts: &Corners| {
                let v: Vec<f64> = pts.iter().map(|pt| pt.0 * axis.0 + pt.1 * axis.1).collect();
                (
                    v.iter().cloned().fold(f64::INFINITY, f64::min),
                    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                )
            };
            let (p0, p1) = proj(p);
            let (q0, q1) = proj(q);
            if p1 < q0 || q1 < p0 {
                return true;
            }
        }
    }
    false
}

/// Pairs of agents whose bodies overlap in `frame`.
pub fn overlaps(frame: &Frame, size: impl Fn(AgentId) -> Size) -> Vec<(AgentId, AgentId)> {
    let mut boxes: Vec<(AgentId, f64, f64, Corners)> = frame
        .agents
        .iter()
        .map(|a| {
            (
                a.id,
                a.x_m,
                a.y_m,
                corners(a.x_m, a.y_m, a.heading_rad, size(a.id)),
            )
        })
        .collect();
    boxes.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut hits = Vec::new();
    for i in 0..boxes.len() {
        for j in i + 1..boxes.len() {
            if boxes[j].1 - boxes[i].1 > 12.0 {
                break;
            }
            if (boxes[j].2 - boxes[i].2).abs() < 12.0 && !separated(&boxes[i].3, &boxes[j].3) {
                hits.push((boxes[i].0.min(boxes[j].0), boxes[i].0.max(boxes[j].0)));
            }
        }
    }
    hits
}

/// Steps `world` `steps` times, calling `check` on every frame.
pub fn drive(world: &mut NativeBackend, steps: u64, mut check: impl FnMut(&NativeBackend)) {
    check(world);
    for _ in 0..steps {
        world.step().expect("step");
        check(world);
    }
}

/// Steps `world` and panics at the first overlap of two bodies, unless one of the
/// pair is in `exempt`.
pub fn assert_no_collisions(world: &mut NativeBackend, steps: u64, exempt: &[AgentId]) {
    drive(world, steps, |w| {
        let hits = overlaps(w.frame(), |id| w.agent_size(id).expect("size"));
        let real: Vec<_> = hits
            .into_iter()
            .filter(|(a, b)| !exempt.contains(a) && !exempt.contains(b))
            .collect();
        if let Some(&(a, b)) = real.first() {
            let fa = w.frame().agent(a).unwrap();
            let fb = w.frame().agent(b).unwrap();
            panic!(
                "t = {:.1} s: agents {a} and {b} overlap: {fa:?} on {} / {fb:?} on {}",
                w.frame().time_s,
                w.lane_name(fa.lane).unwrap(),
                w.lane_name(fb.lane).unwrap()
            );
        }
    });
}

/// Largest heading change of a vehicle in one 0.1 s step: a tight turn at speed or
/// the start of a lane change stays well below it.
pub const MAX_HEADING_STEP_RAD: f64 = 0.15;

/// Checks that every agent present in both frames moved continuously between them:
/// no further than its speed allows and without a jump in heading. Moves longer
/// than `wrap_m` along x are a periodic road's wrap and are skipped.
#[track_caller]
pub fn assert_continuous_motion(prev: &Frame, next: &Frame, step_s: f64, wrap_m: f64) {
    for a in &next.agents {
        let Some(b) = prev.agent(a.id) else { continue };
        let (dx, dy) = (a.x_m - b.x_m, a.y_m - b.y_m);
        if dx.abs() > wrap_m {
            continue;
        }
        let moved = dx.hypot(dy);
        let allowed = a.speed_mps.max(b.speed_mps) * step_s * 1.05 + 1e-6;
        assert!(
            moved <= allowed,
            "t = {}: agent {} jumped {moved} m (at most {allowed})",
            next.time_s,
            a.id
        );
        let turn = sim::geometry::wrap_angle(a.heading_rad - b.heading_rad).abs();
        assert!(
            turn <= MAX_HEADING_STEP_RAD,
            "t = {}: agent {} turned {turn} rad in one step",
            next.time_s,
            a.id
        );
    }
}
