//! A module's parameter store: the tensors of a `VarStore` listed by name in a fixed (sorted)
//! order, which is what the optimizer, the EMA and checkpoints walk over. Every learned method
//! (the U-Net, IBC's energy MLP, C-BeT's transformer) keeps its weights in one.

use tch::{Device, Kind, Tensor, nn};

use super::checkpoint::TensorFile;
use super::error::LearningError;

/// A `VarStore` and its named parameters.
#[derive(Debug)]
pub struct Parameters {
    store: nn::VarStore,
    named: Vec<(String, Tensor)>,
}

impl Parameters {
    /// An empty store on `device` whose new parameters are of `kind`: build the module on
    /// `store.root()`, then [`Parameters::of`].
    pub fn store(device: Device, kind: Kind) -> nn::VarStore {
        let mut store = nn::VarStore::new(device);
        store.set_kind(kind);
        store
    }

    /// The parameters a module built on `store` registered, sorted by name.
    pub fn of(store: nn::VarStore) -> Self {
        let mut named: Vec<(String, Tensor)> = store.variables().into_iter().collect();
        named.sort_by(|a, b| a.0.cmp(&b.0));
        Self { store, named }
    }

    pub fn device(&self) -> Device {
        self.store.device()
    }

    pub fn kind(&self) -> Kind {
        self.store.kind()
    }

    /// (name, tensor), sorted by name.
    pub fn named(&self) -> &[(String, Tensor)] {
        &self.named
    }

    /// The tensors alone, in [`Parameters::named`]' order.
    pub fn tensors(&self) -> Vec<Tensor> {
        self.named
            .iter()
            .map(|(_, tensor)| tensor.shallow_clone())
            .collect()
    }

    /// Total number of scalar parameters.
    pub fn count(&self) -> usize {
        self.named.iter().map(|(_, tensor)| tensor.numel()).sum()
    }

    /// Copies every parameter from the tensors `prefix` + name of `file`. Fails naming the
    /// tensor when one is missing, has another shape, or is left over under `prefix` (a file
    /// of another network).
    pub fn load(&self, file: &TensorFile, prefix: &str) -> Result<(), LearningError> {
        for (name, parameter) in &self.named {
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
            .named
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
        self.named
            .iter()
            .map(|(name, tensor)| (format!("{prefix}{name}"), for_file(tensor)))
            .collect()
    }

    /// Copies `other`'s parameters into these (the same module).
    pub fn copy_from(&self, other: &Parameters) {
        tch::no_grad(|| {
            for ((_, mine), (_, theirs)) in self.named.iter().zip(&other.named) {
                mine.shallow_clone().copy_(theirs);
            }
        });
    }

    /// Stops tracking gradients (for a module that is only evaluated).
    pub fn freeze(&mut self) {
        self.store.freeze();
    }

    /// Sets every gradient to zero.
    pub fn zero_grad(&self) {
        for (_, parameter) in &self.named {
            parameter.shallow_clone().zero_grad();
        }
    }
}

/// A detached, contiguous CPU copy, as a file stores it.
pub fn for_file(tensor: &Tensor) -> Tensor {
    tensor.detach().to_device(Device::Cpu).contiguous().copy()
}
