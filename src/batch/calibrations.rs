//! A batch's calibrations, one file per group (scenario × predictor) in its
//! folder's `calibrations/`, shared by every process writing into that folder: a
//! resumed batch, and the shards of one batch.
//!
//! A group is prepared by one process at a time: it takes `FILE.lock` (created
//! exclusively; it names the host and process, and is touched every few seconds
//! while the work goes on), writes the file atomically and removes the lock. A
//! process that finds the lock waits for the file; a lock whose process has died
//! on this host, or that nobody has touched for
//! [`STALE_AFTER`](super::atomic::STALE_AFTER), is taken over.
//! Every run, sharded or not, uses the preparation as read back from its file, so
//! a run's result does not depend on which process calibrated its group.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, SystemTime};

use anyhow::Context;
use scenarios::Scenario;
use stack::RunConfig;
use stack::preparation_file::{self, PreparationFile};
use stack::prepare::{Prepared, prepare};

use super::atomic::{dead_here, host, remove_dead_temporaries, untouched, write_atomic};
use crate::backends::AllBackends;

/// The folder of a batch's calibrations.
pub const CALIBRATIONS: &str = "calibrations";

/// How often the process holding a lock touches it.
const HEARTBEAT: Duration = Duration::from_secs(2);

/// How often a waiting process looks again.
const POLL: Duration = Duration::from_millis(200);

/// The preparation of a group, when it is ready or being made elsewhere.
pub enum Group {
    /// Read, or prepared here.
    Ready(Box<Prepared>),
    /// Another live process holds the lock.
    Busy,
}

/// The preparation in `path` for `scenario` under `config`: read back if a
/// usable one is there, else made here unless another process is making it; with
/// `wait`, waits for that process instead of returning [`Group::Busy`].
///
/// # Errors
/// The preparation failing, or its file that cannot be written.
pub fn group(
    path: &Path,
    config: &RunConfig,
    scenario: &Scenario,
    wait: bool,
) -> anyhow::Result<Group> {
    let lock = path.with_extension("json.lock");
    let key = preparation_file::key(config, scenario);
    loop {
        if let Some(found) = read(path, &key) {
            if is_stale(&lock) {
                // Left by a process killed between the write and the removal.
                let _ = std::fs::remove_file(&lock);
            }
            return Ok(Group::Ready(Box::new(
                found.into_prepared(config, scenario)?,
            )));
        }
        if let Some(held) = Lock::take(&lock)? {
            let prepared = held.while_held(|| prepare(&AllBackends, config, scenario))?;
            let json = serde_json::to_string(&PreparationFile::of(&prepared, key))?;
            if let Some(dir) = path.parent() {
                remove_dead_temporaries(dir);
            }
            write_atomic(path, json.as_bytes())?;
            drop(held);
            // What every other process will read: the file's numbers, not ours.
            let back: PreparationFile = serde_json::from_str(&json)?;
            return Ok(Group::Ready(Box::new(
                back.into_prepared(config, scenario)?,
            )));
        }
        if is_stale(&lock) {
            let _ = std::fs::remove_file(&lock);
            continue;
        }
        if !wait {
            return Ok(Group::Busy);
        }
        std::thread::sleep(POLL);
    }
}

/// A usable preparation file under `key` (none when missing, unreadable or made
/// under another key: it is made again).
fn read(path: &Path, key: &str) -> Option<PreparationFile> {
    let text = std::fs::read_to_string(path).ok()?;
    let file: PreparationFile = serde_json::from_str(&text).ok()?;
    (file.key == key).then_some(file)
}

/// Whether the lock at `path` was left by a dead process: one of this host that
/// no longer runs, or any that has not touched it for
/// [`STALE_AFTER`](super::atomic::STALE_AFTER).
fn is_stale(path: &Path) -> bool {
    let dead = std::fs::read_to_string(path).ok().is_some_and(|owner| {
        let mut parts = owner.split_whitespace();
        let (Some(h), Some(pid)) = (parts.next(), parts.next()) else {
            return false;
        };
        dead_here(h, pid)
    });
    untouched(path) || dead
}

/// A lock file this process created; removed when dropped.
struct Lock {
    path: PathBuf,
}

impl Lock {
    /// Takes the lock at `path`, or `None` when it exists.
    fn take(path: &Path) -> anyhow::Result<Option<Self>> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
        {
            Ok(mut f) => {
                writeln!(f, "{} {}", host(), std::process::id())
                    .with_context(|| format!("writing {}", path.display()))?;
                Ok(Some(Self {
                    path: path.to_owned(),
                }))
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(None),
            Err(e) => Err(e).with_context(|| format!("creating {}", path.display())),
        }
    }

    /// Runs `work`, touching the lock every [`HEARTBEAT`] meanwhile.
    fn while_held<T>(&self, work: impl FnOnce() -> T) -> T {
        let done = AtomicBool::new(false);
        std::thread::scope(|s| {
            s.spawn(|| {
                let mut since = Duration::ZERO;
                while !done.load(Ordering::Relaxed) {
                    std::thread::sleep(POLL);
                    since += POLL;
                    if since >= HEARTBEAT {
                        since = Duration::ZERO;
                        // A missed touch only risks another process taking over,
                        // which computes the same bytes.
                        let _ = touch(&self.path, SystemTime::now());
                    }
                }
            });
            let out = work();
            done.store(true, Ordering::Relaxed);
            out
        })
    }
}

/// Sets the modification time of the file at `path`.
fn touch(path: &Path, at: SystemTime) -> std::io::Result<()> {
    std::fs::File::options()
        .write(true)
        .open(path)?
        .set_modified(at)
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Best effort: a lock left behind is taken over once stale.
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::atomic::STALE_AFTER;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("oodwatch-locks-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_lock_is_exclusive_and_removed_when_dropped() {
        let d = dir("exclusive");
        let path = d.join("g.json.lock");
        let held = Lock::take(&path).unwrap().unwrap();
        assert!(Lock::take(&path).unwrap().is_none());
        assert!(!is_stale(&path), "held by this live process");
        drop(held);
        assert!(!path.exists());
        assert!(Lock::take(&path).unwrap().is_some());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn locks_of_dead_processes_or_untouched_ones_are_stale() {
        let d = dir("stale");
        let dead = d.join("dead.lock");
        // Process ids stay below 2^22 on Linux.
        std::fs::write(&dead, format!("{} 4294967\n", host())).unwrap();
        assert!(is_stale(&dead));
        let elsewhere = d.join("elsewhere.lock");
        std::fs::write(&elsewhere, "another-host 1\n").unwrap();
        assert!(!is_stale(&elsewhere), "freshly touched on another host");
        let old = SystemTime::now() - STALE_AFTER - Duration::from_secs(1);
        touch(&elsewhere, old).unwrap();
        assert!(is_stale(&elsewhere));
        assert!(!is_stale(&d.join("missing.lock")));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_holder_touches_its_lock_while_it_works() {
        let d = dir("heartbeat");
        let path = d.join("g.json.lock");
        let held = Lock::take(&path).unwrap().unwrap();
        let old = SystemTime::now() - Duration::from_secs(3600);
        touch(&path, old).unwrap();
        held.while_held(|| std::thread::sleep(HEARTBEAT + 4 * POLL));
        let touched = std::fs::metadata(&path).unwrap().modified().unwrap();
        assert!(touched > old + Duration::from_secs(3000));
        drop(held);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
