//! A quantity that is either one value for everybody or drawn per driver, agent or
//! manoeuvre: `x = 1.5`, `x = { min = 1.0, max = 2.0 }` or
//! `x = { mean = 1.5, std = 0.3 }` in a scenario file.

use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};

use crate::check::Check;
use crate::error::Invalid;

/// One value, or a distribution to draw values from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spread {
    /// The same value every time.
    Fixed(f64),
    /// Uniform on `[min, max]`.
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound, at least `min`.
        max: f64,
    },
    /// Normal, truncated at two standard deviations either side of the mean.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, non-negative.
        std: f64,
    },
}

impl Spread {
    /// The value every draw would have without spread: the fixed value, the middle
    /// of the range or the mean.
    pub fn central(&self) -> f64 {
        match *self {
            Spread::Fixed(v) => v,
            Spread::Uniform { min, max } => 0.5 * (min + max),
            Spread::Normal { mean, .. } => mean,
        }
    }

    /// The smallest and largest value a draw can take.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Spread::Fixed(v) => (v, v),
            Spread::Uniform { min, max } => (min, max),
            Spread::Normal { mean, std } => (mean - 2.0 * std, mean + 2.0 * std),
        }
    }

    /// Whether every draw gives the same value (no random number is needed).
    pub fn is_fixed(&self) -> bool {
        let (lo, hi) = self.bounds();
        lo == hi
    }

    /// The value for a uniform draw `u` in `[0, 1)` and a standard normal draw `z`
    /// (only the one the spread needs is used; a truncated normal draw outside two
    /// standard deviations is clamped there).
    pub fn value(&self, u: f64, z: f64) -> f64 {
        match *self {
            Spread::Fixed(v) => v,
            Spread::Uniform { min, max } => min + (max - min) * u,
            Spread::Normal { mean, std } => mean + std * z.clamp(-2.0, 2.0),
        }
    }

    /// Checks that every value the spread can take lies in `[lo, hi]`, naming
    /// `field` otherwise.
    pub(crate) fn within(self, field: &str, lo: f64, hi: f64) -> Check<Spread> {
        let (a, b) = self.bounds();
        let finite = a.is_finite() && b.is_finite();
        if let Spread::Uniform { min, max } = self
            && min > max
        {
            return Err(Invalid::new(
                field,
                format!("min must not exceed max (got {min} > {max})"),
            ));
        }
        if let Spread::Normal { std, .. } = self
            && (std.is_nan() || std < 0.0)
        {
            return Err(Invalid::new(
                field,
                format!("std must be zero or positive (got {std})"),
            ));
        }
        if !finite || a < lo || b > hi {
            let over = match self {
                Spread::Fixed(_) => "",
                Spread::Uniform { .. } => " over the whole range",
                Spread::Normal { .. } => " over mean ± 2 std, where draws are truncated",
            };
            let range = if lo == f64::MIN_POSITIVE && hi == f64::INFINITY {
                "positive".to_string()
            } else if hi == f64::INFINITY {
                format!("at least {lo}")
            } else {
                format!("between {lo} and {hi}")
            };
            return Err(Invalid::new(
                field,
                format!("must be {range}{over} (got {})", self.describe()),
            ));
        }
        Ok(self)
    }

    /// The spread as a scenario file writes it.
    pub fn describe(&self) -> String {
        match *self {
            Spread::Fixed(v) => format!("{v}"),
            Spread::Uniform { min, max } => format!("{{ min = {min}, max = {max} }}"),
            Spread::Normal { mean, std } => format!("{{ mean = {mean}, std = {std} }}"),
        }
    }
}

impl fmt::Display for Spread {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}

impl<'de> Deserialize<'de> for Spread {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(SpreadVisitor)
    }
}

struct SpreadVisitor;

impl<'de> Visitor<'de> for SpreadVisitor {
    type Value = Spread;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number, { min = .., max = .. } or { mean = .., std = .. }")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Spread, E> {
        Ok(Spread::Fixed(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Spread, E> {
        Ok(Spread::Fixed(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Spread, E> {
        Ok(Spread::Fixed(v as f64))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Spread, A::Error> {
        let mut fields: [(&str, Option<f64>); 4] =
            [("min", None), ("max", None), ("mean", None), ("std", None)];
        while let Some(key) = map.next_key::<String>()? {
            let Some(slot) = fields.iter_mut().find(|(name, _)| *name == key) else {
                return Err(de::Error::unknown_field(
                    &key,
                    &["min", "max", "mean", "std"],
                ));
            };
            if slot.1.is_some() {
                return Err(de::Error::custom(format!("duplicate field `{key}`")));
            }
            slot.1 = Some(map.next_value()?);
        }
        match fields.map(|(_, v)| v) {
            [Some(min), Some(max), None, None] => Ok(Spread::Uniform { min, max }),
            [None, None, Some(mean), Some(std)] => Ok(Spread::Normal { mean, std }),
            _ => Err(de::Error::custom(
                "expected { min = .., max = .. } or { mean = .., std = .. }",
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct Holder {
        x: Spread,
    }

    fn parse(text: &str) -> Result<Spread, String> {
        toml::from_str::<Holder>(text)
            .map(|h| h.x)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn reads_the_three_forms() {
        assert_eq!(parse("x = 1.5"), Ok(Spread::Fixed(1.5)));
        assert_eq!(parse("x = 2"), Ok(Spread::Fixed(2.0)));
        assert_eq!(
            parse("x = { min = 1.0, max = 2.0 }"),
            Ok(Spread::Uniform { min: 1.0, max: 2.0 })
        );
        assert_eq!(
            parse("x = { mean = 1.5, std = 0.25 }"),
            Ok(Spread::Normal {
                mean: 1.5,
                std: 0.25
            })
        );
    }

    #[test]
    fn refuses_mixed_and_unknown_keys() {
        assert!(
            parse("x = { min = 1.0, std = 2.0 }")
                .unwrap_err()
                .contains("expected")
        );
        assert!(
            parse("x = { min = 1.0, maks = 2.0 }")
                .unwrap_err()
                .contains("maks")
        );
        assert!(parse("x = \"1.5\"").unwrap_err().contains("a number"));
    }

    #[test]
    fn values_stay_inside_the_bounds() {
        let n = Spread::Normal {
            mean: 1.0,
            std: 0.5,
        };
        assert_eq!(n.value(0.3, 10.0), 2.0);
        assert_eq!(n.value(0.3, -10.0), 0.0);
        let u = Spread::Uniform { min: 1.0, max: 3.0 };
        assert_eq!(u.value(0.5, 0.0), 2.0);
        assert_eq!(u.central(), 2.0);
        assert!(Spread::Fixed(1.0).is_fixed());
        assert!(!u.is_fixed());
    }

    #[test]
    fn checks_name_the_field() {
        let e = Spread::Uniform {
            min: -1.0,
            max: 1.0,
        }
        .within("traffic.driver.x", 0.0, f64::INFINITY)
        .unwrap_err();
        assert!(e.to_string().contains("at least 0"), "{e}");
        let e = Spread::Uniform { min: 2.0, max: 1.0 }
            .within("f", 0.0, 5.0)
            .unwrap_err();
        assert!(e.to_string().contains("min must not exceed max"), "{e}");
    }
}
