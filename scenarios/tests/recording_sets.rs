//! Recording sets (`[replay] files = [...]`): the files matched, the seeded split,
//! the ego rule, the recording each seed replays, and the errors, with a reader
//! that knows the files' facts without parsing them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use scenarios::{
    EgoRule, Monitor, RecordingFacts, RecordingReader, ReplayFormat, Scenario, ScenarioError,
    SplitPart, Tracked,
};

/// Facts by file name; a file it does not know cannot be read.
struct Facts(BTreeMap<String, RecordingFacts>);

impl RecordingReader for Facts {
    fn facts(&self, file: &Path, _: ReplayFormat, _: &[u8]) -> Result<RecordingFacts, String> {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        self.0
            .get(&name)
            .copied()
            .ok_or_else(|| format!("{}: line 3: not a number", file.display()))
    }
}

/// A folder with `n` (empty) files `r00.txt`, … and one `notes.md`, and a reader
/// whose recording `i` runs from 0 to 30 + i seconds with vehicle 100 + i
/// recorded from 1 s to 20 + i s.
fn folder(name: &str, n: usize) -> (PathBuf, Facts) {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("scenarios-sets")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("notes.md"), "").unwrap();
    let mut facts = BTreeMap::new();
    for i in 0..n {
        let file = format!("r{i:02}.txt");
        std::fs::write(d.join(&file), "").unwrap();
        facts.insert(
            file,
            RecordingFacts {
                start_s: 0.0,
                end_s: 30.0 + i as f64,
                longest: Some(Tracked {
                    id: 100 + i as u32,
                    first_s: 1.0,
                    last_s: 20.0 + i as f64,
                }),
            },
        );
    }
    (d, Facts(facts))
}

fn text(replay: &str, monitor: &str) -> String {
    format!(
        r#"[scenario]
name = "set"
description = "A recording set"
seed = 1

[sampling]
preset = "apolloscape"

[replay]
format = "apolloscape"
{replay}

[monitor]
{monitor}
"#
    )
}

fn load(dir: &Path, text: &str, reader: &dyn RecordingReader) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml_str_with(text, "set.toml", dir, reader)
}

#[track_caller]
fn fails(dir: &Path, reader: &Facts, text: &str, field: &str, message: &str) {
    let err = load(dir, text, reader).expect_err("should fail");
    let shown = err.to_string();
    assert_eq!(err.field(), Some(field), "{shown}");
    assert!(shown.contains(message), "`{shown}` lacks `{message}`");
}

fn file_name(s: &Scenario) -> String {
    let r = s.replay().unwrap();
    r.file.file_name().unwrap().to_string_lossy().into_owned()
}

#[test]
fn a_glob_matches_the_files_and_seeds_replay_them_in_turn_each_whole() {
    let (d, reader) = folder("glob", 4);
    let s = load(&d, &text(r#"files = ["*.txt"]"#, "all = true"), &reader).unwrap();
    let set = s.recording_set().unwrap();
    assert_eq!((set.matched, set.recordings.len()), (4, 4));
    assert_eq!(set.ego, None);
    assert_eq!(*s.monitor(), Monitor::All);
    let names: Vec<String> = (1..=5)
        .map(|seed| file_name(&s.clone().with_seed(seed)))
        .collect();
    assert_eq!(
        names,
        ["r00.txt", "r01.txt", "r02.txt", "r03.txt", "r00.txt"]
    );
    let third = s.clone().with_seed(3);
    let r = third.replay().unwrap();
    assert_eq!((r.start_s, r.end_s, r.ego), (0.0, 32.0, None));
    assert_eq!(third.duration_s(), 32.0);
    assert!(
        s.to_string()
            .contains("replay of 4 recording(s) (apolloscape), seed 1 replays"),
        "{s}"
    );
}

#[test]
fn the_ego_rule_picks_the_longest_recorded_vehicle_and_replays_its_span() {
    let (d, reader) = folder("ego", 3);
    let s = load(
        &d,
        &text(
            "files = [\"r00.txt\", \"r0[12].txt\"]\nego = \"longest\"",
            "radius_m = 50.0",
        ),
        &reader,
    )
    .unwrap()
    .with_seed(2);
    assert_eq!(s.recording_set().unwrap().ego, Some(EgoRule::Longest));
    let r = s.replay().unwrap();
    assert_eq!((r.start_s, r.end_s, r.ego), (1.0, 21.0, Some(101)));
    assert_eq!(s.duration_s(), 20.0);
    assert!(
        s.to_string()
            .contains("ego vehicle 101 (the longest recorded)"),
        "{s}"
    );
}

#[test]
fn a_split_gives_disjoint_parts_of_the_stated_sizes_that_cover_the_files() {
    let (d, reader) = folder("split", 20);
    let part = |p: SplitPart| -> Vec<String> {
        let replay = format!(
            "files = [\"*.txt\"]\nsplit = {{ part = \"{}\", validation = 0.25, test = 0.25, seed = 3 }}",
            p.name()
        );
        let s = load(&d, &text(&replay, "all = true"), &reader).unwrap();
        let set = s.recording_set().unwrap();
        assert_eq!(set.matched, 20);
        assert_eq!(set.split.unwrap().part, p);
        (1..=set.recordings.len() as u64)
            .map(|seed| file_name(&s.clone().with_seed(seed)))
            .collect()
    };
    let (train, validation, test) = (
        part(SplitPart::Train),
        part(SplitPart::Validation),
        part(SplitPart::Test),
    );
    assert_eq!((train.len(), validation.len(), test.len()), (10, 5, 5));
    let mut all = [train.clone(), validation, test.clone()].concat();
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 20);
    assert_ne!(
        test,
        ["r00.txt", "r01.txt", "r02.txt", "r03.txt", "r04.txt"],
        "the split shuffles"
    );
    let mut sorted = train.clone();
    sorted.sort();
    assert_eq!(train, sorted, "each part in file-name order");
}

#[test]
fn short_recordings_are_left_out_only_when_asked_and_the_error_names_the_shortest() {
    let (d, reader) = folder("short", 4);
    let set = "files = [\"*.txt\"]";
    let onset = |s: &str| format!("{s}\n\n[ood]\nonset_s = 31.5\n");
    fails(
        &d,
        &reader,
        &onset(&text(set, "all = true")),
        "ood.onset_s",
        "the set's shortest recording",
    );
    let s = load(
        &d,
        &onset(&text(
            &format!("{set}\nmin_duration_s = 32.0"),
            "all = true",
        )),
        &reader,
    )
    .unwrap();
    let kept = s.recording_set().unwrap();
    assert_eq!((kept.recordings.len(), kept.too_short), (2, 2));
    assert!(
        s.to_string().contains("2 shorter than 32 s left out"),
        "{s}"
    );
    fails(
        &d,
        &reader,
        &text(&format!("{set}\nmin_duration_s = 99.0"), "all = true"),
        "replay.min_duration_s",
        "leaves out every one of the 4 recording(s)",
    );
}

#[test]
fn what_a_recording_set_cannot_have_is_refused_by_field() {
    let (d, reader) = folder("errors", 3);
    let set = "files = [\"*.txt\"]";
    let all = "all = true";
    fails(
        &d,
        &reader,
        &text("files = [\"*.csv\"]", all),
        "replay.files[0]",
        "matches no file",
    );
    fails(
        &d,
        &reader,
        &text(&format!("{set}\nfile = \"r00.txt\""), all),
        "replay.files",
        "not both",
    );
    fails(&d, &reader, &text("", all), "replay.file", "is required");
    fails(
        &d,
        &reader,
        &text(&format!("{set}\nend_s = 10.0"), all),
        "replay.end_s",
        "recording set",
    );
    fails(
        &d,
        &reader,
        &text(&format!("{set}\nego = 4"), all),
        "replay.ego",
        "differ from file to file",
    );
    fails(
        &d,
        &reader,
        &text(&format!("{set}\nego = \"first\""), all),
        "replay.ego",
        "unknown rule `first`",
    );
    fails(
        &d,
        &reader,
        &text(set, "target = 5"),
        "monitor.target",
        "differ from file to file",
    );
    fails(
        &d,
        &reader,
        &text(set, "radius_m = 30.0"),
        "monitor.radius_m",
        "ego rule",
    );
    fails(
        &d,
        &reader,
        &text(
            &format!("{set}\nsplit = {{ part = \"test\", validation = 0.5, test = 0.5 }}"),
            all,
        ),
        "replay.split.test",
        "leave no file for training",
    );
    fails(
        &d,
        &reader,
        &text(
            &format!("{set}\nsplit = {{ part = \"validation\", validation = 0.1 }}"),
            all,
        ),
        "replay.split",
        "validation part of the 3 file(s) matched is empty",
    );
    fails(
        &d,
        &reader,
        &text(&format!("{set}\nsplit = {{ part = \"dev\" }}"), all),
        "replay.split.part",
        "expected one of `train`, `validation`, `test`",
    );
    let perturb = |agent: &str| {
        format!(
            "{}\n[[deviations]]\ntime_s = 5.0\n{agent}kind = \"history-perturbation\"\n\
             duration_s = 2.0\nmagnitude_m = 0.5\n",
            text(set, all)
        )
    };
    let every = load(&d, &perturb(""), &reader).unwrap();
    assert_eq!(every.deviations()[0].agent, None, "every watched agent");
    fails(
        &d,
        &reader,
        &perturb("agent = 3\n"),
        "deviations[0].agent",
        "differ from file to file",
    );
    fails(
        &d,
        &reader,
        &perturb("").replace("history-perturbation", "braking"),
        "deviations[0].agent",
        "is required for kind `braking`",
    );
    // One file takes neither a split nor a rule.
    fails(
        &d,
        &reader,
        &text("file = \"r00.txt\"\nend_s = 10.0\nego = \"longest\"", all),
        "replay.ego",
        "a rule (`longest`) picks the ego of each file of a recording set",
    );
    // A file the reader cannot read is named.
    std::fs::write(d.join("r99.txt"), "").unwrap();
    fails(
        &d,
        &reader,
        &text(set, all),
        "replay.files",
        "r99.txt: line 3: not a number",
    );
}

#[test]
fn without_a_reader_a_recording_set_is_refused_and_says_how_to_load_it() {
    let (d, _) = folder("no-reader", 2);
    let err = Scenario::from_toml_str_in(&text("files = [\"*.txt\"]", "all = true"), "s.toml", &d)
        .expect_err("no reader");
    assert_eq!(err.field(), Some("replay.files"));
    assert!(
        err.to_string()
            .contains("load this scenario through oodwatch"),
        "{err}"
    );
}
