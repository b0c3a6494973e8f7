//! A run directory, DESIGN.md's run layout ("Files a run writes"): every file name of it in one
//! place. The study writes one; `legible report`, `sweep` and `evaluate` read it.
//!
//! ```text
//! <run>/config.toml               resolved settings, with the project version and git commit
//!       dataset.hdf5              robomimic layout
//!       checkpoint.safetensors    each learned method's checkpoint: the diffusion network's,
//!       checkpoint-ibc.safetensors  IBC's energy MLP,
//!       checkpoint-c-bet.safetensors  C-BeT's transformer and action bins
//!       oracle/plan_<target>.json the oracle's plans
//!       rollouts/<arm>.jsonl      one episode a line
//!       results.json              statistics, t-tests, time per stage
//!       figures/*.png|svg         figures
//!       tables/*.md|tex           Tables I, II (III for a sweep)
//!       sweep/                    `legible sweep`'s shards and their merge
//!       .stages/<stage>.key|done  which settings each stage ran with, and that it finished
//!       .lock                     the writer's advisory lock: its PID and command
//! ```

use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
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

    /// The settings the run was run with (its `config.toml`); a path that is no directory, or
    /// a directory without one, is refused as not a run.
    pub fn study(&self) -> Result<crate::settings::Study, crate::settings::SettingsError> {
        let not_a_run = |why: &str| crate::settings::SettingsError::NotARun {
            run: self.root.clone(),
            why: why.to_string(),
        };
        if !self.root.exists() {
            return Err(not_a_run("no such directory"));
        }
        if !self.root.is_dir() {
            return Err(not_a_run("it is a file"));
        }
        if !self.config().exists() {
            return Err(not_a_run(
                "it has no config.toml (`legible study` writes one when a run starts)",
            ));
        }
        crate::tasks::registry::load_study(&self.config())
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

    /// The folder of a rollout group's files: `rollouts/`, or `rollouts/<group>/` for a named
    /// group (`tasks::RolloutGroup::name`).
    pub fn group_dir(&self, group: Option<&str>) -> PathBuf {
        match group {
            None => self.rollouts_dir(),
            Some(group) => self.rollouts_dir().join(group),
        }
    }

    /// `arm`'s rollouts file in a rollout group: [`Self::rollouts`], or
    /// `rollouts/<group>/<arm>.jsonl` (the kitchen's groups are its difficulties).
    pub fn rollouts_in(&self, group: Option<&str>, arm: &str) -> PathBuf {
        self.group_dir(group).join(format!("{arm}.jsonl"))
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

/// An advisory lock on a directory a command writes (its `.lock`): one writer at a time, and
/// readers (a sweep's shards reading their run) beside each other but not beside a writer. A
/// second writer is refused at once, naming the holder's PID and command. The lock goes with
/// the process (the system releases it even after `kill -9`), so a dead process's lock is
/// simply taken over. Advisory locks may not hold across NFS clients.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

/// A directory another process holds.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error(
        "{dir} is in use by {holder}: wait for it to finish, or write elsewhere (--out); its lock \
         file is {dir}/.lock"
    )]
    Busy { dir: PathBuf, holder: String },
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Who holds a directory's lock shared.
const READERS: &str = "its readers (a sweep's shards evaluating this run)";

impl DirLock {
    /// The one writer of `dir` (created if need be); the lock file records this process.
    pub fn exclusive(dir: &Path) -> Result<Self, LockError> {
        let (path, mut file) = Self::open(dir)?;
        match file.try_lock() {
            Ok(()) => {}
            // Held by readers: the lock file names the last writer, not them.
            Err(TryLockError::WouldBlock) if file.try_lock_shared().is_ok() => {
                return Err(LockError::Busy {
                    dir: dir.to_path_buf(),
                    holder: READERS.into(),
                });
            }
            Err(TryLockError::WouldBlock) => return Err(Self::busy(dir, &mut file)),
            Err(TryLockError::Error(source)) => return Err(LockError::Io { path, source }),
        }
        let holder = format!(
            "PID {} ({})",
            std::process::id(),
            std::env::args().collect::<Vec<_>>().join(" ")
        );
        file.set_len(0)
            .and_then(|()| file.write_all(holder.as_bytes()))
            .and_then(|()| file.sync_all())
            .map_err(|source| LockError::Io { path, source })?;
        Ok(Self { _file: file })
    }

    /// A reader of `dir`, beside other readers; refused while a writer holds it.
    pub fn shared(dir: &Path) -> Result<Self, LockError> {
        let (path, mut file) = Self::open(dir)?;
        match file.try_lock_shared() {
            Ok(()) => Ok(Self { _file: file }),
            Err(TryLockError::WouldBlock) => Err(Self::busy(dir, &mut file)),
            Err(TryLockError::Error(source)) => Err(LockError::Io { path, source }),
        }
    }

    fn open(dir: &Path) -> Result<(PathBuf, File), LockError> {
        let path = dir.join(".lock");
        crate::files::create_dir_all(dir).map_err(|source| LockError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let file = File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|source| LockError::Io {
                path: path.clone(),
                source,
            })?;
        Ok((path, file))
    }

    fn busy(dir: &Path, file: &mut File) -> LockError {
        let mut holder = String::new();
        let _ = file
            .rewind()
            .and_then(|()| file.read_to_string(&mut holder));
        LockError::Busy {
            dir: dir.to_path_buf(),
            holder: match holder.trim() {
                "" => "another process".into(),
                text => text.to_string(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_is_designs() {
        let run = RunDir::new("runs/study/full");
        assert_eq!(
            run.rollouts("oracle"),
            Path::new("runs/study/full/rollouts/oracle.jsonl")
        );
        assert_eq!(
            run.oracle_plan("left"),
            Path::new("runs/study/full/oracle/plan_left.json")
        );
        assert_eq!(
            run.figure("rollouts"),
            Path::new("runs/study/full/figures/rollouts")
        );
        assert_eq!(run.stages(), Path::new("runs/study/full/.stages"));
    }

    #[test]
    fn one_writer_or_many_readers() {
        let dir = tempfile::tempdir().unwrap();
        let writer = DirLock::exclusive(dir.path()).unwrap();
        // Another open file description is another holder, as another process would be.
        let error = DirLock::exclusive(dir.path()).unwrap_err().to_string();
        assert!(
            error.contains(&format!("is in use by PID {}", std::process::id())),
            "{error}"
        );
        assert!(DirLock::shared(dir.path()).is_err());
        drop(writer);
        let readers = [
            DirLock::shared(dir.path()).unwrap(),
            DirLock::shared(dir.path()).unwrap(),
        ];
        // A writer refused by readers names them, not the earlier writer the file records.
        let error = DirLock::exclusive(dir.path()).unwrap_err().to_string();
        assert!(
            error.contains(&format!("is in use by {READERS}")),
            "{error}"
        );
        assert!(!error.contains("PID"), "{error}");
        drop(readers);
        DirLock::exclusive(dir.path()).unwrap();
    }
}
