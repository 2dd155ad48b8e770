//! Settings of the closed loop.

use super::driver::Idm;

/// Settings of the closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    /// Length of the takeover transition.
    pub takeover_s: f64,
    /// Decelerations beyond this count as hard braking.
    pub hard_brake_mps2: f64,
    /// The automated driver's car following.
    pub automated: Idm,
    /// The human driver's car following.
    pub human: Idm,
    /// How often the human updates the pedal (reaction time).
    pub human_reaction_s: f64,
    /// How far ahead the human anticipates where neighbours go (from their true
    /// speed and turn rate).
    pub human_horizon_s: f64,
    /// Look-ahead of the corridor.
    pub corridor_length_m: f64,
    /// Lateral margin of the corridor on each side of the ego.
    pub corridor_margin_m: f64,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            takeover_s: 2.5,
            hard_brake_mps2: 4.0,
            automated: Idm {
                accel_mps2: 1.5,
                decel_mps2: 2.0,
                headway_s: 1.2,
                min_gap_m: 2.0,
                max_brake_mps2: 8.0,
            },
            human: Idm {
                accel_mps2: 1.2,
                decel_mps2: 2.0,
                headway_s: 1.6,
                min_gap_m: 2.5,
                max_brake_mps2: 8.0,
            },
            human_reaction_s: 0.8,
            human_horizon_s: 3.0,
            corridor_length_m: 80.0,
            corridor_margin_m: 0.3,
        }
    }
}
