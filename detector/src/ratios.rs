//! Mixture log-likelihood ratios over blocks of observations: log-sum-exp
//! without a branch, [`elementary`](crate::elementary)'s `exp` and `ln`, and
//! loops that vectorise, run with the best instruction set the processor has
//! (AVX2 with FMA where there is one, chosen at run time by [`pulp`]). A single
//! observation goes through the same code, and the arithmetic is the same on
//! every instruction set, so a ratio is the same bits however it is batched and
//! wherever it runs.

use pulp::{Arch, Simd, WithSimd};

use crate::elementary::{exp, ln};
use crate::gmm::LogTerms;

/// Observations per block: their intermediate sums stay in the L1 cache.
const BLOCK: usize = 64;

/// `log g(x) / f(x)` of each `xs[i]` into `out[i]` (as many as the shorter
/// holds), NaN for a non-finite `xs[i]`, for the mixtures' precomputed terms.
pub(crate) fn mixture_ratios(g: &LogTerms, f: &LogTerms, xs: &[f64], out: &mut [f64]) {
    Arch::new().dispatch(MixtureRatios { g, f, xs, out });
}

/// `log g(x) / f(x)` for one `x`: the arithmetic of [`mixture_ratios`] on one
/// observation, without its blocks' buffers.
pub(crate) fn mixture_ratio(g: &LogTerms, f: &LogTerms, x: f64) -> f64 {
    Arch::new().dispatch(MixtureRatio { g, f, x })
}

/// [`mixture_ratio`]'s work, for [`Arch::dispatch`].
struct MixtureRatio<'a> {
    g: &'a LogTerms,
    f: &'a LogTerms,
    x: f64,
}

impl WithSimd for MixtureRatio<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> f64 {
        let x = [self.x];
        let (mut mg, mut sg, mut mf, mut sf) = ([0.0], [0.0], [0.0], [0.0]);
        max_and_sum(self.g, &x, &mut mg, &mut sg);
        max_and_sum(self.f, &x, &mut mf, &mut sf);
        ratio(mg[0], sg[0], mf[0], sf[0], self.x)
    }
}

/// [`mixture_ratios`]' work, for [`Arch::dispatch`]: its body is inlined into a
/// function compiled for the instruction set chosen.
struct MixtureRatios<'a> {
    g: &'a LogTerms,
    f: &'a LogTerms,
    xs: &'a [f64],
    out: &'a mut [f64],
}

impl WithSimd for MixtureRatios<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        for (xs, out) in self.xs.chunks(BLOCK).zip(self.out.chunks_mut(BLOCK)) {
            block(self.g, self.f, xs, out);
        }
    }
}

#[inline(always)]
fn block(g: &LogTerms, f: &LogTerms, xs: &[f64], out: &mut [f64]) {
    let n = xs.len().min(out.len()).min(BLOCK);
    let (xs, out) = (&xs[..n], &mut out[..n]);
    let (mut mg, mut sg, mut mf, mut sf) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
    let (mg, sg) = (&mut mg[..n], &mut sg[..n]);
    let (mf, sf) = (&mut mf[..n], &mut sf[..n]);
    max_and_sum(g, xs, mg, sg);
    max_and_sum(f, xs, mf, sf);
    for i in 0..n {
        out[i] = ratio(mg[i], sg[i], mf[i], sf[i], xs[i]);
    }
}

/// `log g(x) / f(x)` from the log-sum-exp parts of g (`mg`, `sg`) and f at `x`,
/// NaN for a non-finite `x`.
#[inline(always)]
fn ratio(mg: f64, sg: f64, mf: f64, sf: f64, x: f64) -> f64 {
    let r = (mg - mf) + ln(sg / sf);
    if x.is_finite() { r } else { f64::NAN }
}

/// `m[i]`, `s[i]` with `ln p(xs[i]) = m[i] + ln s[i]`: `m` the largest component
/// term, `s ≥ 1` the sum of every term's `exp(term − m)` (the largest one's
/// being exactly 1).
#[inline(always)]
fn max_and_sum(terms: &LogTerms, xs: &[f64], m: &mut [f64], s: &mut [f64]) {
    match terms.terms.as_slice() {
        [] => {
            m.fill(f64::NEG_INFINITY);
            s.fill(1.0);
        }
        [t] => {
            for (m, &x) in m.iter_mut().zip(xs) {
                *m = t.at(x);
            }
            s.fill(1.0);
        }
        [a, b] => {
            for ((m, s), &x) in m.iter_mut().zip(s.iter_mut()).zip(xs) {
                let (u, v) = (a.at(x), b.at(x));
                let (hi, lo) = if u > v { (u, v) } else { (v, u) };
                *m = hi;
                *s = 1.0 + exp(lo - hi);
            }
        }
        terms => {
            m.fill(f64::NEG_INFINITY);
            for t in terms {
                for (m, &x) in m.iter_mut().zip(xs) {
                    let u = t.at(x);
                    *m = if u > *m { u } else { *m };
                }
            }
            s.fill(0.0);
            for t in terms {
                for ((s, &m), &x) in s.iter_mut().zip(m.iter()).zip(xs) {
                    *s += exp(t.at(x) - m);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{Gaussian, Gmm, LogLikelihoodRatio};

    fn mixture(parts: &[(f64, f64, f64)]) -> Gmm {
        Gmm::new(
            parts
                .iter()
                .map(|&(w, m, s)| (w, Gaussian::new(m, s).unwrap())),
        )
        .unwrap()
    }

    /// The ratios agree with libm's to a few units in the last place of the
    /// densities' logarithms, with one, two and three components and a zero
    /// weight, and stay finite far in the tails.
    #[test]
    fn ratios_agree_with_libm_and_stay_finite_in_the_tails() {
        let f2 = mixture(&[(0.7, 0.05, 0.03), (0.3, 0.3, 0.2)]);
        let cases = [
            (f2.clone(), f2.shifted(0.5).unwrap()),
            (f2.clone(), Gmm::single(Gaussian::new(0.8, 0.4).unwrap())),
            (
                mixture(&[(0.5, 0.0, 1.0), (0.3, 2.0, 0.5), (0.2, 5.0, 2.0)]),
                mixture(&[(0.0, 1.0, 1.0), (1.0, 3.0, 1.0)]),
            ),
        ];
        for (f, g) in &cases {
            let llr = LogLikelihoodRatio::mixtures(f, g);
            for i in 0..=400 {
                let x = -1.0 + 0.02 * f64::from(i);
                let (ours, libm) = (llr.at(x), g.pdf(x).ln() - f.pdf(x).ln());
                let scale = g.ln_pdf(x).abs() + f.ln_pdf(x).abs() + 1.0;
                assert!(
                    (ours - libm).abs() <= 8.0 * f64::EPSILON * scale,
                    "x = {x}: {ours} vs {libm}"
                );
            }
            for x in [-50.0, 60.0, 1e6, -1e100] {
                assert!(llr.at(x).is_finite(), "x = {x}");
            }
        }
    }

    /// A batch of ratios is `at` one by one, bit for bit, for lengths across
    /// block boundaries, with non-finite observations as NaN.
    #[test]
    fn ratios_in_batches_are_ratios_one_by_one() {
        let f = mixture(&[(0.6, 1.0, 0.3), (0.4, 2.0, 0.5)]);
        let three = mixture(&[(0.5, 0.0, 1.0), (0.3, 2.0, 0.5), (0.2, 5.0, 2.0)]);
        for llr in [
            LogLikelihoodRatio::mixtures(&f, &f.shifted(1.0).unwrap()),
            LogLikelihoodRatio::mixtures(&three, &f),
        ] {
            let mut xs: Vec<f64> = (0..201).map(|i| -3.0 + 0.07 * f64::from(i)).collect();
            xs[7] = f64::NAN;
            xs[70] = f64::INFINITY;
            for n in [0, 1, 2, 63, 64, 65, 201] {
                let mut out = vec![0.0; n];
                llr.ratios_into(&xs[..n], &mut out);
                for (x, r) in xs.iter().zip(&out) {
                    let one = if x.is_finite() { llr.at(*x) } else { f64::NAN };
                    assert_eq!(r.to_bits(), one.to_bits(), "x = {x}");
                }
            }
        }
    }
}
