//! [`Walk::run`]'s whole blocks four at a time in AVX2 lanes, one block per lane:
//! the ratios are transposed so that the eight steps of each block's running sum
//! and running minimum go down the lanes together, instead of one block's eight
//! one after another. The same numbers, bit for bit: every sum is formed as
//! [`Walk::step`] forms it, and the minimum that keeps the earlier of two equal
//! values is associative, so grouping it by block changes nothing.

use core::arch::x86_64::__m256d;

use pulp::x86::V3;

use super::{BLOCK, Blocks, REBASE, Scalar, Walk};

/// Blocks walked side by side.
const LANES: usize = 4;

/// Ratios of [`LANES`] blocks.
const GROUP: usize = LANES * BLOCK;

/// `_CMP_LE_OQ`: `a <= b`, false when either is NaN.
const LESS_OR_EQUAL: i32 = 0x12;

/// `_mm256_permute4x64_pd`'s selector of lanes `[0, 0, 1, 2]`.
const SHIFT_UP: i32 = 0b10_01_00_00;

impl Walk {
    /// [`run`](Self::run), its whole blocks in AVX2 lanes.
    #[inline(always)]
    pub(crate) fn run_avx(&mut self, simd: V3, ratios: &[f64], out: &mut Vec<f64>) -> u64 {
        self.run_with(ratios, out, Avx(simd))
    }
}

/// Blocks walked in AVX2 lanes.
#[derive(Clone, Copy)]
struct Avx(V3);

impl Blocks for Avx {
    #[inline(always)]
    fn whole_blocks(self, walk: &mut Walk, ratios: &[f64], out: &mut Vec<f64>) -> usize {
        let mut done = 0;
        // The sums of the next group are formed before the group at hand is
        // finished, so that their long chain of additions overlaps its work.
        let mut next = ratios.first_chunk::<GROUP>().map(|r| self.sums(r));
        while let Some(p) = next {
            next = ratios[done + GROUP..]
                .first_chunk::<GROUP>()
                .map(|r| self.sums(r));
            let Some(w) = self.finish(walk, &p) else {
                break;
            };
            out.extend_from_slice(&w);
            done += GROUP;
        }
        // Fewer than a group left, or a group that would rebase: block by block.
        done + Scalar.whole_blocks(walk, &ratios[done..], out)
    }
}

impl Avx {
    /// Lane `k` of sum `j`: block `k`'s own running sum of its ratios `0..=j`,
    /// as [`Walk::block_sums`] forms it.
    #[inline(always)]
    fn sums(self, r: &[f64; GROUP]) -> [__m256d; BLOCK] {
        let simd = self.0;
        let avx = simd.avx;
        // Row `2k` holds ratios 0–3 of block `k`, row `2k + 1` ratios 4–7.
        let rows: [__m256d; 2 * LANES] = pulp::cast(*r);
        let [r0, r1, r2, r3] = transpose(simd, [rows[0], rows[2], rows[4], rows[6]]);
        let [r4, r5, r6, r7] = transpose(simd, [rows[1], rows[3], rows[5], rows[7]]);
        let mut p = [avx._mm256_add_pd(r0, avx._mm256_setzero_pd()); BLOCK];
        for (j, r) in [r1, r2, r3, r4, r5, r6, r7].into_iter().enumerate() {
            p[j + 1] = avx._mm256_add_pd(p[j], r);
        }
        p
    }

    /// [`LANES`] whole blocks from a block boundary, whose [`sums`](Self::sums)
    /// are `p`, as [`Walk::block`] on each in turn would walk them; `None`, the
    /// walk untouched, when a ratio is NaN or a sum would leave
    /// `[−REBASE, REBASE]`.
    #[inline(always)]
    fn finish(self, walk: &mut Walk, p: &[__m256d; BLOCK]) -> Option<[f64; GROUP]> {
        let simd = self.0;
        let avx = simd.avx;
        // Each block's base: the sum at its start, the last sum of the one before.
        let ends: [f64; LANES] = pulp::cast(p[BLOCK - 1]);
        let mut bases = [walk.base; LANES];
        for k in 1..LANES {
            bases[k] = bases[k - 1] + ends[k - 1];
        }
        let base = avx._mm256_set_pd(bases[3], bases[2], bases[1], bases[0]);
        let s = p.map(|p| avx._mm256_add_pd(base, p));
        let magnitude: __m256d = pulp::cast([u64::MAX >> 1; LANES]);
        let limit = avx._mm256_set1_pd(REBASE);
        let within = s
            .map(|s| avx._mm256_cmp_pd::<LESS_OR_EQUAL>(avx._mm256_and_pd(s, magnitude), limit))
            .into_iter()
            .reduce(|a, b| avx._mm256_and_pd(a, b));
        if within.is_none_or(|w| avx._mm256_movemask_pd(w) != 0b1111) {
            return None;
        }
        // Each block's own running minimum, then the minimum before each block.
        let mut m = s;
        for j in 1..BLOCK {
            m[j] = earlier_min(simd, m[j - 1], s[j]);
        }
        let before = avx._mm256_blend_pd::<0b0001>(
            simd.avx2._mm256_permute4x64_pd::<SHIFT_UP>(m[BLOCK - 1]),
            avx._mm256_set1_pd(walk.low),
        );
        let low_in = running_min(simd, before);
        let low = m.map(|m| earlier_min(simd, low_in, m));
        let w: [__m256d; BLOCK] = std::array::from_fn(|j| avx._mm256_sub_pd(s[j], low[j]));
        let [w0, w1, w2, w3] = transpose(simd, [w[0], w[1], w[2], w[3]]);
        let [w4, w5, w6, w7] = transpose(simd, [w[4], w[5], w[6], w[7]]);
        let statistics: [f64; GROUP] = pulp::cast([w0, w4, w1, w5, w2, w6, w3, w7]);
        let lows: [f64; LANES] = pulp::cast(low[BLOCK - 1]);
        walk.base = bases[LANES - 1] + ends[LANES - 1];
        walk.low = lows[LANES - 1];
        walk.statistic = statistics[GROUP - 1];
        Some(statistics)
    }
}

/// The 4 × 4 transpose: lane `j` of row `i` to lane `i` of row `j`.
#[inline(always)]
fn transpose(simd: V3, [a, b, c, d]: [__m256d; 4]) -> [__m256d; 4] {
    let avx = simd.avx;
    // [a0 b0 a2 b2], [a1 b1 a3 b3], [c0 d0 c2 d2], [c1 d1 c3 d3]
    let (ab02, ab13) = (avx._mm256_unpacklo_pd(a, b), avx._mm256_unpackhi_pd(a, b));
    let (cd02, cd13) = (avx._mm256_unpacklo_pd(c, d), avx._mm256_unpackhi_pd(c, d));
    [
        avx._mm256_permute2f128_pd::<0x20>(ab02, cd02),
        avx._mm256_permute2f128_pd::<0x20>(ab13, cd13),
        avx._mm256_permute2f128_pd::<0x31>(ab02, cd02),
        avx._mm256_permute2f128_pd::<0x31>(ab13, cd13),
    ]
}

/// Lane by lane, the lesser of `earlier` and `later`, `earlier` on a tie: the
/// walk's `min(earlier, later)`. `vminpd a, b` gives `a < b ? a : b`.
#[inline(always)]
fn earlier_min(simd: V3, earlier: __m256d, later: __m256d) -> __m256d {
    simd.avx._mm256_min_pd(later, earlier)
}

/// The running minimum of the lanes of `s` (none NaN), lane `j` that of lanes
/// `0..=j`, the earliest on a tie.
#[inline(always)]
fn running_min(simd: V3, s: __m256d) -> __m256d {
    let avx = simd.avx;
    let none = avx._mm256_set1_pd(f64::INFINITY);
    // [∞, s0, s1, s2]
    let by_one =
        avx._mm256_blend_pd::<0b0001>(simd.avx2._mm256_permute4x64_pd::<SHIFT_UP>(s), none);
    let pairs = earlier_min(simd, by_one, s);
    // [∞, ∞, pairs0, pairs1]
    let by_two = avx._mm256_permute2f128_pd::<0x02>(pairs, none);
    earlier_min(simd, by_two, pairs)
}
