//! The built-in scenario library: `.toml` files compiled into the crate.

use crate::error::ScenarioError;
use crate::recording_reader::RecordingReader;
use crate::scenario::Scenario;

/// A built-in scenario, as text.
#[derive(Clone, Copy, Debug)]
pub struct Builtin {
    /// Its name (also `scenario.name` inside the text).
    pub name: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

impl Builtin {
    /// Parses and validates it.
    ///
    /// # Errors
    ///
    /// Never for the shipped files (a test checks them all); the error type is that
    /// of any scenario text.
    pub fn load(&self) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str(self.toml, &format!("builtin:{}", self.name))
    }
}

macro_rules! builtin {
    ($name:literal) => {
        Builtin {
            name: $name,
            toml: include_str!(concat!("library/", $name, ".toml")),
        }
    };
}

/// Every built-in scenario, in the order `oodwatch scenarios list` prints them.
pub const BUILTINS: &[Builtin] = &[
    builtin!("straight-id"),
    builtin!("straight-deceptive"),
    builtin!("straight-perturbed"),
    builtin!("intersection-ood"),
    builtin!("highway-to-intersection"),
];

/// The built-in named `name`.
///
/// # Errors
///
/// [`ScenarioError::UnknownBuiltin`] listing the names that exist.
pub fn builtin(name: &str) -> Result<&'static Builtin, ScenarioError> {
    BUILTINS
        .iter()
        .find(|b| b.name == name)
        .ok_or_else(|| ScenarioError::UnknownBuiltin {
            name: name.to_owned(),
            known: BUILTINS
                .iter()
                .map(|b| b.name)
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// A scenario's text before it is parsed: the TOML, its origin in error messages
/// and the folder its relative file names are read from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioText {
    /// The TOML text.
    pub toml: String,
    /// Where it came from (`builtin:NAME` or the file's path).
    pub origin: String,
    /// The folder of the file (empty for a built-in).
    pub base: std::path::PathBuf,
}

impl ScenarioText {
    /// Parses and validates it.
    ///
    /// # Errors
    /// As [`Scenario::from_toml_str_in`].
    pub fn load(&self) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str_in(&self.toml, &self.origin, &self.base)
    }

    /// Parses and validates it, with `reader` reading what a recording set needs
    /// of its files.
    ///
    /// # Errors
    /// As [`Scenario::from_toml_str_in`], and a file of the set that cannot be read.
    pub fn load_with(&self, reader: &dyn RecordingReader) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str_with(&self.toml, &self.origin, &self.base, reader)
    }
}

/// The text of a built-in name or of a `.toml` file: a name without a path
/// separator or `.toml` suffix is looked up in the library, anything else is read
/// as a file.
///
/// # Errors
/// As [`builtin`], or [`ScenarioError::Io`] when the file cannot be read.
pub fn text_of(name_or_path: &str) -> Result<ScenarioText, ScenarioError> {
    let looks_like_path = name_or_path.contains(std::path::MAIN_SEPARATOR)
        || name_or_path.contains('/')
        || name_or_path.ends_with(".toml");
    if looks_like_path {
        let path = std::path::Path::new(name_or_path);
        let toml = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_owned(),
            source,
        })?;
        Ok(ScenarioText {
            toml,
            origin: path.display().to_string(),
            base: path.parent().unwrap_or(std::path::Path::new("")).to_owned(),
        })
    } else {
        let b = builtin(name_or_path)?;
        Ok(ScenarioText {
            toml: b.toml.to_owned(),
            origin: format!("builtin:{}", b.name),
            base: Default::default(),
        })
    }
}

/// A built-in name or a path to a `.toml` file, parsed and validated (see
/// [`text_of`]).
///
/// # Errors
///
/// As [`text_of`] or [`ScenarioText::load`].
pub fn resolve(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    text_of(name_or_path)?.load()
}

/// As [`resolve`], with `reader` reading what a recording set needs of its files.
///
/// # Errors
///
/// As [`resolve`], and a file of the set that cannot be read.
pub fn resolve_with(
    name_or_path: &str,
    reader: &dyn RecordingReader,
) -> Result<Scenario, ScenarioError> {
    text_of(name_or_path)?.load_with(reader)
}
