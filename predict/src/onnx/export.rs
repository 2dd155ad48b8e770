//! This crate's learned models as ONNX graphs in the convention of
//! [`OnnxPredictor`](super::OnnxPredictor): the agent-centred frame, the model and
//! the way back to positions are all in the graph, so that any ONNX runtime
//! predicts what the model predicts (to float32 rounding).

use std::path::Path;

use prost::Message;

use super::graph::{Dim, Graph, int_attribute, ints_attribute};
use crate::point::MIN_TRAVEL_M;
use crate::{Gru, PredictError, Ridge, SavedModel};

/// The ONNX operator set the exported graphs use.
pub const OPSET: i64 = 13;

/// Writes `model` to `path` as an ONNX file (written whole, then renamed into place).
///
/// # Errors
/// [`PredictError::ModelFile`] when the file cannot be written.
pub fn export(model: &SavedModel, path: &Path) -> Result<(), PredictError> {
    let err = |message: String| PredictError::ModelFile {
        path: path.display().to_string(),
        message,
    };
    let (l_i, l_o, doc, mut graph, output) = match model {
        SavedModel::Ridge(r) => {
            let (g, out) = ridge(r);
            (r.history_len, r.horizon, "oodwatch ridge predictor", g, out)
        }
        SavedModel::Gru(m) => {
            let (g, out) = gru(m);
            (m.history_len, m.horizon, "oodwatch GRU predictor", g, out)
        }
    };
    let output = graph.op("Identity", &[&output], Vec::new());
    let proto = graph.model(
        (
            INPUT,
            &[Dim::Named("batch"), Dim::Fixed(l_i), Dim::Fixed(2)],
        ),
        (
            &output,
            &[Dim::Named("batch"), Dim::Fixed(l_o), Dim::Fixed(2)],
        ),
        &format!(
            "{doc}: input [batch, {l_i}, 2], the history in metres relative to its last \
             position; output [batch, {l_o}, 2], the future positions in the same frame"
        ),
        OPSET,
    );
    let tmp = path.with_extension("onnx.tmp");
    std::fs::write(&tmp, proto.encode_to_vec()).map_err(|e| err(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
}

/// The graph's input.
const INPUT: &str = "history";

/// The agent-centred frame of the input, as [`crate::LocalFrame`] builds it.
struct Frame {
    /// Heading cosine and sine, `[batch, 1, 1]` each.
    cos: String,
    sin: String,
    /// Local-frame displacements between consecutive positions, `[batch, L_I − 1, 2]`.
    local: String,
}

fn mul(g: &mut Graph, a: &str, b: &str) -> String {
    g.binary("Mul", a, b)
}

/// The frame of the input history `[batch, l_i, 2]` (relative to its last position).
fn local_frame(g: &mut Graph, l_i: usize) -> Frame {
    let l = l_i as i64;
    // Travel is last − first, and the last position is the origin.
    let first = g.slice(INPUT, 1, 0, 1);
    let travel = g.op("Neg", &[&first], Vec::new());
    let squares = mul(g, &travel, &travel);
    let axes = g.ints(&[2]);
    let sum = g.op(
        "ReduceSum",
        &[&squares, &axes],
        vec![int_attribute("keepdims", 1)],
    );
    let norm = g.op("Sqrt", &[&sum], Vec::new());
    let min_travel = g.floats(&[], vec![MIN_TRAVEL_M as f32]);
    let moved = g.binary("GreaterOrEqual", &norm, &min_travel);
    let tiny = g.floats(&[], vec![1e-12]);
    let safe = g.binary("Max", &norm, &tiny);
    let unit = g.binary("Div", &travel, &safe);
    let east = g.floats(&[1, 1, 2], vec![1.0, 0.0]);
    let heading = g.op("Where", &[&moved, &unit, &east], Vec::new());
    let cos = g.slice(&heading, 2, 0, 1);
    let sin = g.slice(&heading, 2, 1, 2);
    let later = g.slice(INPUT, 1, 1, l);
    let earlier = g.slice(INPUT, 1, 0, l - 1);
    let d = g.binary("Sub", &later, &earlier);
    let dx = g.slice(&d, 2, 0, 1);
    let dy = g.slice(&d, 2, 1, 2);
    let (cdx, sdy) = (mul(g, &cos, &dx), mul(g, &sin, &dy));
    let lx = g.binary("Add", &cdx, &sdy);
    let (cdy, sdx) = (mul(g, &cos, &dy), mul(g, &sin, &dx));
    let ly = g.binary("Sub", &cdy, &sdx);
    let local = g.concat(&[&lx, &ly], 2);
    Frame { cos, sin, local }
}

/// Local-frame points `[batch, L_O, 2]` back to the input's frame.
fn to_input_frame(g: &mut Graph, frame: &Frame, local: &str) -> String {
    let lx = g.slice(local, 2, 0, 1);
    let ly = g.slice(local, 2, 1, 2);
    let (clx, sly) = (mul(g, &frame.cos, &lx), mul(g, &frame.sin, &ly));
    let x = g.binary("Sub", &clx, &sly);
    let (slx, cly) = (mul(g, &frame.sin, &lx), mul(g, &frame.cos, &ly));
    let y = g.binary("Add", &slx, &cly);
    g.concat(&[&x, &y], 2)
}

/// `rows × cols` row-major `m`, transposed, as float32.
fn transposed(m: &[f64], rows: usize, cols: usize) -> Vec<f32> {
    (0..cols)
        .flat_map(|c| (0..rows).map(move |r| m[r * cols + c] as f32))
        .collect()
}

fn floats(v: &[f64]) -> Vec<f32> {
    v.iter().map(|&x| x as f32).collect()
}

/// Ridge: local displacements times the weights, plus the bias row.
fn ridge(r: &Ridge) -> (Graph, String) {
    let mut g = Graph::default();
    let frame = local_frame(&mut g, r.history_len);
    let p = 2 * (r.history_len - 1);
    let q = 2 * r.horizon;
    let features = g.reshape(&frame.local, &[-1, p as i64]);
    let w = g.floats(&[p, q], floats(&r.weights[..p * q]));
    let bias = g.floats(&[q], floats(&r.weights[p * q..]));
    let product = g.binary("MatMul", &features, &w);
    let flat = g.binary("Add", &product, &bias);
    let local = g.reshape(&flat, &[-1, r.horizon as i64, 2]);
    let out = to_input_frame(&mut g, &frame, &local);
    (g, out)
}

/// GRU: the recurrence unrolled over the `L_I − 1` displacements, the linear
/// head, and the constant-velocity residual.
fn gru(m: &Gru) -> (Graph, String) {
    let mut g = Graph::default();
    let hd = m.hidden;
    let frame = local_frame(&mut g, m.history_len);
    let scale = g.floats(&[], vec![(1.0 / m.input_scale) as f32]);
    let inputs = g.binary("Mul", &frame.local, &scale);
    let w_ih = g.floats(&[2, 3 * hd], transposed(&m.w_ih, 3 * hd, 2));
    let w_hh = g.floats(&[hd, 3 * hd], transposed(&m.w_hh, 3 * hd, hd));
    let b_ih = g.floats(&[3 * hd], floats(&m.b_ih));
    let b_hh = g.floats(&[3 * hd], floats(&m.b_hh));
    // h₀ = 0, shaped [batch, H] through a product with zeros.
    let zeros = g.floats(&[2, hd], vec![0.0; 2 * hd]);
    let first = g.slice(&inputs, 1, 0, 1);
    let first = g.reshape(&first, &[-1, 2]);
    let mut h = g.binary("MatMul", &first, &zeros);
    let (h1, h2, h3) = (hd as i64, 2 * hd as i64, 3 * hd as i64);
    for t in 0..(m.history_len - 1) as i64 {
        let x = g.slice(&inputs, 1, t, t + 1);
        let x = g.reshape(&x, &[-1, 2]);
        let xi = g.binary("MatMul", &x, &w_ih);
        let gi = g.binary("Add", &xi, &b_ih);
        let hh = g.binary("MatMul", &h, &w_hh);
        let gh = g.binary("Add", &hh, &b_hh);
        let gate = |g: &mut Graph, from: i64, to: i64| {
            let a = g.slice(&gi, 1, from, to);
            let b = g.slice(&gh, 1, from, to);
            (a, b)
        };
        let (ri, rh) = gate(&mut g, 0, h1);
        let r_sum = g.binary("Add", &ri, &rh);
        let r = g.op("Sigmoid", &[&r_sum], Vec::new());
        let (zi, zh) = gate(&mut g, h1, h2);
        let z_sum = g.binary("Add", &zi, &zh);
        let z = g.op("Sigmoid", &[&z_sum], Vec::new());
        let (ni, nh) = gate(&mut g, h2, h3);
        let reset = mul(&mut g, &r, &nh);
        let n_sum = g.binary("Add", &ni, &reset);
        let n = g.op("Tanh", &[&n_sum], Vec::new());
        // h = z h + (1 − z) n = n + z (h − n)
        let diff = g.binary("Sub", &h, &n);
        let kept = mul(&mut g, &z, &diff);
        h = g.binary("Add", &n, &kept);
    }
    let head_w = g.floats(
        &[hd, 2 * m.horizon],
        transposed(&m.head_w, 2 * m.horizon, hd),
    );
    let head_b = g.floats(&[2 * m.horizon], floats(&m.head_b));
    let head = g.binary("MatMul", &h, &head_w);
    let head = g.binary("Add", &head, &head_b);
    let out_scale = g.floats(&[], vec![m.output_scale as f32]);
    let head = g.binary("Mul", &head, &out_scale);
    let residual = g.reshape(&head, &[-1, m.horizon as i64, 2]);
    // Plus the mean local displacement times k + 1 for future frame k.
    let mean_step = g.op(
        "ReduceMean",
        &[&frame.local],
        vec![ints_attribute("axes", &[1]), int_attribute("keepdims", 1)],
    );
    let steps = g.floats(
        &[1, m.horizon, 1],
        (1..=m.horizon).map(|k| k as f32).collect(),
    );
    let drift = mul(&mut g, &mean_step, &steps);
    let local = g.binary("Add", &residual, &drift);
    let out = to_input_frame(&mut g, &frame, &local);
    (g, out)
}
