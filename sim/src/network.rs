//! The lane network of a road layout: lanes with centre lines, neighbours for lane
//! changes, successors, and (for intersections) connectors with conflict zones.

use scenarios::{Arm, Road, Turn};

use crate::geometry::{Path, Segment, Vec2};
use crate::junction::{Conflict, conflicts_between};

/// Index of a lane in its [`Network`].
pub type LaneIndex = usize;

/// Distance from the edge of the road to the stop line, added to the half width of
/// the crossing road to give the half size of the intersection box.
pub const STOP_LINE_SETBACK_M: f64 = 6.0;

/// Half the side of the square intersection box of `road`, centred at the
/// origin (`None` for a road without an intersection).
pub fn junction_half_size_m(road: &Road) -> Option<f64> {
    let (n, w) = match road {
        Road::Straight(_) => return None,
        Road::Intersection(r) => (r.lanes, r.lane_width_m),
        Road::StraightToIntersection(r) => (r.lanes, r.lane_width_m),
    };
    Some(box_half_size_m(n, w))
}

/// Half the side of the intersection box of `lanes` lanes of `lane_width_m` per
/// direction.
fn box_half_size_m(lanes: u32, lane_width_m: f64) -> f64 {
    f64::from(lanes) * lane_width_m + STOP_LINE_SETBACK_M
}

/// Whether the point `(x_m, y_m)` is inside the intersection box of half side
/// `half_size_m` (centred at the origin).
pub fn in_junction_box(x_m: f64, y_m: f64, half_size_m: f64) -> bool {
    x_m.abs() < half_size_m && y_m.abs() < half_size_m
}

/// Largest lateral acceleration drivers accept in turns; sets connector speeds.
pub const TURN_LATERAL_ACCEL_MPS2: f64 = 2.5;

/// What a lane is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneKind {
    /// An ordinary road lane (lane changes allowed between neighbours).
    Road,
    /// The last stretch before an intersection's stop line, from `arm`.
    Approach {
        /// The arm it belongs to.
        arm: Arm,
    },
    /// A path through the intersection box.
    Connector {
        /// The approach lane it starts from.
        from: LaneIndex,
        /// The movement.
        turn: Turn,
    },
    /// A lane leaving the intersection towards `arm`.
    Exit {
        /// The arm it belongs to.
        arm: Arm,
    },
}

/// One lane.
#[derive(Clone, Debug)]
pub struct Lane {
    /// Name shown in frames and files, unique in the network.
    pub name: String,
    /// Centre line.
    pub path: Path,
    /// Lane index across the road, 0 = rightmost.
    pub index: u32,
    /// What it is for.
    pub kind: LaneKind,
    /// Neighbour to the left for lane changes.
    pub left: Option<LaneIndex>,
    /// Neighbour to the right for lane changes.
    pub right: Option<LaneIndex>,
    /// Where traffic continues; several only for approaches (one per movement).
    pub successors: Vec<LaneIndex>,
    /// The lane that ends where this one starts, if any.
    pub predecessor: Option<LaneIndex>,
    /// Speed limit.
    pub speed_limit_mps: f64,
    /// Whether new vehicles enter the world at the start of this lane.
    pub entry: bool,
}

impl Lane {
    /// Length of the centre line.
    pub fn length_m(&self) -> f64 {
        self.path.length_m()
    }
}

/// All lanes of a layout.
#[derive(Clone, Debug)]
pub struct Network {
    /// The lanes.
    pub lanes: Vec<Lane>,
    /// `conflicts[c]`: the conflict zones of connector `c` with other connectors.
    pub conflicts: Vec<Vec<Conflict>>,
    /// Whether the straight road wraps around.
    pub periodic: bool,
    /// Lanes where initial vehicles are spread, in lane-index order per group.
    pub initial_lanes: Vec<LaneIndex>,
    /// Entry lanes grouped by the inflow stream that feeds them.
    pub entry_groups: Vec<Vec<LaneIndex>>,
}

impl Network {
    /// The lanes of `road`; `clearance_m` is the centre-line distance under which two
    /// connectors conflict.
    pub fn build(road: &Road, clearance_m: f64) -> Network {
        let mut net = Network {
            lanes: Vec::new(),
            conflicts: Vec::new(),
            periodic: false,
            initial_lanes: Vec::new(),
            entry_groups: Vec::new(),
        };
        match road {
            Road::Straight(r) => {
                net.periodic = r.periodic;
                let lanes = net.parallel_lanes(
                    "road",
                    r.lanes,
                    r.lane_width_m,
                    Vec2::new(0.0, 0.0),
                    r.length_m,
                    r.speed_limit_mps,
                );
                for &l in &lanes {
                    net.lanes[l].entry = !r.periodic;
                    if r.periodic {
                        net.lanes[l].successors.push(l);
                        net.lanes[l].predecessor = Some(l);
                    }
                }
                net.initial_lanes = lanes.clone();
                if !r.periodic {
                    net.entry_groups.push(lanes);
                }
            }
            Road::Intersection(r) => {
                net.intersection(
                    r.lanes,
                    r.lane_width_m,
                    r.arm_length_m,
                    r.speed_limit_mps,
                    None,
                    clearance_m,
                );
            }
            Road::StraightToIntersection(r) => {
                net.intersection(
                    r.lanes,
                    r.lane_width_m,
                    r.arm_length_m,
                    r.speed_limit_mps,
                    Some(r.approach_length_m),
                    clearance_m,
                );
            }
        }
        net.conflicts.resize(net.lanes.len(), Vec::new());
        net
    }

    /// `n` parallel lanes heading +x whose right edge starts at `origin`.
    fn parallel_lanes(
        &mut self,
        prefix: &str,
        n: u32,
        w: f64,
        origin: Vec2,
        length_m: f64,
        limit: f64,
    ) -> Vec<LaneIndex> {
        let first = self.lanes.len();
        for i in 0..n {
            let y = origin.y + (f64::from(i) + 0.5) * w;
            self.lanes.push(Lane {
                name: format!("{prefix}:{i}"),
                path: Path::line(Vec2::new(origin.x, y), Vec2::new(origin.x + length_m, y)),
                index: i,
                kind: LaneKind::Road,
                left: (i + 1 < n).then_some(first + i as usize + 1),
                right: (i > 0).then(|| first + i as usize - 1),
                successors: Vec::new(),
                predecessor: None,
                speed_limit_mps: limit,
                entry: false,
            });
        }
        (first..first + n as usize).collect()
    }

    fn push(&mut self, lane: Lane) -> LaneIndex {
        self.lanes.push(lane);
        self.lanes.len() - 1
    }

    /// A four-way intersection centred at the origin, `n` lanes each way on each arm;
    /// with `highway_m`, a straight road of that length with lane changes feeds the
    /// west approach.
    fn intersection(
        &mut self,
        n: u32,
        w: f64,
        arm_m: f64,
        limit: f64,
        highway_m: Option<f64>,
        clearance_m: f64,
    ) {
        let h = box_half_size_m(n, w);
        let mut approaches = Vec::new(); // (arm, lane index i, lane)
        let mut exits = std::collections::HashMap::new();
        for arm in Arm::ALL {
            let out = arm_direction(arm); // from the centre towards the arm
            let inward = out.scale(-1.0);
            for i in 0..n {
                // Right-hand traffic: lane i sits (n - i - 0.5) lane widths right of the axis.
                let offset = (f64::from(n - i) - 0.5) * w;
                let in_right = inward.left().scale(-offset);
                let start = out.scale(h + arm_m).plus(in_right);
                let end = out.scale(h).plus(in_right);
                let lane = self.push(Lane {
                    name: format!("in:{}:{i}", arm.name()),
                    path: Path::line(start, end),
                    index: i,
                    kind: LaneKind::Approach { arm },
                    left: None,
                    right: None,
                    successors: Vec::new(),
                    predecessor: None,
                    speed_limit_mps: limit,
                    entry: true,
                });
                approaches.push((arm, i, lane));
                let out_right = out.left().scale(-offset);
                let exit = self.push(Lane {
                    name: format!("out:{}:{i}", arm.name()),
                    path: Path::line(
                        out.scale(h).plus(out_right),
                        out.scale(h + arm_m).plus(out_right),
                    ),
                    index: i,
                    kind: LaneKind::Exit { arm },
                    left: None,
                    right: None,
                    successors: Vec::new(),
                    predecessor: None,
                    speed_limit_mps: limit,
                    entry: false,
                });
                exits.insert((arm, i), exit);
            }
        }
        for &(arm, i, lane) in &approaches {
            let end = self.lanes[lane].path.pose_at(f64::INFINITY);
            for turn in [Turn::Right, Turn::Straight, Turn::Left] {
                let target_arm = match turn {
                    Turn::Straight => opposite(arm),
                    Turn::Left => left_of(arm),
                    Turn::Right => right_of(arm),
                };
                let allowed = match turn {
                    Turn::Straight => true,
                    Turn::Left => i == n - 1,
                    Turn::Right => i == 0,
                };
                if !allowed {
                    continue;
                }
                let exit = exits[&(target_arm, i)];
                let exit_start = self.lanes[exit].path.pose_at(0.0).position;
                let (path, speed) = match turn {
                    Turn::Straight => (Path::line(end.position, exit_start), limit),
                    _ => {
                        let radius_m = exit_start
                            .minus(end.position)
                            .dot(Vec2::from_heading(end.heading_rad));
                        let arc = Segment::quarter_arc(
                            end.position,
                            end.heading_rad,
                            radius_m,
                            turn == Turn::Left,
                        );
                        (
                            Path::new(vec![arc]),
                            limit.min((TURN_LATERAL_ACCEL_MPS2 * radius_m).sqrt()),
                        )
                    }
                };
                let connector = self.push(Lane {
                    name: format!("{}:{i}:{}", arm.name(), turn.name()),
                    path,
                    index: i,
                    kind: LaneKind::Connector { from: lane, turn },
                    left: None,
                    right: None,
                    successors: vec![exit],
                    predecessor: Some(lane),
                    speed_limit_mps: speed,
                    entry: false,
                });
                self.lanes[lane].successors.push(connector);
            }
        }
        let mut groups: Vec<Vec<LaneIndex>> = Arm::ALL
            .iter()
            .map(|&arm| {
                approaches
                    .iter()
                    .filter(|a| a.0 == arm)
                    .map(|a| a.2)
                    .collect()
            })
            .collect();
        self.initial_lanes = groups.concat();
        if let Some(highway_m) = highway_m {
            let west = &groups[0];
            let x0 = -(h + arm_m + highway_m);
            let y0 = -(f64::from(n) * w);
            let road = self.parallel_lanes("road", n, w, Vec2::new(x0, y0), highway_m, limit);
            for (k, &r) in road.iter().enumerate() {
                let a = west[k];
                self.lanes[r].successors.push(a);
                self.lanes[r].entry = true;
                self.lanes[a].predecessor = Some(r);
                self.lanes[a].entry = false;
            }
            self.initial_lanes = road.clone();
            groups[0] = road;
        }
        self.entry_groups = groups;
        self.conflicts = vec![Vec::new(); self.lanes.len()];
        let connectors: Vec<LaneIndex> = (0..self.lanes.len())
            .filter(|&l| matches!(self.lanes[l].kind, LaneKind::Connector { .. }))
            .collect();
        for (ia, &a) in connectors.iter().enumerate() {
            for &b in &connectors[ia + 1..] {
                if self.lanes[a].predecessor == self.lanes[b].predecessor {
                    continue; // diverging from one approach: car following handles it
                }
                if let Some((za, zb)) =
                    conflicts_between(&self.lanes[a].path, &self.lanes[b].path, clearance_m)
                {
                    self.conflicts[a].push(Conflict {
                        other: b,
                        enter_m: za.0,
                        exit_m: za.1,
                    });
                    self.conflicts[b].push(Conflict {
                        other: a,
                        enter_m: zb.0,
                        exit_m: zb.1,
                    });
                }
            }
        }
    }

    /// The lane after `lane` for a vehicle making `turn` at the next intersection;
    /// straight on when the turn is not possible from this lane.
    pub fn next_lane(&self, lane: LaneIndex, turn: Turn) -> Option<LaneIndex> {
        let l = &self.lanes[lane];
        match l.successors.len() {
            0 => None,
            1 => Some(l.successors[0]),
            _ => {
                let pick = |t: Turn| {
                    l.successors.iter().copied().find(|&c| matches!(self.lanes[c].kind, LaneKind::Connector { turn, .. } if turn == t))
                };
                pick(turn)
                    .or_else(|| pick(Turn::Straight))
                    .or(Some(l.successors[0]))
            }
        }
    }

    /// Whether the network has an intersection.
    pub fn has_junction(&self) -> bool {
        self.lanes
            .iter()
            .any(|l| matches!(l.kind, LaneKind::Connector { .. }))
    }
}

/// Unit vector from the intersection centre towards `arm`.
pub fn arm_direction(arm: Arm) -> Vec2 {
    match arm {
        Arm::West => Vec2::new(-1.0, 0.0),
        Arm::South => Vec2::new(0.0, -1.0),
        Arm::East => Vec2::new(1.0, 0.0),
        Arm::North => Vec2::new(0.0, 1.0),
    }
}

fn opposite(arm: Arm) -> Arm {
    match arm {
        Arm::West => Arm::East,
        Arm::South => Arm::North,
        Arm::East => Arm::West,
        Arm::North => Arm::South,
    }
}

/// The arm a vehicle coming from `arm` reaches by turning left.
fn left_of(arm: Arm) -> Arm {
    match arm {
        Arm::West => Arm::North,
        Arm::South => Arm::West,
        Arm::East => Arm::South,
        Arm::North => Arm::East,
    }
}

/// The arm a vehicle coming from `arm` reaches by turning right.
fn right_of(arm: Arm) -> Arm {
    match arm {
        Arm::West => Arm::South,
        Arm::South => Arm::East,
        Arm::East => Arm::North,
        Arm::North => Arm::West,
    }
}
