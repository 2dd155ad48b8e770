//! Why a recording cannot be replayed: [`ReplayError`].
//!
//! Its own file, importing neither the backend trait nor the replay backend, so that
//! `crate::backend::BackendError` can hold it without a circle between the files.

use crate::frame::AgentId;
use crate::trajectories::TrajectoryError;

/// Why a recording cannot be replayed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The file cannot be read, or a line does not follow the layout (the error
    /// names the file and the line).
    #[error(transparent)]
    Rows(#[from] TrajectoryError),
    /// An agent appears twice in one frame.
    #[error(
        "{file}:{line}: agent {agent} appears a second time in frame {frame} (first on line \
         {first_line}); a file must hold one recording (split files that hold several \
         locations or sequences)"
    )]
    Duplicate {
        /// The file.
        file: String,
        /// The second line.
        line: usize,
        /// The first line.
        first_line: usize,
        /// The agent.
        agent: AgentId,
        /// The frame number.
        frame: i64,
    },
    /// The recording does not fit what the scenario asks of it.
    #[error("{file}: {field}: {message}")]
    Mismatch {
        /// The data file.
        file: String,
        /// The scenario field concerned, e.g. `replay.start_s`.
        field: &'static str,
        /// What does not fit.
        message: String,
    },
}
