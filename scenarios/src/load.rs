//! Reading a scenario: TOML text → [`ScenarioSpec`] → [`Scenario`], with errors that
//! name the file, the line and the field.

use std::path::Path;

use crate::error::{Invalid, ScenarioError};
use crate::locate::Locator;
use crate::recording_reader::{NoReader, RecordingReader};
use crate::recordings::{Recording, RecordingSet};
use crate::scenario::{Scenario, Simulated, Source};
use crate::spec::{ScenarioSpec, TrafficSpec};
use crate::validate_agents::Cast;
use crate::{validate, validate_agents, validate_backend, validate_replay};

/// A table that a simulated scenario must have.
fn required_table<'a, T>(field: &str, table: &'a Option<T>, what: &str) -> Result<&'a T, Invalid> {
    table
        .as_ref()
        .ok_or_else(|| Invalid::new(field, format!("is required for {what}")))
}

/// The shortest recording of `set`, against which a set's timings are checked.
fn shortest(set: &RecordingSet) -> Option<&Recording> {
    set.recordings
        .iter()
        .min_by(|a, b| a.duration_s().total_cmp(&b.duration_s()))
}

/// `e`, when it is about a time of the run (the sampling window, a deviation's
/// start, the onset), saying which recording of `set` (if any) it was checked
/// against.
fn in_shortest(mut e: Invalid, set: Option<&RecordingSet>) -> Invalid {
    let timing =
        e.field == "replay.files" || e.field.ends_with("time_s") || e.field.starts_with("ood");
    if let Some(r) = set.and_then(shortest).filter(|_| timing) {
        e.message = format!(
            "{} (checked against the set's shortest recording, {}, which lasts {} s; \
             `replay.min_duration_s` leaves short recordings out)",
            e.message,
            r.file.display(),
            r.duration_s()
        );
    }
    e
}

impl Scenario {
    /// Validates a parsed specification; a replay's file name is relative to the
    /// current folder.
    ///
    /// # Errors
    ///
    /// The first field that is out of range or inconsistent with the others.
    pub fn from_spec(spec: ScenarioSpec) -> Result<Scenario, Invalid> {
        Scenario::from_spec_in(spec, Path::new(""))
    }

    /// Validates a parsed specification; a replay's file name is relative to
    /// `base` (the scenario file's folder).
    ///
    /// # Errors
    ///
    /// The first field that is out of range or inconsistent with the others.
    pub fn from_spec_in(spec: ScenarioSpec, base: &Path) -> Result<Scenario, Invalid> {
        Scenario::from_spec_with(spec, base, &NoReader)
    }

    /// As [`Scenario::from_spec_in`], with `reader` reading what a recording set
    /// (`replay.files`) needs of each of its files.
    ///
    /// # Errors
    ///
    /// As [`Scenario::from_spec_in`], and a file of the set that cannot be read.
    pub fn from_spec_with(
        spec: ScenarioSpec,
        base: &Path,
        reader: &dyn RecordingReader,
    ) -> Result<Scenario, Invalid> {
        let step_s = validate::header(&spec.scenario)?;
        let mut recordings = None;
        let (duration_s, step_s, sampling, source) = match &spec.replay {
            None => {
                let (duration_s, step_s) = validate::simulated_timing(&spec.scenario, step_s)?;
                let (sampling, step_s) = validate::sampling(
                    &spec.sampling,
                    Some(step_s),
                    duration_s,
                    "scenario.duration_s",
                )?;
                let what = "a simulated scenario (or give a [replay] table)";
                let road = validate::road(required_table("road", &spec.road, what)?)?;
                let default_traffic = TrafficSpec::default();
                let traffic =
                    validate::traffic(spec.traffic.as_ref().unwrap_or(&default_traffic), &road)?;
                let ego = validate_agents::ego(required_table("ego", &spec.ego, what)?, &road)?;
                let agents = validate_agents::agents(&spec.agents, &road, &ego)?;
                let world = Simulated {
                    road,
                    traffic,
                    ego,
                    agents,
                };
                (
                    duration_s,
                    step_s,
                    sampling,
                    Source::Simulated(Box::new(world)),
                )
            }
            Some(r) => {
                validate_replay::nothing_simulated(&spec)?;
                let (replay, set) = validate_replay::replay(r, base, reader)?;
                recordings = set;
                let duration_s = recordings
                    .as_ref()
                    .and_then(shortest)
                    .map_or(replay.end_s - replay.start_s, Recording::duration_s);
                let step_s = validate::replay_step(step_s)?;
                let field = match &recordings {
                    Some(_) => "replay.files",
                    None => "replay.end_s",
                };
                let (sampling, step_s) =
                    validate::sampling(&spec.sampling, step_s, duration_s, field)
                        .map_err(|e| in_shortest(e, recordings.as_ref()))?;
                (duration_s, step_s, sampling, Source::Replay(replay))
            }
        };
        let cast = match (&source, &recordings) {
            (Source::Simulated(w), _) => Cast::Placed {
                agents: &w.agents,
                road: &w.road,
            },
            (Source::Replay(_), Some(set)) => Cast::RecordedSet {
                has_ego: set.ego.is_some(),
            },
            (Source::Replay(r), None) => Cast::Recorded { ego: r.ego },
        };
        let monitor = validate_agents::monitor(&spec.monitor, cast)?;
        let in_set = |e| in_shortest(e, recordings.as_ref());
        let deviations =
            validate_agents::deviations(&spec.deviations, cast, duration_s).map_err(in_set)?;
        let ood_onset =
            validate_agents::ood_onset(&spec.ood, &source, duration_s).map_err(in_set)?;
        let backends = validate_backend::backends(&spec.backend, step_s, &source)?;
        let perception = crate::perception::perception(spec.perception.as_ref())?;
        let scenario = Scenario {
            name: spec.scenario.name,
            description: spec.scenario.description,
            seed: spec.scenario.seed,
            duration_s,
            step_s,
            sampling,
            source,
            monitor,
            deviations,
            ood_onset,
            backends,
            perception,
            recordings,
        };
        let seed = scenario.seed;
        Ok(scenario.with_seed(seed))
    }

    /// Parses and validates TOML text; `file` names its origin in error messages.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Parse`] for text that is not TOML, wrong types, unknown or
    /// missing fields; [`ScenarioError::Invalid`] for values that fail validation.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str_in(text, file, Path::new(""))
    }

    /// As [`Scenario::from_toml_str`], with a replay's file name relative to `base`.
    ///
    /// # Errors
    ///
    /// As [`Scenario::from_toml_str`].
    pub fn from_toml_str_in(
        text: &str,
        file: &str,
        base: &Path,
    ) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str_with(text, file, base, &NoReader)
    }

    /// As [`Scenario::from_toml_str_in`], with `reader` reading what a recording
    /// set needs of its files.
    ///
    /// # Errors
    ///
    /// As [`Scenario::from_toml_str`].
    pub fn from_toml_str_with(
        text: &str,
        file: &str,
        base: &Path,
        reader: &dyn RecordingReader,
    ) -> Result<Scenario, ScenarioError> {
        let locator = Locator::new(text);
        let spec: ScenarioSpec = toml::from_str(text).map_err(|e| {
            let offset = e.span().map_or(0, |s| s.start);
            ScenarioError::Parse {
                file: file.to_owned(),
                line: locator.line_of(offset),
                field: e.span().and_then(|_| locator.field_at(offset)),
                message: e.message().trim().to_owned(),
            }
        })?;
        Scenario::from_spec_with(spec, base, reader).map_err(|e| ScenarioError::Invalid {
            file: file.to_owned(),
            line: locator.line_of_field(&e.field),
            field: e.field,
            message: e.message,
        })
    }

    /// Reads, parses and validates a scenario file; a replay's file name is
    /// relative to the scenario file's folder.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Io`] when the file cannot be read, otherwise as
    /// [`Scenario::from_toml_str`].
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_owned(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new(""));
        Scenario::from_toml_str_in(&text, &path.display().to_string(), base)
    }
}
