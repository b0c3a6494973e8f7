//! The one error type of the learned arms' core.

use std::path::PathBuf;

use crate::engine::EngineError;
use crate::files::WriteError;

/// Training, loading or sampling could not go on. Every message names the file, the tensor or
/// the argument at fault.
#[derive(Debug, thiserror::Error)]
pub enum LearningError {
    /// A checkpoint or weights file that cannot be used.
    #[error("{}: {message}", path.display())]
    Checkpoint { path: PathBuf, message: String },
    /// A dataset that cannot be trained on.
    #[error("{}: {message}", path.display())]
    Dataset { path: PathBuf, message: String },
    /// A caller passed arrays of the wrong shape or settings that cannot work.
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("libtorch: {0}")]
    Torch(#[from] tch::TchError),
}
