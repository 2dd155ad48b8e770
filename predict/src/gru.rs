//! A small recurrent predictor: a GRU over the history displacements and a linear
//! head to the future positions, trained with candle, evaluated in plain Rust.
//!
//! Inputs are the `L_I − 1` displacements in the agent-centred [`LocalFrame`], divided
//! by a scale measured on the training data; the head outputs, divided by another,
//! the `L_O` corrections to the constant-velocity extrapolation of the history (a
//! residual: the network learns how traffic departs from uniform motion, which is
//! small, rather than the motion itself). Training uses
//! candle (AdamW on the mean squared error, seeded initialisation and batch order);
//! the fitted weights are then copied out, so that a prediction costs a few
//! microseconds of arithmetic and no tensor machinery. The two evaluations agree
//! (see the tests).

use candle_core::{DType, Device, Tensor, Var};
use candle_nn::{Module, Optimizer, RNN, VarBuilder, VarMap};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

use crate::predictor::check_history;
use crate::{Dataset, LocalFrame, Point, PredictError, Predictor};

/// Training settings of the GRU predictor.
#[derive(Debug, Clone, PartialEq)]
pub struct GruOptions {
    /// Hidden units.
    pub hidden: usize,
    /// Passes over the training set.
    pub epochs: usize,
    /// Samples per gradient step.
    pub batch: usize,
    /// AdamW learning rate.
    pub learning_rate: f64,
    /// Seed of the initial weights and of the batch order.
    pub seed: u64,
}

impl Default for GruOptions {
    fn default() -> Self {
        Self {
            hidden: 32,
            epochs: 30,
            batch: 256,
            learning_rate: 2e-2,
            seed: 42,
        }
    }
}

/// A trained GRU predictor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gru {
    pub(crate) history_len: usize,
    pub(crate) horizon: usize,
    pub(crate) hidden: usize,
    pub(crate) input_scale: f64,
    pub(crate) output_scale: f64,
    /// `3H × 2`, gates r, z, n.
    pub(crate) w_ih: Vec<f64>,
    /// `3H × H`.
    pub(crate) w_hh: Vec<f64>,
    pub(crate) b_ih: Vec<f64>,
    pub(crate) b_hh: Vec<f64>,
    /// `2 L_O × H`.
    pub(crate) head_w: Vec<f64>,
    pub(crate) head_b: Vec<f64>,
}

/// Loss after training.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GruTraining {
    /// Mean squared error (scaled units) of the last epoch.
    pub final_loss: f64,
}

fn scale_of(values: impl Iterator<Item = f64>) -> f64 {
    let (mut n, mut sq) = (0.0, 0.0);
    for v in values {
        n += 1.0;
        sq += v * v;
    }
    let rms = if n > 0.0 { (sq / n).sqrt() } else { 0.0 };
    if rms > 1e-6 { rms } else { 1.0 }
}

impl Gru {
    /// Trains a GRU predictor on `data`.
    ///
    /// # Errors
    /// [`PredictError::BadSettings`] for `L_I < 2` or zero-sized settings;
    /// [`PredictError::Network`] when candle fails.
    pub fn fit(data: &Dataset, options: &GruOptions) -> Result<(Self, GruTraining), PredictError> {
        let (l_i, l_o) = (data.history_len(), data.horizon());
        if l_i < 2 || options.hidden == 0 || options.epochs == 0 || options.batch == 0 {
            return Err(PredictError::BadSettings(
                "GRU needs L_I >= 2 and non-zero hidden units, epochs and batch".into(),
            ));
        }
        if !(options.learning_rate.is_finite() && options.learning_rate > 0.0) {
            return Err(PredictError::BadSettings(
                "learning rate must be > 0".into(),
            ));
        }
        let steps = l_i - 1;
        let mut inputs = Vec::with_capacity(data.len() * steps * 2);
        let mut targets = Vec::with_capacity(data.len() * l_o * 2);
        for s in data.samples() {
            let frame = LocalFrame::of(&s.history);
            for d in frame.displacements(&s.history) {
                inputs.extend([d.x_m, d.y_m]);
            }
            let v = mean_step(&frame, &s.history);
            for (k, f) in s.future.iter().enumerate() {
                let l = frame.to_local(*f);
                let base = v.scaled((k + 1) as f64);
                targets.extend([l.x_m - base.x_m, l.y_m - base.y_m]);
            }
        }
        let input_scale = scale_of(inputs.iter().copied());
        let output_scale = scale_of(targets.iter().copied());
        let dev = Device::Cpu;
        let n = data.len();
        let to_f32 = |v: &[f64], k: f64| v.iter().map(|x| (x / k) as f32).collect::<Vec<f32>>();
        let x_all = Tensor::from_vec(to_f32(&inputs, input_scale), (n, steps, 2), &dev)?;
        let y_all = Tensor::from_vec(to_f32(&targets, output_scale), (n, 2 * l_o), &dev)?;

        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &dev);
        let h = options.hidden;
        let gru = candle_nn::gru(2, h, candle_nn::GRUConfig::default(), vb.pp("gru"))?;
        let head = candle_nn::linear(h, 2 * l_o, vb.pp("head"))?;
        let mut rng = Pcg64Mcg::seed_from_u64(options.seed);
        seeded_init(&varmap, h, &mut rng)?;
        let mut opt = candle_nn::AdamW::new(
            varmap.all_vars(),
            candle_nn::ParamsAdamW {
                lr: options.learning_rate,
                weight_decay: 0.0,
                ..Default::default()
            },
        )?;
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut final_loss = f64::NAN;
        for _ in 0..options.epochs {
            order.shuffle(&mut rng);
            let (mut total, mut batches) = (0.0, 0.0);
            for chunk in order.chunks(options.batch) {
                let idx = Tensor::from_slice(chunk, chunk.len(), &dev)?;
                let xb = x_all.index_select(&idx, 0)?;
                let yb = y_all.index_select(&idx, 0)?;
                let states = gru.seq(&xb)?;
                let last = states.last().ok_or_else(no_step)?.h();
                let loss = candle_nn::loss::mse(&head.forward(last)?, &yb)?;
                opt.backward_step(&loss)?;
                total += f64::from(loss.to_scalar::<f32>()?);
                batches += 1.0;
            }
            final_loss = total / batches;
        }
        let model = Self::from_varmap(&varmap, l_i, l_o, h, input_scale, output_scale)?;
        Ok((model, GruTraining { final_loss }))
    }

    fn from_varmap(
        varmap: &VarMap,
        history_len: usize,
        horizon: usize,
        hidden: usize,
        input_scale: f64,
        output_scale: f64,
    ) -> Result<Self, PredictError> {
        let data = varmap
            .data()
            .lock()
            // Only this thread holds the map; a poisoned lock still holds valid tensors.
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let get = |name: &str| -> Result<Vec<f64>, PredictError> {
            let v = data
                .get(name)
                .ok_or_else(|| PredictError::BadData(format!("no variable {name}")))?;
            let flat = v.as_tensor().flatten_all()?.to_vec1::<f32>()?;
            Ok(flat.into_iter().map(f64::from).collect())
        };
        Ok(Self {
            history_len,
            horizon,
            hidden,
            input_scale,
            output_scale,
            w_ih: get("gru.weight_ih_l0")?,
            w_hh: get("gru.weight_hh_l0")?,
            b_ih: get("gru.bias_ih_l0")?,
            b_hh: get("gru.bias_hh_l0")?,
            head_w: get("head.weight")?,
            head_b: get("head.bias")?,
        })
    }

    /// Checks a deserialised model's shape.
    pub(crate) fn validate(&self) -> Result<(), String> {
        let h = self.hidden;
        let q = 2 * self.horizon;
        let shapes = [
            ("w_ih", self.w_ih.len(), 3 * h * 2),
            ("w_hh", self.w_hh.len(), 3 * h * h),
            ("b_ih", self.b_ih.len(), 3 * h),
            ("b_hh", self.b_hh.len(), 3 * h),
            ("head_w", self.head_w.len(), q * h),
            ("head_b", self.head_b.len(), q),
        ];
        if self.history_len < 2 || self.horizon == 0 || h == 0 {
            return Err("GRU needs L_I >= 2, L_O >= 1 and hidden units".into());
        }
        for (name, got, want) in shapes {
            if got != want {
                return Err(format!("GRU {name} holds {got} values, expected {want}"));
            }
        }
        let all = [
            &self.w_ih,
            &self.w_hh,
            &self.b_ih,
            &self.b_hh,
            &self.head_w,
            &self.head_b,
        ];
        if all.iter().any(|v| v.iter().any(|x| !x.is_finite()))
            || !(self.input_scale > 0.0 && self.output_scale > 0.0)
        {
            return Err("GRU parameters are not all finite and positive where required".into());
        }
        Ok(())
    }

    /// Hidden units.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// The prediction computed by candle, for cross-checking the plain evaluation.
    ///
    /// # Errors
    /// As [`Predictor::predict_into`], or when candle fails.
    pub fn predict_with_candle(&self, history: &[Point]) -> Result<Vec<Point>, PredictError> {
        check_history(history, self.history_len)?;
        let dev = Device::Cpu;
        let mut tensors = std::collections::HashMap::new();
        let t = |v: &[f64], shape: &[usize]| {
            Tensor::from_vec(v.iter().map(|x| *x as f32).collect::<Vec<_>>(), shape, &dev)
        };
        let h = self.hidden;
        let q = 2 * self.horizon;
        tensors.insert("gru.weight_ih_l0".to_owned(), t(&self.w_ih, &[3 * h, 2])?);
        tensors.insert("gru.weight_hh_l0".to_owned(), t(&self.w_hh, &[3 * h, h])?);
        tensors.insert("gru.bias_ih_l0".to_owned(), t(&self.b_ih, &[3 * h])?);
        tensors.insert("gru.bias_hh_l0".to_owned(), t(&self.b_hh, &[3 * h])?);
        tensors.insert("head.weight".to_owned(), t(&self.head_w, &[q, h])?);
        tensors.insert("head.bias".to_owned(), t(&self.head_b, &[q])?);
        let vb = VarBuilder::from_tensors(tensors, DType::F32, &dev);
        let gru = candle_nn::gru(2, h, candle_nn::GRUConfig::default(), vb.pp("gru"))?;
        let head = candle_nn::linear(h, q, vb.pp("head"))?;
        let frame = LocalFrame::of(history);
        let xs: Vec<f64> = frame
            .displacements(history)
            .flat_map(|d| [d.x_m / self.input_scale, d.y_m / self.input_scale])
            .collect();
        let x = t(&xs, &[1, self.history_len - 1, 2])?;
        let states = gru.seq(&x)?;
        let out = head
            .forward(states.last().ok_or_else(no_step)?.h())?
            .flatten_all()?
            .to_vec1::<f32>()?;
        let v = mean_step(&frame, history);
        Ok((0..self.horizon)
            .map(|k| {
                let l = Point::new(f64::from(out[2 * k]), f64::from(out[2 * k + 1]))
                    .scaled(self.output_scale);
                frame.to_world(l.plus(v.scaled((k + 1) as f64)))
            })
            .collect())
    }
}

/// The error of a history that gives the network no displacement to read.
fn no_step() -> PredictError {
    PredictError::BadSettings("the history gives the network no step (L_I < 2)".into())
}

/// Overwrites every variable with seeded uniform values in `±1/√fan` (the usual GRU
/// and linear initialisation), so that training is reproducible for a seed.
fn seeded_init(varmap: &VarMap, hidden: usize, rng: &mut Pcg64Mcg) -> Result<(), PredictError> {
    let data = varmap
        .data()
        .lock()
        // Only this thread holds the map; a poisoned lock still holds valid tensors.
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    for name in names {
        let var: &Var = &data[name];
        // Both the GRU and the head have `hidden` as their fan.
        let bound = 1.0 / (hidden as f64).sqrt();
        let count = var.elem_count();
        let values: Vec<f32> = (0..count)
            .map(|_| rng.random_range(-bound..bound) as f32)
            .collect();
        var.set(&Tensor::from_vec(values, var.shape(), var.device())?)?;
    }
    Ok(())
}

/// The mean displacement per frame over the history, in the local frame: the
/// constant-velocity step the network corrects.
fn mean_step(frame: &LocalFrame, history: &[Point]) -> Point {
    let n = (history.len() - 1) as f64;
    let total = frame
        .displacements(history)
        .fold(Point::default(), Point::plus);
    total.scaled(1.0 / n)
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl Predictor for Gru {
    fn kind(&self) -> crate::PredictorKind {
        crate::PredictorKind::Gru
    }

    fn history_len(&self) -> usize {
        self.history_len
    }

    fn horizon(&self) -> usize {
        self.horizon
    }

    fn predict_into(&self, history: &[Point], out: &mut Vec<Point>) -> Result<(), PredictError> {
        check_history(history, self.history_len)?;
        let frame = LocalFrame::of(history);
        let hd = self.hidden;
        let mut h = vec![0.0; hd];
        let mut next = vec![0.0; hd];
        for d in frame.displacements(history) {
            let x = [d.x_m / self.input_scale, d.y_m / self.input_scale];
            let gate = |row: usize, h: &[f64]| -> (f64, f64) {
                let wi = &self.w_ih[row * 2..row * 2 + 2];
                let input = wi[0] * x[0] + wi[1] * x[1] + self.b_ih[row];
                let wh = &self.w_hh[row * hd..(row + 1) * hd];
                let recurrent = wh.iter().zip(h).map(|(w, v)| w * v).sum::<f64>() + self.b_hh[row];
                (input, recurrent)
            };
            for j in 0..hd {
                let (ri, rh) = gate(j, &h);
                let (zi, zh) = gate(hd + j, &h);
                let (ni, nh) = gate(2 * hd + j, &h);
                let r = sigmoid(ri + rh);
                let z = sigmoid(zi + zh);
                let n = (ni + r * nh).tanh();
                next[j] = z * h[j] + (1.0 - z) * n;
            }
            std::mem::swap(&mut h, &mut next);
        }
        out.clear();
        let v = mean_step(&frame, history);
        for k in 0..self.horizon {
            let row = |r: usize| {
                self.head_w[r * hd..(r + 1) * hd]
                    .iter()
                    .zip(&h)
                    .map(|(w, v)| w * v)
                    .sum::<f64>()
                    + self.head_b[r]
            };
            let l = Point::new(row(2 * k), row(2 * k + 1)).scaled(self.output_scale);
            out.push(frame.to_world(l.plus(v.scaled((k + 1) as f64))));
        }
        Ok(())
    }
}
