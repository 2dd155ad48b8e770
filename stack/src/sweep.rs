//! Parameter sweeps of a batch: run settings and scenario fields varied over
//! lists or ranges, every combination (a *point*) run as its own group.
//!
//! ```toml
//! [sweep]                                   # run settings, under their batch keys
//! takeover_s = [1.0, 2.5, 4.0]
//! mtfa_hours = { from = 0.5, to = 2.0, step = 0.5 }
//!
//! [sweep.scenario]                          # fields of every scenario, by path
//! "deviations.0.offset_m" = [-0.3, -0.7]
//! "perception.position_noise_m" = [0.0, 0.2]
//! ```
//!
//! A scenario path is dotted, with array positions as numbers (from 0); it may
//! name a field a scenario does not set (it is then added, as if written in its
//! file), and the scenario is validated again with the value in place, so a bad
//! value is refused with the scenario, the path and the value. Paths joined by
//! `+` take the same values together (`"deviations.0.time_s+ood.onset_s"` moves a
//! deviation and the onset it marks). Parameters are
//! ordered by name; the points are their product, the last parameter varying
//! fastest.

use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};

/// More points than this are refused: a sweep that large is a typo.
pub const MAX_POINTS: usize = 100_000;

/// One swept parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// Its name in tables: the run setting's key, or the scenario path.
    pub name: String,
    /// A scenario field (`true`) or a run setting.
    pub scenario: bool,
    /// Its values, in order.
    pub values: Vec<toml::Value>,
}

/// One combination of values: one per parameter, in the parameters' order.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// `(name, value)` per parameter.
    pub values: Vec<(String, toml::Value)>,
}

/// A value as a table cell and in folder names: numbers as TOML writes them,
/// strings bare.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Point {
    /// The folder of this point's runs (`name=value,…`; empty for the single
    /// point of a batch without a sweep).
    pub fn folder(&self) -> String {
        self.folder_without(&[])
    }

    /// [`folder`](Self::folder) without the parameters named in `left_out` (the
    /// folder of a point's calibrations leaves out what they do not depend on).
    pub fn folder_without(&self, left_out: &[&str]) -> String {
        self.values
            .iter()
            .filter(|(k, _)| !left_out.contains(&k.as_str()))
            .map(|(k, v)| format!("{k}={}", value_text(v)).replace(['/', '\\'], "_"))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The run settings of this point applied to `settings` (a batch's `[batch]`
    /// table without its lists).
    pub fn apply_settings(&self, params: &[Parameter], settings: &mut toml::Table) {
        for ((name, value), p) in self.values.iter().zip(params) {
            if !p.scenario {
                settings.insert(name.clone(), value.clone());
            }
        }
    }

    /// The scenario fields of this point applied to a scenario's text.
    ///
    /// # Errors
    /// A path that runs through an array position that does not exist or through
    /// a value that is not a table.
    pub fn apply_scenario(&self, params: &[Parameter], text: &str) -> anyhow::Result<String> {
        let mut table: toml::Table = text.parse().context("the scenario is not TOML")?;
        let mut changed = false;
        for ((name, value), p) in self.values.iter().zip(params) {
            if p.scenario {
                for path in name.split('+') {
                    set_path(&mut table, path, value.clone())?;
                }
                changed = true;
            }
        }
        Ok(if changed {
            toml::to_string(&table)?
        } else {
            text.to_owned()
        })
    }
}

/// Sets the dotted `path` of `table` to `value`, adding missing tables.
fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) -> anyhow::Result<()> {
    let mut root = toml::Value::Table(std::mem::take(table));
    let parts: Vec<&str> = path.split('.').collect();
    let set = set_in(&mut root, &parts, "", value);
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    set
}

/// Sets `parts` below `node` (reached by the path `so_far`) to `value`.
fn set_in(
    node: &mut toml::Value,
    parts: &[&str],
    so_far: &str,
    value: toml::Value,
) -> anyhow::Result<()> {
    let Some((first, rest)) = parts.split_first() else {
        *node = value;
        return Ok(());
    };
    let here = if so_far.is_empty() {
        (*first).to_owned()
    } else {
        format!("{so_far}.{first}")
    };
    match node {
        toml::Value::Table(t) => {
            let child = t
                .entry((*first).to_owned())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set_in(child, rest, &here, value)
        }
        toml::Value::Array(items) => {
            let Ok(at) = first.parse::<usize>() else {
                bail!(
                    "`{so_far}` is a list: the next part of the path must be a position, not `{first}`"
                );
            };
            let len = items.len();
            let Some(item) = items.get_mut(at) else {
                bail!("`{so_far}` has {len} entries, so there is no position {at}");
            };
            set_in(item, rest, &here, value)
        }
        _ => bail!("`{so_far}` is a value, not a table"),
    }
}

/// The values of one parameter as written: a list, or a range
/// `{ from, to, step }` (both ends included, `to` reached within a millionth of a
/// step).
fn values(name: &str, raw: &toml::Value) -> anyhow::Result<Vec<toml::Value>> {
    match raw {
        toml::Value::Array(items) if items.is_empty() => bail!("`{name}` lists no values"),
        toml::Value::Array(items) => {
            for (i, a) in items.iter().enumerate() {
                if items[..i].contains(a) {
                    bail!("`{name}` lists {a} twice");
                }
            }
            Ok(items.clone())
        }
        toml::Value::Table(t) => {
            let keys: Vec<&str> = t.keys().map(String::as_str).collect();
            if keys.iter().any(|k| !["from", "to", "step"].contains(k)) || keys.len() != 3 {
                bail!(
                    "`{name}`: a range is {{ from = A, to = B, step = S }}, got the keys {keys:?}"
                );
            }
            let number = |k: &str| -> anyhow::Result<f64> {
                match &t[k] {
                    toml::Value::Integer(i) => Ok(*i as f64),
                    toml::Value::Float(f) if f.is_finite() => Ok(*f),
                    other => bail!("`{name}.{k}` must be a number, got {other}"),
                }
            };
            let (from, to, step) = (number("from")?, number("to")?, number("step")?);
            if step == 0.0 || (to - from) * step < 0.0 {
                bail!("`{name}`: the step {step} does not lead from {from} to {to}");
            }
            let steps = ((to - from) / step + 1e-6).floor();
            if steps + 1.0 > MAX_POINTS as f64 {
                bail!("`{name}` has more than {MAX_POINTS} values");
            }
            let integers = t.values().all(|v| matches!(v, toml::Value::Integer(_)));
            Ok((0..=steps as usize)
                .map(|i| {
                    if integers {
                        toml::Value::Integer((from + i as f64 * step).round() as i64)
                    } else {
                        // Rounded to 12 significant digits: 0.1 + 2 × 0.1 is 0.3.
                        let x = from + i as f64 * step;
                        let scale = 10f64.powi(11 - x.abs().log10().floor().max(-300.0) as i32);
                        toml::Value::Float(if x == 0.0 {
                            0.0
                        } else {
                            (x * scale).round() / scale
                        })
                    }
                })
                .collect())
        }
        other => {
            bail!("`{name}` must be a list of values or a range {{ from, to, step }}, got {other}")
        }
    }
}

/// The parameters of a `[sweep]` table (run settings at its top, scenario
/// fields under `scenario`), ordered by name; `run_keys` are the settings a
/// batch takes.
///
/// # Errors
/// An unknown run setting, a list or range that is not one, two parameters with
/// one name, or more than [`MAX_POINTS`] points.
pub fn parameters(sweep: &toml::Table, run_keys: &[&str]) -> anyhow::Result<Vec<Parameter>> {
    let mut out = Vec::new();
    for (name, raw) in sweep {
        if name == "scenario" {
            let toml::Value::Table(fields) = raw else {
                bail!("`scenario` holds scenario fields by path: write it as [sweep.scenario]");
            };
            for (path, raw) in fields {
                if path
                    .split('+')
                    .any(|p| p.is_empty() || p.split('.').any(str::is_empty))
                {
                    bail!(
                        "`scenario.{path}` is not a path (parts joined by dots, several \
                         paths that take the same values joined by +)"
                    );
                }
                out.push(Parameter {
                    name: path.clone(),
                    scenario: true,
                    values: values(&format!("scenario.{path}"), raw)?,
                });
            }
            continue;
        }
        if [
            "scenarios",
            "seeds",
            "predictors",
            "handover",
            "predictor",
            "model",
        ]
        .contains(&name.as_str())
        {
            bail!("`{name}` is not swept here: list its values in [batch]");
        }
        if !run_keys.contains(&name.as_str()) {
            bail!(
                "`{name}` is not a run setting (they are: {}); scenario fields go under \
                 [sweep.scenario]",
                run_keys.join(", ")
            );
        }
        out.push(Parameter {
            name: name.clone(),
            scenario: false,
            values: values(name, raw)?,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    for w in out.windows(2) {
        if w[0].name == w[1].name {
            bail!("`{}` is both a run setting and a scenario path", w[0].name);
        }
    }
    let count = out
        .iter()
        .try_fold(1usize, |n, p| n.checked_mul(p.values.len()))
        .filter(|&n| n <= MAX_POINTS);
    if count.is_none() {
        bail!("the sweep has more than {MAX_POINTS} points");
    }
    Ok(out)
}

/// Every point of `params`, the last parameter varying fastest (one empty point
/// without parameters).
pub fn points(params: &[Parameter]) -> Vec<Point> {
    let mut points = vec![Point { values: Vec::new() }];
    for p in params {
        points = points
            .into_iter()
            .flat_map(|pt| {
                p.values.iter().map(move |v| {
                    let mut values = pt.values.clone();
                    values.push((p.name.clone(), v.clone()));
                    Point { values }
                })
            })
            .collect();
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    #[test]
    fn ranges_include_both_ends_without_drift() {
        let v = values(
            "x",
            &toml::Value::Table(table("from = 0.1\nto = 0.5\nstep = 0.1")),
        )
        .unwrap();
        let got: Vec<String> = v.iter().map(value_text).collect();
        assert_eq!(got, ["0.1", "0.2", "0.3", "0.4", "0.5"]);
        let down = values(
            "x",
            &toml::Value::Table(table("from = 3\nto = 1\nstep = -1")),
        )
        .unwrap();
        assert_eq!(down, [3, 2, 1].map(toml::Value::Integer));
        for (bad, says) in [
            ("from = 1\nto = 2\nstep = 0", "does not lead"),
            ("from = 1\nto = 2\nstep = -1", "does not lead"),
            ("from = 1\nto = 2", "a range is"),
            ("from = 1\nto = 2\nstep = \"a\"", "must be a number"),
        ] {
            let e = values("x", &toml::Value::Table(table(bad)))
                .unwrap_err()
                .to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
        let e = values("x", &toml::Value::Array(vec![1.into(), 1.into()])).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
    }

    #[test]
    fn points_are_the_product_in_name_order() {
        let sweep = table(
            "takeover_s = [1.0, 2.5]\n[scenario]\n\"deviations.0.offset_m\" = [-0.3, -0.7, -1.0]\n",
        );
        let params = parameters(&sweep, &["takeover_s"]).unwrap();
        assert_eq!(params[0].name, "deviations.0.offset_m");
        let pts = points(&params);
        assert_eq!(pts.len(), 6);
        assert_eq!(pts[1].folder(), "deviations.0.offset_m=-0.3,takeover_s=2.5");
        assert_eq!(points(&[]).len(), 1);
        assert_eq!(points(&[])[0].folder(), "");
        let e = parameters(&table("trials_ = [1]"), &["trials"]).unwrap_err();
        assert!(e.to_string().contains("not a run setting"), "{e}");
        let e = parameters(&table("seeds = [1]"), &["trials"]).unwrap_err();
        assert!(e.to_string().contains("list its values in [batch]"), "{e}");
    }

    #[test]
    fn scenario_paths_set_fields_in_lists_and_add_missing_ones() {
        let params = vec![
            Parameter {
                name: "deviations.0.offset_m".into(),
                scenario: true,
                values: vec![],
            },
            Parameter {
                name: "perception.correlation_s".into(),
                scenario: true,
                values: vec![],
            },
        ];
        let point = Point {
            values: vec![
                ("deviations.0.offset_m".into(), toml::Value::Float(-1.5)),
                ("perception.correlation_s".into(), toml::Value::Float(0.7)),
            ],
        };
        let text = "[[deviations]]\ntime_s = 40.0\noffset_m = -0.7\n";
        let out: toml::Table = point
            .apply_scenario(&params, text)
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(out["deviations"][0]["offset_m"].as_float(), Some(-1.5));
        assert_eq!(out["deviations"][0]["time_s"].as_float(), Some(40.0));
        assert_eq!(out["perception"]["correlation_s"].as_float(), Some(0.7));
        let linked = Parameter {
            name: "deviations.0.time_s+ood.onset_s".into(),
            scenario: true,
            values: vec![],
        };
        let moved = Point {
            values: vec![(linked.name.clone(), toml::Value::Float(55.0))],
        };
        let out: toml::Table = moved
            .apply_scenario(
                std::slice::from_ref(&linked),
                "[ood]\nonset_s = 40.0\n[[deviations]]\ntime_s = 40.0\n",
            )
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(out["deviations"][0]["time_s"].as_float(), Some(55.0));
        assert_eq!(out["ood"]["onset_s"].as_float(), Some(55.0));
        let far = Point {
            values: vec![("deviations.3.offset_m".into(), toml::Value::Float(1.0))],
        };
        let e = far
            .apply_scenario(&params[..1], text)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("has 1 entries, so there is no position 3"),
            "{e}"
        );
    }
}
