//! CSV fields as the `csv` crate reads and writes them: quoted fields (a lane name
//! or an ignored column holding a comma, quoted numbers) read correctly by the
//! trajectory, NGSIM and oodwatch-replay readers; lane names holding a comma, a
//! quote or a line break written quoted and read back as they were; ordinary rows
//! written exactly as `{}` formats their numbers; and error lines that count every
//! line of the file (CRLF, blank lines, quoted line breaks).

use std::path::{Path, PathBuf};

use scenarios::Scenario;
use sim::trajectories::{HEADER, Trajectories, TrajectoryWriter};
use sim::{AgentState, Frame, LaneId, NativeBackend, ReplayBackend, TrafficBackend, run};

/// A fresh folder for one test's files.
fn folder(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("csv_fields")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn agent(id: u32, x_m: f64, lane: u32) -> AgentState {
    AgentState {
        id,
        x_m,
        y_m: -1.75,
        heading_rad: 0.0,
        speed_mps: 10.0,
        lane: LaneId(lane),
    }
}

/// `frames` written with `lanes` naming the lane ids.
fn written(frames: &[Frame], lanes: &[&str]) -> String {
    let mut w = TrajectoryWriter::new(Vec::new()).unwrap();
    for f in frames {
        w.write_frame(f.index, f, |l| lanes.get(l.0 as usize).copied())
            .unwrap();
    }
    String::from_utf8(w.finish().unwrap()).unwrap()
}

#[test]
fn quoted_fields_of_a_trajectory_csv_read_correctly() {
    let text = format!(
        "{HEADER}\n\
         0,\"0.5\",1,\"1.5\",2,0,3,\"ramp, west\"\n\
         0,0.5,2,4,2,0,3,\"say \"\"hi\"\"\"\n\
         1,1,1,\"2.5\",2,0,3,ramp\n"
    );
    let t = Trajectories::read(text.as_bytes(), "t.csv").unwrap();
    assert_eq!(t.lanes, ["ramp, west", "say \"hi\"", "ramp"]);
    assert_eq!(t.frames.len(), 2);
    let f = &t.frames[0];
    assert_eq!(f.time_s, 0.5);
    assert_eq!((f.agents[0].id, f.agents[0].x_m), (1, 1.5));
    assert_eq!(t.lane_name(f.agents[0].lane), Some("ramp, west"));
    assert_eq!(t.lane_name(f.agents[1].lane), Some("say \"hi\""));
    assert_eq!(t.frames[1].agents[0].x_m, 2.5);
}

#[test]
fn lane_names_with_commas_quotes_and_line_breaks_are_written_quoted_and_read_back() {
    let lanes = ["road:0", "ramp, west", "say \"hi\"", "two\nlines"];
    let frames: Vec<Frame> = (0..3u64)
        .map(|k| Frame {
            index: k,
            time_s: 0.1 * k as f64,
            agents: (0..4).map(|i| agent(i, 1.0 / 3.0 + k as f64, i)).collect(),
        })
        .collect();
    let text = written(&frames, &lanes);
    assert!(
        text.contains(",\"ramp, west\"\n") && text.contains(",\"say \"\"hi\"\"\"\n"),
        "{text}"
    );
    assert!(text.contains(",\"two\nlines\"\n"), "{text}");
    assert!(
        text.contains(",road:0\n"),
        "ordinary names stay unquoted: {text}"
    );
    let back = Trajectories::read(text.as_bytes(), "t.csv").unwrap();
    assert_eq!(back.frames.len(), frames.len());
    for (f, g) in frames.iter().zip(&back.frames) {
        assert_eq!(f.time_s.to_bits(), g.time_s.to_bits());
        for (a, b) in f.agents.iter().zip(&g.agents) {
            assert_eq!((a.id, a.x_m.to_bits()), (b.id, b.x_m.to_bits()));
            assert_eq!(Some(lanes[a.lane.0 as usize]), back.lane_name(b.lane));
        }
    }
}

#[test]
fn ordinary_rows_are_written_as_display_formats_their_numbers() {
    // Numbers whose `{}` form differs from other float formats (no exponents).
    let xs = [
        1e-7,
        1e21,
        -0.0,
        f64::MIN_POSITIVE,
        5e-324,
        0.1 + 0.2,
        -123.456,
    ];
    let frame = Frame {
        index: 3,
        time_s: 1e-9,
        agents: xs
            .iter()
            .enumerate()
            .map(|(i, &x)| AgentState {
                heading_rad: -x,
                speed_mps: x.abs(),
                ..agent(i as u32, x, 0)
            })
            .collect(),
    };
    let mut expected = format!("{HEADER}\n");
    for a in &frame.agents {
        expected.push_str(&format!(
            "3,{},{},{},{},{},{},in:west:0\n",
            frame.time_s, a.id, a.x_m, a.y_m, a.heading_rad, a.speed_mps
        ));
    }
    assert_eq!(written(&[frame], &["in:west:0"]), expected);
}

#[test]
fn a_native_run_is_written_as_display_formats_it() {
    let scenario = scenarios::builtin("highway-to-intersection")
        .unwrap()
        .load()
        .unwrap();
    let mut backend = NativeBackend::new();
    let mut writer = TrajectoryWriter::new(Vec::new()).unwrap();
    let mut expected = format!("{HEADER}\n");
    run(&mut backend, &scenario, |k, f, b: &NativeBackend| {
        for a in &f.agents {
            expected.push_str(&format!(
                "{k},{},{},{},{},{},{},{}\n",
                f.time_s,
                a.id,
                a.x_m,
                a.y_m,
                a.heading_rad,
                a.speed_mps,
                b.lane_name(a.lane).unwrap()
            ));
        }
        writer.write_frame(k, f, |l| b.lane_name(l))
    })
    .unwrap();
    let bytes = writer.finish().unwrap();
    assert!(bytes.len() > 10_000);
    assert!(String::from_utf8(bytes).unwrap() == expected);
}

#[test]
fn error_lines_count_crlf_blank_lines_and_quoted_line_breaks() {
    let text =
        format!("{HEADER}\r\n0,0,0,1,2,0,3,\"two\r\nlines\"\r\n\r\n0,0,1,1,oops,0,3,road\r\n");
    let err = Trajectories::read(text.as_bytes(), "t.csv").unwrap_err();
    assert_eq!(err.to_string(), "t.csv:5: y_m: `oops` is not a valid f64");
    let err = Trajectories::read(format!("\n{HEADER}\n").as_bytes(), "t.csv").unwrap_err();
    assert!(err.to_string().starts_with("t.csv:1: header:"), "{err}");
    let err = Trajectories::read("\n".as_bytes(), "t.csv").unwrap_err();
    assert!(err.to_string().starts_with("t.csv:1: header:"), "{err}");
    let empty = Trajectories::read("".as_bytes(), "t.csv").unwrap();
    assert!(empty.frames.is_empty());
    let err = Trajectories::read(format!("{HEADER}\n0,0,0,1,2\n").as_bytes(), "t.csv").unwrap_err();
    assert_eq!(err.to_string(), "t.csv:2: row: expected 8 fields, found 5");
}

/// A replay scenario over `file` from 0 s to 1 s in steps of 0.5 s, watching
/// vehicle `target`.
fn replay_scenario(file: &Path, format: &str, target: u32) -> Scenario {
    let text = format!(
        "[scenario]\nname = \"fixture\"\ndescription = \"A fixture\"\nseed = 1\n\n\
         [sampling]\nframe_step_s = 0.5\nhistory_frames = 1\nfuture_frames = 1\n\n\
         [replay]\nfile = {:?}\nformat = \"{format}\"\nstart_s = 0.0\nend_s = 1.0\n\n\
         [monitor]\ntarget = {target}\n",
        file.display().to_string()
    );
    Scenario::from_toml_str(&text, "fixture.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// NGSIM's columns, with a text column before the ones read.
const NGSIM_HEADER: &str =
    "Vehicle_ID,Frame_ID,Location,Local_X,Local_Y,v_length,v_Width,v_Vel,Lane_ID";

#[test]
fn quoted_fields_of_an_ngsim_csv_read_correctly() {
    let dir = folder("ngsim");
    // Vehicle 7 at 10 ft/s, its front at Local_Y; the location holds a comma and
    // some numbers are quoted.
    let rows: Vec<String> = (0..=12)
        .map(|f| {
            format!(
                "7,{f},\"us-101, southbound\",\"12.0\",{},15.0,\"6.0\",10.0,\"2\"",
                100 + f
            )
        })
        .collect();
    let file = dir.join("us101.csv");
    std::fs::write(
        &file,
        format!("{NGSIM_HEADER}\r\n{}\r\n", rows.join("\r\n")),
    )
    .unwrap();
    let mut world = ReplayBackend::new();
    world.reset(&replay_scenario(&file, "ngsim", 7)).unwrap();
    let a = *world.frame().agent(7).unwrap();
    assert!((a.x_m - 92.5 * 0.3048).abs() < 1e-12, "{}", a.x_m);
    assert!((a.y_m + 12.0 * 0.3048).abs() < 1e-12, "{}", a.y_m);
    assert!((a.speed_mps - 3.048).abs() < 1e-12);
    assert_eq!(world.lane_name(a.lane), Some("lane-2"));
    assert!((world.agent_size(7).unwrap().width_m - 6.0 * 0.3048).abs() < 1e-12);

    // A bad row's line counts the CRLF lines and the blank line before it.
    let bad = rows[1].replace("\"12.0\"", "\"twelve, ft\"");
    let text = format!("{NGSIM_HEADER}\r\n{}\r\n\r\n{bad}\r\n", rows[0]);
    std::fs::write(&file, text).unwrap();
    let err = ReplayBackend::new()
        .reset(&replay_scenario(&file, "ngsim", 7))
        .unwrap_err()
        .to_string();
    assert!(
        err.ends_with(":4: Local_X: `twelve, ft` is not a valid f64"),
        "{err}"
    );
    let text = format!("{NGSIM_HEADER}\n{}\n  \n7,2,\"a,b\",1\n", rows[0]);
    std::fs::write(&file, text).unwrap();
    let err = ReplayBackend::new()
        .reset(&replay_scenario(&file, "ngsim", 7))
        .unwrap_err()
        .to_string();
    assert!(
        err.ends_with(":4: row: expected 9 fields as in the header, found 4"),
        "{err}"
    );
}

#[test]
fn a_written_csv_whose_lane_names_hold_commas_replays_with_them() {
    let dir = folder("oodwatch");
    let lanes = ["ramp, west", "say \"hi\""];
    let frames: Vec<Frame> = (0..=2u64)
        .map(|k| Frame {
            index: k,
            time_s: 0.5 * k as f64,
            agents: vec![agent(1, 5.0 * k as f64, 0), agent(2, 3.0, 1)],
        })
        .collect();
    let file = dir.join("trajectories.csv");
    std::fs::write(&file, written(&frames, &lanes)).unwrap();
    let mut world = ReplayBackend::new();
    world.reset(&replay_scenario(&file, "oodwatch", 1)).unwrap();
    for k in 0..=2 {
        let f = world.frame();
        assert_eq!(f.time_s, 0.5 * k as f64);
        let (a, b) = (f.agent(1).unwrap(), f.agent(2).unwrap());
        assert_eq!(a.x_m, 5.0 * k as f64);
        assert_eq!(world.lane_name(a.lane), Some("ramp, west"));
        assert_eq!(world.lane_name(b.lane), Some("say \"hi\""));
        if k < 2 {
            world.step().unwrap();
        }
    }
}
