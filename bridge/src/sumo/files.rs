//! SUMO's input files for a scenario: the road network as plain XML (nodes and
//! edges, turned into a `.net.xml` by `netconvert`) and the routes file with one
//! vehicle type and one vehicle per planned vehicle.
//!
//! The geometry is the native simulator's: a straight road runs along +x with its
//! right edge on y = 0; an intersection is centred at the origin with its arms
//! `h + arm_length_m` long, `h = lanes × lane_width_m + STOP_LINE_SETBACK_M`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use scenarios::{Arm, EGO_ID, Road, Scenario, Simulated, SumoJunction, Turn};
use sim::network::STOP_LINE_SETBACK_M;

use crate::error::BridgeError;
use crate::plan::{Planned, Segment, segment_length_m};

/// Half size of the intersection box, from the centre to the start of each arm.
pub(crate) fn box_half_m(lanes: u32, lane_width_m: f64) -> f64 {
    f64::from(lanes) * lane_width_m + STOP_LINE_SETBACK_M
}

/// Unit vector from the centre towards `arm`.
pub(crate) fn arm_direction(arm: Arm) -> (f64, f64) {
    match arm {
        Arm::West => (-1.0, 0.0),
        Arm::South => (0.0, -1.0),
        Arm::East => (1.0, 0.0),
        Arm::North => (0.0, 1.0),
    }
}

/// The arm a vehicle from `arm` leaves by.
pub(crate) fn exit_arm(arm: Arm, turn: Turn) -> Arm {
    // The arm's place in Arm::ALL, which is counter-clockwise: W, S, E, N.
    let i = match arm {
        Arm::West => 0,
        Arm::South => 1,
        Arm::East => 2,
        Arm::North => 3,
    };
    // Arm::ALL is counter-clockwise: W, S, E, N. Straight on is opposite; a left
    // turn from the west ends north (three steps on), a right turn south (one on).
    let step = match turn {
        Turn::Right => 1,
        Turn::Straight => 2,
        Turn::Left => 3,
    };
    Arm::ALL[(i + step) % 4]
}

fn in_edge(arm: Arm) -> String {
    format!("in_{}", arm.name())
}

fn out_edge(arm: Arm) -> String {
    format!("out_{}", arm.name())
}

/// The edges a planned vehicle drives. The ego's route goes on along a run-out
/// edge past the end of the road, so that it never leaves the world.
pub(crate) fn route(road: &Road, v: &Planned) -> Vec<String> {
    let mut edges = match (road, v.segment) {
        (Road::Straight(_), _) => vec!["road".to_owned()],
        (Road::StraightToIntersection(_), Segment::Road) => vec![
            "road".to_owned(),
            in_edge(Arm::West),
            out_edge(exit_arm(Arm::West, v.turn)),
        ],
        (_, Segment::Arm(arm)) => vec![in_edge(arm), out_edge(exit_arm(arm, v.turn))],
        (Road::Intersection(_), Segment::Road) => {
            vec![in_edge(Arm::West), out_edge(exit_arm(Arm::West, v.turn))]
        }
    };
    if v.id == EGO_ID {
        let runout = match edges.last().and_then(|last| last.strip_prefix("out_")) {
            Some(arm) => format!("runout_{arm}"),
            None => "runout".to_owned(),
        };
        edges.push(runout);
    }
    edges
}

/// `nodes.xml` and `edges.xml` of the scenario's road.
pub(crate) fn network_xml(
    scenario: &Scenario,
    world: &Simulated,
    junction: SumoJunction,
) -> (String, String) {
    let junction = junction.name();
    let road = &world.road;
    let (n, w) = (road.lanes(), road.lane_width_m());
    let runout_m = 100.0 + scenario.duration_s() * 40.0;
    let mut nodes = String::from("<nodes>\n");
    let mut edges = String::from("<edges>\n");
    let edge = |edges: &mut String, id: &str, from: &str, to: &str, speed: f64, priority: u32| {
        let _ = writeln!(
            edges,
            r#"  <edge id="{id}" from="{from}" to="{to}" numLanes="{n}" width="{w}" speed="{speed}" priority="{priority}"/>"#
        );
    };
    let intersection = |nodes: &mut String, edges: &mut String, arm_m: f64, limit: f64| {
        let reach = box_half_m(n, w) + arm_m;
        let _ = writeln!(
            nodes,
            r#"  <node id="c" x="0" y="0" type="{junction}" radius="{STOP_LINE_SETBACK_M}"/>"#
        );
        for arm in Arm::ALL {
            let (dx, dy) = arm_direction(arm);
            let _ = writeln!(
                nodes,
                r#"  <node id="{}" x="{}" y="{}" type="priority"/>"#,
                arm.name(),
                dx * reach,
                dy * reach
            );
            let priority = if matches!(arm, Arm::West | Arm::East) {
                2
            } else {
                1
            };
            let _ = writeln!(
                nodes,
                r#"  <node id="{}_far" x="{}" y="{}"/>"#,
                arm.name(),
                dx * (reach + runout_m),
                dy * (reach + runout_m)
            );
            edge(edges, &in_edge(arm), arm.name(), "c", limit, priority);
            edge(edges, &out_edge(arm), "c", arm.name(), limit, priority);
            let far = format!("{}_far", arm.name());
            edge(
                edges,
                &format!("runout_{}", arm.name()),
                arm.name(),
                &far,
                limit,
                priority,
            );
        }
    };
    match road {
        Road::Straight(r) => {
            let top = f64::from(n) * w;
            let _ = writeln!(nodes, r#"  <node id="a" x="0" y="{top}"/>"#);
            let _ = writeln!(nodes, r#"  <node id="b" x="{}" y="{top}"/>"#, r.length_m);
            let far = r.length_m + runout_m;
            let _ = writeln!(nodes, r#"  <node id="z" x="{far}" y="{top}"/>"#);
            edge(&mut edges, "road", "a", "b", r.speed_limit_mps, 1);
            edge(&mut edges, "runout", "b", "z", r.speed_limit_mps, 1);
        }
        Road::Intersection(r) => {
            intersection(&mut nodes, &mut edges, r.arm_length_m, r.speed_limit_mps);
        }
        Road::StraightToIntersection(r) => {
            intersection(&mut nodes, &mut edges, r.arm_length_m, r.speed_limit_mps);
            let x0 = -(box_half_m(n, w) + r.arm_length_m + r.approach_length_m);
            let _ = writeln!(nodes, r#"  <node id="a" x="{x0}" y="0"/>"#);
            edge(
                &mut edges,
                "road",
                "a",
                Arm::West.name(),
                r.speed_limit_mps,
                2,
            );
        }
    }
    nodes.push_str("</nodes>\n");
    edges.push_str("</edges>\n");
    (nodes, edges)
}

/// The routes file: one vehicle type and one vehicle per planned vehicle, sorted by
/// departure as SUMO requires.
pub(crate) fn routes_xml(world: &Simulated, plan: &[Planned]) -> String {
    let (road, d) = (&world.road, world.traffic.driver);
    let mut out = String::from("<routes>\n");
    for v in plan {
        let _ = writeln!(
            out,
            r#"  <vType id="t{id}" length="{len:.3}" width="{wid:.3}" maxSpeed="{max:.3}" speedFactor="1" speedDev="0" carFollowModel="IDM" accel="{a}" decel="{b}" emergencyDecel="9" tau="{tau}" minGap="{gap}" lcCooperative="1" lcKeepRight="1"/>"#,
            id = v.id,
            len = v.length_m,
            wid = v.width_m,
            max = v.desired_speed_mps,
            a = d.max_accel_mps2,
            b = d.comfort_decel_mps2,
            tau = d.time_headway_s,
            gap = d.min_gap_m,
        );
    }
    for v in plan {
        let edges = route(road, v).join(" ");
        let start = if v.placed {
            let len = segment_length_m(road, v.segment);
            let front = (v.rear_m + v.length_m).min(len - 0.1);
            format!(
                r#"departPos="{front:.3}" departSpeed="{:.3}" insertionChecks="none""#,
                v.speed_mps
            )
        } else {
            r#"departPos="base" departSpeed="max""#.to_owned()
        };
        let _ = writeln!(
            out,
            r#"  <vehicle id="{id}" type="t{id}" depart="{t:.2}" departLane="{lane}" {start}><route edges="{edges}"/></vehicle>"#,
            id = v.id,
            t = v.depart_s,
            lane = v.lane,
        );
    }
    out.push_str("</routes>\n");
    out
}

/// Writes the plain network files into `dir` and runs `netconvert` on them.
///
/// # Errors
///
/// [`BridgeError::Io`] on file errors, [`BridgeError::Tool`] when netconvert
/// fails, [`BridgeError::Missing`] when it is not installed.
pub(crate) fn build_network(
    scenario: &Scenario,
    world: &Simulated,
    junction: SumoJunction,
    dir: &Path,
    netconvert: &Path,
    sumo_home: &Path,
) -> Result<PathBuf, BridgeError> {
    let (nodes, edges) = network_xml(scenario, world, junction);
    let nodes_path = write(dir, "net.nod.xml", &nodes)?;
    let edges_path = write(dir, "net.edg.xml", &edges)?;
    let net = dir.join("net.net.xml");
    let output = Command::new(netconvert)
        .env("SUMO_HOME", sumo_home)
        .arg("--node-files")
        .arg(&nodes_path)
        .arg("--edge-files")
        .arg(&edges_path)
        .arg("--output-file")
        .arg(&net)
        .args([
            "--offset.disable-normalization",
            "true",
            "--no-turnarounds",
            "true",
            "--no-warnings",
            "true",
        ])
        .output()
        .map_err(|e| BridgeError::Io {
            path: netconvert.display().to_string(),
            message: e.to_string(),
        })?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(8).collect();
        return Err(BridgeError::Tool {
            tool: netconvert.display().to_string(),
            status: output.status.to_string(),
            stderr: tail.into_iter().rev().collect::<Vec<_>>().join("\n"),
        });
    }
    Ok(net)
}

/// Writes `text` to `dir/name`.
pub(crate) fn write(dir: &Path, name: &str, text: &str) -> Result<PathBuf, BridgeError> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| BridgeError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_leave_by_the_arm_on_that_side() {
        assert_eq!(exit_arm(Arm::West, Turn::Left), Arm::North);
        assert_eq!(exit_arm(Arm::West, Turn::Right), Arm::South);
        assert_eq!(exit_arm(Arm::West, Turn::Straight), Arm::East);
        assert_eq!(exit_arm(Arm::North, Turn::Left), Arm::East);
        assert_eq!(exit_arm(Arm::South, Turn::Right), Arm::East);
    }

    #[test]
    fn the_straight_road_puts_its_left_edge_at_lanes_times_width() {
        let s = scenarios::builtin("straight-id").unwrap().load().unwrap();
        let (nodes, edges) = network_xml(&s, s.simulated().unwrap(), SumoJunction::Priority);
        assert!(
            nodes.contains(r#"<node id="a" x="0" y="10.5"/>"#),
            "{nodes}"
        );
        assert!(
            edges.contains(r#"numLanes="3" width="3.5" speed="30""#),
            "{edges}"
        );
    }

    #[test]
    fn routes_list_placed_vehicles_exactly_and_arrivals_at_the_entry() {
        let s = scenarios::builtin("intersection-ood")
            .unwrap()
            .load()
            .unwrap();
        let w = s.simulated().unwrap();
        let plan = crate::plan::plan(&s, w);
        let xml = routes_xml(w, &plan);
        let ego = xml
            .lines()
            .find(|l| l.contains(r#"<vehicle id="0""#))
            .unwrap();
        // Rear at 25 m, length 4.6 m: the front at 29.6 m; left turn from the west.
        assert!(ego.contains(r#"departPos="29.600""#), "{ego}");
        assert!(
            ego.contains(r#"edges="in_west out_north runout_north""#),
            "{ego}"
        );
        assert!(xml.contains(r#"departPos="base""#));
    }
}
