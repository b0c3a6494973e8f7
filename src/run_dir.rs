//! A run directory, DESIGN.md's run layout ("Files a run writes"): every file name of it in one
//! place. The study writes one; `legible report`, `sweep` and `evaluate` read it.
//!
//! ```text
//! <run>/config.toml               resolved settings, with the project version and git commit
//!       dataset.hdf5              robomimic layout
//!       checkpoint.safetensors    each learned method's checkpoint (the diffusion network's)
//!       oracle/plan_<target>.json the oracle's plans
//!       rollouts/<arm>.jsonl      one episode a line
//!       results.json              statistics, t-tests, time per stage
//!       figures/*.png|svg         figures
//!       tables/*.md|tex           Tables I, II (III for a sweep)
//!       sweep/                    `legible sweep`'s shards and their merge
//!       .stages/<stage>.key|done  which settings each stage ran with, and that it finished
//! ```

use std::path::{Path, PathBuf};

/// The files of one run, under its root.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// `config.toml`.
    pub fn config(&self) -> PathBuf {
        self.root.join("config.toml")
    }

    /// `dataset.hdf5`.
    pub fn dataset(&self) -> PathBuf {
        self.root.join("dataset.hdf5")
    }

    /// A learned method's checkpoint, `file` its name (`checkpoint.safetensors`).
    pub fn checkpoint(&self, file: &str) -> PathBuf {
        self.root.join(file)
    }

    /// `oracle/plan_<target>.json`.
    pub fn oracle_plan(&self, target: &str) -> PathBuf {
        self.root.join("oracle").join(format!("plan_{target}.json"))
    }

    /// `rollouts/`.
    pub fn rollouts_dir(&self) -> PathBuf {
        self.root.join("rollouts")
    }

    /// `rollouts/<arm>.jsonl`.
    pub fn rollouts(&self, arm: &str) -> PathBuf {
        self.rollouts_dir().join(format!("{arm}.jsonl"))
    }

    /// `results.json`.
    pub fn results(&self) -> PathBuf {
        self.root.join("results.json")
    }

    /// `figures/`.
    pub fn figures(&self) -> PathBuf {
        self.root.join("figures")
    }

    /// `figures/<name>`, without its extension (a figure is written as PNG and SVG).
    pub fn figure(&self, name: &str) -> PathBuf {
        self.figures().join(name)
    }

    /// `tables/`.
    pub fn tables(&self) -> PathBuf {
        self.root.join("tables")
    }

    /// `sweep/`.
    pub fn sweep(&self) -> PathBuf {
        self.root.join("sweep")
    }

    /// `.stages/`.
    pub fn stages(&self) -> PathBuf {
        self.root.join(".stages")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_is_designs() {
        let run = RunDir::new("runs/block_reach/full");
        assert_eq!(
            run.rollouts("oracle"),
            Path::new("runs/block_reach/full/rollouts/oracle.jsonl")
        );
        assert_eq!(
            run.oracle_plan("left"),
            Path::new("runs/block_reach/full/oracle/plan_left.json")
        );
        assert_eq!(
            run.figure("rollouts"),
            Path::new("runs/block_reach/full/figures/rollouts")
        );
        assert_eq!(run.stages(), Path::new("runs/block_reach/full/.stages"));
    }
}
