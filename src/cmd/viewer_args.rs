//! Where `run` and `demo` send a Rerun recording: a file, or a live viewer.

use std::path::{Path, PathBuf};

use clap::Args;

use rerun_recorder::Destination;

/// Rerun recording options (at most one of them).
#[derive(Debug, Args, Clone, Default)]
#[group(multiple = false)]
pub struct ViewerArgs {
    /// Write a Rerun recording of the monitored run to FILE (`.rrd`; open it with
    /// `rerun FILE`).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Stream the monitored run to a Rerun viewer started now (`rerun` of the
    /// Python environment, or on the PATH).
    #[arg(long)]
    pub spawn: bool,
    /// Stream the monitored run to a Rerun viewer listening at ADDR (HOST:PORT, or
    /// a rerun+http:// URL).
    #[arg(long, value_name = "ADDR")]
    pub connect: Option<String>,
}

impl ViewerArgs {
    /// The destination chosen, or a file at `default` when none is (and a default
    /// is given).
    pub fn destination(&self, default: Option<&Path>) -> anyhow::Result<Option<Destination>> {
        let record = self.record.as_deref().or(default);
        Ok(Destination::from_args(
            record,
            self.spawn,
            self.connect.as_deref(),
        )?)
    }
}
