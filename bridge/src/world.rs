//! Pieces both Python backends share: the lane-name table behind frame
//! [`LaneId`]s, angle conversion, and the timing of scripted deviations.

use std::collections::HashMap;
use std::f64::consts::PI;

use scenarios::{Deviation, DeviationKind, Side};
use sim::{AgentId, BackendError, EgoCommand, LaneId};

/// Lane names interned as [`LaneId`]s in order of first sight.
#[derive(Clone, Debug, Default)]
pub(crate) struct LaneTable {
    names: Vec<String>,
    ids: HashMap<String, LaneId>,
}

impl LaneTable {
    /// The id of `name`, interning it when new.
    pub(crate) fn id(&mut self, name: &str) -> LaneId {
        if let Some(&id) = self.ids.get(name) {
            return id;
        }
        let id = LaneId(self.names.len() as u32);
        self.names.push(name.to_owned());
        self.ids.insert(name.to_owned(), id);
        id
    }

    /// The name of `id`.
    pub(crate) fn name(&self, id: LaneId) -> Option<&str> {
        self.names.get(id.0 as usize).map(String::as_str)
    }
}

/// An angle in `(-π, π]`.
pub(crate) fn wrap_angle(a: f64) -> f64 {
    let mut a = a % (2.0 * PI);
    if a <= -PI {
        a += 2.0 * PI;
    } else if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// What an ego command asks of the longitudinal control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Longitudinal {
    /// The backend's driver model drives.
    Driver,
    /// Reach this speed by the end of the next step.
    Speed(f64),
    /// Apply this acceleration.
    Accel(f64),
}

/// Checks an ego command.
///
/// # Errors
///
/// [`BackendError::InvalidCommand`] for non-finite values, negative speeds and
/// commands these backends do not execute.
pub(crate) fn longitudinal(command: EgoCommand) -> Result<Longitudinal, BackendError> {
    if let EgoCommand::Driver { reaction_s } = command
        && !(reaction_s.is_finite() && reaction_s >= 0.0)
    {
        Err(BackendError::InvalidCommand(format!(
            "reaction time {reaction_s} s"
        )))
    } else if matches!(command, EgoCommand::Auto | EgoCommand::Driver { .. }) {
        Ok(Longitudinal::Driver)
    } else if let EgoCommand::Speed { speed_mps } = command {
        if speed_mps.is_finite() && speed_mps >= 0.0 {
            Ok(Longitudinal::Speed(speed_mps))
        } else {
            Err(BackendError::InvalidCommand(format!(
                "speed {speed_mps} m/s"
            )))
        }
    } else if let EgoCommand::Acceleration { accel_mps2 } = command {
        if accel_mps2.is_finite() {
            Ok(Longitudinal::Accel(accel_mps2))
        } else {
            Err(BackendError::InvalidCommand(format!(
                "acceleration {accel_mps2} m/s²"
            )))
        }
    } else {
        Err(BackendError::InvalidCommand(format!(
            "{command:?} is not supported"
        )))
    }
}

/// A behavioural deviation in progress, advanced once per step.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Active {
    /// The deviating agent.
    pub agent: AgentId,
    /// Time since it started.
    pub elapsed_s: f64,
    /// Its duration.
    pub duration_s: f64,
    /// What it does.
    pub action: Action,
    /// Direction of travel when it started (sideways moves are across it).
    pub base_heading_rad: f64,
}

/// What an active deviation does each step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Action {
    /// Move sideways by `total_m` (positive to the left) along a smoothstep profile.
    Lateral {
        /// Total sideways move.
        total_m: f64,
    },
    /// Brake at this rate.
    Braking {
        /// Deceleration, positive.
        decel_mps2: f64,
    },
}

impl Active {
    /// Checks the kind and starts it.
    ///
    /// # Errors
    ///
    /// [`BackendError::NotBehavioural`] for the monitor's kinds.
    pub(crate) fn start(d: &Deviation, lane_width_m: f64) -> Result<Active, BackendError> {
        let action = match d.kind {
            DeviationKind::LateralDrift { offset_m } => Action::Lateral { total_m: offset_m },
            DeviationKind::LateLaneChange { direction } => Action::Lateral {
                total_m: match direction {
                    Side::Left => lane_width_m,
                    Side::Right => -lane_width_m,
                },
            },
            DeviationKind::Braking { decel_mps2 } => Action::Braking { decel_mps2 },
            other => return Err(BackendError::NotBehavioural(other.name())),
        };
        let agent = d.agent.ok_or(BackendError::NotBehavioural(d.kind.name()))?;
        Ok(Active {
            agent,
            elapsed_s: 0.0,
            duration_s: d.duration_s,
            action,
            base_heading_rad: 0.0,
        })
    }

    /// The sideways move during the next step of `step_s`.
    pub(crate) fn lateral_step_m(&self, step_s: f64) -> f64 {
        let Action::Lateral { total_m } = self.action else {
            return 0.0;
        };
        let profile = |t: f64| {
            let u = (t / self.duration_s).clamp(0.0, 1.0);
            u * u * (3.0 - 2.0 * u)
        };
        total_m * (profile(self.elapsed_s + step_s) - profile(self.elapsed_s))
    }

    /// Whether it has run its duration.
    pub(crate) fn finished(&self) -> bool {
        scenarios::time::reached(self.elapsed_s, self.duration_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lateral_steps_add_up_to_the_total() {
        let d = Deviation {
            time_s: 1.0,
            agent: Some(1),
            duration_s: 2.0,
            kind: DeviationKind::LateLaneChange {
                direction: Side::Right,
            },
        };
        let mut a = Active::start(&d, 3.5).unwrap();
        let mut sum = 0.0;
        while !a.finished() {
            sum += a.lateral_step_m(0.1);
            a.elapsed_s += 0.1;
        }
        assert!((sum + 3.5).abs() < 1e-9, "{sum}");
        let perturb = Deviation {
            kind: DeviationKind::HistoryPerturbation { magnitude_m: 1.0 },
            ..d
        };
        assert!(matches!(
            Active::start(&perturb, 3.5),
            Err(BackendError::NotBehavioural("history-perturbation"))
        ));
    }

    #[test]
    fn lane_names_intern_in_order() {
        let mut t = LaneTable::default();
        assert_eq!(t.id("a"), LaneId(0));
        assert_eq!(t.id("b"), LaneId(1));
        assert_eq!(t.id("a"), LaneId(0));
        assert_eq!(t.name(LaneId(1)), Some("b"));
        assert_eq!(t.name(LaneId(2)), None);
    }
}
