//! Glances away from the road ([`scenarios::Glances`]): when each driver looks
//! away and for how long (how it sees the car ahead meanwhile: `World::seen`).
//!
//! The schedule draws from its own random stream, so switching glances on
//! leaves every other draw of the world, and so its traffic until the first
//! glance matters, as it was.

use rand::{Rng, SeedableRng};
use rand_distr::{Exp1, StandardNormal};
use rand_pcg::Pcg64;
use scenarios::{EGO_ID, Glances};

use crate::frame::AgentId;

/// A driver braking harder than this keeps its eyes on the road: a glance that
/// falls due then waits.
const GLANCE_MAX_DECEL_MPS2: f64 = 1.0;

/// Mixed into the scenario's seed for the glances' own random stream.
const GLANCE_STREAM: u64 = 0x9e37_79b9_7f4a_7c15;

/// One driver's glances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Glance {
    /// When the next glance falls due (infinite: never).
    pub due_s: f64,
    /// The glance under way: the step it began on, and until when it lasts.
    pub away: Option<(u64, f64)>,
}

impl Glance {
    /// A driver who never looks away (the ego, or glances switched off).
    pub const NEVER: Glance = Glance {
        due_s: f64::INFINITY,
        away: None,
    };

    /// How many steps before `step` the driver looked away, while it does.
    pub(crate) fn steps_away(&self, step: u64) -> Option<usize> {
        let (from, _) = self.away?;
        Some((step - from) as usize)
    }
}

/// The glances of a world's drivers and the random stream they draw from.
pub(crate) struct GlanceSchedule {
    glances: Glances,
    rng: Pcg64,
}

impl GlanceSchedule {
    /// The schedule of `glances` for a world seeded with `seed`; `None` without
    /// glances.
    pub(crate) fn new(glances: Option<Glances>, seed: u64) -> Option<Self> {
        glances.map(|glances| GlanceSchedule {
            glances,
            rng: Pcg64::seed_from_u64(seed ^ GLANCE_STREAM),
        })
    }

    /// The glances of a driver appearing at `now_s`: its first one falls due an
    /// exponential time later.
    pub(crate) fn first(&mut self, id: AgentId, now_s: f64) -> Glance {
        if id == EGO_ID {
            return Glance::NEVER;
        }
        Glance {
            due_s: now_s + self.interval_s(),
            away: None,
        }
    }

    /// Starts or ends the glance `g` of a driver at time `t` (step `step`): one
    /// that has lasted its time ends (the next falls due an exponential time
    /// later), and a due one begins unless the driver brakes harder than
    /// [`GLANCE_MAX_DECEL_MPS2`] (`accel_mps2`, its acceleration of the step
    /// before).
    pub(crate) fn update(&mut self, g: &mut Glance, accel_mps2: f64, t: f64, step: u64) {
        match g.away {
            Some((_, until_s)) if t >= until_s => {
                g.away = None;
                g.due_s = t + self.interval_s();
            }
            None if t >= g.due_s && accel_mps2 >= -GLANCE_MAX_DECEL_MPS2 => {
                g.away = Some((step, t + self.duration_s()));
            }
            _ => {}
        }
    }

    fn interval_s(&mut self) -> f64 {
        let e: f64 = self.rng.sample(Exp1);
        e * self.glances.interval_s
    }

    fn duration_s(&mut self) -> f64 {
        let (u, z): (f64, f64) = (self.rng.random(), self.rng.sample(StandardNormal));
        self.glances.duration_s.value(u, z)
    }
}
