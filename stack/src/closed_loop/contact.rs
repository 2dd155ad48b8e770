//! Overlap of two oriented rectangles (separating-axis test).

use sim::frame::{AgentState, Size};

fn corners(a: &AgentState, s: Size) -> [(f64, f64); 4] {
    let (c, n) = (a.heading_rad.cos(), a.heading_rad.sin());
    let (hl, hw) = (s.length_m / 2.0, s.width_m / 2.0);
    [(hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw)]
        .map(|(u, v)| (a.x_m + u * c - v * n, a.y_m + u * n + v * c))
}

/// Whether the bodies of `a` and `b` overlap.
pub fn overlaps(a: &AgentState, sa: Size, b: &AgentState, sb: Size) -> bool {
    let reach = (sa.length_m.hypot(sa.width_m) + sb.length_m.hypot(sb.width_m)) / 2.0;
    if (a.x_m - b.x_m).hypot(a.y_m - b.y_m) > reach {
        return false;
    }
    let (ca, cb) = (corners(a, sa), corners(b, sb));
    for h in [a.heading_rad, b.heading_rad] {
        for axis in [(h.cos(), h.sin()), (-h.sin(), h.cos())] {
            let project = |pts: &[(f64, f64); 4]| {
                pts.iter()
                    .map(|p| p.0 * axis.0 + p.1 * axis.1)
                    .fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)))
            };
            let ((a0, a1), (b0, b1)) = (project(&ca), project(&cb));
            if a1 < b0 || b1 < a0 {
                return false;
            }
        }
    }
    true
}
