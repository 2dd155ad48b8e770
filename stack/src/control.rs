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
    /// On the monitor's alarm, as [`Monitor`](Self::Monitor), and cautious before
    /// it: from the monitor's first warning (a lower threshold, calibrated to a
    /// shorter MTFA) the automated driver keeps a longer headway, drives slower
    /// and crosses only with a wider gap. Run only when a warning is asked for.
    Tiered,
}

impl Handover {
    /// Every policy, in the order an experiment runs them (the tiered one only
    /// with a warning threshold).
    pub const ALL: [Self; 4] = [Self::Monitor, Self::Never, Self::Oracle, Self::Tiered];

    /// Whether the monitor's alarm hands over (the monitor's and the tiered
    /// policy).
    pub fn on_alarm(self) -> bool {
        matches!(self, Self::Monitor | Self::Tiered)
    }

    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Monitor => "monitor",
            Self::Never => "never",
            Self::Oracle => "oracle",
            Self::Tiered => "tiered",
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
