//! Which traffic backend runs a scenario, as a type rather than a name.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A traffic backend: the native simulator, the replay of recordings, or one of
/// the simulators reached through Python.
///
/// Its [`name`](Self::name) is the spelling of the command line and of batch and
/// result files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum BackendKind {
    /// The native simulator (no Python needed).
    Native,
    /// Recorded trajectories of a scenario's `[replay]` table.
    Replay,
    /// SUMO through libsumo.
    Sumo,
    /// highway-env.
    HighwayEnv,
}

impl BackendKind {
    /// Every backend, native first.
    pub const ALL: [Self; 4] = [Self::Native, Self::Replay, Self::Sumo, Self::HighwayEnv];

    /// The stable name: `native`, `replay`, `sumo` or `highway-env`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Native => "native",
            Self::Replay => "replay",
            Self::Sumo => "sumo",
            Self::HighwayEnv => "highway-env",
        }
    }

    /// Whether this backend simulates traffic that reacts (every one but the replay).
    pub fn is_simulator(self) -> bool {
        self != Self::Replay
    }
}

impl fmt::Display for BackendKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// A backend name that is none of [`BackendKind::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown backend '{0}': expected native, replay, sumo or highway-env")]
pub struct UnknownBackend(pub String);

impl FromStr for BackendKind {
    type Err = UnknownBackend;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownBackend(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_parse() {
        for kind in BackendKind::ALL {
            assert_eq!(kind.name().parse::<BackendKind>(), Ok(kind));
            assert_eq!(kind.to_string(), kind.name());
        }
        assert!("highway_env".parse::<BackendKind>().is_err());
    }
}
