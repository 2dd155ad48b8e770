//! Parsing of model and law arguments (`normal:MEAN,SD`, `gmm:W,MEAN,SD;…`,
//! `empirical:FILE`) and of files of numbers.

use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use anyhow::{Context, bail};
use detector::{Gmm, Kappa, Law, Pool};
use sim::trajectories::CsvRecords;

/// A model given on the command line, as a mixture (a Gaussian is one component).
#[derive(Debug, Clone)]
pub struct ModelArg(pub Gmm);

impl FromStr for ModelArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        detector::spec::parse_model(s)
            .map(ModelArg)
            .map_err(|e| format!("{e} (in model '{s}')"))
    }
}

fn number(text: &str, what: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| format!("{what} '{}' is not a number", text.trim()))
}

/// A law that generates samples: a model, or `empirical:FILE` (resampled values).
#[derive(Debug, Clone)]
pub enum LawArg {
    /// A parametric model.
    Model(Gmm),
    /// A file of recorded values, one per line.
    Empirical(PathBuf),
}

impl FromStr for LawArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.strip_prefix("empirical:") {
            Some("") => Err("empirical: needs a file path".to_owned()),
            Some(path) => Ok(Self::Empirical(PathBuf::from(path))),
            None => s.parse::<ModelArg>().map(|m| Self::Model(m.0)),
        }
    }
}

impl LawArg {
    /// Builds the law, reading the file of an empirical pool.
    pub fn load(&self) -> anyhow::Result<Law> {
        match self {
            Self::Model(g) => Ok(Law::Mixture(g.clone())),
            Self::Empirical(path) => {
                let values = read_numbers(path, None)?;
                Pool::new(values)
                    .map(Law::Empirical)
                    .with_context(|| format!("empirical pool {}", path.display()))
            }
        }
    }
}

/// The robust CUSUM's κ: a number, or `Nsd` for N pre-change standard deviations.
#[derive(Debug, Clone, Copy)]
pub struct KappaArg(pub Kappa);

impl FromStr for KappaArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (text, wrap): (&str, fn(f64) -> Kappa) = match s.strip_suffix("sd") {
            Some(m) => (m, Kappa::PreSd),
            None => (s, Kappa::Absolute),
        };
        let v = number(text, "kappa")?;
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("kappa must be > 0, got {s}"));
        }
        Ok(Self(wrap(v)))
    }
}

/// Reads numbers from `path`: one per line (blank lines and `#` comments skipped),
/// or, with `column`, the named column of a CSV file with a header line (read with
/// the `csv` crate, so fields may be quoted; blank lines and `#` comments skipped).
pub fn read_numbers(path: &Path, column: Option<&str>) -> anyhow::Result<Vec<f64>> {
    let values = match column {
        None => read_lines(path)?,
        Some(name) => read_column(path, name)?,
    };
    if values.is_empty() {
        bail!("{}: no numbers found", path.display());
    }
    Ok(values)
}

/// The numbers of a file of one number per line.
fn read_lines(path: &Path) -> anyhow::Result<Vec<f64>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut values = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        values.push(parse_number(path, i + 1, l)?);
    }
    Ok(values)
}

/// The numbers of column `name` of a CSV file with a header line.
fn read_column(path: &Path, name: &str) -> anyhow::Result<Vec<f64>> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut records = CsvRecords::with_comments(BufReader::new(file), &path.display().to_string());
    let mut index = None;
    let mut values = Vec::new();
    while let Some((line, record)) = records.next_record()? {
        let first = record.get(0).unwrap_or_default().trim();
        // Blank lines, and comments that do not start the line.
        if (record.len() == 1 && first.is_empty()) || first.starts_with('#') {
            continue;
        }
        let Some(i) = index else {
            let columns: Vec<&str> = record.iter().map(str::trim).collect();
            let i = columns.iter().position(|c| *c == name).with_context(|| {
                format!(
                    "{}: no column '{name}' in header ({})",
                    path.display(),
                    columns.join(", ")
                )
            })?;
            index = Some(i);
            continue;
        };
        let field = record
            .get(i)
            .map(str::trim)
            .with_context(|| format!("{}:{line}: fewer than {} fields", path.display(), i + 1))?;
        values.push(parse_number(path, line, field)?);
    }
    if index.is_none() {
        bail!(
            "{}: empty file, expected a CSV header with column '{name}'",
            path.display()
        );
    }
    Ok(values)
}

/// `field`, on `line` of `path`, as a number.
fn parse_number(path: &Path, line: usize, field: &str) -> anyhow::Result<f64> {
    field
        .parse()
        .map_err(|_| anyhow::anyhow!("{}:{line}: '{field}' is not a number", path.display()))
}
