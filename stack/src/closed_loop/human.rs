//! The human-driver model: the simulator's own driver logic on true states (car
//! following, stop lines and right of way, as every simulated driver), which sees
//! how fast the car ahead goes one reaction time late. Control right after the
//! takeover is degraded: for a while the reaction time is longer.

use sim::backend::EgoCommand;

use super::config::LoopConfig;

/// The human driver from the moment it drives.
pub(super) struct Human {
    reaction_s: f64,
    degraded_reaction_s: f64,
    degraded_s: f64,
}

impl Human {
    /// The human of `config`.
    pub(super) fn new(config: &LoopConfig) -> Self {
        Self {
            reaction_s: config.human_reaction_s,
            degraded_reaction_s: config.degraded_reaction_s,
            degraded_s: config.degraded_s,
        }
    }

    /// The command at `time_s` for a human driving since `since_s`.
    pub(super) fn command(&self, time_s: f64, since_s: f64) -> EgoCommand {
        let reaction_s = if time_s - since_s < self.degraded_s {
            self.degraded_reaction_s
        } else {
            self.reaction_s
        };
        EgoCommand::Driver { reaction_s }
    }
}
