//! Writing result files so that none is ever half-written under its final name: every write
//! goes to a temporary file in the same folder and is renamed into place (atomic on POSIX).

use std::io::Write;
use std::path::{Path, PathBuf};

/// A write that failed, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct WriteError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// Creates the folder `path` and its parents; where a file stands in the way, the error says
/// which (not the system's "File exists").
pub fn create_dir_all(path: &Path) -> Result<(), std::io::Error> {
    std::fs::create_dir_all(path).map_err(|error| {
        match path.ancestors().find(|ancestor| ancestor.is_file()) {
            Some(file) => {
                std::io::Error::other(format!("{} is a file, not a folder", file.display()))
            }
            None => error,
        }
    })
}

/// SHA-256 of `bytes`, as 64 lowercase hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect()
}

/// SHA-256 of the file at `path` ([`sha256_hex`] of its bytes).
pub fn file_sha256(path: &Path) -> std::io::Result<String> {
    Ok(sha256_hex(&std::fs::read(path)?))
}

/// Writes `bytes` to `path` atomically, creating the parent folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let error = |source| WriteError {
        path: path.to_path_buf(),
        source,
    };
    let temporary = temporary_path(path);
    if let Some(parent) = path
        .parent()
        .filter(|parent| !parent.as_os_str().is_empty())
    {
        create_dir_all(parent).map_err(error)?;
    }
    let written = std::fs::File::create(&temporary).and_then(|mut file| {
        file.write_all(bytes)?;
        file.sync_all()
    });
    discard_on_error(&temporary, written).map_err(error)?;
    std::fs::rename(&temporary, path).map_err(error)
}

/// `result`, the temporary file removed first if it is an error (a full disk, a read-only
/// folder): a failed write leaves nothing half-written behind.
pub fn discard_on_error<T, E>(temporary: &Path, result: Result<T, E>) -> Result<T, E> {
    if result.is_err() {
        let _ = std::fs::remove_file(temporary);
    }
    result
}

/// Renames a finished temporary file (see [`temporary_path`]) to `path`.
pub fn commit(temporary: &Path, path: &Path) -> Result<(), WriteError> {
    std::fs::rename(temporary, path).map_err(|source| WriteError {
        path: path.to_path_buf(),
        source,
    })
}

/// `dir/.name.partial.ext`: hidden, in the same folder (so the rename is atomic), keeping the
/// extension (tools that infer the format from it still work).
pub fn temporary_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(extension) => format!(".{stem}.partial.{}", extension.to_string_lossy()),
        None => format!(".{stem}.partial"),
    };
    path.with_file_name(name)
}
