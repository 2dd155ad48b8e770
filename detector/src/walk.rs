//! The CUSUM walk `W_t = max(0, W_{t−1} + r_t)` over log-likelihood ratios `r_t`,
//! kept as `W_t = S_t − min(0, S_1, …, S_t)` for the running sum `S_t`.
//!
//! `S_t` is summed in blocks of [`BLOCK`] ratios: the sum at the last block
//! boundary plus the current block's own running sum. Step by step that is the
//! same sum to rounding; over a whole block it lets the ratios' partial sums be
//! formed apart from the walk, so that consecutive blocks wait on each other only
//! through one addition. A run over many ratios ([`Walk::run`]) takes whole blocks
//! at a time (with AVX2, four side by side: [`Walk::run_avx`]) and is, bit for
//! bit, the same as [`Walk::step`] on each ratio.

#[cfg(target_arch = "x86_64")]
mod avx;

/// Ratios per block of the running sum.
const BLOCK: usize = 8;

/// The sum is rebased (to `S = W`, `low = 0`) once it leaves `[−REBASE, REBASE]`,
/// so that `W = S − low` keeps an absolute rounding error near `ulp(REBASE)` ≈ 4e-12;
/// a rebase costs a block of the run, so it should be rare: a walk drifting down
/// by a few nats a sample, as in-distribution ones do, rebases every few
/// thousand samples.
pub(crate) const REBASE: f64 = 16384.0;

/// The lesser of `a` and `b` (`a` on a tie).
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// The walk's state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Walk {
    /// `S` at the last block boundary (or rebase).
    base: f64,
    /// The current block's ratios summed so far.
    partial: f64,
    /// How many ratios the current block holds.
    filled: usize,
    /// `min(0, S_1, …, S_t)`.
    low: f64,
    /// `W_t`.
    statistic: f64,
}

impl Walk {
    /// `W_t`.
    #[inline]
    pub(crate) fn statistic(&self) -> f64 {
        self.statistic
    }

    /// Whether the sum was restarted by the last step (for tests).
    #[cfg(test)]
    pub(crate) fn just_rebased(&self) -> bool {
        self.low == 0.0 && self.filled == 0 && self.base == self.statistic
    }

    /// Adds one ratio (never NaN).
    #[inline(always)]
    pub(crate) fn step(&mut self, r: f64) {
        // `partial` is zero at a block's start.
        let p = self.partial + r;
        let s = self.base + p;
        // |S| ≤ REBASE at every step kept implies low ≥ −REBASE.
        if s.abs() <= REBASE {
            self.low = min(self.low, s);
            self.statistic = s - self.low;
            let full = self.filled + 1 == BLOCK;
            self.base = if full { s } else { self.base };
            self.partial = if full { 0.0 } else { p };
            self.filled = if full { 0 } else { self.filled + 1 };
        } else {
            self.rebase(r);
        }
    }

    /// Rarely (a long walk, an extreme ratio, or a statistic beyond REBASE,
    /// where every step comes here): restarts the sum at the statistic,
    /// saturated so that a finite ratio cannot make W infinite.
    #[cold]
    fn rebase(&mut self, r: f64) {
        let w = (self.statistic + r).clamp(0.0, f64::MAX);
        *self = Self {
            base: w,
            partial: 0.0,
            filled: 0,
            low: 0.0,
            statistic: w,
        };
    }

    /// A block's own running sums, as [`step`](Self::step) forms them from a
    /// partial sum of zero (−0 becomes +0).
    #[inline(always)]
    fn block_sums(r: &[f64; BLOCK]) -> [f64; BLOCK] {
        let mut p = *r;
        p[0] += 0.0;
        for j in 1..BLOCK {
            p[j] = p[j - 1] + r[j];
        }
        p
    }

    /// A whole block from a block boundary: the statistics after each of its
    /// ratios, as [`step`](Self::step) on each would give them; `None`, the state
    /// untouched, when a ratio is NaN or the sum would leave `[−REBASE, REBASE]`.
    #[inline(always)]
    fn block(&mut self, r: &[f64; BLOCK]) -> Option<[f64; BLOCK]> {
        let s = Self::block_sums(r).map(|p| self.base + p);
        // NaN fails the comparison too.
        if !s.iter().all(|s| s.abs() <= REBASE) {
            return None;
        }
        let mut low = self.low;
        let w = s.map(|s| {
            low = min(low, s);
            s - low
        });
        self.low = low;
        self.base = s[BLOCK - 1];
        self.statistic = w[BLOCK - 1];
        Some(w)
    }

    /// [`step`](Self::step) on each ratio of `ratios` that is not NaN (NaN: skipped),
    /// appending the statistic after each to `out`; returns how many were
    /// skipped. Whole blocks without NaN or rebase go in one piece.
    #[inline(always)]
    pub(crate) fn run(&mut self, ratios: &[f64], out: &mut Vec<f64>) -> u64 {
        self.run_with(ratios, out, Scalar)
    }

    /// [`run`](Self::run) with `blocks` taking the whole blocks.
    #[inline(always)]
    fn run_with(&mut self, ratios: &[f64], out: &mut Vec<f64>, blocks: impl Blocks) -> u64 {
        let mut walk = *self;
        let mut skipped = 0;
        let mut i = 0;
        out.reserve(ratios.len());
        while i < ratios.len() {
            if walk.filled == 0 {
                let done = blocks.whole_blocks(&mut walk, &ratios[i..], out);
                if done > 0 {
                    i += done;
                    continue;
                }
            }
            let r = ratios[i];
            if r.is_nan() {
                skipped += 1;
            } else {
                walk.step(r);
            }
            out.push(walk.statistic);
            i += 1;
        }
        *self = walk;
        skipped
    }
}

/// A way to walk whole blocks. A trait rather than a closure: handed a closure,
/// [`Walk::run_with`] left the SIMD calls in it out of line (the closure did not
/// get its caller's instruction set), twenty times slower.
trait Blocks: Copy {
    /// From a block boundary, walks as many whole blocks from the start of
    /// `ratios` as hold no NaN and keep the sum within `[−REBASE, REBASE]`,
    /// appending their statistics to `out` as [`Walk::block`] gives them, and
    /// returns how many ratios that took (0: none, the walk untouched).
    fn whole_blocks(self, walk: &mut Walk, ratios: &[f64], out: &mut Vec<f64>) -> usize;
}

/// Blocks walked ratio by ratio.
#[derive(Clone, Copy)]
struct Scalar;

impl Blocks for Scalar {
    #[inline(always)]
    fn whole_blocks(self, walk: &mut Walk, ratios: &[f64], out: &mut Vec<f64>) -> usize {
        let mut done = 0;
        while let Some(r) = ratios[done..].first_chunk::<BLOCK>()
            && let Some(w) = walk.block(r)
        {
            out.extend_from_slice(&w);
            done += BLOCK;
        }
        done
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ratios that test a run: NaN (skipped, which shifts the blocks), rebases at
    /// both ends, negative zeros, and stretches whose sums repeat exactly (ties
    /// of the running minimum).
    fn awkward_ratios() -> Vec<f64> {
        let mut ratios: Vec<f64> = (0..5000)
            .map(|i| ((i as f64) * 0.7).sin() * 3.0 - if i < 2500 { 1.0 } else { -1.0 })
            .collect();
        for i in [3, 17, 18, 19, 1001, 4999] {
            ratios[i] = f64::NAN;
        }
        ratios[2000] = 1e6;
        // A negative zero where a block starts and inside one.
        ratios[2400] = -0.0;
        ratios[2403] = -0.0;
        // Sums going up and down by the same exact steps, ties of the running
        // minimum and negative zeros, where the sum stays within REBASE (after
        // the 1e6 at 2000, every step rebases and no whole block is walked).
        for (k, r) in ratios[1100..1500].iter_mut().enumerate() {
            *r = [0.5, -0.5, -0.25, 0.25, -0.0, 0.0][k % 6];
        }
        ratios
    }

    /// `run` is the same, bit for bit, as stepping ratio by ratio from every
    /// start within a block.
    fn check_run(name: &str, run: impl Fn(&mut Walk, &[f64], &mut Vec<f64>) -> u64) {
        let ratios = awkward_ratios();
        for start in 0..BLOCK + 1 {
            let mut stepped = Walk::default();
            let mut expected = Vec::new();
            for &r in ratios[..start].iter().filter(|r| !r.is_nan()) {
                stepped.step(r);
            }
            let mut walk = stepped;
            let mut skipped = 0;
            for &r in &ratios[start..] {
                if r.is_nan() {
                    skipped += 1;
                } else {
                    stepped.step(r);
                }
                expected.push(stepped.statistic.to_bits());
            }
            let mut walked = Vec::new();
            assert_eq!(run(&mut walk, &ratios[start..], &mut walked), skipped);
            let got: Vec<u64> = walked.iter().map(|w| w.to_bits()).collect();
            assert_eq!(got, expected, "{name}, start {start}");
            assert_eq!(walk, stepped, "{name}, start {start}");
        }
    }

    #[test]
    fn a_run_is_its_steps_bit_for_bit() {
        check_run("run", |walk, ratios, out| walk.run(ratios, out));
    }

    #[test]
    fn a_run_in_avx2_lanes_is_its_steps_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = pulp::x86::V3::try_new() {
            check_run("run_avx", |walk, ratios, out| {
                walk.run_avx(simd, ratios, out)
            });
            return;
        }
        println!("skipped: this processor has no AVX2");
    }
}
