//! What `legible doctor` reports: the environment, the libpython this process really loaded,
//! and whether each engine imports and runs.

use pyo3::prelude::*;

use super::interpreter::{environment, import, with_python};
use super::torch;

/// One engine's state: its version, or why it does not load.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EngineStatus {
    pub name: String,
    pub version: Option<String>,
    pub error: Option<String>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DoctorReport {
    pub python: Option<String>,
    pub python_version: Option<String>,
    /// The `libpython*.so` mapped into this process (from `/proc/self/maps`).
    pub libpython_loaded: Option<String>,
    /// The `libtorch_cpu.so` mapped into this process.
    pub libtorch_loaded: Option<String>,
    /// The `libtorch_cuda.so` mapped into this process (without it libtorch has no CUDA
    /// backend, whatever the machine has). The binary does not link it; it loads it before
    /// `legible doctor` runs, as before every command that may use a GPU ([`torch::load_cuda`]).
    pub libtorch_cuda_loaded: Option<String>,
    /// Why `libtorch_cuda.so` did not load (the loader's message), if it did not: a CPU-only
    /// wheel has none.
    pub libtorch_cuda_error: Option<String>,
    /// libtorch's devices and threads, if it loads.
    pub torch: Option<torch::TorchInfo>,
    /// The OpenMP settings in this process's environment (`OMP_NUM_THREADS`,
    /// `OMP_WAIT_POLICY`), as libtorch's OpenMP read them at start.
    pub openmp: Vec<(String, Option<String>)>,
    pub engines: Vec<EngineStatus>,
}

impl DoctorReport {
    /// Whether every engine loads.
    pub fn healthy(&self) -> bool {
        self.python.is_some() && self.engines.iter().all(|engine| engine.error.is_none())
    }
}

/// Imports each engine (drake, mujoco, torch from Python; libtorch through tch) and reports.
pub fn diagnose() -> DoctorReport {
    // The binary loaded it before the command ran (`torch::load_cuda`), if it did.
    let libtorch_cuda_error = match torch::cuda_load_outcome() {
        Some(outcome) => outcome.err(),
        None => Some("this process did not ask for it".into()),
    };
    let mut report = DoctorReport {
        python: None,
        python_version: None,
        libpython_loaded: None,
        libtorch_loaded: None,
        libtorch_cuda_loaded: None,
        libtorch_cuda_error,
        torch: None,
        openmp: ["OMP_NUM_THREADS", "OMP_WAIT_POLICY"]
            .iter()
            .map(|name| (name.to_string(), std::env::var(name).ok()))
            .collect(),
        engines: Vec::new(),
    };
    match environment() {
        Ok(env) => {
            report.python = Some(env.python.display().to_string());
            report.python_version = Some(env.version.clone());
        }
        Err(error) => {
            report.engines.push(EngineStatus {
                name: "python".into(),
                version: None,
                error: Some(error.to_string()),
            });
            return report;
        }
    }
    for (name, module) in [
        ("drake", "pydrake.multibody.plant"),
        ("mujoco", "mujoco"),
        ("torch (Python)", "torch"),
    ] {
        let distribution = name.split(' ').next().unwrap_or(name);
        let result = with_python(&format!("import {module}"), |py| {
            import(py, module)?;
            import(py, "importlib.metadata")?
                .call_method1("version", (distribution,))?
                .extract::<String>()
        });
        report.engines.push(EngineStatus {
            name: name.into(),
            version: result.as_ref().ok().cloned(),
            error: result.err().map(|error| error.to_string()),
        });
    }
    let libtorch = torch::check();
    report.engines.push(EngineStatus {
        name: "libtorch (tch)".into(),
        version: libtorch
            .as_ref()
            .ok()
            .map(|info| format!("cuda: {}, cpu threads: {}", info.cuda, info.cpu_threads)),
        error: libtorch.as_ref().err().map(|error| error.to_string()),
    });
    report.torch = libtorch.ok();
    report.libpython_loaded = mapped_library("libpython");
    report.libtorch_loaded = mapped_library("libtorch_cpu");
    report.libtorch_cuda_loaded = mapped_library("libtorch_cuda.so");
    report
}

/// The path of the first mapped shared library whose file name starts with `prefix`.
fn mapped_library(prefix: &str) -> Option<String> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    maps.lines()
        .filter_map(|line| line.split_whitespace().nth(5))
        .find(|path| {
            path.rsplit('/')
                .next()
                .is_some_and(|file| file.starts_with(prefix))
        })
        .map(str::to_string)
}
