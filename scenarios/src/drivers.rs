//! `[traffic.driver]`: the driver population. Each IDM and MOBIL parameter is one
//! value for every driver or a [`Spread`] drawn per driver; the lane-change
//! duration is drawn per manoeuvre; a small random acceleration (AR(1) in time)
//! stands for what car-following models leave out; drivers may look away from
//! the road now and then ([`Glances`]).

use crate::check::{Check, non_negative, one_of, positive, required};
use crate::spec::DriverSpec;
use crate::spread::Spread;

/// One driver's IDM and MOBIL parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverParams {
    /// IDM desired time headway T.
    pub time_headway_s: f64,
    /// IDM jam distance s0.
    pub min_gap_m: f64,
    /// IDM maximum acceleration a.
    pub max_accel_mps2: f64,
    /// IDM comfortable deceleration b.
    pub comfort_decel_mps2: f64,
    /// MOBIL politeness p in [0, 1].
    pub politeness: f64,
    /// MOBIL switching threshold.
    pub change_threshold_mps2: f64,
    /// MOBIL safe deceleration limit of the new follower.
    pub safe_decel_mps2: f64,
    /// Duration of a normal lane change.
    pub lane_change_s: f64,
    /// Reaction time: the driver sees the vehicle ahead this late (its speed, or
    /// its speed and the gap, as the population's [`ReactionLag`] says); 0: at
    /// once.
    pub reaction_s: f64,
}

/// What a driver's reaction time delays, for the whole population.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ReactionLag {
    /// The leader's speed is seen one reaction time late, the gap at once: a
    /// shrinking gap is braked for at once.
    #[default]
    Speed,
    /// The gap and the leader's speed are both seen one reaction time late, and
    /// the driver carries the gap it saw forward by the approach rate it saw
    /// (the anticipation of Treiber, Kesting and Helbing's human driver model,
    /// Physica A 360, 2006): steady following is unchanged, but a sudden brake
    /// ahead goes unanswered for the whole reaction time. The native simulator
    /// only; SUMO and highway-env keep their own car following.
    GapAndSpeed,
}

impl ReactionLag {
    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            ReactionLag::Speed => "speed",
            ReactionLag::GapAndSpeed => "gap-and-speed",
        }
    }
}

/// Glances away from the road (at the mirrors, the radio, a phone): while one
/// lasts, the driver acts on the car ahead as it saw it when it looked away,
/// carried forward by the approach rate it saw then, as a driver with that long
/// a reaction time and [`ReactionLag::GapAndSpeed`] would (a car that cut in
/// meanwhile is seen where it was then). A driver looks away only while it does
/// not brake; stop lines and yields are seen regardless. The native simulator
/// only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Glances {
    /// Mean time between the end of one glance and the next one's being due
    /// (exponential); a due glance waits until the driver does not brake.
    pub interval_s: f64,
    /// Duration of each glance, drawn per glance, at most [`MAX_GLANCE_S`].
    pub duration_s: Spread,
}

/// The longest glance away a scenario may give its drivers.
pub const MAX_GLANCE_S: f64 = 3.0;

/// The driver population of a scenario's background traffic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverModel {
    /// IDM desired time headway T, per driver.
    pub time_headway_s: Spread,
    /// IDM jam distance s0, per driver.
    pub min_gap_m: Spread,
    /// IDM maximum acceleration a, per driver.
    pub max_accel_mps2: Spread,
    /// IDM comfortable deceleration b, per driver.
    pub comfort_decel_mps2: Spread,
    /// MOBIL politeness p in [0, 1], per driver.
    pub politeness: Spread,
    /// MOBIL switching threshold, per driver.
    pub change_threshold_mps2: Spread,
    /// MOBIL safe deceleration limit of the new follower, per driver.
    pub safe_decel_mps2: Spread,
    /// Duration of a normal lane change, per manoeuvre.
    pub lane_change_s: Spread,
    /// Reaction time, per driver.
    pub reaction_s: Spread,
    /// What the reaction time delays.
    pub reaction_lag: ReactionLag,
    /// Glances away from the road (`None`: drivers always watch it).
    pub glances: Option<Glances>,
    /// Standard deviation of the random acceleration added to every background
    /// driver's (0: none).
    pub accel_noise_mps2: f64,
    /// Correlation time of that random acceleration.
    pub accel_noise_s: f64,
}

impl DriverModel {
    /// Every driver with the central values ([`Spread::central`]); what the SUMO
    /// and highway-env backends use.
    pub fn central(&self) -> DriverParams {
        self.params(|s| s.central())
    }

    /// Whether every driver is the same and drives without noise.
    pub fn is_uniform(&self) -> bool {
        self.accel_noise_mps2 == 0.0 && self.per_driver().iter().all(|s| s.is_fixed())
    }

    /// One driver's parameters; `draw(spread)` is called for the per-driver
    /// spreads that are not fixed, in field order (so a population without spread
    /// uses no random numbers). The lane-change duration is the central one: it is
    /// drawn per manoeuvre from [`DriverModel::lane_change_s`].
    pub fn draw(&self, mut draw: impl FnMut(&Spread) -> f64) -> DriverParams {
        self.params(|s| if s.is_fixed() { s.central() } else { draw(s) })
    }

    fn per_driver(&self) -> [Spread; 8] {
        [
            self.time_headway_s,
            self.min_gap_m,
            self.max_accel_mps2,
            self.comfort_decel_mps2,
            self.politeness,
            self.change_threshold_mps2,
            self.safe_decel_mps2,
            self.reaction_s,
        ]
    }

    fn params(&self, mut value: impl FnMut(&Spread) -> f64) -> DriverParams {
        DriverParams {
            time_headway_s: value(&self.time_headway_s),
            min_gap_m: value(&self.min_gap_m),
            max_accel_mps2: value(&self.max_accel_mps2),
            comfort_decel_mps2: value(&self.comfort_decel_mps2),
            politeness: value(&self.politeness),
            change_threshold_mps2: value(&self.change_threshold_mps2),
            safe_decel_mps2: value(&self.safe_decel_mps2),
            lane_change_s: self.lane_change_s.central(),
            reaction_s: value(&self.reaction_s),
        }
    }
}

/// The longest reaction time a scenario may give its drivers.
pub const MAX_REACTION_S: f64 = 3.0;

/// Validates `[traffic.driver]` (every key optional, with the defaults below).
pub(crate) fn drivers(d: &DriverSpec) -> Check<DriverModel> {
    let spread = |name: &str, v: Option<Spread>, default: f64, lo: f64, hi: f64| {
        v.unwrap_or(Spread::Fixed(default))
            .within(&format!("traffic.driver.{name}"), lo, hi)
    };
    // Strictly positive quantities: the lower bound is the smallest value that
    // keeps the models well defined.
    let pos = f64::MIN_POSITIVE;
    let inf = f64::INFINITY;
    Ok(DriverModel {
        time_headway_s: spread("time_headway_s", d.time_headway_s, 1.5, pos, inf)?,
        min_gap_m: spread("min_gap_m", d.min_gap_m, 2.0, pos, inf)?,
        max_accel_mps2: spread("max_accel_mps2", d.max_accel_mps2, 1.5, pos, inf)?,
        comfort_decel_mps2: spread("comfort_decel_mps2", d.comfort_decel_mps2, 2.0, pos, inf)?,
        politeness: spread("politeness", d.politeness, 0.2, 0.0, 1.0)?,
        change_threshold_mps2: spread(
            "change_threshold_mps2",
            d.change_threshold_mps2,
            0.1,
            0.0,
            inf,
        )?,
        safe_decel_mps2: spread("safe_decel_mps2", d.safe_decel_mps2, 4.0, pos, inf)?,
        lane_change_s: spread("lane_change_s", d.lane_change_s, 3.0, pos, inf)?,
        reaction_s: spread("reaction_s", d.reaction_s, 0.0, 0.0, MAX_REACTION_S)?,
        reaction_lag: match &d.reaction_lag {
            Some(name) => one_of(
                "traffic.driver.reaction_lag",
                name,
                &[ReactionLag::Speed, ReactionLag::GapAndSpeed].map(|l| (l.name(), l)),
            )?,
            None => ReactionLag::Speed,
        },
        glances: glances(d)?,
        accel_noise_mps2: non_negative(
            "traffic.driver.accel_noise_mps2",
            d.accel_noise_mps2.unwrap_or(0.0),
        )?,
        accel_noise_s: positive(
            "traffic.driver.accel_noise_s",
            d.accel_noise_s.unwrap_or(1.0),
        )?,
    })
}

/// Validates `glance_interval_s` and `glance_s`, which come together.
fn glances(d: &DriverSpec) -> Check<Option<Glances>> {
    let what = "glances away from the road";
    match (d.glance_interval_s, d.glance_s) {
        (None, None) => Ok(None),
        (interval, duration) => Ok(Some(Glances {
            interval_s: positive(
                "traffic.driver.glance_interval_s",
                required("traffic.driver.glance_interval_s", interval, what)?,
            )?,
            duration_s: required("traffic.driver.glance_s", duration, what)?.within(
                "traffic.driver.glance_s",
                f64::MIN_POSITIVE,
                MAX_GLANCE_S,
            )?,
        })),
    }
}
