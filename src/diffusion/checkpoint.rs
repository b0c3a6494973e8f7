//! `checkpoint.safetensors`, the diffusion network's checkpoint: the layout of
//! `crate::learning::checkpoint` with
//!
//! ```text
//! meta.json                           U8     UTF-8 JSON: CheckpointMeta (settings, shapes, split, step)
//! ema.<state_dict name>               F32    the EMA weights: what sampling uses
//! history.validation                  F64    (n, 2) step, validation loss
//! ```
//!
//! `<state_dict name>` is diffusion_policy's (`down_modules.0.0.blocks.0.block.0.weight`, ...).

use tch::Tensor;

use super::unet::UnetConfig;
use crate::learning::{DatasetRecord, LearningError, TensorFile};
use crate::settings::TrainingSettings;

/// Version of the layout above.
pub const FORMAT: u32 = 1;

/// The file name inside a run folder.
pub const FILE_NAME: &str = "checkpoint.safetensors";

/// What a checkpoint says about itself (`meta.json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CheckpointMeta {
    pub format: u32,
    pub legible_version: String,
    /// The `[training]` settings that produced it.
    pub training: TrainingSettings,
    /// τ_a (`score.action_steps`), which set the windows' end padding.
    pub action_steps: usize,
    pub network: UnetConfig,
    pub observation_dim: usize,
    pub action_dim: usize,
    /// Optimizer steps done.
    pub step: usize,
    pub dataset: DatasetRecord,
}

/// The checkpoint's `meta.json`, parsed.
pub fn read_meta(file: &TensorFile) -> Result<CheckpointMeta, LearningError> {
    let bytes = file.bytes("meta.json").map_err(|_| {
        file.error(
            "no `meta.json`: not a checkpoint written by `legible train` (a bare weights \
             file loads with Network::load)"
                .into(),
        )
    })?;
    if let Some(method) = crate::learning::checkpoint::meta_method(&bytes)
        && method != "diffusion"
    {
        return Err(file.error(format!(
            "a checkpoint of {method} (`legible train --method {method}`), not of the \
             diffusion network: evaluate it with --arm {method}"
        )));
    }
    let meta: CheckpointMeta = serde_json::from_slice(&bytes)
        .map_err(|source| file.error(format!("`meta.json` is not a checkpoint's: {source}")))?;
    if meta.format != FORMAT {
        return Err(file.error(format!(
            "checkpoint format {}, this build reads format {FORMAT}",
            meta.format
        )));
    }
    Ok(meta)
}

/// `meta.json` as a U8 tensor.
pub fn meta_tensor(meta: &CheckpointMeta) -> Tensor {
    let text = serde_json::to_vec_pretty(meta).expect("the meta serializes");
    Tensor::from_slice(&text)
}
