//! The one error type of the recorder.

/// A recording that could not be opened, written or finished.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// Rerun refused: `what` was being done.
    #[error("{what}")]
    Rerun {
        /// What was being done.
        what: String,
        /// Rerun's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// A file operation failed.
    #[error("{what}")]
    Io {
        /// What was being done.
        what: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// `--connect` was given something that is neither `HOST:PORT` nor a URL.
    #[error(
        "--connect expects HOST:PORT (a viewer started with `rerun` listens on \
         127.0.0.1:9876) or a rerun+http:// URL, got `{0}`"
    )]
    BadAddress(String),
}

impl RecordingError {
    /// A Rerun error met while doing `what`.
    pub fn rerun(
        what: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::Rerun {
            what: what.into(),
            source: Box::new(source),
        }
    }

    /// A file error met while doing `what`.
    pub fn io(what: impl Into<String>, source: std::io::Error) -> Self {
        Self::Io {
            what: what.into(),
            source,
        }
    }
}
