//! A whole recording as a scenario: every vehicle watched, no ego, the sampling
//! of the scenario it is compared with.

use std::path::Path;

use anyhow::Context;
use scenarios::spec::{HeaderSpec, MonitorSpec, ReplaySpec, SamplingSpec, ScenarioSpec};
use scenarios::{ReplayFormat, Sampling, Scenario};

/// The ApolloScape object types of vehicles (small and big), the default of
/// `replay.object_types`.
const VEHICLES: [u8; 2] = [1, 2];

/// The scenario that replays all of `file` (in `format`) with `sampling`,
/// watching every recorded vehicle (there is no ego).
///
/// # Errors
/// The file cannot be read, holds no frame, or is shorter than one frame step.
pub fn recording_scenario(
    file: &Path,
    format: ReplayFormat,
    sampling: &Sampling,
) -> anyhow::Result<Scenario> {
    let (start_s, end_s) = sim::replay::span(file, format, &VEHICLES)?;
    let name = file.file_stem().map_or_else(
        || "recording".to_owned(),
        |s| s.to_string_lossy().replace(' ', "_"),
    );
    let spec = ScenarioSpec {
        scenario: HeaderSpec {
            name,
            description: format!("the whole recording {}", file.display()),
            seed: 1,
            duration_s: None,
            step_s: None,
        },
        sampling: SamplingSpec {
            preset: None,
            frame_step_s: Some(sampling.frame_step_s),
            history_frames: Some(sampling.history_frames as i64),
            future_frames: Some(sampling.future_frames as i64),
        },
        replay: Some(ReplaySpec {
            file: Some(file.display().to_string()),
            files: None,
            format: format.name().to_owned(),
            start_s: Some(start_s),
            end_s: Some(end_s),
            ego: None,
            object_types: None,
            split: None,
            min_duration_s: None,
        }),
        road: None,
        traffic: None,
        ego: None,
        agents: Vec::new(),
        monitor: MonitorSpec {
            target: None,
            agents: None,
            radius_m: None,
            all: Some(true),
        },
        deviations: Vec::new(),
        ood: Default::default(),
        backend: Default::default(),
        perception: None,
    };
    Scenario::from_spec_in(spec, Path::new(""))
        .with_context(|| format!("replaying {} as a whole", file.display()))
}
