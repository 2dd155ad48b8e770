//! Where a Rerun recording goes: a `.rrd` file (written atomically), a viewer
//! spawned for it, or a viewer already listening.

use std::path::{Path, PathBuf};

use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::RecordingError;

/// The application id the viewer groups recordings under.
pub const APPLICATION_ID: &str = "oodwatch";

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// A `.rrd` file.
    File(PathBuf),
    /// A viewer started now (`rerun` on the PATH, or the one in the Python
    /// environment).
    Spawn,
    /// A viewer already listening at this gRPC URL.
    Connect(String),
}

impl Destination {
    /// From the command-line options: `--spawn`, `--connect ADDR` or `--record FILE`
    /// (at most one is given; clap checks that).
    pub fn from_args(
        record: Option<&Path>,
        spawn: bool,
        connect: Option<&str>,
    ) -> Result<Option<Destination>, RecordingError> {
        Ok(match (record, spawn, connect) {
            (_, true, _) => Some(Destination::Spawn),
            (_, _, Some(addr)) => Some(Destination::Connect(grpc_url(addr)?)),
            (Some(path), _, _) => Some(Destination::File(path.to_owned())),
            (None, false, None) => None,
        })
    }
}

/// `rerun+http://HOST:PORT/proxy` from `HOST:PORT` or from a full URL.
pub fn grpc_url(addr: &str) -> Result<String, RecordingError> {
    if addr.contains("://") {
        return Ok(addr.to_owned());
    }
    match addr.rsplit_once(':') {
        Some((host, port)) if !host.is_empty() && port.parse::<u16>().is_ok() => {
            Ok(format!("rerun+http://{addr}/proxy"))
        }
        _ => Err(RecordingError::BadAddress(addr.to_owned())),
    }
}

/// An open recording and, for a file, where it is being written.
pub struct Opened {
    /// The stream.
    pub stream: RecordingStream,
    /// The partial file and its final path, for [`Opened::finish`].
    file: Option<(PathBuf, PathBuf)>,
}

impl Opened {
    /// Flushes everything logged and, for a file, moves it to its final path.
    ///
    /// # Errors
    /// A flush that fails, or a file that cannot be renamed.
    pub fn finish(self) -> Result<Option<PathBuf>, RecordingError> {
        self.stream
            .flush_blocking()
            .map_err(|e| RecordingError::rerun("flushing the Rerun recording", e))?;
        drop(self.stream);
        let Some((partial, path)) = self.file else {
            return Ok(None);
        };
        std::fs::rename(&partial, &path).map_err(|e| {
            RecordingError::io(
                format!("renaming {} to {}", partial.display(), path.display()),
                e,
            )
        })?;
        Ok(Some(path))
    }
}

/// Opens a recording named `name` to `destination`; a viewer to spawn is
/// `viewer` when given (the one of the Python environment), else `rerun` on the
/// PATH.
///
/// # Errors
/// A file that cannot be created, a viewer that cannot be spawned, a bad URL.
pub fn open(
    destination: &Destination,
    name: &str,
    viewer: Option<&Path>,
) -> Result<Opened, RecordingError> {
    let builder = RecordingStreamBuilder::new(APPLICATION_ID).recording_name(name);
    Ok(match destination {
        Destination::File(path) => {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .map_err(|e| RecordingError::io(format!("creating {}", dir.display()), e))?;
            }
            let partial = path.with_extension("rrd.partial");
            let stream = builder.save(&partial).map_err(|e| {
                RecordingError::rerun(format!("creating the recording {}", partial.display()), e)
            })?;
            Opened {
                stream,
                file: Some((partial, path.clone())),
            }
        }
        Destination::Spawn => {
            let options = rerun::SpawnOptions {
                executable_path: viewer.map(|p| p.display().to_string()),
                ..rerun::SpawnOptions::default()
            };
            let stream = builder.spawn_opts(&options).map_err(|e| {
                RecordingError::rerun(
                    "spawning the Rerun viewer (install it with scripts/setup-python.sh, or put \
                     `rerun` on the PATH)",
                    e,
                )
            })?;
            Opened { stream, file: None }
        }
        Destination::Connect(url) => {
            let stream = builder.connect_grpc_opts(url.clone()).map_err(|e| {
                RecordingError::rerun(format!("connecting to the Rerun viewer at {url}"), e)
            })?;
            Opened { stream, file: None }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn connect_takes_host_port_or_a_url() {
        assert_eq!(
            grpc_url("127.0.0.1:9876").unwrap(),
            "rerun+http://127.0.0.1:9876/proxy"
        );
        assert_eq!(
            grpc_url("rerun+http://viewer:1234/proxy").unwrap(),
            "rerun+http://viewer:1234/proxy"
        );
        for bad in ["9876", "localhost", ":9876", "host:port"] {
            let e = grpc_url(bad).unwrap_err().to_string();
            assert!(e.contains("HOST:PORT") && e.contains(bad), "{e}");
        }
    }

    #[test]
    fn one_destination_wins_and_none_means_no_recording() {
        let file = Path::new("x.rrd");
        assert_eq!(Destination::from_args(None, false, None).unwrap(), None);
        assert_eq!(
            Destination::from_args(Some(file), false, None).unwrap(),
            Some(Destination::File(file.to_owned()))
        );
        assert_eq!(
            Destination::from_args(Some(file), true, None).unwrap(),
            Some(Destination::Spawn)
        );
        assert_eq!(
            Destination::from_args(Some(file), false, Some("h:1")).unwrap(),
            Some(Destination::Connect("rerun+http://h:1/proxy".into()))
        );
    }
}
