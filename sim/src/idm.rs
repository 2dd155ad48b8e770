//! Car following (IDM, Treiber et al. 2000) and lane-change incentives (MOBIL,
//! Kesting et al. 2007) as pure functions of the driver parameters.

use scenarios::DriverParams;

/// The hardest braking a vehicle can do; IDM's demand is clipped here.
pub const MAX_BRAKING_MPS2: f64 = 9.0;

/// Smallest gap used in the IDM interaction term, to keep it finite.
const MIN_GAP_FLOOR_M: f64 = 0.01;

/// What a driver sees ahead: bumper-to-bumper gap and the leader's speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leader {
    /// Gap from this vehicle's front to the leader's rear.
    pub gap_m: f64,
    /// The leader's speed.
    pub speed_mps: f64,
}

/// IDM acceleration at `speed_mps` towards `desired_mps`, following `leader`.
pub fn idm_accel(
    p: &DriverParams,
    speed_mps: f64,
    desired_mps: f64,
    leader: Option<Leader>,
) -> f64 {
    idm_accel_with(p, braking_scale(p), speed_mps, desired_mps, leader)
}

/// `2 √(a b)` of driver `p`: the scale of IDM's braking term, which
/// [`idm_accel_with`] takes ready-made.
pub(crate) fn braking_scale(p: &DriverParams) -> f64 {
    2.0 * (p.max_accel_mps2 * p.comfort_decel_mps2).sqrt()
}

/// [`idm_accel`] with the driver's [`braking_scale`] worked out beforehand
/// (once per driver instead of once per call).
pub(crate) fn idm_accel_with(
    p: &DriverParams,
    braking_scale: f64,
    speed_mps: f64,
    desired_mps: f64,
    leader: Option<Leader>,
) -> f64 {
    let ratio = speed_mps / desired_mps.max(0.1);
    let r2 = ratio * ratio;
    let free = 1.0 - r2 * r2;
    let interaction = match leader {
        None => 0.0,
        Some(l) => {
            let dv = speed_mps - l.speed_mps;
            let s_star = p.min_gap_m
                + (speed_mps * p.time_headway_s + speed_mps * dv / braking_scale).max(0.0);
            let q = s_star / l.gap_m.max(MIN_GAP_FLOOR_M);
            q * q
        }
    };
    (p.max_accel_mps2 * (free - interaction)).max(-MAX_BRAKING_MPS2)
}

/// The earliest time to cover `d` from speed `v`, accelerating at `a` up to
/// `v_max` (0 for `d <= 0`).
pub fn earliest_time_s(d: f64, v: f64, a: f64, v_max: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let v_max = v_max.max(v).max(0.1);
    let t1 = (v_max - v) / a;
    let d1 = 0.5 * (v + v_max) * t1;
    if d <= d1 {
        (-v + (v * v + 2.0 * a * d).sqrt()) / a
    } else {
        t1 + (d - d1) / v_max
    }
}

/// The accelerations MOBIL weighs for one candidate lane change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MobilInputs {
    /// This vehicle, now.
    pub own_now_mps2: f64,
    /// This vehicle, after the change.
    pub own_after_mps2: f64,
    /// The new follower, now (0 when there is none).
    pub new_follower_now_mps2: f64,
    /// The new follower, after the change (0 when there is none).
    pub new_follower_after_mps2: f64,
    /// The old follower, now (0 when there is none).
    pub old_follower_now_mps2: f64,
    /// The old follower, after the change (0 when there is none).
    pub old_follower_after_mps2: f64,
}

/// MOBIL: whether the change is safe (the new follower brakes at most
/// `safe_decel_mps2`) and worth it (own gain plus politeness times the others' gain
/// exceeds the threshold plus `bias_mps2`, positive against the change).
pub fn mobil_accepts(p: &DriverParams, m: &MobilInputs, bias_mps2: f64) -> bool {
    if m.new_follower_after_mps2 < -p.safe_decel_mps2 {
        return false;
    }
    let own = m.own_after_mps2 - m.own_now_mps2;
    let others = (m.new_follower_after_mps2 - m.new_follower_now_mps2)
        + (m.old_follower_after_mps2 - m.old_follower_now_mps2);
    own + p.politeness * others > p.change_threshold_mps2 + bias_mps2
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> DriverParams {
        DriverParams {
            time_headway_s: 1.5,
            min_gap_m: 2.0,
            max_accel_mps2: 1.5,
            comfort_decel_mps2: 2.0,
            politeness: 0.2,
            change_threshold_mps2: 0.1,
            safe_decel_mps2: 4.0,
            lane_change_s: 3.0,
            reaction_s: 0.0,
        }
    }

    #[test]
    fn free_road_accelerates_from_rest_at_the_maximum_and_stops_at_the_desired_speed() {
        let p = params();
        assert_eq!(idm_accel(&p, 0.0, 30.0, None), 1.5);
        assert!(idm_accel(&p, 30.0, 30.0, None).abs() < 1e-12);
        assert!(idm_accel(&p, 33.0, 30.0, None) < 0.0);
    }

    #[test]
    fn equilibrium_gap_gives_zero_acceleration_in_a_platoon() {
        let p = params();
        let (v, v0) = (20.0, 30.0);
        // Equilibrium: s = s* / sqrt(1 - (v/v0)^4) with dv = 0.
        let s_star = p.min_gap_m + v * p.time_headway_s;
        let gap = s_star / (1.0 - (v / v0).powi(4)).sqrt();
        let a = idm_accel(
            &p,
            v,
            v0,
            Some(Leader {
                gap_m: gap,
                speed_mps: v,
            }),
        );
        assert!(a.abs() < 1e-9, "{a}");
    }

    #[test]
    fn closing_in_brakes_and_the_braking_is_bounded() {
        let p = params();
        let a = idm_accel(
            &p,
            20.0,
            30.0,
            Some(Leader {
                gap_m: 10.0,
                speed_mps: 10.0,
            }),
        );
        assert!(a < -2.0);
        let crash = idm_accel(
            &p,
            20.0,
            30.0,
            Some(Leader {
                gap_m: 0.0,
                speed_mps: 0.0,
            }),
        );
        assert_eq!(crash, -MAX_BRAKING_MPS2);
    }

    #[test]
    fn mobil_refuses_unsafe_changes_and_needs_a_gain() {
        let p = params();
        let gain = MobilInputs {
            own_now_mps2: -1.0,
            own_after_mps2: 1.0,
            new_follower_now_mps2: 0.0,
            new_follower_after_mps2: -0.5,
            old_follower_now_mps2: 0.0,
            old_follower_after_mps2: 0.2,
        };
        assert!(mobil_accepts(&p, &gain, 0.0));
        assert!(!mobil_accepts(
            &p,
            &MobilInputs {
                new_follower_after_mps2: -5.0,
                ..gain
            },
            0.0
        ));
        assert!(!mobil_accepts(
            &p,
            &MobilInputs {
                own_after_mps2: -0.95,
                ..gain
            },
            0.0
        ));
    }
}
