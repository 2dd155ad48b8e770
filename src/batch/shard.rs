//! Shards: a disjoint, deterministic part of a batch, so that N processes (a
//! Slurm job array, a Kubernetes Indexed Job, or N commands on one machine) run
//! one batch into one shared folder.
//!
//! Shard K of N takes the K-th of N contiguous blocks of the batch's runs in their
//! fixed order (scenario, predictor, handover detector, seed), so each shard needs
//! the calibrations of few groups; the blocks differ in length by at most one run.

use std::fmt;
use std::str::FromStr;

use anyhow::{Context, bail};

/// Where a shard's index and count come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardSpec {
    /// Given: shard `K/N`.
    Given(Shard),
    /// A Slurm job array: `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_MIN`,
    /// `SLURM_ARRAY_TASK_COUNT` (and `SLURM_ARRAY_TASK_STEP`, when not 1).
    Slurm,
    /// A Kubernetes Indexed Job: `JOB_COMPLETION_INDEX` (from 0), with the count
    /// given (`k8s/N`) or in `OODWATCH_SHARD_COUNT`.
    Kubernetes(Option<usize>),
}

/// One shard: `index` (from 1) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// From 1 to `count`.
    pub index: usize,
    /// Shards in all.
    pub count: usize,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

fn count(text: &str, what: &str) -> anyhow::Result<usize> {
    match text.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => bail!("{what} must be a whole number of at least 1, got `{text}`"),
    }
}

impl Shard {
    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// Unless 1 ≤ `index` ≤ `count`.
    pub fn new(index: usize, count: usize) -> anyhow::Result<Self> {
        if count == 0 || index == 0 || index > count {
            bail!("a shard K/N needs 1 <= K <= N, got {index}/{count}");
        }
        Ok(Self { index, count })
    }

    /// The half-open range of positions, among `total` runs, this shard runs.
    pub fn range(&self, total: usize) -> std::ops::Range<usize> {
        let at = |i: usize| i * total / self.count;
        at(self.index - 1)..at(self.index)
    }
}

impl FromStr for ShardSpec {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> anyhow::Result<Self> {
        match s {
            "slurm" => return Ok(Self::Slurm),
            "k8s" => return Ok(Self::Kubernetes(None)),
            _ => {}
        }
        if let Some(n) = s.strip_prefix("k8s/") {
            return Ok(Self::Kubernetes(Some(count(
                n,
                "the shard count of k8s/N",
            )?)));
        }
        let Some((k, n)) = s.split_once('/') else {
            bail!("expected K/N (shard K of N), slurm, k8s or k8s/N, got `{s}`");
        };
        let k = count(k, "K of --shard K/N")?;
        let n = count(n, "N of --shard K/N")?;
        Ok(Self::Given(Shard::new(k, n)?))
    }
}

impl ShardSpec {
    /// The shard, reading what it needs from `env` (the process environment in
    /// the binary).
    ///
    /// # Errors
    /// A variable missing or not a number, naming it, or an index outside the count.
    pub fn resolve(&self, env: &dyn Fn(&str) -> Option<String>) -> anyhow::Result<Shard> {
        let var = |name: &str, why: &str| -> anyhow::Result<usize> {
            let Some(text) = env(name) else {
                bail!("{why} needs {name} in the environment; it is not set");
            };
            text.trim()
                .parse::<usize>()
                .with_context(|| format!("{name} must be a whole number, got `{text}`"))
        };
        match *self {
            Self::Given(shard) => Ok(shard),
            Self::Slurm => {
                let why = "--shard slurm (a job array, sbatch --array)";
                let id = var("SLURM_ARRAY_TASK_ID", why)?;
                let min = var("SLURM_ARRAY_TASK_MIN", why)?;
                let total = var("SLURM_ARRAY_TASK_COUNT", why)?;
                let step = match env("SLURM_ARRAY_TASK_STEP") {
                    Some(_) => var("SLURM_ARRAY_TASK_STEP", why)?.max(1),
                    None => 1,
                };
                let offset = id.checked_sub(min).filter(|o| o % step == 0);
                let Some(offset) = offset else {
                    bail!(
                        "SLURM_ARRAY_TASK_ID={id} is not MIN + a multiple of STEP \
                         (SLURM_ARRAY_TASK_MIN={min}, step {step}): submit the array as \
                         a range, --array=A-B"
                    );
                };
                Shard::new(offset / step + 1, total).with_context(|| {
                    format!(
                        "SLURM_ARRAY_TASK_ID={id} with SLURM_ARRAY_TASK_MIN={min} and \
                         SLURM_ARRAY_TASK_COUNT={total}: the array is not a range A-B"
                    )
                })
            }
            Self::Kubernetes(given) => {
                let why = "--shard k8s (an Indexed Job)";
                let index = var("JOB_COMPLETION_INDEX", why)?;
                let total = match given {
                    Some(n) => n,
                    None => var(
                        "OODWATCH_SHARD_COUNT",
                        "--shard k8s without /N (the Job's completions)",
                    )?,
                };
                Shard::new(index + 1, total)
                    .with_context(|| format!("JOB_COMPLETION_INDEX={index} with {total} shards"))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| (*v).to_owned())
        }
    }

    fn resolve(spec: &str, vars: &[(&str, &str)]) -> anyhow::Result<Shard> {
        spec.parse::<ShardSpec>()?.resolve(&env(vars))
    }

    #[test]
    fn blocks_cover_every_run_once_and_differ_by_at_most_one() {
        for total in [0, 1, 5, 7, 100] {
            for count in 1..=9 {
                let ranges: Vec<_> = (1..=count)
                    .map(|k| Shard::new(k, count).unwrap().range(total))
                    .collect();
                assert_eq!(ranges[0].start, 0);
                assert_eq!(ranges[count - 1].end, total);
                for w in ranges.windows(2) {
                    assert_eq!(w[0].end, w[1].start);
                }
                let lens: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
                let (lo, hi) = (lens.iter().min().unwrap(), lens.iter().max().unwrap());
                assert!(hi - lo <= 1, "{total} runs in {count}: {lens:?}");
            }
        }
    }

    #[test]
    fn given_shards_are_checked() {
        assert_eq!(resolve("2/4", &[]).unwrap(), Shard { index: 2, count: 4 });
        for (bad, says) in [
            (
                "0/4",
                "K of --shard K/N must be a whole number of at least 1",
            ),
            ("5/4", "1 <= K <= N, got 5/4"),
            ("1/0", "N of --shard K/N must be"),
            ("a/4", "K of --shard K/N must be"),
            ("3", "expected K/N"),
        ] {
            let e = format!("{:#}", resolve(bad, &[]).unwrap_err());
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn slurm_arrays_give_index_and_count() {
        let vars = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            resolve("slurm", &vars).unwrap(),
            Shard { index: 3, count: 4 }
        );
        let from_zero = [
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ];
        assert_eq!(
            resolve("slurm", &from_zero).unwrap(),
            Shard { index: 1, count: 2 }
        );
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ];
        assert_eq!(
            resolve("slurm", &stepped).unwrap(),
            Shard { index: 3, count: 3 }
        );
        let e = format!("{:#}", resolve("slurm", &vars[..2]).unwrap_err());
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT"), "{e}");
        let listed = [
            ("SLURM_ARRAY_TASK_ID", "9"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ];
        let e = format!("{:#}", resolve("slurm", &listed).unwrap_err());
        assert!(e.contains("not a range"), "{e}");
    }

    #[test]
    fn kubernetes_indexed_jobs_give_index_and_count() {
        let vars = [("JOB_COMPLETION_INDEX", "0")];
        assert_eq!(
            resolve("k8s/3", &vars).unwrap(),
            Shard { index: 1, count: 3 }
        );
        let counted = [("JOB_COMPLETION_INDEX", "2"), ("OODWATCH_SHARD_COUNT", "3")];
        assert_eq!(
            resolve("k8s", &counted).unwrap(),
            Shard { index: 3, count: 3 }
        );
        let e = format!("{:#}", resolve("k8s", &vars).unwrap_err());
        assert!(e.contains("OODWATCH_SHARD_COUNT"), "{e}");
        let e = format!(
            "{:#}",
            resolve("k8s/2", &[("JOB_COMPLETION_INDEX", "2")]).unwrap_err()
        );
        assert!(e.contains("JOB_COMPLETION_INDEX=2 with 2 shards"), "{e}");
        let e = format!("{:#}", resolve("k8s/2", &[]).unwrap_err());
        assert!(e.contains("JOB_COMPLETION_INDEX"), "{e}");
    }
}
