//! Publishing a run (`legible report RUN --publish`): the generic parts each task's page
//! uses (`RunReport::publish`): copying a run's figures and tables into the repository and
//! the time-per-stage table. The 3-D replay page beside them is `replay::page::publish`'s.

use std::path::{Path, PathBuf};

use crate::files::{WriteError, write_atomic};

/// A run that cannot be published.
#[derive(Debug, thiserror::Error)]
pub enum PublishError {
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// The table `name` (`table1_legibility.md`) of `run_dir`, empty where it is missing.
pub fn read_table(run_dir: &Path, name: &str) -> String {
    std::fs::read_to_string(crate::run_dir::RunDir::new(run_dir).tables().join(name))
        .unwrap_or_default()
}

/// The rows of a time-per-stage table (`| stage | seconds |`), and the total.
pub fn stage_rows(seconds_per_stage: &std::collections::BTreeMap<String, f64>) -> (String, f64) {
    let rows = seconds_per_stage
        .iter()
        .map(|(stage, seconds)| format!("| {stage} | {seconds:.1} |\n"))
        .collect();
    (rows, seconds_per_stage.values().sum())
}

/// Copies every file of `source` into `target`, atomically each, in name order.
pub fn copy_folder(source: &Path, target: &Path) -> Result<Vec<PathBuf>, WriteError> {
    let read_error = |error| WriteError {
        path: source.to_path_buf(),
        source: error,
    };
    let mut names: Vec<PathBuf> = std::fs::read_dir(source)
        .map_err(read_error)?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.is_file())
        .collect();
    names.sort();
    let mut written = Vec::new();
    for path in names {
        let bytes = std::fs::read(&path).map_err(|error| WriteError {
            path: path.clone(),
            source: error,
        })?;
        let copy = target.join(path.file_name().expect("a file has a name"));
        write_atomic(&copy, &bytes)?;
        written.push(copy);
    }
    Ok(written)
}
