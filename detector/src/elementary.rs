//! `exp` and `ln` in plain arithmetic: additions, products, fused multiply-adds
//! and bit operations only, with no branch and no table, so that a loop over
//! them vectorises, and so that they give the same bits on every machine (a
//! fused multiply-add is rounded once wherever it runs). Both are accurate to
//! about one unit in the last place over the ranges the mixture ratios use.
//!
//! The reductions are the classical ones: `exp(x) = 2^k e^r` with `r = x − k ln 2`
//! in two parts and a degree-13 Taylor polynomial for `e^r` on `|r| ≤ ln(2)/2`;
//! `ln(x) = k ln 2 + ln(m)` with `m ∈ [√2/2, √2)` and `ln(m) = 2 atanh(s)`,
//! `s = (m − 1)/(m + 1)`, through fdlibm's minimax series (Sun Microsystems,
//! `e_log.c`).

/// `1.5 × 2^52`: adding it rounds a value below 2^51 in magnitude to an integer,
/// ties to even, and leaves that integer in the low bits of the sum.
const ROUND: f64 = 6_755_399_441_055_744.0;
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// ln 2 in two parts, the first with trailing zero bits (fdlibm's split).
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// `i!` for `i ≤ 13`, exact in `f64`.
const FACTORIALS: [f64; 14] = [
    1.0,
    1.0,
    2.0,
    6.0,
    24.0,
    120.0,
    720.0,
    5_040.0,
    40_320.0,
    362_880.0,
    3_628_800.0,
    39_916_800.0,
    479_001_600.0,
    6_227_020_800.0,
];
/// Below this, `exp` returns 0 (its result would be subnormal).
const EXP_FLUSH: f64 = -708.0;

/// `e^x` for `x ≤ 708`; 0 below −708 (where `e^x` < 4e-308 is subnormal or
/// zero), NaN for NaN.
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    let t = x.mul_add(LOG2_E, ROUND);
    let k = t - ROUND;
    let r = (-k).mul_add(LN2_HI, x);
    let r = (-k).mul_add(LN2_LO, r);
    // Σ r^i / i! for i ≤ 13, by Estrin's scheme (pairs, then powers r², r⁴,
    // r⁸), which waits on fewer products in a row than Horner's.
    let c = |i: usize| 1.0 / FACTORIALS[i];
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q = |i: usize| c(i + 1).mul_add(r, c(i));
    let u0 = q(2).mul_add(r2, q(0));
    let u1 = q(6).mul_add(r2, q(4));
    let u2 = q(10).mul_add(r2, q(8));
    let v0 = u1.mul_add(r4, u0);
    let v1 = q(12).mul_add(r4, u2);
    let p = v1.mul_add(r8, v0);
    // 2^k from the integer left in the low bits of `t`.
    let k_bits = t.to_bits().wrapping_sub(ROUND.to_bits());
    let scale = f64::from_bits(k_bits.wrapping_add(1023) << 52);
    let e = p * scale;
    if x < EXP_FLUSH { 0.0 } else { e }
}

/// `2^52`, whose bit pattern ORed with a small integer `n` is `2^52 + n`.
const TWO_52: f64 = 4_503_599_627_370_496.0;
const MANTISSA: u64 = (1 << 52) - 1;
/// fdlibm's coefficients of `ln(m)` in `s²`.
const LG: [f64; 7] = [
    6.666_666_666_666_735e-1,
    3.999_999_999_940_942e-1,
    2.857_142_874_366_239e-1,
    2.222_219_843_214_978_4e-1,
    1.818_357_216_161_805e-1,
    1.531_383_769_920_937_3e-1,
    1.479_819_860_511_658_6e-1,
];

/// `ln(x)` for positive, normal, finite `x`; NaN otherwise.
#[inline(always)]
pub(crate) fn ln(x: f64) -> f64 {
    let bits = x.to_bits();
    // m in [1, 2), then in [√2/2, √2) with k adjusted.
    let m = f64::from_bits((bits & MANTISSA) | 1.0f64.to_bits());
    let big = m > std::f64::consts::SQRT_2;
    let m = if big { 0.5 * m } else { m };
    let biased = f64::from_bits((bits >> 52) | TWO_52.to_bits()) - TWO_52;
    let k = biased - 1023.0 + if big { 1.0 } else { 0.0 };
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * LG[5].mul_add(w, LG[3]).mul_add(w, LG[1]);
    let t2 = z * LG[6].mul_add(w, LG[4]).mul_add(w, LG[2]).mul_add(w, LG[0]);
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    let v = k.mul_add(LN2_HI, -((hfsq - s.mul_add(hfsq + r, k * LN2_LO)) - f));
    if (f64::MIN_POSITIVE..f64::INFINITY).contains(&x) {
        v
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs() / f64::EPSILON
    }

    #[test]
    fn exp_is_within_two_ulps_of_libm() {
        for i in 0..=200_000 {
            let x = -708.0 + 716.0 * f64::from(i) / 200_000.0;
            assert!(
                ulps(exp(x), x.exp()) <= 2.0,
                "exp({x}) = {} vs {}",
                exp(x),
                x.exp()
            );
        }
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-709.0), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert!(exp(f64::NAN).is_nan());
    }

    #[test]
    fn ln_is_within_two_ulps_of_libm() {
        for i in 1..=200_000 {
            let x = 1e-3 * f64::from(i) * (1.0 + 1e-7 * f64::from(i));
            assert!(
                ulps(ln(x), x.ln()) <= 2.0 || (ln(x) - x.ln()).abs() <= 2.0 * f64::EPSILON,
                "ln({x}) = {} vs {}",
                ln(x),
                x.ln()
            );
        }
        for x in [
            f64::MIN_POSITIVE,
            0.5,
            2.0,
            f64::MAX,
            std::f64::consts::SQRT_2,
        ] {
            assert!(ulps(ln(x), x.ln()) <= 2.0, "ln({x})");
        }
        assert_eq!(ln(1.0), 0.0);
        for x in [0.0, -1.0, f64::INFINITY, f64::NAN, 1e-310] {
            assert!(ln(x).is_nan(), "ln({x})");
        }
    }
}
