//! Who drives the ego, and when control goes to the human: the vocabulary shared
//! by the closed loop and the recorders.

use serde::{Deserialize, Serialize};

/// When control goes to the human.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Handover {
    /// On the monitor's alarm.
    Monitor,
    /// Never: the automated driver drives throughout.
    Never,
    /// At the scenario's ground-truth OOD onset (the best a monitor could do).
    Oracle,
}

impl Handover {
    /// Every policy, in the order an experiment runs them.
    pub const ALL: [Self; 3] = [Self::Monitor, Self::Never, Self::Oracle];

    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Monitor => "monitor",
            Self::Never => "never",
            Self::Oracle => "oracle",
        }
    }
}

impl std::fmt::Display for Handover {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// Who drives the ego.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Control {
    /// The automated driver, planning with predictions.
    Automated,
    /// The takeover transition: the automated driver still drives.
    Takeover,
    /// The human-driver model.
    Human,
}
