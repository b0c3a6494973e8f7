//! libtorch through `tch`, linked to the environment's torch wheel (`LIBTORCH_USE_PYTORCH`,
//! rpath from `build.rs`): what `legible doctor` checks before the learned arms need it, and
//! the CUDA backend loaded on demand ([`load_cuda`]).

use std::ffi::CStr;
use std::sync::OnceLock;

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
    /// What making a one-element tensor on `cuda:0` gave: `"made"` on a GPU, or libtorch's
    /// reason (its first line). Without a registered CUDA backend the reason is "Could not run
    /// 'aten::empty.memory_format' with arguments from the 'CUDA' backend"; with it, on a
    /// machine without a GPU, that it found no driver or device.
    pub cuda_tensor: String,
}

/// What [`load_cuda`] found, once it has run in this process.
static LOADED: OnceLock<Result<(), String>> = OnceLock::new();

/// [`load_cuda`]'s outcome in this process, or `None` where nothing asked for it (the command
/// cannot use a GPU, or the library is called from elsewhere than the binary).
pub fn cuda_load_outcome() -> Option<Result<(), String>> {
    LOADED.get().cloned()
}

/// The CUDA wheel's backend library, found through the binary's `RPATH` to the wheel's `lib/`.
const LIBTORCH_CUDA: &CStr = c"libtorch_cuda.so";

/// Loads `libtorch_cuda.so` into this process, once, so that libtorch registers its CUDA
/// backend. The binary does not link it (`build.rs`): mapped at start-up it costs every command
/// about 370 MB of resident memory and a quarter of a second, `legible --help` included, where
/// only a GPU run can use it. The binary calls it first thing, before its command runs, for the
/// commands that may put a network on a device (`cli::Cli::may_use_a_gpu`): it must come
/// before anything in the process asks libtorch about CUDA, because libtorch looks its CUDA
/// hooks up once, on the first such question, and keeps the answer (loaded later, the library
/// leaves a half-registered backend: "Cannot initialize CUDA without ATen_cuda library").
///
/// `Err` names the loader's reason where the library is absent (a CPU-only wheel) or does not
/// load; libtorch then has no CUDA backend and every device is the CPU, which is the right
/// outcome on a machine without one, so callers go on.
pub fn load_cuda() -> Result<(), String> {
    LOADED
        .get_or_init(|| {
            // SAFETY: dlopen with a NUL-terminated name; the handle is never closed, so the
            // library (and the backend it registers) lives as long as the process. dlerror's
            // string is copied at once, before any other dl call.
            unsafe {
                let handle =
                    libc::dlopen(LIBTORCH_CUDA.as_ptr(), libc::RTLD_NOW | libc::RTLD_GLOBAL);
                if handle.is_null() {
                    let reason = libc::dlerror();
                    Err(if reason.is_null() {
                        "dlopen(libtorch_cuda.so) failed".to_string()
                    } else {
                        CStr::from_ptr(reason).to_string_lossy().into_owned()
                    })
                } else {
                    Ok(())
                }
            }
        })
        .clone()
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
        cuda_tensor: match Tensor::f_zeros([1], (Kind::Float, Device::Cuda(0))) {
            Ok(_) => "made".into(),
            Err(error) => error.to_string().lines().next().unwrap_or_default().into(),
        },
    })
}
