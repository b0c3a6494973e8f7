//! A [`ConditionalUnet1D`] with its own parameter store, its parameters listed by name in a
//! fixed (sorted) order: what the optimizer, the EMA and checkpoints walk over.

use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, Tensor};

use super::unet::{ConditionalUnet1D, UnetConfig};
use crate::learning::TensorFile;
use crate::learning::error::LearningError;
use crate::learning::parameters::Parameters;
pub use crate::learning::parameters::for_file;

/// A network and its named parameters.
#[derive(Debug)]
pub struct Network {
    parameters: Parameters,
    unet: ConditionalUnet1D,
}

impl Network {
    /// A network of `config` on `device` with parameters of `kind`, initialized from `rng`.
    pub fn new(config: &UnetConfig, device: Device, kind: Kind, rng: &mut ChaCha8Rng) -> Self {
        let store = Parameters::store(device, kind);
        let unet = ConditionalUnet1D::new(&store.root(), config, rng);
        Self {
            parameters: Parameters::of(store),
            unet,
        }
    }

    pub fn config(&self) -> &UnetConfig {
        self.unet.config()
    }

    pub fn device(&self) -> Device {
        self.parameters.device()
    }

    pub fn kind(&self) -> Kind {
        self.parameters.kind()
    }

    /// (name, tensor), sorted by the upstream `state_dict` name.
    pub fn parameters(&self) -> &[(String, Tensor)] {
        self.parameters.named()
    }

    /// The parameter tensors alone, in [`Network::parameters`]' order.
    pub fn tensors(&self) -> Vec<Tensor> {
        self.parameters.tensors()
    }

    /// Total number of scalar parameters.
    pub fn parameter_count(&self) -> usize {
        self.parameters.count()
    }

    /// sample (B, T, D_a), diffusion steps (B,) int64, global condition (B, C) → (B, T, D_a).
    pub fn forward(&self, sample: &Tensor, steps: &Tensor, global_cond: &Tensor) -> Tensor {
        self.unet.forward(sample, steps, global_cond)
    }

    /// Copies every parameter from the tensors `prefix` + name of `file` ([`Parameters::load`]).
    pub fn load(&self, file: &TensorFile, prefix: &str) -> Result<(), LearningError> {
        self.parameters.load(file, prefix)
    }

    /// The parameters as CPU tensors named `prefix` + name, for a file.
    pub fn named_for_file(&self, prefix: &str) -> Vec<(String, Tensor)> {
        self.parameters.named_for_file(prefix)
    }

    /// Copies `other`'s parameters into this network (same config).
    pub fn copy_from(&self, other: &Network) {
        self.parameters.copy_from(&other.parameters);
    }

    /// Stops tracking gradients (for a network that is only evaluated).
    pub fn freeze(&mut self) {
        self.parameters.freeze();
    }
}
