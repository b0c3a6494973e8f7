//! The embedded interpreter: started once, given the environment's `site-packages` (an embedded
//! interpreter does not read a venv's `pyvenv.cfg`) and the project's own modules from
//! `python/`, compiled into the binary so it always runs the engine code it was built with.

use std::ffi::CString;
use std::sync::OnceLock;

use pyo3::prelude::*;
use pyo3::types::PyModule;

use super::EngineError;
use super::python_env::PythonEnvironment;

/// The project's Python modules: (module name, source).
const MODULES: &[(&str, &str)] = &[
    (
        "drake_kinematics",
        include_str!("../../python/drake_kinematics.py"),
    ),
    ("mujoco_sim", include_str!("../../python/mujoco_sim.py")),
    ("drake_nlp", include_str!("../../python/drake_nlp.py")),
    ("replay", include_str!("../../python/replay.py")),
    ("dataset_hdf5", include_str!("../../python/dataset_hdf5.py")),
    (
        "diffusion_reference",
        include_str!("../../python/diffusion_reference.py"),
    ),
    (
        "franka_kitchen",
        include_str!("../../python/franka_kitchen.py"),
    ),
    (
        "bench_diffusion",
        include_str!("../../python/bench_diffusion.py"),
    ),
];

static STARTED: OnceLock<Result<PythonEnvironment, String>> = OnceLock::new();

/// The environment the interpreter runs in, starting the interpreter on the first call.
pub fn environment() -> Result<&'static PythonEnvironment, EngineError> {
    STARTED
        .get_or_init(|| start().map_err(|error| error.to_string()))
        .as_ref()
        .map_err(|message| EngineError::Environment(message.clone()))
}

/// Runs `body` with the interpreter attached; a raised exception becomes
/// [`EngineError::Python`] naming `call`, with the traceback. The one place a `PyErr` is mapped.
pub fn with_python<R>(
    call: &str,
    body: impl for<'py> FnOnce(Python<'py>) -> PyResult<R>,
) -> Result<R, EngineError> {
    environment()?;
    Python::attach(|py| body(py).map_err(|error| python_error(py, call, error)))
}

/// An imported module of ours or of the environment.
pub fn import<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyModule>> {
    PyModule::import(py, name)
}

fn start() -> Result<PythonEnvironment, EngineError> {
    let environment = PythonEnvironment::locate()?;
    Python::initialize();
    Python::attach(|py| -> Result<(), EngineError> {
        let info = py.version_info();
        let wanted = format!("{}.{}", info.major, info.minor);
        if !environment.version.starts_with(&format!("{wanted}.")) {
            return Err(EngineError::Environment(format!(
                "{} is Python {}, but this binary embeds Python {wanted}: point LEGIBLE_PYTHON \
                 at a {wanted} interpreter",
                environment.python.display(),
                environment.version
            )));
        }
        let site = PyModule::import(py, "site").map_err(|e| python_error(py, "import site", e))?;
        for folder in &environment.site_packages {
            site.call_method1("addsitedir", (folder.to_string_lossy().as_ref(),))
                .map_err(|e| python_error(py, "site.addsitedir", e))?;
        }
        let modules = PyModule::import(py, "sys")
            .and_then(|sys| sys.getattr("modules"))
            .map_err(|e| python_error(py, "sys.modules", e))?;
        for (name, source) in MODULES {
            let module = compile_module(py, name, source)
                .map_err(|e| python_error(py, &format!("loading python/{name}.py"), e))?;
            modules
                .set_item(*name, module)
                .map_err(|e| python_error(py, "sys.modules", e))?;
        }
        Ok(())
    })?;
    Ok(environment)
}

fn compile_module<'py>(
    py: Python<'py>,
    name: &str,
    source: &str,
) -> PyResult<Bound<'py, PyModule>> {
    let text = |s: &str| CString::new(s).expect("module names and sources have no NUL byte");
    PyModule::from_code(
        py,
        &text(source),
        &text(&format!("python/{name}.py")),
        &text(name),
    )
}

/// Formats the exception with its traceback, as Python would print it.
fn python_error(py: Python<'_>, call: &str, error: PyErr) -> EngineError {
    // Our modules' refusals of bad files (`DatasetError`, `SceneError`) are messages for the
    // user, each naming the file and the place: no traceback.
    let kind = error
        .get_type(py)
        .name()
        .map(|name| name.to_string())
        .unwrap_or_default();
    if kind == "DatasetError" || kind == "SceneError" {
        return EngineError::Data(error.value(py).to_string());
    }
    let traceback = error
        .traceback(py)
        .and_then(|traceback| traceback.format().ok())
        .unwrap_or_default();
    EngineError::Python {
        call: call.to_string(),
        message: format!("{traceback}{error}"),
    }
}
