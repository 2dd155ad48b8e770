//! Files written whole or not at all: the bytes go to a temporary file beside the
//! target, which is then renamed over it. A batch killed at any moment leaves each
//! result either complete or absent; a write that fails (a full disk, a file-size
//! limit) removes its temporary file and names the target in its error. Each write
//! has its own temporary name (host, process and a counter), so processes sharing a
//! folder (the shards of a batch) can write one file at the same time: the last
//! rename wins, and every reader sees one whole file.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

use anyhow::Context;

/// A lock or temporary file nobody has touched for this long was left by a dead
/// process (a lock's holder touches it every few seconds; a write takes far less).
pub const STALE_AFTER: Duration = Duration::from_secs(60);

/// This machine's name, as far as it can be read (for temporary names and locks).
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_owned())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".to_owned())
}

/// The temporary name of one write of `path`.
fn temporary(path: &Path) -> PathBuf {
    static WRITES: AtomicU64 = AtomicU64::new(0);
    let n = WRITES.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(
        ".{name}.{}-{}-{n}.partial",
        host(),
        std::process::id()
    ))
}

/// Writes `bytes` to `path` through a temporary file beside it and a rename.
///
/// # Errors
/// When the temporary file cannot be written or renamed; nothing is left of it
/// then.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = temporary(path);
    let written = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = written {
        // Best effort: the error that matters is the write's, reported below.
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("writing {}", path.display()));
    }
    Ok(())
}

/// Removes from `dir` the temporary files of writes that will never finish:
/// those of a process of this host that no longer runs, and those nobody has
/// touched for [`STALE_AFTER`] (a write takes far less). A batch killed between
/// writing a temporary file and renaming it leaves one behind; the batch that
/// resumes it sweeps the folders it writes to. Best effort: a folder that cannot
/// be read is left as it is (temporary files are never read).
pub fn remove_dead_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else {
            continue;
        };
        if name.starts_with('.')
            && name.ends_with(".partial")
            && (writer_is_dead(name) || untouched(&entry.path()))
        {
            // Best effort, as above: a file gone meanwhile is fine.
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Whether the temporary file `name` (as [`temporary`] names it) was written by
/// a process of this host that no longer runs.
fn writer_is_dead(name: &str) -> bool {
    let Some(stem) = name.strip_suffix(".partial") else {
        return false;
    };
    let mut parts = stem.rsplitn(3, '-');
    let (Some(_), Some(pid), Some(rest)) = (parts.next(), parts.next(), parts.next()) else {
        return false;
    };
    let here = host();
    rest.strip_suffix(&here)
        .is_some_and(|r| r.ends_with('.') && dead_here(&here, pid))
}

/// Whether process `pid` of host `h` is one of this host that no longer runs
/// (never, where `/proc` cannot tell).
pub(super) fn dead_here(h: &str, pid: &str) -> bool {
    h == host()
        && pid.parse::<u32>().is_ok()
        && Path::new("/proc/self").exists()
        && !Path::new("/proc").join(pid).exists()
}

/// Whether nobody has written to `path` for [`STALE_AFTER`].
pub(super) fn untouched(path: &Path) -> bool {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|m| SystemTime::now().duration_since(m).ok())
        .is_some_and(|age| age > STALE_AFTER)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dead writer's temporary file goes, a live one's stays, and so do the
    /// results and other files.
    #[test]
    fn the_temporaries_of_dead_writers_are_swept() {
        let dir = std::env::temp_dir().join(format!("oodwatch-sweep-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // No process of this host has pid 4294967295 (above Linux's pid_max).
        let dead = format!(".stream.csv.{}-4294967295-3.partial", host());
        let live = temporary(&dir.join("result.json"));
        let kept = ["result.json", ".hidden", "other.partial"];
        for name in [dead.as_str()].into_iter().chain(kept) {
            std::fs::write(dir.join(name), b"x").unwrap();
        }
        std::fs::write(&live, b"x").unwrap();
        remove_dead_temporaries(&dir);
        assert!(!dir.join(&dead).exists(), "{dead} is left");
        assert!(live.exists(), "this live process's temporary file went");
        for name in kept {
            assert!(dir.join(name).exists(), "{name} went");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn concurrent_writers_of_one_file_leave_one_whole_file_and_no_temporaries() {
        let dir = std::env::temp_dir().join(format!("oodwatch-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("shared.json");
        let texts: Vec<Vec<u8>> = (0..8u8).map(|i| vec![b'a' + i; 100_000]).collect();
        std::thread::scope(|s| {
            for t in &texts {
                let target = &target;
                s.spawn(move || {
                    for _ in 0..20 {
                        write_atomic(target, t).unwrap();
                    }
                });
            }
        });
        let got = std::fs::read(&target).unwrap();
        assert!(texts.contains(&got));
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("shared.json")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
