//! Points in the plane and the agent-centred frame learned predictors work in.

use serde::{Deserialize, Serialize};

/// A position in metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// East.
    pub x_m: f64,
    /// North.
    pub y_m: f64,
}

impl Point {
    /// The point `(x_m, y_m)`.
    pub const fn new(x_m: f64, y_m: f64) -> Self {
        Self { x_m, y_m }
    }

    /// Euclidean distance to `other`.
    pub fn distance(self, other: Self) -> f64 {
        (self.x_m - other.x_m).hypot(self.y_m - other.y_m)
    }

    /// Component-wise difference `self − other`.
    pub fn minus(self, other: Self) -> Self {
        Self::new(self.x_m - other.x_m, self.y_m - other.y_m)
    }

    /// Component-wise sum.
    pub fn plus(self, other: Self) -> Self {
        Self::new(self.x_m + other.x_m, self.y_m + other.y_m)
    }

    /// Scaled by `k`.
    pub fn scaled(self, k: f64) -> Self {
        Self::new(self.x_m * k, self.y_m * k)
    }

    /// Length of the vector from the origin.
    pub fn norm(self) -> f64 {
        self.x_m.hypot(self.y_m)
    }

    /// Whether both coordinates are finite.
    pub fn is_finite(self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite()
    }
}

/// Below this travel over the history the heading is taken as the world's x axis.
pub(crate) const MIN_TRAVEL_M: f64 = 0.5;

/// The frame centred on an agent's last observed position, x along its direction of
/// travel over the history. Learned predictors see the world in this frame, so that a
/// model trained on eastbound traffic also serves westbound traffic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: Point,
    cos: f64,
    sin: f64,
}

impl LocalFrame {
    /// The frame of `history` (oldest first, non-empty).
    pub fn of(history: &[Point]) -> Self {
        let last = history[history.len() - 1];
        let travel = last.minus(history[0]);
        let (cos, sin) = if travel.norm() >= MIN_TRAVEL_M {
            let n = travel.norm();
            (travel.x_m / n, travel.y_m / n)
        } else {
            (1.0, 0.0)
        };
        Self {
            origin: last,
            cos,
            sin,
        }
    }

    /// World → local.
    pub fn to_local(&self, p: Point) -> Point {
        let d = p.minus(self.origin);
        Point::new(
            self.cos * d.x_m + self.sin * d.y_m,
            -self.sin * d.x_m + self.cos * d.y_m,
        )
    }

    /// Local → world.
    pub fn to_world(&self, p: Point) -> Point {
        Point::new(
            self.origin.x_m + self.cos * p.x_m - self.sin * p.y_m,
            self.origin.y_m + self.sin * p.x_m + self.cos * p.y_m,
        )
    }

    /// Local-frame displacements between consecutive history points: the features of
    /// the learned predictors (`2 (L_I − 1)` numbers, x then y per step).
    pub fn displacements<'a>(&self, history: &'a [Point]) -> impl Iterator<Item = Point> + 'a {
        let (cos, sin) = (self.cos, self.sin);
        history.windows(2).map(move |w| {
            let d = w[1].minus(w[0]);
            Point::new(cos * d.x_m + sin * d.y_m, -sin * d.x_m + cos * d.y_m)
        })
    }
}
