//! The one error type of the engine bridge.

use std::path::PathBuf;

use super::mjcf::MjcfError;

/// Why an engine call failed. A solver status or a failed rollout is *not* an error: those are
/// values in the caller's results. This type means the bridge itself broke.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The Python environment could not be found or created.
    #[error("Python environment: {0}")]
    Environment(String),
    /// A Python call raised; `message` holds the exception and its traceback.
    #[error("{call} failed in Python:\n{message}")]
    Python { call: String, message: String },
    /// A Python call returned an array of an unexpected shape.
    #[error("{call} returned an array of shape {found:?}, expected {expected}")]
    Shape {
        call: String,
        expected: String,
        found: Vec<usize>,
    },
    /// A dataset file that cannot be read or written, with the reason (naming the file).
    #[error("{0}")]
    Data(String),
    /// A Rust caller passed batches of different lengths.
    #[error("{call}: {message}")]
    Input { call: String, message: String },
    /// The scene file is not one both engines can load.
    #[error(transparent)]
    Mjcf(#[from] MjcfError),
    /// libtorch (tch) failed.
    #[error("libtorch: {0}")]
    Torch(String),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}
