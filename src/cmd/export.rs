//! `oodwatch export`: a learned model file as an ONNX model, in the convention
//! `--predictor onnx:FILE` reads.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use predict::{OnnxPredictor, PredictorKind, SavedModel, export_onnx};

/// Arguments of `export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The kind of model in --model: ridge or gru.
    #[arg(long, value_name = "NAME")]
    predictor: PredictorKind,
    /// The model file (from `oodwatch train`).
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// The ONNX file to write.
    #[arg(long, value_name = "FILE.onnx")]
    out: PathBuf,
}

/// Runs `export`.
pub fn execute(args: ExportArgs) -> anyhow::Result<()> {
    if !matches!(args.predictor, PredictorKind::Ridge | PredictorKind::Gru) {
        bail!(
            "--predictor {}: only the learned models (ridge, gru) have a model file to export",
            args.predictor
        );
    }
    let (saved, _) = SavedModel::load(&args.model)?;
    let native = saved.clone().into_predictor();
    if native.kind() != args.predictor {
        bail!(
            "{} holds a {} model, not {}",
            args.model.display(),
            native.kind(),
            args.predictor
        );
    }
    export_onnx(&saved, &args.out)?;
    // Read it back as `--predictor onnx:FILE` will.
    OnnxPredictor::load(&args.out, native.history_len(), native.horizon())
        .with_context(|| format!("reading back {}", args.out.display()))?;
    println!(
        "wrote {}: the {} model as ONNX (opset {}), input float32 [batch, {}, 2] and output \
         [batch, {}, 2] relative to the last observed position; use it as --predictor onnx:{}",
        args.out.display(),
        args.predictor,
        predict::ONNX_OPSET,
        native.history_len(),
        native.horizon(),
        args.out.display()
    );
    Ok(())
}
