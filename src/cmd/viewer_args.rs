//! Where `run` and `demo` send a Rerun recording: a file, or a live viewer.

use std::path::{Path, PathBuf};

use clap::Args;

use crate::recording::Destination;

/// Rerun recording options (at most one of them).
#[derive(Debug, Args, Clone, Default)]
#[group(multiple = false)]
#[command(next_help_heading = "Rerun recording")]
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
    /// is given, and this build records: without the `rerun` feature a default is
    /// dropped and any of the options is an error naming the feature).
    ///
    /// # Errors
    /// A bad address, or a recording asked of a build without Rerun.
    pub fn destination(&self, default: Option<&Path>) -> anyhow::Result<Option<Destination>> {
        crate::recording::destination(
            self.record.as_deref(),
            self.spawn,
            self.connect.as_deref(),
            default,
        )
    }
}
