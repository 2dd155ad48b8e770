//! The textual model syntax of the command line: `normal:MEAN,SD` and
//! `gmm:W,MEAN,SD;W,MEAN,SD[;...]`.
//!
//! Parsing lives here rather than in the program so that it is one function of
//! text to [`Gmm`], testable and fuzzable on its own; every rejection is a
//! [`SpecError`] that says which part of the text is wrong.

use thiserror::Error;

use crate::{Gaussian, Gmm, ModelError};

/// Why a model text could not be parsed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SpecError {
    /// No `KIND:` prefix.
    #[error("expected normal:MEAN,SD or gmm:W,MEAN,SD;W,MEAN,SD[;...]")]
    NoKind,
    /// A kind other than `normal` or `gmm`.
    #[error("unknown model kind '{0}': expected normal or gmm")]
    UnknownKind(String),
    /// `normal:` with other than two values.
    #[error("normal takes MEAN,SD, got {0} values")]
    NormalArity(usize),
    /// A `gmm:` component with other than three values.
    #[error("gmm component {component} takes W,MEAN,SD, got {got} values")]
    ComponentArity {
        /// The component, counted from 1.
        component: usize,
        /// How many values it has.
        got: usize,
    },
    /// A field is not a number.
    #[error("{what} '{text}' is not a number")]
    NotANumber {
        /// The field (`mean`, `standard deviation`, `weight`).
        what: &'static str,
        /// Its text, trimmed.
        text: String,
    },
    /// A component's Gaussian is invalid.
    #[error("component {component}: {source}")]
    Component {
        /// The component, counted from 1.
        component: usize,
        /// Why.
        source: ModelError,
    },
    /// The model as a whole is invalid (weights, moments).
    #[error(transparent)]
    Model(#[from] ModelError),
}

fn number(text: &str, what: &'static str) -> Result<f64, SpecError> {
    let text = text.trim();
    text.parse::<f64>().map_err(|_| SpecError::NotANumber {
        what,
        text: text.to_owned(),
    })
}

/// Writes `model` in the syntax [`parse_model`] reads (`gmm:W,MEAN,SD;…`), every
/// number in its shortest form that reads back to the same `f64`, so a printed
/// model is accepted back exactly, at any scale.
///
/// ```
/// let g = detector::spec::parse_model("gmm:0.6,1e-6,2.5e-7;0.4,3e-6,1e-6")?;
/// let text = detector::spec::format_model(&g);
/// assert_eq!(text, "gmm:0.6,1e-6,2.5e-7;0.4,3e-6,1e-6");
/// assert_eq!(detector::spec::parse_model(&text)?, g);
/// # Ok::<(), detector::spec::SpecError>(())
/// ```
pub fn format_model(model: &Gmm) -> String {
    let parts: Vec<String> = model
        .components()
        .iter()
        .map(|c| {
            format!(
                "{},{},{}",
                shortest(c.weight),
                shortest(c.gaussian.mean()),
                shortest(c.gaussian.sd())
            )
        })
        .collect();
    format!("gmm:{}", parts.join(";"))
}

/// The shortest text that parses back to `x` (Rust's `Debug` form, without the
/// `.0` of whole numbers).
fn shortest(x: f64) -> String {
    let text = format!("{x:?}");
    match text.strip_suffix(".0") {
        Some(whole) => whole.to_owned(),
        None => text,
    }
}

/// Parses `normal:MEAN,SD` (a one-component mixture) or `gmm:W,MEAN,SD;…`.
///
/// ```
/// let g = detector::spec::parse_model("gmm:0.5,0,1;0.5,3,1")?;
/// assert_eq!(g.k(), 2);
/// assert!(detector::spec::parse_model("normal:0,-1").is_err());
/// # Ok::<(), detector::spec::SpecError>(())
/// ```
///
/// # Errors
/// A [`SpecError`] naming the part of the text that is wrong.
pub fn parse_model(s: &str) -> Result<Gmm, SpecError> {
    let (kind, rest) = s.split_once(':').ok_or(SpecError::NoKind)?;
    match kind {
        "normal" => {
            let parts: Vec<&str> = rest.split(',').collect();
            let [mean, sd] = parts[..] else {
                return Err(SpecError::NormalArity(parts.len()));
            };
            let g = Gaussian::new(number(mean, "mean")?, number(sd, "standard deviation")?)?;
            Ok(Gmm::single(g))
        }
        "gmm" => {
            let mut components = Vec::new();
            for (i, part) in rest.split(';').enumerate() {
                let fields: Vec<&str> = part.split(',').collect();
                let [w, mean, sd] = fields[..] else {
                    return Err(SpecError::ComponentArity {
                        component: i + 1,
                        got: fields.len(),
                    });
                };
                let g = Gaussian::new(number(mean, "mean")?, number(sd, "standard deviation")?)
                    .map_err(|source| SpecError::Component {
                        component: i + 1,
                        source,
                    })?;
                components.push((number(w, "weight")?, g));
            }
            Ok(Gmm::new(components)?)
        }
        other => Err(SpecError::UnknownKind(other.to_owned())),
    }
}
