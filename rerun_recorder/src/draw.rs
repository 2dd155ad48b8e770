//! Colours, heights and conversions shared by what the recorder draws.

use predict::Point;
use rerun::datatypes::Quaternion;
use stack::record::Event;

/// The ego.
pub const EGO: [u8; 3] = [40, 110, 230];
/// An agent the scenario singles out (its target, a deviating agent).
pub const TARGET: [u8; 3] = [240, 150, 30];
/// Any other agent.
pub const OTHER: [u8; 3] = [150, 150, 150];
/// Lane centre lines.
pub const ROAD: [u8; 3] = [90, 90, 90];
/// Observed histories.
pub const HISTORY: [u8; 3] = [60, 180, 75];
/// Predictions.
pub const FORECAST: [u8; 3] = [200, 60, 200];
/// Ground truth.
pub const TRUTH: [u8; 3] = [20, 20, 20];
/// Thresholds and alarms.
pub const ALARM: [u8; 3] = [220, 30, 30];

/// Height of the agents' boxes.
pub const BOX_HEIGHT_M: f32 = 1.5;
/// Lines are drawn just above the ground.
pub const LINE_Z_M: f32 = 0.05;
/// Markers float above the boxes.
pub const MARKER_Z_M: f32 = 3.0;

/// A ground point at height `z`.
pub fn at(x_m: f64, y_m: f64, z: f32) -> [f32; 3] {
    [x_m as f32, y_m as f32, z]
}

/// A predictor point on the line height.
pub fn point(p: &Point) -> [f32; 3] {
    at(p.x_m, p.y_m, LINE_Z_M)
}

/// A rotation by `heading_rad` about the vertical.
pub fn yaw(heading_rad: f64) -> Quaternion {
    let half = (heading_rad / 2.0) as f32;
    Quaternion::from_xyzw([0.0, 0.0, half.sin(), half.cos()])
}

/// The marker entity name, log level, colour and text of an event.
pub fn event(event: &Event) -> (&'static str, &'static str, [u8; 3], String) {
    use rerun::components::TextLogLevel as L;
    match event {
        Event::OodOnset => (
            "ood_onset",
            L::WARN,
            TARGET,
            "OOD onset (ground truth)".into(),
        ),
        Event::Deviation { agent, kind } => (
            "deviation",
            L::INFO,
            TARGET,
            match agent {
                Some(agent) => format!("agent {agent} starts deviating: {kind}"),
                None => format!("every watched agent starts deviating: {kind}"),
            },
        ),
        Event::Warning => (
            "warning",
            L::WARN,
            TARGET,
            "warning: the handover detector reached its warning threshold (tiered alarms: \
             the automated driver turns cautious)"
                .into(),
        ),
        Event::Alarm => (
            "alarm",
            L::WARN,
            ALARM,
            "alarm: the takeover window starts".into(),
        ),
        Event::HumanInControl => (
            "human_in_control",
            L::INFO,
            EGO,
            "the human driver is in control: the takeover window ends".into(),
        ),
        Event::Collision { agent } => (
            "collision",
            L::ERROR,
            ALARM,
            format!("collision with agent {agent}"),
        ),
        Event::HardBrake { decel_mps2 } => (
            "hard_brake",
            L::WARN,
            ALARM,
            format!("hard braking at {decel_mps2:.1} m/s²"),
        ),
    }
}
