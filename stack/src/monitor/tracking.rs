//! Tracking: which agents of a frame the monitor follows (the scored ones and
//! those near enough to predict for the planner); the tracks of the others are
//! dropped.

use predict::Point;
use scenarios::EGO_ID;
use sim::frame::{AgentId, Frame};

use super::config::{MonitorConfig, Watch};
use super::pool::Pool;
use super::slot::DetectorSlot;
use super::track::Track;

/// The tracks, in order of first appearance.
#[derive(Default)]
pub(super) struct Tracks {
    tracks: Vec<Track>,
    /// Per track, whether the current frame keeps it (recycled between frames).
    keep: Vec<bool>,
}

impl Tracks {
    /// Updates the tracks from the observed `frame`, monitor frame `k`: each
    /// followed agent's position is pushed (a new agent gets a track holding
    /// `capacity` positions) and marked scored or not, with its true position from
    /// `truth` when predictions are scored against the truth; tracks of agents no
    /// longer followed are dropped.
    pub(super) fn update(
        &mut self,
        frame: &Frame,
        truth: Option<&Frame>,
        k: u64,
        config: &MonitorConfig,
        capacity: usize,
        pool: &mut Pool,
    ) {
        let ego = frame.agent(EGO_ID).map(|a| Point::new(a.x_m, a.y_m));
        self.keep.clear();
        self.keep.resize(self.tracks.len(), false);
        // Agents mostly come in the order of their tracks: try the track after the
        // last one found before searching.
        let mut next = 0;
        for a in &frame.agents {
            if a.id == EGO_ID {
                continue;
            }
            let p = Point::new(a.x_m, a.y_m);
            // Squared distances to the ego against squared radii.
            let d2 = ego.map(|e| {
                let (dx, dy) = (p.x_m - e.x_m, p.y_m - e.y_m);
                dx * dx + dy * dy
            });
            let scored = watched(&config.watch, a.id, d2);
            let r = config.predict_radius_m;
            let near = d2.is_some_and(|d2| d2 <= r * r);
            if !(scored || near) {
                continue;
            }
            let i = match self.tracks.get(next) {
                Some(t) if t.agent == a.id => next,
                _ => self.index_of(a.id, &config.slots, capacity),
            };
            next = i + 1;
            self.keep[i] = true;
            let true_p = truth
                .and_then(|t| t.agent(a.id))
                .map(|t| Point::new(t.x_m, t.y_m));
            self.tracks[i].push(k, p, true_p, pool);
            self.tracks[i].scored = scored;
        }
        let mut index = 0;
        let keep = &self.keep;
        self.tracks.retain(|_| {
            index += 1;
            keep[index - 1]
        });
    }

    /// Index of the track of `agent`, created (not yet kept) if there is none.
    fn index_of(&mut self, agent: AgentId, slots: &[DetectorSlot], capacity: usize) -> usize {
        match self.tracks.iter().position(|t| t.agent == agent) {
            Some(i) => i,
            None => {
                self.tracks.push(Track::new(agent, slots, capacity));
                self.keep.push(false);
                self.tracks.len() - 1
            }
        }
    }

    /// The track of `agent`, if it is tracked.
    pub(super) fn get(&self, agent: AgentId) -> Option<&Track> {
        self.tracks.iter().find(|t| t.agent == agent)
    }

    /// The `i`-th track, in the order of [`iter_mut`](Self::iter_mut).
    pub(super) fn nth_mut(&mut self, i: usize) -> &mut Track {
        &mut self.tracks[i]
    }

    /// Every track, in order.
    pub(super) fn iter_mut(&mut self) -> std::slice::IterMut<'_, Track> {
        self.tracks.iter_mut()
    }
}

/// Whether `watch` scores agent `id` at squared distance `d2` from the ego (none
/// without an ego).
fn watched(watch: &Watch, id: AgentId, d2: Option<f64>) -> bool {
    match watch {
        Watch::Agent(agent) => *agent == id,
        Watch::Agents(ids) => ids.binary_search(&id).is_ok(),
        Watch::Neighbours { radius_m } => d2.is_some_and(|d2| d2 <= radius_m * radius_m),
        Watch::All => true,
    }
}
