//! Comparing two samples of one quantity: quantiles, the Kolmogorov–Smirnov
//! statistic and the 1-Wasserstein distance.

use serde::Serialize;

/// A sample, sorted, without non-finite values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sorted(Vec<f64>);

impl Sorted {
    /// Sorts `values`, dropping those that are not finite.
    pub fn new(mut values: Vec<f64>) -> Self {
        values.retain(|v| v.is_finite());
        values.sort_by(f64::total_cmp);
        Sorted(values)
    }

    /// The values, ascending.
    pub fn values(&self) -> &[f64] {
        &self.0
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there is no value.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The `q`-quantile (linear interpolation between order statistics, the
    /// usual "type 7" definition); `None` for an empty sample.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        let v = &self.0;
        let last = v.len().checked_sub(1)?;
        let h = q.clamp(0.0, 1.0) * last as f64;
        let (lo, frac) = (h.floor() as usize, h - h.floor());
        let hi = (lo + 1).min(last);
        Some(v[lo] + frac * (v[hi] - v[lo]))
    }

    /// The empirical distribution function at `x`: the share of values `<= x`.
    pub fn cdf(&self, x: f64) -> f64 {
        if self.0.is_empty() {
            return 0.0;
        }
        self.0.partition_point(|&v| v <= x) as f64 / self.0.len() as f64
    }
}

/// How far apart two samples are.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Distance {
    /// Kolmogorov–Smirnov statistic: the largest gap between the two empirical
    /// distribution functions, in [0, 1].
    pub ks: f64,
    /// 1-Wasserstein (earth mover's) distance, in the quantity's unit: the area
    /// between the two distribution functions.
    pub wasserstein: f64,
}

/// The distance between `a` and `b`; `None` when either is empty.
pub fn distance(a: &Sorted, b: &Sorted) -> Option<Distance> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    // Walk the merged values; between two consecutive ones both CDFs are flat.
    let (x, y) = (a.values(), b.values());
    let (na, nb) = (x.len() as f64, y.len() as f64);
    let (mut i, mut j) = (0, 0);
    let (mut ks, mut w) = (0.0_f64, 0.0);
    let mut prev: Option<f64> = None;
    while i < x.len() || j < y.len() {
        let v = match (x.get(i), y.get(j)) {
            (Some(&p), Some(&q)) => p.min(q),
            (Some(&p), None) => p,
            (None, Some(&q)) => q,
            (None, None) => break,
        };
        if let Some(p) = prev {
            w += (i as f64 / na - j as f64 / nb).abs() * (v - p);
        }
        while i < x.len() && x[i] == v {
            i += 1;
        }
        while j < y.len() && y[j] == v {
            j += 1;
        }
        ks = ks.max((i as f64 / na - j as f64 / nb).abs());
        prev = Some(v);
    }
    Some(Distance { ks, wasserstein: w })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate() {
        let s = Sorted::new(vec![3.0, 1.0, 2.0, f64::NAN, 4.0]);
        assert_eq!(s.len(), 4);
        assert_eq!(s.quantile(0.0), Some(1.0));
        assert_eq!(s.quantile(0.5), Some(2.5));
        assert_eq!(s.quantile(1.0), Some(4.0));
        assert_eq!(Sorted::default().quantile(0.5), None);
        assert_eq!(s.cdf(2.0), 0.5);
    }

    #[test]
    fn a_shift_moves_wasserstein_by_the_shift() {
        let a = Sorted::new((0..1000).map(f64::from).collect());
        let b = Sorted::new((0..1000).map(|k| f64::from(k) + 2.5).collect());
        let d = distance(&a, &b).unwrap();
        assert!((d.wasserstein - 2.5).abs() < 1e-9, "{d:?}");
        assert!((d.ks - 0.003).abs() < 1e-9, "{d:?}");
        let same = distance(&a, &a).unwrap();
        assert_eq!((same.ks, same.wasserstein), (0.0, 0.0));
    }

    #[test]
    fn disjoint_samples_are_ks_one() {
        let a = Sorted::new(vec![0.0, 1.0]);
        let b = Sorted::new(vec![10.0, 11.0]);
        let d = distance(&a, &b).unwrap();
        assert_eq!(d.ks, 1.0);
        assert!((d.wasserstein - 10.0).abs() < 1e-12);
        assert!(distance(&a, &Sorted::default()).is_none());
    }
}
