//! Finds the Python environment the engines run in, creating it on first use.
//!
//! The interpreter `LEGIBLE_PYTHON` names, used as it is; otherwise the one `python/setup_env.sh`
//! prints: the pinned `python/requirements.txt` installed in a cache folder keyed by the
//! requirements' hash, created on first use (progress on stderr, pip's log named on failure)
//! and found again in milliseconds afterwards. The Makefile builds against the same script's
//! environment, so the binary and the engines use the same torch and libpython.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::EngineError;

const SETUP_SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/python/setup_env.sh");

/// Prints the interpreter's `site-packages` folders, `LIBDIR` and version, one per line.
const QUERY: &str = r#"
import site, sys, sysconfig
print(sysconfig.get_config_var("LIBDIR"))
print(sys.version.split()[0])
for path in site.getsitepackages():
    print(path)
"#;

/// A located Python environment.
#[derive(Debug, Clone)]
pub struct PythonEnvironment {
    /// The interpreter (`.../bin/python`).
    pub python: PathBuf,
    /// Folder of the `libpython` the environment's interpreter uses.
    pub libpython_dir: PathBuf,
    /// `major.minor.micro` of the interpreter.
    pub version: String,
    /// Its `site-packages` folders, added to the embedded interpreter's `sys.path`.
    pub site_packages: Vec<PathBuf>,
}

impl PythonEnvironment {
    /// Locates (and if needed creates) the environment; see the module doc for the order.
    pub fn locate() -> Result<Self, EngineError> {
        let python = match std::env::var_os("LEGIBLE_PYTHON") {
            Some(path) => PathBuf::from(path),
            None => setup()?,
        };
        Self::describe(&python)
    }

    /// Asks `python` for its site-packages, libpython folder and version.
    fn describe(python: &Path) -> Result<Self, EngineError> {
        let output = Command::new(python)
            .args(["-c", QUERY])
            .output()
            .map_err(|error| {
                EngineError::Environment(format!("cannot run {}: {error}", python.display()))
            })?;
        if !output.status.success() {
            return Err(EngineError::Environment(format!(
                "{} failed: {}",
                python.display(),
                String::from_utf8_lossy(&output.stderr)
            )));
        }
        let stdout = String::from_utf8_lossy(&output.stdout);
        let mut lines = stdout.lines();
        let libpython_dir = PathBuf::from(lines.next().unwrap_or_default());
        let version = lines.next().unwrap_or_default().to_string();
        Ok(Self {
            python: python.to_path_buf(),
            libpython_dir,
            version,
            site_packages: lines.map(PathBuf::from).collect(),
        })
    }
}

/// Runs `python/setup_env.sh` (progress on the terminal) and returns the interpreter it printed.
fn setup() -> Result<PathBuf, EngineError> {
    let output = Command::new("bash")
        .arg(SETUP_SCRIPT)
        .stderr(Stdio::inherit())
        .output()
        .map_err(|error| EngineError::Environment(format!("cannot run {SETUP_SCRIPT}: {error}")))?;
    if !output.status.success() {
        return Err(EngineError::Environment(format!(
            "{SETUP_SCRIPT} failed (its message above names pip's log)"
        )));
    }
    Ok(PathBuf::from(
        String::from_utf8_lossy(&output.stdout).trim(),
    ))
}
