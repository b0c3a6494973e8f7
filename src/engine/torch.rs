//! libtorch through `tch`, linked to the environment's torch wheel (`LIBTORCH_USE_PYTORCH`,
//! rpath from `build.rs`): what `legible doctor` checks before the learned arms need it.

use tch::{Device, Kind, Tensor};

use super::EngineError;

/// What this process's libtorch offers.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TorchInfo {
    /// Whether a CUDA device is usable (the learned arms then train there).
    pub cuda: bool,
    /// The CUDA devices libtorch sees (0 without a GPU, or without `libtorch_cuda` loaded).
    pub cuda_devices: i64,
    /// Intra-op CPU threads libtorch will use.
    pub cpu_threads: i32,
    /// Inter-op CPU threads.
    pub interop_threads: i32,
}

/// Runs a small matrix product on the CPU and checks its value, so a broken link or a missing
/// library shows here rather than in the middle of training.
pub fn check() -> Result<TorchInfo, EngineError> {
    let a = Tensor::from_slice(&[1.0f64, 2.0, 3.0, 4.0]).reshape([2, 2]);
    let product = a.matmul(&a.transpose(0, 1)).to_kind(Kind::Double);
    let values: Vec<f64> = Vec::<f64>::try_from(product.flatten(0, -1))
        .map_err(|error| EngineError::Torch(error.to_string()))?;
    // [[1,2],[3,4]]·[[1,3],[2,4]] = [[5,11],[11,25]]
    if values != [5.0, 11.0, 11.0, 25.0] {
        return Err(EngineError::Torch(format!("2×2 product gave {values:?}")));
    }
    Ok(TorchInfo {
        cuda: tch::Cuda::is_available() && Device::cuda_if_available().is_cuda(),
        cuda_devices: tch::Cuda::device_count(),
        cpu_threads: tch::get_num_threads(),
        interop_threads: tch::get_num_interop_threads(),
    })
}
