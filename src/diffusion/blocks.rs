//! The U-Net's building blocks, named as diffusion_policy's `conv1d_components.py` and
//! `conditional_unet1d.py` name them, so a PyTorch `state_dict` loads by name. Tensors are
//! channels-first, (B, C, T).
//!
//! Weights start as PyTorch's defaults do (`crate::learning::layers::uniform`; GroupNorm:
//! ones and zeros), drawn from the seeded generator passed in.

use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor, nn};

use crate::learning::layers::{Linear, uniform};

/// `nn.Conv1d` with a bias; `padding` on both sides.
#[derive(Debug)]
pub struct Conv1d {
    weight: Tensor,
    bias: Tensor,
    stride: i64,
    padding: i64,
}

impl Conv1d {
    pub fn new(
        path: &nn::Path,
        [inputs, outputs, kernel]: [i64; 3],
        stride: i64,
        padding: i64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let bound = 1.0 / ((inputs * kernel) as f64).sqrt();
        Self {
            weight: uniform(path, "weight", &[outputs, inputs, kernel], bound, rng),
            bias: uniform(path, "bias", &[outputs], bound, rng),
            stride,
            padding,
        }
    }

    pub fn forward(&self, x: &Tensor) -> Tensor {
        x.conv1d(
            &self.weight,
            Some(&self.bias),
            [self.stride],
            [self.padding],
            [1],
            1,
        )
    }
}

/// `Downsample1d`: Conv1d(C, C, 3, stride 2, padding 1), T → T/2.
#[derive(Debug)]
pub struct Downsample1d {
    conv: Conv1d,
}

impl Downsample1d {
    pub fn new(path: &nn::Path, channels: i64, rng: &mut ChaCha8Rng) -> Self {
        Self {
            conv: Conv1d::new(&(path / "conv"), [channels, channels, 3], 2, 1, rng),
        }
    }

    pub fn forward(&self, x: &Tensor) -> Tensor {
        self.conv.forward(x)
    }
}

/// `Upsample1d`: ConvTranspose1d(C, C, 4, stride 2, padding 1), T → 2T. Its weight is
/// (C_in, C_out, 4), so PyTorch's fan-in is C_out · 4.
#[derive(Debug)]
pub struct Upsample1d {
    weight: Tensor,
    bias: Tensor,
}

impl Upsample1d {
    pub fn new(path: &nn::Path, channels: i64, rng: &mut ChaCha8Rng) -> Self {
        let path = path / "conv";
        let bound = 1.0 / ((channels * 4) as f64).sqrt();
        Self {
            weight: uniform(&path, "weight", &[channels, channels, 4], bound, rng),
            bias: uniform(&path, "bias", &[channels], bound, rng),
        }
    }

    pub fn forward(&self, x: &Tensor) -> Tensor {
        x.conv_transpose1d(&self.weight, Some(&self.bias), [2], [1], [0], 1, [1])
    }
}

/// `Conv1dBlock`: Conv1d (same padding) → GroupNorm → Mish, under `block.0` and `block.1`.
#[derive(Debug)]
pub struct Conv1dBlock {
    conv: Conv1d,
    norm_weight: Tensor,
    norm_bias: Tensor,
    groups: i64,
}

impl Conv1dBlock {
    pub fn new(
        path: &nn::Path,
        [inputs, outputs, kernel]: [i64; 3],
        groups: i64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let block = path / "block";
        let norm = &block / "1";
        Self {
            conv: Conv1d::new(
                &(&block / "0"),
                [inputs, outputs, kernel],
                1,
                kernel / 2,
                rng,
            ),
            norm_weight: norm.ones("weight", &[outputs]),
            norm_bias: norm.zeros("bias", &[outputs]),
            groups,
        }
    }

    pub fn forward(&self, x: &Tensor) -> Tensor {
        self.conv
            .forward(x)
            .group_norm(
                self.groups,
                Some(&self.norm_weight),
                Some(&self.norm_bias),
                1e-5,
                false,
            )
            .mish()
    }
}

/// `ConditionalResidualBlock1D` with FiLM (`cond_predict_scale=True`):
/// h = block₀(x); [s, b] = Linear(Mish(c)); h = block₁(s ⊙ h + b); out = h + residual(x),
/// the residual a 1×1 convolution when the channel count changes.
#[derive(Debug)]
pub struct ConditionalResidualBlock1D {
    blocks: [Conv1dBlock; 2],
    cond_encoder: Linear,
    residual_conv: Option<Conv1d>,
    out_channels: i64,
}

impl ConditionalResidualBlock1D {
    pub fn new(
        path: &nn::Path,
        [inputs, outputs]: [i64; 2],
        cond_dim: i64,
        kernel: i64,
        groups: i64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let blocks = path / "blocks";
        let first = Conv1dBlock::new(&(&blocks / "0"), [inputs, outputs, kernel], groups, rng);
        let second = Conv1dBlock::new(&(&blocks / "1"), [outputs, outputs, kernel], groups, rng);
        let cond_encoder = Linear::new(&(path / "cond_encoder" / "1"), cond_dim, 2 * outputs, rng);
        let residual_conv = (inputs != outputs)
            .then(|| Conv1d::new(&(path / "residual_conv"), [inputs, outputs, 1], 1, 0, rng));
        Self {
            blocks: [first, second],
            cond_encoder,
            residual_conv,
            out_channels: outputs,
        }
    }

    /// x (B, C_in, T), cond (B, cond_dim) → (B, C_out, T).
    pub fn forward(&self, x: &Tensor, cond: &Tensor) -> Tensor {
        let out = self.blocks[0].forward(x);
        let film = self.cond_encoder.forward(&cond.mish()).reshape([
            cond.size()[0],
            2,
            self.out_channels,
            1,
        ]);
        let out = film.select(1, 0) * out + film.select(1, 1);
        let out = self.blocks[1].forward(&out);
        match &self.residual_conv {
            Some(conv) => out + conv.forward(x),
            None => out + x,
        }
    }
}

/// `SinusoidalPosEmb`: (B,) diffusion steps → (B, dim), [sin(k fᵢ), cos(k fᵢ)] with
/// fᵢ = exp(−i · ln 10000 / (dim/2 − 1)), i < dim/2.
pub fn sinusoidal_embedding(steps: &Tensor, dim: i64, kind: Kind) -> Tensor {
    let half = dim / 2;
    let scale = (10000f64).ln() / (half - 1) as f64;
    let frequencies: Vec<f64> = (0..half).map(|i| (-(i as f64) * scale).exp()).collect();
    let frequencies = Tensor::from_slice(&frequencies)
        .to_kind(kind)
        .to_device(steps.device());
    let arguments = steps.to_kind(kind).unsqueeze(1) * frequencies.unsqueeze(0);
    Tensor::cat(&[arguments.sin(), arguments.cos()], -1)
}
