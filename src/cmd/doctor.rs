//! `oodwatch doctor`: what the Python backends need, found or missing (a build
//! without the `python` feature has no Python backends, and says so).

use clap::Args;

/// Arguments of `doctor` (none).
#[derive(Debug, Args)]
pub struct DoctorArgs {}

/// Prints one line per check and fails when something required is missing.
///
/// # Errors
/// A required part missing, or a build without the `python` feature.
#[cfg(feature = "python")]
pub fn execute(_args: DoctorArgs) -> anyhow::Result<()> {
    let checks = bridge::doctor::checks();
    let width = checks.iter().map(|c| c.name.len()).max().unwrap_or(0);
    for check in &checks {
        let (mark, text) = match &check.outcome {
            Ok(found) => ("ok", found.as_str()),
            Err(_) if !check.required => ("--", "not found (optional)"),
            Err(why) => ("MISSING", why.as_str()),
        };
        println!("{:width$}  {mark:7}  {text}", check.name);
    }
    let failed: Vec<&str> = checks
        .iter()
        .filter(|c| c.fails())
        .map(|c| c.name.as_str())
        .collect();
    if !failed.is_empty() {
        anyhow::bail!(
            "missing: {}; run {}",
            failed.join(", "),
            bridge::env::setup_command()
        );
    }
    Ok(())
}

/// Fails: this build has no Python backends to check.
///
/// # Errors
/// Always.
#[cfg(not(feature = "python"))]
pub fn execute(_args: DoctorArgs) -> anyhow::Result<()> {
    anyhow::bail!(
        "{} (the sumo and highway-env backends and their Python environment)",
        crate::backends::missing_python("`doctor`")
    )
}
