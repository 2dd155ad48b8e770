//! Files written whole or not at all: the bytes go to a temporary file beside the
//! target, which is then renamed over it. A batch killed at any moment leaves each
//! result either complete or absent; a write that fails (a full disk, a file-size
//! limit) removes its temporary file and names the target in its error. Each write
//! has its own temporary name (host, process and a counter), so processes sharing a
//! folder (the shards of a batch) can write one file at the same time: the last
//! rename wins, and every reader sees one whole file.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::Context;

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

#[cfg(test)]
mod tests {
    use super::*;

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
