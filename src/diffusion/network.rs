//! A [`ConditionalUnet1D`] with its own parameter store, its parameters listed by name in a
//! fixed (sorted) order: what the optimizer, the EMA and checkpoints walk over.

use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, Tensor, nn};

use super::checkpoint::TensorFile;
use super::error::DiffusionError;
use super::unet::{ConditionalUnet1D, UnetConfig};

/// A network and its named parameters.
#[derive(Debug)]
pub struct Network {
    store: nn::VarStore,
    unet: ConditionalUnet1D,
    parameters: Vec<(String, Tensor)>,
}

impl Network {
    /// A network of `config` on `device` with parameters of `kind`, initialized from `rng`.
    pub fn new(config: &UnetConfig, device: Device, kind: Kind, rng: &mut ChaCha8Rng) -> Self {
        let mut store = nn::VarStore::new(device);
        store.set_kind(kind);
        let unet = ConditionalUnet1D::new(&store.root(), config, rng);
        let mut parameters: Vec<(String, Tensor)> = store.variables().into_iter().collect();
        parameters.sort_by(|a, b| a.0.cmp(&b.0));
        Self {
            store,
            unet,
            parameters,
        }
    }

    pub fn config(&self) -> &UnetConfig {
        self.unet.config()
    }

    pub fn device(&self) -> Device {
        self.store.device()
    }

    pub fn kind(&self) -> Kind {
        self.store.kind()
    }

    /// (name, tensor), sorted by the upstream `state_dict` name.
    pub fn parameters(&self) -> &[(String, Tensor)] {
        &self.parameters
    }

    /// The parameter tensors alone, in [`Network::parameters`]' order.
    pub fn tensors(&self) -> Vec<Tensor> {
        self.parameters
            .iter()
            .map(|(_, tensor)| tensor.shallow_clone())
            .collect()
    }

    /// Total number of scalar parameters.
    pub fn parameter_count(&self) -> usize {
        self.parameters
            .iter()
            .map(|(_, tensor)| tensor.numel())
            .sum()
    }

    /// sample (B, T, D_a), diffusion steps (B,) int64, global condition (B, C) → (B, T, D_a).
    pub fn forward(&self, sample: &Tensor, steps: &Tensor, global_cond: &Tensor) -> Tensor {
        self.unet.forward(sample, steps, global_cond)
    }

    /// Copies every parameter from the tensors `prefix` + name of `file`. Fails naming the
    /// tensor when one is missing, has another shape, or is left over under `prefix` (a file
    /// of another network).
    pub fn load(&self, file: &TensorFile, prefix: &str) -> Result<(), DiffusionError> {
        for (name, parameter) in &self.parameters {
            let key = format!("{prefix}{name}");
            let stored = file.tensor(&key)?;
            if stored.size() != parameter.size() {
                return Err(file.error(format!(
                    "tensor `{key}` has shape {:?}, the network expects {:?}: the file holds \
                     another network shape",
                    stored.size(),
                    parameter.size()
                )));
            }
            tch::no_grad(|| parameter.shallow_clone().copy_(stored));
        }
        let expected: std::collections::BTreeSet<String> = self
            .parameters
            .iter()
            .map(|(name, _)| format!("{prefix}{name}"))
            .collect();
        if let Some(extra) = file
            .names()
            .find(|name| name.starts_with(prefix) && !expected.contains(*name))
        {
            return Err(file.error(format!(
                "tensor `{extra}` belongs to no parameter of this network: the file holds \
                 another network shape"
            )));
        }
        Ok(())
    }

    /// The parameters as CPU tensors named `prefix` + name, for a file.
    pub fn named_for_file(&self, prefix: &str) -> Vec<(String, Tensor)> {
        self.parameters
            .iter()
            .map(|(name, tensor)| (format!("{prefix}{name}"), for_file(tensor)))
            .collect()
    }

    /// Copies `other`'s parameters into this network (same config).
    pub fn copy_from(&self, other: &Network) {
        tch::no_grad(|| {
            for ((_, mine), (_, theirs)) in self.parameters.iter().zip(&other.parameters) {
                mine.shallow_clone().copy_(theirs);
            }
        });
    }

    /// Stops tracking gradients (for a network that is only evaluated).
    pub fn freeze(&mut self) {
        self.store.freeze();
    }
}

/// A detached, contiguous CPU copy, as a file stores it.
pub fn for_file(tensor: &Tensor) -> Tensor {
    tensor.detach().to_device(Device::Cpu).contiguous().copy()
}
