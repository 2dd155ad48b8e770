//! Overlap of two oriented rectangles (separating-axis test).

use sim::frame::{AgentState, Size};

fn corners(a: &AgentState, s: Size) -> [(f64, f64); 4] {
    let (c, n) = (a.heading_rad.cos(), a.heading_rad.sin());
    let (hl, hw) = (s.length_m / 2.0, s.width_m / 2.0);
    [(hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw)]
        .map(|(u, v)| (a.x_m + u * c - v * n, a.y_m + u * n + v * c))
}

/// Half the diagonal of a body of size `s`.
fn half_diagonal(s: Size) -> f64 {
    (s.length_m * s.length_m + s.width_m * s.width_m).sqrt() / 2.0
}

/// Whether the bodies of `a` and `b` overlap.
pub fn overlaps(a: &AgentState, sa: Size, b: &AgentState, sb: Size) -> bool {
    // Bodies whose circumscribed circles are apart cannot touch: compared in
    // squared distances (no `hypot`: its three calls per agent and step had taken
    // a tenth of a system-level calibration),
    // with a margin far above rounding, so that the exact test below decides
    // every case near the edge.
    let reach = half_diagonal(sa) + half_diagonal(sb);
    let (dx, dy) = (a.x_m - b.x_m, a.y_m - b.y_m);
    if dx * dx + dy * dy > reach * reach * (1.0 + 1e-9) {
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
