//! Predictors from ONNX files, run by tract (a pure-Rust runtime), and the export
//! of this crate's learned models to ONNX.
//!
//! The convention: input float32 `[batch, L_I, 2]`, the history in metres relative
//! to the last observed position (oldest first); output float32 `[batch, L_O, 2]`,
//! the future positions in the same frame. A model that declares other fixed
//! sizes than the scenario's `L_I` and `L_O` is refused at load, naming both.

mod export;
mod graph;

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

use tract_onnx::prelude::*;

use crate::predictor::check_history;
use crate::{Point, PredictError, Predictor, PredictorKind};

pub use export::{OPSET, export};

/// A predictor read from an ONNX file.
///
/// The model is planned for fixed batch sizes, powers of two, each the first time
/// a batch needs it (a batch is padded with still histories up to its size): a
/// plan of fixed shapes runs several times faster than one for a symbolic batch.
pub struct OnnxPredictor {
    /// The model as read, its input declared `[batch, L_I, 2]`.
    model: InferenceModel,
    /// The plans made so far, by batch size.
    plans: Mutex<HashMap<usize, Arc<TypedRunnableModel>>>,
    history_len: usize,
    horizon: usize,
}

impl std::fmt::Debug for OnnxPredictor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxPredictor")
            .field("history_len", &self.history_len)
            .field("horizon", &self.horizon)
            .finish_non_exhaustive()
    }
}

/// A dimension of a declared shape, as text (`?` when unknown).
fn dim_text(d: &tract_onnx::tract_hir::infer::DimFact) -> String {
    use tract_onnx::tract_hir::infer::Factoid;
    d.concretize().map_or("?".to_owned(), |d| d.to_string())
}

impl OnnxPredictor {
    /// Reads `path` for a scenario sampling `history_len` (`L_I`) observed and
    /// `horizon` (`L_O`) future frames, and plans it for any batch size.
    ///
    /// # Errors
    /// [`PredictError::ModelFile`] when the file cannot be read or parsed, has
    /// other than one input and one output, or declares shapes other than
    /// `[batch, L_I, 2]` in and `[batch, L_O, 2]` out.
    pub fn load(path: &Path, history_len: usize, horizon: usize) -> Result<Self, PredictError> {
        let err = |message: String| PredictError::ModelFile {
            path: path.display().to_string(),
            message,
        };
        let mut model = tract_onnx::onnx()
            .model_for_path(path)
            .map_err(|e| err(format!("not a readable ONNX model: {e:#}")))?;
        if model.inputs.len() != 1 || model.outputs.len() != 1 {
            return Err(err(format!(
                "has {} inputs and {} outputs; the convention is one input [batch, L_I, 2] \
                 and one output [batch, L_O, 2]",
                model.inputs.len(),
                model.outputs.len()
            )));
        }
        let declared = model
            .input_fact(0)
            .map_err(|e| err(format!("{e:#}")))?
            .shape
            .clone();
        let dims: Vec<String> = declared.dims().map(dim_text).collect();
        let wanted = [history_len, 2];
        // No declared shape at all is accepted; a declared one has rank 3, and its
        // fixed sizes after the batch are L_I and 2 (symbolic ones are set below).
        let rank_ok = (declared.is_open() && dims.is_empty()) || dims.len() == 3;
        let fixed_ok = dims
            .iter()
            .skip(1)
            .zip(wanted)
            .all(|(d, w)| d.parse::<usize>().is_err() || d.parse::<usize>() == Ok(w));
        if !rank_ok || !fixed_ok {
            return Err(err(format!(
                "input shape [{}], the scenario needs [batch, {history_len}, 2] (L_I = \
                 {history_len} positions of x, y)",
                dims.join(", ")
            )));
        }
        let batch = model.sym("batch");
        let fact = f32::fact([batch.to_dim(), history_len.to_dim(), 2.to_dim()]);
        model
            .set_input_fact(0, fact.into())
            .map_err(|e| err(format!("{e:#}")))?;
        let typed = model.clone().into_typed().map_err(|e| {
            err(format!(
                "cannot be analysed for input [batch, {history_len}, 2]: {e:#}"
            ))
        })?;
        let out = typed.output_fact(0).map_err(|e| err(format!("{e:#}")))?;
        let out_dims: Vec<String> = out.shape.iter().map(|d| d.to_string()).collect();
        let ok = out.datum_type == f32::datum_type()
            && out_dims.len() == 3
            && out_dims[1] == horizon.to_string()
            && out_dims[2] == "2";
        if !ok {
            return Err(err(format!(
                "output {:?} [{}], the scenario needs float32 [batch, {horizon}, 2] (L_O = \
                 {horizon} future positions)",
                out.datum_type,
                out_dims.join(", ")
            )));
        }
        let predictor = Self {
            model,
            plans: Mutex::new(HashMap::new()),
            history_len,
            horizon,
        };
        // Plan the single-agent size now, so that a model tract cannot plan fails here.
        predictor
            .plan(1)
            .map_err(|e| err(format!("cannot be planned: {e:#}")))?;
        Ok(predictor)
    }

    /// The plan for batches of `size`.
    fn plan(&self, size: usize) -> TractResult<Arc<TypedRunnableModel>> {
        let mut plans = self
            .plans
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(p) = plans.get(&size) {
            return Ok(Arc::clone(p));
        }
        let mut model = self.model.clone();
        let fact = f32::fact([size, self.history_len, 2]);
        model.set_input_fact(0, fact.into())?;
        let plan = model.into_optimized()?.into_runnable()?;
        plans.insert(size, Arc::clone(&plan));
        Ok(plan)
    }

    /// Runs the model once on `histories` and writes each agent's prediction into
    /// the matching element of `out`.
    fn run(&self, histories: &[&[Point]], out: &mut [Vec<Point>]) -> Result<(), PredictError> {
        let n = histories.len();
        if n == 0 {
            return Ok(());
        }
        let size = n.next_power_of_two();
        let mut input = Vec::with_capacity(size * self.history_len * 2);
        for h in histories {
            check_history(h, self.history_len)?;
            let last = h[h.len() - 1];
            for p in *h {
                input.push((p.x_m - last.x_m) as f32);
                input.push((p.y_m - last.y_m) as f32);
            }
        }
        // Padding: still histories at the origin.
        input.resize(size * self.history_len * 2, 0.0);
        let failed = |e: TractError| PredictError::BadData(format!("ONNX model: {e:#}"));
        let plan = self.plan(size).map_err(failed)?;
        let tensor = Tensor::from_shape(&[size, self.history_len, 2], &input).map_err(failed)?;
        let result = plan.run(tvec!(tensor.into())).map_err(failed)?;
        let view = result[0].to_plain_array_view::<f32>().map_err(failed)?;
        if view.shape() != [size, self.horizon, 2] {
            return Err(PredictError::BadData(format!(
                "ONNX model returned shape {:?} for {size} histories, expected [{size}, {}, 2]",
                view.shape(),
                self.horizon
            )));
        }
        for (i, (h, o)) in histories.iter().zip(out.iter_mut()).enumerate() {
            let last = h[h.len() - 1];
            o.clear();
            for k in 0..self.horizon {
                let x = f64::from(view[[i, k, 0]]) + last.x_m;
                let y = f64::from(view[[i, k, 1]]) + last.y_m;
                if !(x.is_finite() && y.is_finite()) {
                    return Err(PredictError::BadData(format!(
                        "ONNX model predicted a non-finite position (agent {i} of the batch, \
                         frame {})",
                        k + 1
                    )));
                }
                o.push(Point::new(x, y));
            }
        }
        Ok(())
    }
}

impl Predictor for OnnxPredictor {
    fn kind(&self) -> PredictorKind {
        PredictorKind::Onnx
    }

    fn history_len(&self) -> usize {
        self.history_len
    }

    fn horizon(&self) -> usize {
        self.horizon
    }

    fn predict_into(&self, history: &[Point], out: &mut Vec<Point>) -> Result<(), PredictError> {
        self.run(&[history], std::slice::from_mut(out))
    }

    fn predict_batch_into(
        &self,
        histories: &[&[Point]],
        out: &mut [Vec<Point>],
    ) -> Result<(), PredictError> {
        self.run(histories, out)
    }
}
