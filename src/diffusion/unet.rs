//! Diffusion Policy's `ConditionalUnet1D` (Chi et al. 2023,
//! `diffusion_policy/model/diffusion/conditional_unet1d.py`) with a global condition and FiLM.
//!
//! ```text
//! k ─► SinusoidalPosEmb ─► Linear(d, 4d) ─► Mish ─► Linear(4d, d) ─┐
//!                                                global condition ─┴► c = [emb(k), cond]
//! x (B, T, D_a) ─► (B, D_a, T) ─► down levels: 2 residual blocks(c), Downsample (not the last)
//!                               ─► 2 mid residual blocks(c)
//!                               ─► up levels: concat skip, 2 residual blocks(c), Upsample
//!                               ─► Conv1dBlock ─► 1×1 Conv1d ─► (B, T, D_a)
//! ```
//!
//! Parameter names are the upstream `state_dict`'s (`diffusion_step_encoder.1.weight`,
//! `down_modules.0.0.blocks.0.block.0.weight`, `mid_modules.1.cond_encoder.1.bias`,
//! `up_modules.0.2.conv.weight`, `final_conv.1.weight`, ...), so PyTorch weights load by name.
//! Two upstream details kept on purpose: every up level upsamples, and the final block's
//! GroupNorm has 8 groups whatever `n_groups` is.

use rand_chacha::ChaCha8Rng;
use tch::{Tensor, nn};

use super::blocks::{
    ConditionalResidualBlock1D, Conv1d, Conv1dBlock, Downsample1d, Upsample1d, sinusoidal_embedding,
};
use crate::learning::layers::Linear;

/// The network's shape.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct UnetConfig {
    /// D_a, channels of the denoised sequence.
    pub input_dim: i64,
    /// Width of the global condition.
    pub global_cond_dim: i64,
    pub diffusion_step_embed_dim: i64,
    pub down_dims: Vec<i64>,
    pub kernel_size: i64,
    pub n_groups: i64,
}

impl UnetConfig {
    /// Floating-point operations of one forward pass over `batch` sequences of `horizon` steps:
    /// two a multiply-add of every convolution (a Conv1d's C_in·C_out·k at each output
    /// position, the Upsample's ConvTranspose1d's at each input position) and of every Linear
    /// (the step encoder's and each block's FiLM encoder, once a sequence), as PyTorch's
    /// `torch.utils.flop_counter` counts them. GroupNorm, Mish, FiLM's scale and shift and the
    /// residual sums, a few operations an element, are left out. Lengths follow the layers:
    /// Downsample1d (k 3, stride 2, padding 1) makes ⌈L/2⌉, Upsample1d 2L.
    pub fn forward_flops(&self, batch: i64, horizon: i64) -> f64 {
        let batch = batch as f64;
        let conv = |inputs: i64, outputs: i64, kernel: i64, positions: i64| {
            2.0 * batch * (inputs * outputs * kernel * positions) as f64
        };
        let linear = |inputs: i64, outputs: i64| 2.0 * batch * (inputs * outputs) as f64;
        let (kernel, dsed) = (self.kernel_size, self.diffusion_step_embed_dim);
        let cond_dim = dsed + self.global_cond_dim;
        // ConditionalResidualBlock1D: two Conv1dBlocks, the FiLM Linear, a 1×1 residual conv
        // where the width changes.
        let block = |inputs: i64, outputs: i64, length: i64| {
            conv(inputs, outputs, kernel, length)
                + conv(outputs, outputs, kernel, length)
                + linear(cond_dim, 2 * outputs)
                + if inputs == outputs {
                    0.0
                } else {
                    conv(inputs, outputs, 1, length)
                }
        };
        let mut flops = linear(dsed, 4 * dsed) + linear(4 * dsed, dsed);
        let mut all_dims = vec![self.input_dim];
        all_dims.extend(&self.down_dims);
        let in_out: Vec<(i64, i64)> = all_dims.windows(2).map(|w| (w[0], w[1])).collect();
        let mut length = horizon;
        for (index, &(dim_in, dim_out)) in in_out.iter().enumerate() {
            flops += block(dim_in, dim_out, length) + block(dim_out, dim_out, length);
            if index + 1 < in_out.len() {
                length = (length + 1) / 2;
                flops += conv(dim_out, dim_out, 3, length);
            }
        }
        let mid_dim = *all_dims.last().expect("at least the input width");
        flops += 2.0 * block(mid_dim, mid_dim, length);
        for &(dim_in, dim_out) in in_out[1..].iter().rev() {
            flops += block(2 * dim_out, dim_in, length) + block(dim_in, dim_in, length);
            flops += conv(dim_in, dim_in, 4, length);
            length *= 2;
        }
        let start_dim = self.down_dims[0];
        flops
            + conv(start_dim, start_dim, kernel, length)
            + conv(start_dim, self.input_dim, 1, length)
    }

    /// Floating-point operations of one training step: the forward and a backward of twice
    /// its count (each layer's gradients of its input and of its weights), the usual
    /// three-forward count; AdamW's few operations a parameter are left out.
    pub fn training_step_flops(&self, batch: i64, horizon: i64) -> f64 {
        3.0 * self.forward_flops(batch, horizon)
    }
}

/// The final Conv1dBlock's GroupNorm groups, fixed upstream.
const FINAL_GROUPS: i64 = 8;

#[derive(Debug)]
struct Level {
    first: ConditionalResidualBlock1D,
    second: ConditionalResidualBlock1D,
    /// Downsample on the way down, Upsample on the way up; `None` for the deepest down level.
    resample: Option<Resample>,
}

#[derive(Debug)]
enum Resample {
    Down(Downsample1d),
    Up(Upsample1d),
}

/// ConditionalUnet1D. Forward: sample (B, T, D_a), diffusion steps (B,) int64, global
/// condition (B, C) → predicted noise (B, T, D_a).
#[derive(Debug)]
pub struct ConditionalUnet1D {
    config: UnetConfig,
    step_linear_in: Linear,
    step_linear_out: Linear,
    down: Vec<Level>,
    mid: [ConditionalResidualBlock1D; 2],
    up: Vec<Level>,
    final_block: Conv1dBlock,
    final_conv: Conv1d,
}

impl ConditionalUnet1D {
    /// Creates the parameters under `path` (the root for upstream names), drawing their
    /// initial values from `rng`.
    pub fn new(path: &nn::Path, config: &UnetConfig, rng: &mut ChaCha8Rng) -> Self {
        let dsed = config.diffusion_step_embed_dim;
        let cond_dim = dsed + config.global_cond_dim;
        let (kernel, groups) = (config.kernel_size, config.n_groups);
        let block = |path: nn::Path, inputs: i64, outputs: i64, rng: &mut ChaCha8Rng| {
            ConditionalResidualBlock1D::new(&path, [inputs, outputs], cond_dim, kernel, groups, rng)
        };
        let step = path / "diffusion_step_encoder";
        let step_linear_in = Linear::new(&(&step / "1"), dsed, 4 * dsed, rng);
        let step_linear_out = Linear::new(&(&step / "3"), 4 * dsed, dsed, rng);

        let mut all_dims = vec![config.input_dim];
        all_dims.extend(&config.down_dims);
        let in_out: Vec<(i64, i64)> = all_dims.windows(2).map(|w| (w[0], w[1])).collect();
        let mid_dim = *all_dims.last().expect("at least the input width");

        // Upstream's construction order (step encoder, mid, down, up, final).
        let mid = [
            block(path / "mid_modules" / "0", mid_dim, mid_dim, rng),
            block(path / "mid_modules" / "1", mid_dim, mid_dim, rng),
        ];
        let mut down = Vec::new();
        for (index, &(dim_in, dim_out)) in in_out.iter().enumerate() {
            let level = path / "down_modules" / index;
            let last = index + 1 == in_out.len();
            down.push(Level {
                first: block(&level / "0", dim_in, dim_out, rng),
                second: block(&level / "1", dim_out, dim_out, rng),
                resample: (!last)
                    .then(|| Resample::Down(Downsample1d::new(&(&level / "2"), dim_out, rng))),
            });
        }
        let mut up = Vec::new();
        for (index, &(dim_in, dim_out)) in in_out[1..].iter().rev().enumerate() {
            let level = path / "up_modules" / index;
            up.push(Level {
                first: block(&level / "0", 2 * dim_out, dim_in, rng),
                second: block(&level / "1", dim_in, dim_in, rng),
                resample: Some(Resample::Up(Upsample1d::new(&(&level / "2"), dim_in, rng))),
            });
        }
        let start_dim = config.down_dims[0];
        let final_block = Conv1dBlock::new(
            &(path / "final_conv" / "0"),
            [start_dim, start_dim, kernel],
            FINAL_GROUPS,
            rng,
        );
        let final_conv = Conv1d::new(
            &(path / "final_conv" / "1"),
            [start_dim, config.input_dim, 1],
            1,
            0,
            rng,
        );
        Self {
            config: config.clone(),
            step_linear_in,
            step_linear_out,
            down,
            mid,
            up,
            final_block,
            final_conv,
        }
    }

    pub fn config(&self) -> &UnetConfig {
        &self.config
    }

    /// sample (B, T, D_a), steps (B,) int64, global_cond (B, C) → (B, T, D_a).
    pub fn forward(&self, sample: &Tensor, steps: &Tensor, global_cond: &Tensor) -> Tensor {
        let kind = sample.kind();
        let embedding = sinusoidal_embedding(steps, self.config.diffusion_step_embed_dim, kind);
        let embedding = self
            .step_linear_out
            .forward(&self.step_linear_in.forward(&embedding).mish());
        let feature = Tensor::cat(&[embedding, global_cond.shallow_clone()], -1);

        let mut x = sample.transpose(1, 2);
        let mut skips = Vec::with_capacity(self.down.len());
        for level in &self.down {
            x = level
                .second
                .forward(&level.first.forward(&x, &feature), &feature);
            skips.push(x.shallow_clone());
            if let Some(Resample::Down(downsample)) = &level.resample {
                x = downsample.forward(&x);
            }
        }
        for block in &self.mid {
            x = block.forward(&x, &feature);
        }
        for level in &self.up {
            let skip = skips.pop().expect("one skip per up level");
            x = Tensor::cat(&[x, skip], 1);
            x = level
                .second
                .forward(&level.first.forward(&x, &feature), &feature);
            if let Some(Resample::Up(upsample)) = &level.resample {
                x = upsample.forward(&x);
            }
        }
        self.final_conv
            .forward(&self.final_block.forward(&x))
            .transpose(1, 2)
    }
}
