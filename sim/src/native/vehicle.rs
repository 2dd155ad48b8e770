//! The state of one vehicle in the native simulator.

use scenarios::{DriverParams, Turn};

use super::glance::Glance;
use crate::frame::AgentId;
use crate::geometry::smoothstep;
use crate::network::LaneIndex;

/// A smooth transition of a lateral offset from `from_m` to `to_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ramp {
    pub start_s: f64,
    pub duration_s: f64,
    pub from_m: f64,
    pub to_m: f64,
}

impl Ramp {
    /// Offset and its rate of change at time `t`; held at `to_m` after the end.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let (k, dk) = smoothstep((t - self.start_s) / self.duration_s);
        let span = self.to_m - self.from_m;
        let rate = if (self.start_s..self.start_s + self.duration_s).contains(&t) {
            span * dk / self.duration_s
        } else {
            0.0
        };
        (self.from_m + span * k, rate)
    }

    pub fn done(&self, t: f64) -> bool {
        t >= self.start_s + self.duration_s
    }
}

/// An obligation to let another vehicle clear a conflict zone first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Yield {
    /// The vehicle to let through.
    pub other: AgentId,
    /// Its connector.
    pub other_connector: LaneIndex,
    /// Where the zone starts on this vehicle's connector.
    pub enter_m: f64,
    /// From when this vehicle's driver acts on it: at once for a yield the right
    /// of way assigns, one reaction time late for a car seen entering the box
    /// without it.
    pub from_s: f64,
    /// Who the yield is between.
    pub kind: YieldKind,
    /// For a yield to a car that entered unbidden: since when that car has stood
    /// or crept, if it does.
    pub waiting_since: Option<f64>,
}

/// Who a [`Yield`] is between.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum YieldKind {
    /// One the right of way assigned, from an earlier grant to a later one.
    Assigned,
    /// To a car that entered the box without the right of way.
    ToUnbidden,
    /// Of that car, to one that could not stop for it: kept only while the car
    /// can still stop before the zone (once it cannot, it clears the zone).
    OfUnbidden,
}

/// How many past states a vehicle keeps for followers that see it late (or
/// look away).
pub(crate) fn history_len(step_s: f64) -> usize {
    (scenarios::MAX_REACTION_S.max(scenarios::MAX_GLANCE_S) / step_s).ceil() as usize + 1
}

/// A vehicle at the end of a past step: what a driver who sees it late sees.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Past {
    /// Its speed.
    pub speed_mps: f64,
    /// How far it had travelled (along its path, across lanes and wraps).
    pub travelled_m: f64,
}

/// A vehicle's states at the last steps: at most `keep` of them (the
/// [`history_len`] of the world), in a ring whose length is a power of two so
/// that a step back is a mask.
#[derive(Clone, Debug, Default)]
pub(crate) struct History {
    /// Empty until the first state comes.
    ring: Vec<Past>,
    /// Where the newest state is.
    newest: usize,
    /// How many states are kept (at most `keep`).
    len: usize,
}

impl History {
    /// Adds the newest state, forgetting the oldest beyond `keep`.
    pub fn push(&mut self, past: Past, keep: usize) {
        if self.ring.is_empty() {
            self.ring = vec![Past::default(); keep.max(1).next_power_of_two()];
        }
        let mask = self.ring.len() - 1;
        self.newest = (self.newest + 1) & mask;
        self.ring[self.newest] = past;
        self.len = (self.len + 1).min(keep);
    }

    /// How many steps back it reaches: 0 with one state, `None` before the
    /// first.
    pub fn reach(&self) -> Option<usize> {
        self.len.checked_sub(1)
    }

    /// The state `steps` steps ago (the oldest kept, when it is younger);
    /// `None` before the first.
    pub fn steps_ago(&self, steps: usize) -> Option<Past> {
        let back = steps.min(self.reach()?);
        let mask = self.ring.len() - 1;
        Some(self.ring[self.newest.wrapping_sub(back) & mask])
    }
}

/// One vehicle. `s_m` is the arc length of its centre along `lane`.
#[derive(Clone, Debug)]
// Laid out in this order, what every step reads of a vehicle first: a search
// of a lane's list reads `s_m` alone, a follower reads its leader's first
// two cache lines.
#[repr(C)]
pub(crate) struct Vehicle {
    pub s_m: f64,
    pub speed_mps: f64,
    pub length_m: f64,
    pub lane: LaneIndex,
    pub accel_mps2: f64,
    pub id: AgentId,
    pub turn: Turn,
    /// Whether MOBIL may change its lane.
    pub mobil: bool,
    /// Under a deviation: no discretionary lane changes any more.
    pub scripted: bool,
    /// Marked for removal at the end of the step.
    pub gone: bool,
    /// The driver's [`braking_scale`](crate::idm::braking_scale).
    pub braking_scale: f64,
    pub desired_mps: f64,
    /// Its states at the last steps (kept only when some driver has a
    /// reaction time): what followers who see it late see.
    pub history: History,
    /// How far it has travelled since it appeared.
    pub travelled_m: f64,
    /// The driver's reaction time in steps (`None`: none), for a vehicle
    /// other than the ego (whose reaction comes from its command).
    pub reaction_steps: Option<usize>,
    /// The driver's random acceleration now (AR(1) in time).
    pub noise_mps2: f64,
    /// When the driver looks away from the road.
    pub glance: Glance,
    /// No discretionary lane change before this time.
    pub calm_until_s: f64,
    /// The driver's IDM and MOBIL parameters.
    pub driver: DriverParams,
    pub width_m: f64,
    /// A lane change in progress: offset from the new lane's centre, towards 0.
    pub lane_change: Option<Ramp>,
    /// The lane a lane change in progress started from.
    pub change_from: Option<LaneIndex>,
    /// A lateral-drift deviation: offset from 0 to its magnitude, then held.
    pub drift: Option<Ramp>,
    /// A braking deviation: until when, and how hard.
    pub braking: Option<(f64, f64)>,
    /// Right of way at the next intersection has been granted for this connector.
    pub grant: Option<LaneIndex>,
    /// Vehicles that were let through ahead of this one in a conflict zone; it
    /// stops before the zone until they have cleared it.
    pub yield_to: Vec<Yield>,
    /// When it first asked for the right of way at the coming intersection.
    pub request_s: Option<f64>,
    /// It entered its connector without the right of way (only an ego driven by
    /// something other than the simulator's driver logic can), and the holders of
    /// conflicting grants are still to be told who yields to whom.
    pub entered_unbidden: bool,
}

impl Vehicle {
    /// This driver's reaction time: how late it sees how fast its leader goes.
    /// The ego's comes from its `command`: none while it is commanded an
    /// acceleration or a speed.
    pub fn reaction_s(&self, command: crate::backend::EgoCommand) -> f64 {
        use crate::backend::EgoCommand;
        if self.id != scenarios::EGO_ID {
            return self.driver.reaction_s;
        }
        match command {
            EgoCommand::Auto => self.driver.reaction_s,
            EgoCommand::Driver { reaction_s } => reaction_s,
            EgoCommand::Acceleration { .. } | EgoCommand::Speed { .. } => 0.0,
        }
    }

    /// Its speed `steps` steps ago (the oldest kept, when it is younger).
    pub fn speed_steps_ago(&self, steps: usize) -> f64 {
        self.history
            .steps_ago(steps)
            .map_or(self.speed_mps, |p| p.speed_mps)
    }

    /// Its state now.
    pub fn now(&self) -> Past {
        Past {
            speed_mps: self.speed_mps,
            travelled_m: self.travelled_m,
        }
    }

    /// Total lateral offset from the lane centre (positive left) and its rate.
    pub fn lateral(&self, t: f64) -> (f64, f64) {
        let (a, ra) = self.lane_change.map_or((0.0, 0.0), |r| r.at(t));
        let (b, rb) = self.drift.map_or((0.0, 0.0), |r| r.at(t));
        (a + b, ra + rb)
    }
}

#[cfg(test)]
mod tests {
    use std::collections::VecDeque;

    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// The ring answers as a queue of the last `keep` states does, before
        /// it is full and after it has wrapped.
        #[test]
        fn the_ring_keeps_the_last_states(
            keep in 1usize..40,
            pushes in 0usize..100,
            steps in 0usize..45,
        ) {
            let (mut ring, mut queue) = (History::default(), VecDeque::new());
            for k in 0..pushes {
                let speed = Past { speed_mps: k as f64, travelled_m: 2.0 * k as f64 };
                ring.push(speed, keep);
                if queue.len() == keep {
                    queue.pop_front();
                }
                queue.push_back(speed);
                let n = queue.len();
                let expected = queue[n - 1 - steps.min(n - 1)];
                prop_assert_eq!(ring.steps_ago(steps), Some(expected));
                prop_assert_eq!(ring.reach(), Some(n - 1));
            }
            if pushes == 0 {
                prop_assert_eq!(ring.steps_ago(steps), None);
            }
        }
    }
}
