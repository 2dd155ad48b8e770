//! Validation of the `[replay]` table: the recording, its layout, the span replayed
//! and the vehicle that plays the ego.

use std::path::Path;

use crate::check::{Check, absent, count, non_negative, one_of, within};
use crate::error::Invalid;
use crate::recording_reader::RecordingReader;
use crate::recordings::{
    EgoRule, Recording, RecordingSet, Split, SplitPart, matched_files, split_files,
};
use crate::scenario::{Replay, ReplayFormat};
use crate::spec::{ReplayEgoSpec, ReplaySpec, ScenarioSpec, SplitSpec};
use crate::validate::MAX_DURATION_S;

/// ApolloScape object types kept by default: small and big vehicles.
const VEHICLE_TYPES: [u8; 2] = [1, 2];

/// The tables a replay scenario must not have: its traffic is the recording's.
pub(crate) fn nothing_simulated(spec: &ScenarioSpec) -> Check<()> {
    let what = "a replay scenario (its traffic comes from `replay.file`)";
    absent("road", &spec.road, what)?;
    absent("traffic", &spec.traffic, what)?;
    absent(
        "ego",
        &spec.ego,
        &format!("{what}; name the ego with `replay.ego`"),
    )?;
    if !spec.agents.is_empty() {
        return Err(Invalid::new(
            "agents",
            format!("is not used by {what}; remove the [[agents]] tables"),
        ));
    }
    absent(
        "scenario.duration_s",
        &spec.scenario.duration_s,
        "a replay scenario (it lasts from `replay.start_s` to `replay.end_s`, or a \
         recording set's recording whole)",
    )
}

/// The `[replay]` table; `base` is the folder file names are relative to, and
/// `reader` reads what a recording set needs of each file. For a recording set,
/// the [`Replay`] is that of its first recording, and the set comes with it.
pub(crate) fn replay(
    r: &ReplaySpec,
    base: &Path,
    reader: &dyn RecordingReader,
) -> Check<(Replay, Option<RecordingSet>)> {
    let formats: Vec<(&str, ReplayFormat)> =
        ReplayFormat::ALL.iter().map(|f| (f.name(), *f)).collect();
    let format = one_of("replay.format", &r.format, &formats)?;
    let object_types = match (format, &r.object_types) {
        (ReplayFormat::Apolloscape, None) => VEHICLE_TYPES.to_vec(),
        (ReplayFormat::Apolloscape, Some(list)) => object_types(list)?,
        (_, types) => {
            absent(
                "replay.object_types",
                types,
                &format!("format `{}`", r.format),
            )?;
            Vec::new()
        }
    };
    match (&r.file, &r.files) {
        (Some(_), Some(_)) => Err(Invalid::new(
            "replay.files",
            "give either `file` (one recording, a span of it) or `files` (a recording set), not both",
        )),
        (None, None) => Err(Invalid::new(
            "replay.file",
            "is required: name the data file (or give `files`, a recording set)",
        )),
        (Some(file), None) => {
            let replay = one_file(r, file, base, format, object_types)?;
            Ok((replay, None))
        }
        (None, Some(patterns)) => {
            let set = recording_set(r, patterns, base, format, &object_types, reader)?;
            let Some(first) = set.recordings.first() else {
                return Err(Invalid::new("replay.files", "holds no recording"));
            };
            let replay = Replay {
                file: first.file.clone(),
                format,
                start_s: first.start_s,
                end_s: first.end_s,
                ego: first.ego,
                object_types,
            };
            Ok((replay, Some(set)))
        }
    }
}

/// A span of one file.
fn one_file(
    r: &ReplaySpec,
    file: &str,
    base: &Path,
    format: ReplayFormat,
    object_types: Vec<u8>,
) -> Check<Replay> {
    absent(
        "replay.split",
        &r.split,
        "one file (a split divides the files of a recording set, `files`)",
    )?;
    absent(
        "replay.min_duration_s",
        &r.min_duration_s,
        "one file (it leaves short recordings out of a recording set, `files`)",
    )?;
    if file.trim().is_empty() {
        return Err(Invalid::new("replay.file", "must name a file"));
    }
    let file = base.join(file);
    if !file.is_file() {
        return Err(Invalid::new(
            "replay.file",
            format!("{} is not a file", file.display()),
        ));
    }
    let start_s = non_negative("replay.start_s", r.start_s.unwrap_or(0.0))?;
    let end_s = r.end_s.ok_or_else(|| {
        Invalid::new(
            "replay.end_s",
            "is required for one file: the recording time of the last frame replayed",
        )
    })?;
    if !(end_s.is_finite() && end_s > start_s) {
        return Err(Invalid::new(
            "replay.end_s",
            format!("must be after replay.start_s ({start_s} s), got {end_s}"),
        ));
    }
    if end_s - start_s > MAX_DURATION_S {
        return Err(Invalid::new(
            "replay.end_s",
            format!(
                "the replay may last at most {MAX_DURATION_S} s (one day), got {} s",
                end_s - start_s
            ),
        ));
    }
    let ego = match &r.ego {
        None => None,
        Some(ReplayEgoSpec::Id(id)) => Some(count("replay.ego", *id, 0, i64::from(u32::MAX))?),
        Some(ReplayEgoSpec::Rule(rule)) => {
            return Err(Invalid::new(
                "replay.ego",
                format!(
                    "a rule (`{rule}`) picks the ego of each file of a recording set (`files`); \
                     name the ego of one file by its recorded id"
                ),
            ));
        }
    };
    Ok(Replay {
        file,
        format,
        start_s,
        end_s,
        ego,
        object_types,
    })
}

/// A recording set: the files its patterns match, its split part, each file's
/// span and ego.
fn recording_set(
    r: &ReplaySpec,
    patterns: &[String],
    base: &Path,
    format: ReplayFormat,
    object_types: &[u8],
    reader: &dyn RecordingReader,
) -> Check<RecordingSet> {
    let whole = "a recording set (each of its files is replayed whole)";
    absent("replay.start_s", &r.start_s, whole)?;
    absent("replay.end_s", &r.end_s, whole)?;
    let ego = match &r.ego {
        None => None,
        Some(ReplayEgoSpec::Rule(rule)) if rule == "longest" => Some(EgoRule::Longest),
        Some(ReplayEgoSpec::Rule(rule)) => {
            return Err(Invalid::new(
                "replay.ego",
                format!("unknown rule `{rule}`, expected `longest` (or leave it out: no ego)"),
            ));
        }
        Some(ReplayEgoSpec::Id(id)) => {
            return Err(Invalid::new(
                "replay.ego",
                format!(
                    "names vehicle {id}, but the ids of a recording set differ from file to \
                     file: give the rule `ego = \"longest\"` or leave it out (no ego)"
                ),
            ));
        }
    };
    let files = matched_files(patterns, base)?;
    let matched = files.len();
    let split = r.split.as_ref().map(split).transpose()?;
    let files = match &split {
        Some(s) => split_files(files, s),
        None => files,
    };
    if let (true, Some(s)) = (files.is_empty(), &split) {
        return Err(Invalid::new(
            "replay.split",
            format!(
                "its {} part of the {matched} file(s) matched is empty: give it a larger \
                 share, or match more files",
                s.part.name()
            ),
        ));
    }
    let min_duration_s = non_negative("replay.min_duration_s", r.min_duration_s.unwrap_or(0.0))?;
    let part = files.len();
    let mut recordings = Vec::with_capacity(files.len());
    for file in files {
        let facts = reader
            .facts(&file, format, object_types)
            .map_err(|e| Invalid::new("replay.files", e))?;
        let recording = match ego {
            None => Recording {
                file,
                start_s: facts.start_s,
                end_s: facts.end_s,
                ego: None,
            },
            Some(EgoRule::Longest) => {
                let Some(t) = facts.longest else {
                    return Err(Invalid::new(
                        "replay.ego",
                        format!(
                            "{}: holds no vehicle for the rule `longest` to pick",
                            file.display()
                        ),
                    ));
                };
                Recording {
                    file,
                    start_s: t.first_s,
                    end_s: t.last_s,
                    ego: Some(t.id),
                }
            }
        };
        if recording.duration_s() >= min_duration_s {
            recordings.push(recording);
        }
    }
    if recordings.is_empty() {
        return Err(Invalid::new(
            "replay.min_duration_s",
            format!("leaves out every one of the {part} recording(s): lower it"),
        ));
    }
    Ok(RecordingSet {
        patterns: patterns.to_vec(),
        matched,
        split,
        ego,
        too_short: part - recordings.len(),
        min_duration_s,
        recordings,
    })
}

/// `replay.split`.
fn split(s: &SplitSpec) -> Check<Split> {
    let parts: Vec<(&str, SplitPart)> = SplitPart::ALL.iter().map(|p| (p.name(), *p)).collect();
    let part = one_of("replay.split.part", &s.part, &parts)?;
    let validation = within(
        "replay.split.validation",
        s.validation.unwrap_or(0.2),
        0.0,
        1.0,
    )?;
    let test = within("replay.split.test", s.test.unwrap_or(0.2), 0.0, 1.0)?;
    if validation + test >= 1.0 {
        return Err(Invalid::new(
            "replay.split.test",
            format!(
                "validation ({validation}) and test ({test}) leave no file for training: \
                 their sum must be below 1"
            ),
        ));
    }
    Ok(Split {
        part,
        validation,
        test,
        seed: s.seed.unwrap_or(1),
    })
}

fn object_types(list: &[i64]) -> Check<Vec<u8>> {
    if list.is_empty() {
        return Err(Invalid::new(
            "replay.object_types",
            "must keep at least one type (1 small vehicle, 2 big vehicle, 3 pedestrian, 4 motorcyclist or bicyclist, 5 other)",
        ));
    }
    let mut kept = Vec::with_capacity(list.len());
    for (i, &t) in list.iter().enumerate() {
        let field = format!("replay.object_types[{i}]");
        let t = count(&field, t, 1, 5)? as u8;
        if kept.contains(&t) {
            return Err(Invalid::new(field, format!("type {t} is listed twice")));
        }
        kept.push(t);
    }
    kept.sort_unstable();
    Ok(kept)
}
