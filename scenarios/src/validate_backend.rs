//! Validation of the `[backend.*]` tables: the values each backend restricts.

use crate::check::{Check, one_of};
use crate::error::Invalid;
use crate::scenario::{
    BackendOptions, HighwayEnvId, HighwayEnvOptions, NativeOptions, Source, SumoJunction,
    SumoOptions,
};
use crate::spec::{BackendSpec, HighwayEnvSpec, SumoSpec};

/// The backend tables of a scenario whose simulation step is `step_s` and whose
/// traffic comes from `source`.
pub(crate) fn backends(b: &BackendSpec, step_s: f64, source: &Source) -> Check<BackendOptions> {
    Ok(BackendOptions {
        native: NativeOptions {},
        sumo: b
            .sumo
            .as_ref()
            .map(|s| sumo(s, step_s))
            .transpose()?
            .unwrap_or_default(),
        highway_env: b
            .highway_env
            .as_ref()
            .map(|h| highway_env(h, source))
            .transpose()?
            .unwrap_or_default(),
    })
}

fn sumo(s: &SumoSpec, step_s: f64) -> Check<SumoOptions> {
    if let Some(step) = s.step_length_s
        && !(step.is_finite() && (step - step_s).abs() <= crate::time::TIME_TOLERANCE_S)
    {
        return Err(Invalid::new(
            "backend.sumo.step_length_s",
            format!(
                "must equal scenario.step_s ({step_s} s), the step SUMO runs at, or be left \
                 out (got {step})"
            ),
        ));
    }
    let junctions: Vec<(&str, SumoJunction)> =
        SumoJunction::ALL.iter().map(|j| (j.name(), *j)).collect();
    let junction = match &s.junction {
        Some(name) => one_of("backend.sumo.junction", name, &junctions)?,
        None => SumoJunction::default(),
    };
    Ok(SumoOptions {
        step_length_s: s.step_length_s,
        junction,
    })
}

fn highway_env(h: &HighwayEnvSpec, source: &Source) -> Check<HighwayEnvOptions> {
    let Some(name) = &h.env else {
        return Ok(HighwayEnvOptions { env: None });
    };
    let field = "backend.highway_env.env";
    let known: Vec<(&str, HighwayEnvId)> =
        HighwayEnvId::ALL.iter().map(|e| (e.name(), *e)).collect();
    let env = one_of(field, name, &known)?;
    // On a road highway-env cannot run, or a replay, there is no family to match:
    // the backend refuses the scenario itself, saying why.
    if let Source::Simulated(w) = source {
        let family = HighwayEnvId::family_for(&w.road);
        if !family.is_empty() && !family.contains(&env) {
            let names: Vec<String> = family.iter().map(|e| format!("`{}`", e.name())).collect();
            return Err(Invalid::new(
                field,
                format!(
                    "`{name}` does not run layout `{}`; use one of {}",
                    w.road.layout_name(),
                    names.join(", ")
                ),
            ));
        }
    }
    Ok(HighwayEnvOptions { env: Some(env) })
}
