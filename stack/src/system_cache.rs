//! System-level calibrations kept on disk, keyed by everything they depend on,
//! so that a scenario calibrated once is not simulated again for its next run,
//! batch group or shard.
//!
//! The key hashes the program (its version, and the size and modification time
//! of the executable, so a rebuild never reuses an older program's result), the
//! reference scenario, the backend, the predictor (with its model file's bytes),
//! the detectors with their fitted mixtures, the loop and the hours asked for.
//! A file is written whole under a temporary name and renamed, so readers never
//! see half of one; two processes computing the same key write the same bytes.
//! A file that does not parse is ignored and recomputed.
//!
//! The folder is `OODWATCH_CACHE_DIR`, else `$XDG_CACHE_HOME/oodwatch`, else
//! `$HOME/.cache/oodwatch`; `OODWATCH_CACHE_DIR=""` turns the cache off.

use std::path::{Path, PathBuf};

use crate::handover_rate::SystemThreshold;

/// Bumped when what a cache file holds changes.
const FORMAT: &str = "oodwatch-system-calibration-2";

/// A folder of cached system-level calibrations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SystemCache {
    dir: PathBuf,
}

impl SystemCache {
    /// The cache in `dir`.
    pub fn in_dir(dir: impl Into<PathBuf>) -> Self {
        SystemCache { dir: dir.into() }
    }

    /// The cache the environment names (see the [module docs](self)), if any.
    pub fn from_env() -> Option<Self> {
        let var = |name: &str| std::env::var_os(name).map(PathBuf::from);
        match var("OODWATCH_CACHE_DIR") {
            Some(d) if d.as_os_str().is_empty() => None,
            Some(d) => Some(Self::in_dir(d)),
            None => var("XDG_CACHE_HOME")
                .filter(|d| d.is_absolute())
                .or_else(|| var("HOME").map(|h| h.join(".cache")))
                .map(|d| Self::in_dir(d.join("oodwatch"))),
        }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of `key`.
    pub fn file(&self, key: &str) -> PathBuf {
        self.dir.join(format!("system-{key}.json"))
    }

    /// The calibration stored under `key`, if there is a readable one.
    pub fn get(&self, key: &str) -> Option<Vec<SystemThreshold>> {
        let text = std::fs::read_to_string(self.file(key)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Stores `value` under `key` (best effort: a cache that cannot be written
    /// only costs time, so the error is returned for the caller to report or not).
    ///
    /// # Errors
    /// The folder or the file cannot be written.
    pub fn put(&self, key: &str, value: &[SystemThreshold]) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
        let target = self.file(key);
        let temporary = self
            .dir
            .join(format!(".system-{key}.{}.partial", std::process::id()));
        std::fs::write(&temporary, text + "\n")?;
        std::fs::rename(&temporary, &target)
    }
}

/// The key of a calibration: a hash of `parts` and of the program that runs.
pub fn key(parts: &[&str]) -> String {
    let mut h = Fnv::default();
    h.write(FORMAT.as_bytes());
    h.write(env!("CARGO_PKG_VERSION").as_bytes());
    h.write(program_identity().as_bytes());
    for p in parts {
        h.write(&[0]);
        h.write(p.as_bytes());
    }
    format!("{:016x}", h.0)
}

/// The size and modification time of the running executable.
fn program_identity() -> String {
    std::env::current_exe()
        .and_then(std::fs::metadata)
        .map(|m| {
            let modified = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            format!("{}:{modified}", m.len())
        })
        .unwrap_or_default()
}

/// The bytes of a file, as a hash for a key (empty when it cannot be read).
pub fn file_hash(path: &Path) -> String {
    std::fs::read(path)
        .map(|bytes| {
            let mut h = Fnv::default();
            h.write(&bytes);
            format!("{:016x}", h.0)
        })
        .unwrap_or_default()
}

/// FNV-1a, 64 bits: stable across runs and platforms (unlike `DefaultHasher`).
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handover_rate::MeasuredRate;
    use detector::DetectorKind;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("oodwatch-cache-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_stored_calibration_reads_back_and_a_broken_file_is_a_miss() {
        let cache = SystemCache::in_dir(dir("roundtrip"));
        let value = vec![SystemThreshold {
            detector: DetectorKind::Mix,
            threshold: 12.5,
            feasible: true,
            calibration: MeasuredRate::of(90, 100.0),
            validation: MeasuredRate::of(20, 25.0),
            warning: None,
        }];
        let k = key(&["a", "b"]);
        assert_eq!(cache.get(&k), None);
        cache.put(&k, &value).unwrap();
        assert_eq!(cache.get(&k), Some(value));
        std::fs::write(cache.file(&k), "{ half a file").unwrap();
        assert_eq!(cache.get(&k), None);
        let _ = std::fs::remove_dir_all(cache.dir());
    }

    #[test]
    fn keys_differ_with_any_part() {
        assert_eq!(key(&["a", "b"]), key(&["a", "b"]));
        assert_ne!(key(&["a", "b"]), key(&["ab"]));
        assert_ne!(key(&["a", "b"]), key(&["a", "c"]));
    }
}
