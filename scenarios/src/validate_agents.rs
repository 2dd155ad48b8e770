//! Validation of the ego, the placed agents, the monitor, the deviations and the OOD
//! onset: everything that refers to agents and times.

use crate::check::{Check, absent, count, one_of, positive, required, within};
use crate::error::Invalid;
use crate::scenario::{
    Arm, Deviation, DeviationKind, Ego, Monitor, PlacedAgent, Placement, Road, Side, Turn,
};
use crate::scenario::{OodOnset, Source};
use crate::spec::{AgentSpec, DeviationSpec, EgoSpec, MonitorSpec, OodSpec};

const ARMS: [(&str, Arm); 4] = [
    ("west", Arm::West),
    ("south", Arm::South),
    ("east", Arm::East),
    ("north", Arm::North),
];
const TURNS: [(&str, Turn); 3] = [
    ("left", Turn::Left),
    ("straight", Turn::Straight),
    ("right", Turn::Right),
];

/// Length of the lane a vehicle can be placed on, from its start.
fn entry_length_m(road: &Road, arm: Option<Arm>) -> f64 {
    match road {
        Road::Straight(r) => r.length_m,
        Road::Intersection(r) => r.arm_length_m,
        Road::StraightToIntersection(r) if arm == Some(Arm::West) => {
            r.approach_length_m + r.arm_length_m
        }
        Road::StraightToIntersection(r) => r.arm_length_m,
    }
}

/// The fields that ego and placed agents share.
struct Common {
    placement: Placement,
    speed_mps: f64,
    desired_speed_mps: f64,
    turn: Turn,
    length_m: f64,
    width_m: f64,
}

#[allow(clippy::too_many_arguments)]
fn common(
    prefix: &str,
    road: &Road,
    arm: &Option<String>,
    lane: i64,
    position_m: f64,
    speed_mps: f64,
    desired: Option<f64>,
    turn: &Option<String>,
    length_m: Option<f64>,
    width_m: Option<f64>,
) -> Check<Common> {
    let field = |name: &str| format!("{prefix}.{name}");
    let arm = match road {
        Road::Straight(_) => {
            absent(&field("arm"), arm, "layout `straight`")?;
            absent(&field("turn"), turn, "layout `straight`")?;
            None
        }
        _ => Some(match arm {
            Some(a) => one_of(&field("arm"), a, &ARMS)?,
            None => Arm::West,
        }),
    };
    let lanes = road.lanes();
    let lane = count(&field("lane"), lane, 0, i64::from(lanes) - 1).map_err(|_| {
        Invalid::new(
            field("lane"),
            format!("must be a lane index from 0 to {} (got {lane})", lanes - 1),
        )
    })?;
    let entry_m = entry_length_m(road, arm);
    let position_m = within(&field("position_m"), position_m, 0.0, entry_m)?;
    let speed_mps = within(&field("speed_mps"), speed_mps, 0.0, 70.0)?;
    let desired_speed_mps = match desired {
        Some(v) => within(&field("desired_speed_mps"), v, 0.5, 70.0)?,
        None if speed_mps > 0.0 => speed_mps,
        None => {
            return Err(Invalid::new(
                field("desired_speed_mps"),
                "is required when speed_mps is 0",
            ));
        }
    };
    let turn = match turn {
        Some(t) => one_of(&field("turn"), t, &TURNS)?,
        None => Turn::Straight,
    };
    match turn {
        Turn::Left if lane != lanes - 1 => {
            return Err(Invalid::new(
                field("turn"),
                format!("left turns start from the leftmost lane ({})", lanes - 1),
            ));
        }
        Turn::Right if lane != 0 => {
            return Err(Invalid::new(
                field("turn"),
                "right turns start from the rightmost lane (0)",
            ));
        }
        _ => {}
    }
    let length_m = within(&field("length_m"), length_m.unwrap_or(4.6), 2.0, 20.0)?;
    let width_m = positive(&field("width_m"), width_m.unwrap_or(1.8))?;
    if width_m >= road.lane_width_m() {
        return Err(Invalid::new(
            field("width_m"),
            format!("must be narrower than a lane ({} m)", road.lane_width_m()),
        ));
    }
    Ok(Common {
        placement: Placement {
            arm,
            lane,
            position_m,
        },
        speed_mps,
        desired_speed_mps,
        turn,
        length_m,
        width_m,
    })
}

pub(crate) fn ego(e: &EgoSpec, road: &Road) -> Check<Ego> {
    let c = common(
        "ego",
        road,
        &e.arm,
        e.lane,
        e.position_m,
        e.speed_mps,
        e.desired_speed_mps,
        &e.turn,
        e.length_m,
        e.width_m,
    )?;
    Ok(Ego {
        placement: c.placement,
        speed_mps: c.speed_mps,
        desired_speed_mps: c.desired_speed_mps,
        turn: c.turn,
        length_m: c.length_m,
        width_m: c.width_m,
    })
}

pub(crate) fn agents(specs: &[AgentSpec], road: &Road, ego: &Ego) -> Check<Vec<PlacedAgent>> {
    let mut agents: Vec<PlacedAgent> = Vec::with_capacity(specs.len());
    for (i, a) in specs.iter().enumerate() {
        let prefix = format!("agents[{i}]");
        let id =
            count(&format!("{prefix}.id"), a.id, 1, i64::from(u32::MAX / 2)).map_err(|_| {
                Invalid::new(
                    format!("{prefix}.id"),
                    format!("must be at least 1, 0 is the ego (got {})", a.id),
                )
            })?;
        if agents.iter().any(|b| b.id == id) {
            return Err(Invalid::new(
                format!("{prefix}.id"),
                format!("agent id {id} is used twice"),
            ));
        }
        let c = common(
            &prefix,
            road,
            &a.arm,
            a.lane,
            a.position_m,
            a.speed_mps,
            a.desired_speed_mps,
            &a.turn,
            a.length_m,
            a.width_m,
        )?;
        let placed = PlacedAgent {
            id,
            placement: c.placement,
            speed_mps: c.speed_mps,
            desired_speed_mps: c.desired_speed_mps,
            turn: c.turn,
            lane_changes: a.lane_changes.unwrap_or(false),
            length_m: c.length_m,
            width_m: c.width_m,
        };
        let overlaps = |p: &Placement, length_m: f64| {
            p.arm == placed.placement.arm
                && p.lane == placed.placement.lane
                && (p.position_m - placed.placement.position_m).abs()
                    < (length_m + placed.length_m) / 2.0 + 1.0
        };
        if overlaps(&ego.placement, ego.length_m) {
            return Err(Invalid::new(
                format!("{prefix}.position_m"),
                "overlaps the ego vehicle",
            ));
        }
        if let Some(other) = agents.iter().find(|b| overlaps(&b.placement, b.length_m)) {
            return Err(Invalid::new(
                format!("{prefix}.position_m"),
                format!("overlaps agent {}", other.id),
            ));
        }
        agents.push(placed);
    }
    agents.sort_by_key(|a| a.id);
    Ok(agents)
}

fn known_agent<'a>(field: &str, id: i64, agents: &'a [PlacedAgent]) -> Check<&'a PlacedAgent> {
    match agents.iter().find(|a| i64::from(a.id) == id) {
        Some(a) => Ok(a),
        None => {
            let ids: Vec<String> = agents.iter().map(|a| a.id.to_string()).collect();
            let known = if ids.is_empty() {
                "there are none".to_owned()
            } else {
                format!("placed agents are {}", ids.join(", "))
            };
            Err(Invalid::new(
                field,
                format!("agent {id} does not exist ({known})"),
            ))
        }
    }
}

/// The agents that `[monitor]` and `[[deviations]]` may name.
#[derive(Clone, Copy)]
pub(crate) enum Cast<'a> {
    /// The placed agents of a simulated scenario, on its road.
    Placed {
        /// The agents.
        agents: &'a [PlacedAgent],
        /// The road.
        road: &'a Road,
    },
    /// Any recorded vehicle but the one that plays the ego; whether it is in the
    /// recording is checked when the file is read.
    Recorded {
        /// The recorded id of the ego, if any.
        ego: Option<u32>,
    },
    /// The recordings of a set: their ids differ from file to file, so none may be
    /// named.
    RecordedSet {
        /// Whether an ego rule gives each recording an ego.
        has_ego: bool,
    },
}

impl<'a> Cast<'a> {
    /// The id named by `field`, with the placed agent and its road when simulated.
    fn agent(&self, field: &str, id: i64) -> Check<(u32, Option<(&'a PlacedAgent, &'a Road)>)> {
        match *self {
            Cast::Placed { agents, road } => {
                let agent = known_agent(field, id, agents)?;
                Ok((agent.id, Some((agent, road))))
            }
            Cast::Recorded { ego } => {
                let id = count(field, id, 0, i64::from(u32::MAX))?;
                if ego == Some(id) {
                    return Err(Invalid::new(
                        field,
                        format!("vehicle {id} is the ego (`replay.ego`), which is never predicted"),
                    ));
                }
                Ok((id, None))
            }
            Cast::RecordedSet { .. } => Err(Invalid::new(
                field,
                format!(
                    "names vehicle {id}, but the ids of a recording set (`replay.files`) differ \
                     from file to file: watch with `radius_m` (with an ego rule) or `all = true`"
                ),
            )),
        }
    }
}

pub(crate) fn monitor(m: &MonitorSpec, cast: Cast<'_>) -> Check<Monitor> {
    let all = m.all.unwrap_or(false);
    let given = [
        m.target.is_some(),
        m.agents.is_some(),
        m.radius_m.is_some(),
        all,
    ];
    if given.iter().filter(|g| **g).count() > 1 {
        let field = if all {
            "monitor.all"
        } else if m.radius_m.is_some() {
            "monitor.radius_m"
        } else {
            "monitor.agents"
        };
        return Err(Invalid::new(
            field,
            "give one of `target`, `agents`, `radius_m` and `all`, not several",
        ));
    }
    if all {
        return Ok(Monitor::All);
    }
    if let Some(t) = m.target {
        return Ok(Monitor::Target {
            agent: cast.agent("monitor.target", t)?.0,
        });
    }
    if let Some(list) = &m.agents {
        if list.is_empty() {
            return Err(Invalid::new(
                "monitor.agents",
                "must name at least one agent",
            ));
        }
        let mut agents = Vec::with_capacity(list.len());
        for (i, &id) in list.iter().enumerate() {
            let field = format!("monitor.agents[{i}]");
            let (id, _) = cast.agent(&field, id)?;
            if agents.contains(&id) {
                return Err(Invalid::new(field, format!("agent {id} is listed twice")));
            }
            agents.push(id);
        }
        agents.sort_unstable();
        return Ok(Monitor::Agents { agents });
    }
    match (m.radius_m, cast) {
        (Some(_), Cast::RecordedSet { has_ego: false }) => Err(Invalid::new(
            "monitor.radius_m",
            "watches the neighbours of the ego: give the set an ego rule \
             (`replay.ego = \"longest\"`), or watch every vehicle with `all = true`",
        )),
        (Some(_), Cast::Recorded { ego: None }) => Err(Invalid::new(
            "monitor.radius_m",
            "watches the neighbours of the ego: set `replay.ego` to the recorded vehicle \
             that plays it, or name the agents with `target` or `agents`",
        )),
        (Some(r), _) => Ok(Monitor::Neighbours {
            radius_m: within("monitor.radius_m", r, 1.0, 1_000.0)?,
        }),
        (None, _) => Err(Invalid::new(
            "monitor",
            "give `target = ID`, `agents = [ID, ...]`, `radius_m = R` or `all = true`",
        )),
    }
}

pub(crate) fn deviations(
    specs: &[DeviationSpec],
    cast: Cast<'_>,
    duration_s: f64,
) -> Check<Vec<Deviation>> {
    let mut out = Vec::with_capacity(specs.len());
    for (i, d) in specs.iter().enumerate() {
        let field = |name: &str| format!("deviations[{i}].{name}");
        let time_s = within(&field("time_s"), d.time_s, 0.0, f64::MAX)?;
        if time_s >= duration_s {
            return Err(Invalid::new(
                field("time_s"),
                format!("is at or after the end of the run ({duration_s} s), got {time_s}"),
            ));
        }
        let duration_s_dev = positive(&field("duration_s"), d.duration_s)?;
        let kinds = [
            ("lateral-drift", 0u8),
            ("braking", 1),
            ("late-lane-change", 2),
            ("history-perturbation", 3),
        ];
        let kind_code = one_of(&field("kind"), &d.kind, &kinds)?;
        let (agent_id, placed) = match d.agent {
            Some(id) => {
                let (id, placed) = cast.agent(&field("agent"), id)?;
                (Some(id), placed)
            }
            None if kind_code == 3 => (None, None),
            None => {
                return Err(Invalid::new(
                    field("agent"),
                    format!(
                        "is required for kind `{}` (only a history perturbation may leave it \
                         out, to perturb every watched agent)",
                        d.kind
                    ),
                ));
            }
        };
        let what = format!("kind `{}`", d.kind);
        let (offset, decel, direction, magnitude) =
            (d.offset_m, d.decel_mps2, &d.direction, d.magnitude_m);
        if kind_code != 0 {
            absent(&field("offset_m"), &offset, &what)?;
        }
        if kind_code != 1 {
            absent(&field("decel_mps2"), &decel, &what)?;
        }
        if kind_code != 2 {
            absent(&field("direction"), direction, &what)?;
        }
        if kind_code != 3 {
            absent(&field("magnitude_m"), &magnitude, &what)?;
        }
        let kind = match (kind_code, placed) {
            (3, _) => DeviationKind::HistoryPerturbation {
                magnitude_m: within(
                    &field("magnitude_m"),
                    required(&field("magnitude_m"), magnitude, &what)?,
                    0.001,
                    20.0,
                )?,
            },
            // Behavioural kinds change what a vehicle does: only a simulator can.
            (_, None) => {
                return Err(Invalid::new(
                    field("kind"),
                    format!(
                        "`{}` changes what a vehicle does, which recorded traffic cannot; \
                         a replay takes only `history-perturbation` (the monitor executes it)",
                        d.kind
                    ),
                ));
            }
            (0, Some((agent, road))) => {
                let offset_m = required(&field("offset_m"), offset, &what)?;
                let room_m = (road.lane_width_m() - agent.width_m) / 2.0;
                if offset_m == 0.0 || !offset_m.is_finite() || offset_m.abs() > room_m {
                    return Err(Invalid::new(
                        field("offset_m"),
                        format!(
                            "must be non-zero and keep the agent inside its lane (|offset| <= {room_m:.2} m), got {offset_m}"
                        ),
                    ));
                }
                DeviationKind::LateralDrift { offset_m }
            }
            (1, Some(_)) => DeviationKind::Braking {
                decel_mps2: within(
                    &field("decel_mps2"),
                    required(&field("decel_mps2"), decel, &what)?,
                    0.05,
                    4.0,
                )?,
            },
            (_, Some((agent, road))) => {
                let name = direction.as_deref().ok_or_else(|| {
                    Invalid::new(field("direction"), format!("is required for {what}"))
                })?;
                let direction = one_of(
                    &field("direction"),
                    name,
                    &[("left", Side::Left), ("right", Side::Right)],
                )?;
                within(&field("duration_s"), duration_s_dev, 0.5, 10.0)?;
                if !agent.lane_changes {
                    let lane = agent.placement.lane;
                    let exists = match direction {
                        Side::Left => lane + 1 < road.lanes(),
                        Side::Right => lane > 0,
                    };
                    if !exists {
                        return Err(Invalid::new(
                            field("direction"),
                            format!(
                                "agent {} keeps lane {lane}, which has no lane to its {name}",
                                agent.id
                            ),
                        ));
                    }
                }
                DeviationKind::LateLaneChange { direction }
            }
        };
        out.push(Deviation {
            time_s,
            agent: agent_id,
            duration_s: duration_s_dev,
            kind,
        });
    }
    out.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    Ok(out)
}

pub(crate) fn ood_onset(
    ood: &OodSpec,
    source: &Source,
    duration_s: f64,
) -> Check<Option<OodOnset>> {
    match (ood.onset_s, ood.onset.as_deref()) {
        (Some(_), Some(_)) => Err(Invalid::new(
            "ood.onset",
            "give a fixed onset (onset_s) or a derived one (onset), not both",
        )),
        (None, None) => Ok(None),
        (Some(t), None) if t.is_finite() && (0.0..duration_s).contains(&t) => {
            Ok(Some(OodOnset::At(t)))
        }
        (Some(t), None) => Err(Invalid::new(
            "ood.onset_s",
            format!("must be in the run, from 0 to before {duration_s} s (got {t})"),
        )),
        (None, Some("junction")) => match source {
            Source::Simulated(w) if !matches!(w.road, Road::Straight(_)) => {
                Ok(Some(OodOnset::Junction))
            }
            _ => Err(Invalid::new(
                "ood.onset",
                "\"junction\" needs a simulated road with an intersection",
            )),
        },
        (None, Some(other)) => Err(Invalid::new(
            "ood.onset",
            format!("unknown derived onset `{other}` (expected \"junction\")"),
        )),
    }
}
