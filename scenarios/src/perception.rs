//! `[perception]`: what the predictors and the monitor observe of the other agents
//! is a tracker's output, not the world's true state.

use crate::check::{Check, one_of, positive, within};
use crate::spec::PerceptionSpec;
use crate::spread::Spread;

/// What the monitor's future positions are scored against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScoreAgainst {
    /// The observed (noisy) positions, as datasets score predictions against their
    /// own annotations.
    Observed,
    /// The true positions of the world.
    Truth,
}

impl ScoreAgainst {
    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            ScoreAgainst::Observed => "observed",
            ScoreAgainst::Truth => "truth",
        }
    }
}

/// The tracker model: every agent but the ego is observed with a position error
/// that follows a stationary AR(1) (Ornstein–Uhlenbeck) process per axis, with the
/// standard deviation drawn per agent from `position_noise_m` and the correlation
/// time `correlation_s`; heading and speed are those of the noisy track; a track
/// may be lost for a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perception {
    /// Stationary standard deviation of the position error per axis, per agent.
    pub position_noise_m: Spread,
    /// Correlation time of the position error.
    pub correlation_s: f64,
    /// Probability that an agent is missing from one monitor frame.
    pub dropout_prob: f64,
    /// What predictions are scored against.
    pub score_against: ScoreAgainst,
}

impl Perception {
    /// Exact perception: the monitor sees the true states (no `[perception]` table).
    pub const EXACT: Perception = Perception {
        position_noise_m: Spread::Fixed(0.0),
        correlation_s: 1.0,
        dropout_prob: 0.0,
        score_against: ScoreAgainst::Observed,
    };

    /// Whether the monitor sees the true states.
    pub fn is_exact(&self) -> bool {
        self.position_noise_m == Spread::Fixed(0.0) && self.dropout_prob == 0.0
    }
}

impl Default for Perception {
    fn default() -> Self {
        Perception::EXACT
    }
}

/// Validates `[perception]`.
pub(crate) fn perception(p: Option<&PerceptionSpec>) -> Check<Perception> {
    let Some(p) = p else {
        return Ok(Perception::EXACT);
    };
    let choices = [
        (ScoreAgainst::Observed.name(), ScoreAgainst::Observed),
        (ScoreAgainst::Truth.name(), ScoreAgainst::Truth),
    ];
    Ok(Perception {
        position_noise_m: p.position_noise_m.unwrap_or(Spread::Fixed(0.0)).within(
            "perception.position_noise_m",
            0.0,
            f64::INFINITY,
        )?,
        correlation_s: positive("perception.correlation_s", p.correlation_s.unwrap_or(1.0))?,
        dropout_prob: within(
            "perception.dropout_prob",
            p.dropout_prob.unwrap_or(0.0),
            0.0,
            0.5,
        )?,
        score_against: match &p.score_against {
            Some(name) => one_of("perception.score_against", name, &choices)?,
            None => ScoreAgainst::Observed,
        },
    })
}
