//! The layers every learned method builds on, named as PyTorch names them so that a
//! `state_dict` loads by name: `nn.Linear` (IBC's MLP, minGPT, the U-Net's condition
//! encoders), and the seeded uniform draw every layer starts from.
//!
//! Weights start as PyTorch's defaults do, U(−1/√fan_in, 1/√fan_in) for weights and biases,
//! but drawn from the seeded generator passed in, not from libtorch's global one.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use tch::{Tensor, nn};

/// A parameter of `dims` drawn from U(−bound, bound).
pub fn uniform(
    path: &nn::Path,
    name: &str,
    dims: &[i64],
    bound: f64,
    rng: &mut ChaCha8Rng,
) -> Tensor {
    let count: i64 = dims.iter().product();
    let values: Vec<f64> = (0..count)
        .map(|_| rng.random_range(-bound..bound))
        .collect();
    let initial = Tensor::from_slice(&values)
        .reshape(dims)
        .to_kind(path.kind());
    path.var_copy(name, &initial)
}

/// `nn.Linear`: y = x Wᵀ + b.
#[derive(Debug)]
pub struct Linear {
    weight: Tensor,
    bias: Option<Tensor>,
}

impl Linear {
    /// PyTorch's default initialization.
    pub fn new(path: &nn::Path, inputs: i64, outputs: i64, rng: &mut ChaCha8Rng) -> Self {
        let bound = 1.0 / (inputs as f64).sqrt();
        Self {
            weight: uniform(path, "weight", &[outputs, inputs], bound, rng),
            bias: Some(uniform(path, "bias", &[outputs], bound, rng)),
        }
    }

    /// minGPT's initialization: weights N(0, std²), biases zero (or none).
    pub fn normal(
        path: &nn::Path,
        [inputs, outputs]: [i64; 2],
        std: f64,
        bias: bool,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let weight =
            crate::learning::random::gaussian(rng, &[outputs, inputs], path.kind(), path.device());
        Self {
            weight: path.var_copy("weight", &(weight * std)),
            bias: bias.then(|| path.zeros("bias", &[outputs])),
        }
    }

    pub fn forward(&self, x: &Tensor) -> Tensor {
        x.linear(&self.weight, self.bias.as_ref())
    }
}
