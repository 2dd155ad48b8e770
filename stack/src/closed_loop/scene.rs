//! What the automated driver and the outcome measures see on a step: the ego, the
//! corridor ahead of it, the other agents with their sizes, the nearest leader
//! perceived in the corridor, the nearest follower behind the ego and the
//! intersection ahead.

use scenarios::EGO_ID;
use sim::JunctionAhead;
use sim::frame::{AgentId, AgentState, Frame, Size};

use super::config::LoopConfig;
use super::driver::{Corridor, leader_and_follower};
use crate::stepping::LoopError;

/// Size assumed for an agent whose size the backend does not know.
const UNKNOWN_SIZE: Size = Size {
    length_m: 4.5,
    width_m: 1.8,
};

/// One step's view of the world, on true states.
pub(super) struct Scene<'a> {
    /// The frame.
    pub(super) frame: &'a Frame,
    /// Its time.
    pub(super) time_s: f64,
    /// The ego's state.
    pub(super) ego: AgentState,
    /// The ego's size.
    pub(super) ego_size: Size,
    /// The corridor ahead of the ego.
    pub(super) corridor: Corridor,
    /// The nearest perceived `(gap, speed along the corridor)` in it.
    pub(super) perceived: Option<(f64, f64)>,
    /// The nearest `(gap, speed along the corridor)` behind the ego, in the
    /// corridor's extension backwards and heading the ego's way.
    pub(super) follower: Option<(f64, f64)>,
    /// The intersection ahead, when the backend knows it and the automated
    /// driver drives.
    pub(super) junction: Option<JunctionAhead>,
    /// The backend's size of an agent, if it knows it.
    sizes: &'a dyn Fn(AgentId) -> Option<Size>,
}

impl<'a> Scene<'a> {
    /// The view of `frame` for an ego of `ego_size`, with the corridor of `config`,
    /// agent sizes from `sizes` and the intersection ahead.
    ///
    /// # Errors
    /// [`LoopError::NoEgo`] when the ego is not in the frame.
    pub(super) fn new(
        frame: &'a Frame,
        ego_size: Size,
        config: &LoopConfig,
        sizes: &'a dyn Fn(AgentId) -> Option<Size>,
        junction: Option<JunctionAhead>,
    ) -> Result<Self, LoopError> {
        let time_s = frame.time_s;
        let ego = *frame.agent(EGO_ID).ok_or(LoopError::NoEgo(time_s))?;
        let corridor = Corridor::ahead(
            &ego,
            ego_size,
            config.corridor_length_m,
            config.corridor_margin_m,
        );
        let mut scene = Self {
            frame,
            time_s,
            ego,
            ego_size,
            corridor,
            perceived: None,
            follower: None,
            junction,
            sizes,
        };
        (scene.perceived, scene.follower) = leader_and_follower(&scene.corridor, scene.others());
        Ok(scene)
    }

    /// The size of `agent` (a typical car's when the backend does not know it).
    pub(super) fn size_of(&self, agent: AgentId) -> Size {
        (self.sizes)(agent).unwrap_or(UNKNOWN_SIZE)
    }

    /// Every agent but the ego, with its size.
    pub(super) fn others(&self) -> impl Iterator<Item = (AgentState, Size)> + '_ {
        self.frame
            .agents
            .iter()
            .filter(|a| a.id != EGO_ID)
            .map(|a| (*a, self.size_of(a.id)))
    }
}
