//! Stage outputs keyed by the settings they depend on: a stage whose key matches the stamp it
//! left, and whose outputs all exist, is skipped; anything else reruns it. A stamp is written
//! (atomically) only after the stage's outputs are complete, so an interrupted stage — even by
//! `kill -9` — has no stamp and reruns.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::files::{WriteError, write_atomic};
pub use crate::tasks::KeyedStage;

/// The key of a stage: SHA-256 of the JSON of everything it depends on, including the keys of
/// the stages it reads.
pub fn key_of(inputs: &impl Serialize) -> String {
    let json = serde_json::to_string(inputs).expect("settings serialize to JSON");
    crate::files::sha256_hex(json.as_bytes())
}

/// The keys of a study's stages, all assembled here: each hashes the settings its stage
/// depends on and the keys of the stages it reads (the scene by its content, not its path).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StageKeys {
    pub scene: String,
    /// The demos (and the dataset they make).
    pub demos: String,
    /// The oracle's plans.
    pub oracle: String,
}

impl StageKeys {
    /// The keys of `study` whose scene file holds `scene_text`, its task `task` (whose own
    /// settings enter them where it says so: [`crate::tasks::TaskKind::key_part`]).
    pub fn of(study: &crate::settings::Study, scene_text: &str, task: &crate::tasks::Task) -> Self {
        let scene_settings = crate::settings::SceneSettings {
            mjcf: PathBuf::new(),
            ..study.scene.clone()
        };
        let scene = key_of(&(&scene_settings, scene_text));
        // The demos by `[demos]`, and by the part of the task's settings its demonstrator
        // reads (a task without settings keeps the key it always had).
        let demos = match task.key_part(KeyedStage::Demos) {
            None => key_of(&(&scene, &study.demos)),
            Some(part) => key_of(&(&scene, &study.demos, part)),
        };
        // The plans by `[oracle]` and the task's settings, or the pre-grasp height.
        let oracle = match task.key_part(KeyedStage::Oracle) {
            None => key_of(&(&scene, study.demos.pregrasp_height_m, &study.oracle)),
            Some(part) => key_of(&(&scene, &study.oracle, part)),
        };
        Self {
            scene,
            demos,
            oracle,
        }
    }

    /// A learned method's training (`settings`: what it depends on in the study).
    pub fn train(&self, settings: &serde_json::Value) -> String {
        key_of(&(&self.demos, settings))
    }

    /// An arm's rollouts: `upstream` the key of what made its motion (the oracle's, the
    /// demos', a training's), and for a learned arm its guidance (as it samples,
    /// [`crate::settings::GuidanceSettings::keyed`]) and name.
    pub fn rollouts(
        &self,
        study: &crate::settings::Study,
        upstream: &str,
        learned: Option<&str>,
    ) -> String {
        let common = key_of(&(
            crate::eval::episode::ROLLOUT_FORMAT,
            upstream,
            &self.scene,
            &study.demos,
            &study.evaluation,
            study.score.rollouts_key(),
        ));
        match learned {
            None => common,
            Some(arm) => key_of(&(common, study.guidance.keyed(), arm)),
        }
    }

    /// Everything a sweep's numbers depend on but the checkpoint itself and the device (shards
    /// may run on different machines): the manifest's `settings_key`.
    pub fn sweep(&self, study: &crate::settings::Study, task: &crate::tasks::Task) -> String {
        let training = crate::settings::TrainingSettings {
            device: String::new(),
            ..study.training.clone()
        };
        let key = key_of(&(
            crate::eval::episode::ROLLOUT_FORMAT,
            &self.scene,
            &study.demos,
            &study.dataset,
            &study.score,
            &study.evaluation,
            &study.guidance,
            &study.sweep,
            training,
        ));
        // And by the task's settings, where it has them.
        match task.key_part(KeyedStage::Sweep) {
            None => key,
            Some(part) => key_of(&(key, part)),
        }
    }
}

/// One stage of a run: its name, key and the files it writes.
pub struct Stage {
    pub name: String,
    pub key: String,
    pub outputs: Vec<PathBuf>,
    stamp: PathBuf,
}

impl Stage {
    pub fn new(
        run_dir: &Path,
        name: impl Into<String>,
        key: String,
        outputs: Vec<PathBuf>,
    ) -> Self {
        let name = name.into();
        let stamp = crate::run_dir::RunDir::new(run_dir)
            .stages()
            .join(format!("{name}.key"));
        Self {
            name,
            key,
            outputs,
            stamp,
        }
    }

    /// Whether the stage's outputs are complete, made with these settings and as it wrote them
    /// (each one's size and SHA-256, recorded in its stamp, checked again).
    pub fn state(&self) -> StageState {
        let Ok(stamp) = std::fs::read_to_string(&self.stamp) else {
            return StageState::NotDone;
        };
        let mut lines = stamp.lines();
        let (Some(key), Some(seconds)) = (lines.next(), lines.next()) else {
            return StageState::NotDone;
        };
        let Ok(seconds) = seconds.trim().parse() else {
            return StageState::NotDone;
        };
        if key != self.key || !self.outputs.iter().all(|path| path.exists()) {
            return StageState::NotDone;
        }
        // A stamp written before stamps recorded their outputs has nothing to check them by.
        let written: Vec<&str> = lines.collect();
        if written.is_empty() {
            return StageState::Done(seconds);
        }
        for (path, line) in self.outputs.iter().zip(&written) {
            let mut fields = line.split(' ');
            let (Some(sha256), Some(size)) = (fields.next(), fields.next()) else {
                return StageState::NotDone;
            };
            let now = match Written::of(path) {
                Ok(now) => now,
                Err(error) => {
                    return StageState::Damaged {
                        path: path.clone(),
                        what: format!("cannot be read ({error})"),
                    };
                }
            };
            if now.size.to_string() != size {
                return StageState::Damaged {
                    path: path.clone(),
                    what: format!("is {} bytes; the stage wrote {size}", now.size),
                };
            }
            if now.sha256 != sha256 {
                return StageState::Damaged {
                    path: path.clone(),
                    what: "is not the file the stage wrote (its SHA-256 differs)".into(),
                };
            }
        }
        StageState::Done(seconds)
    }

    /// Marks the stage as begun with its key; `true` if it had begun with this same key before
    /// (so partial outputs on disk, a checkpoint, are this stage's to continue), `false` if
    /// whatever is on disk was made with other settings.
    pub fn begin(&self) -> Result<bool, WriteError> {
        let marker = self.stamp.with_extension("begun");
        let same = std::fs::read_to_string(&marker).is_ok_and(|key| key.trim() == self.key);
        write_atomic(&marker, format!("{}\n", self.key).as_bytes())?;
        Ok(same)
    }

    /// Records that the outputs are complete, made in `seconds`, with each one's SHA-256 and
    /// size (`<sha256> <bytes> <file name>`, a line each, in the outputs' order).
    pub fn mark_done(&self, seconds: f64) -> Result<(), WriteError> {
        let mut stamp = format!("{}\n{seconds}\n", self.key);
        for path in &self.outputs {
            let written = Written::of(path).map_err(|source| WriteError {
                path: path.clone(),
                source,
            })?;
            let name = path.file_name().unwrap_or_default().to_string_lossy();
            stamp += &format!("{} {} {name}\n", written.sha256, written.size);
        }
        write_atomic(&self.stamp, stamp.as_bytes())
    }
}

/// What a stage's stamp says of its outputs ([`Stage::state`]).
#[derive(Debug, Clone, PartialEq)]
pub enum StageState {
    /// Made with this key, every output as written: the seconds the stage took.
    Done(f64),
    /// Never finished with this key, or an output is missing: the stage runs.
    NotDone,
    /// Finished with this key, but `path` is not what it wrote (`what`).
    Damaged { path: PathBuf, what: String },
}

/// An output as written: its size and SHA-256.
struct Written {
    size: u64,
    sha256: String,
}

impl Written {
    fn of(path: &Path) -> std::io::Result<Self> {
        let bytes = std::fs::read(path)?;
        Ok(Self {
            size: bytes.len() as u64,
            sha256: crate::files::sha256_hex(&bytes),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_is_done_only_with_its_key_and_all_outputs() {
        let dir = tempfile::tempdir().unwrap();
        let output = dir.path().join("out.txt");
        let stage = Stage::new(dir.path(), "demo", key_of(&("a", 1)), vec![output.clone()]);
        assert_eq!(stage.state(), StageState::NotDone);
        std::fs::write(&output, "x").unwrap();
        assert_eq!(stage.state(), StageState::NotDone, "no stamp yet");
        stage.mark_done(1.5).unwrap();
        assert_eq!(stage.state(), StageState::Done(1.5));
        let changed = Stage::new(dir.path(), "demo", key_of(&("a", 2)), vec![output.clone()]);
        assert_eq!(changed.state(), StageState::NotDone, "another key");
        std::fs::remove_file(&output).unwrap();
        assert_eq!(stage.state(), StageState::NotDone, "an output is missing");
        assert_eq!(key_of(&("a", 1)).len(), 64);
    }

    #[test]
    fn a_stage_whose_output_changed_since_it_was_written_is_damaged() {
        let dir = tempfile::tempdir().unwrap();
        let output = dir.path().join("dataset.hdf5");
        std::fs::write(&output, "0123456789").unwrap();
        let stage = Stage::new(dir.path(), "demos", key_of(&1), vec![output.clone()]);
        stage.mark_done(2.0).unwrap();
        assert_eq!(stage.state(), StageState::Done(2.0));
        std::fs::write(&output, "01234").unwrap();
        assert_eq!(
            stage.state(),
            StageState::Damaged {
                path: output.clone(),
                what: "is 5 bytes; the stage wrote 10".into()
            }
        );
        std::fs::write(&output, "9876543210").unwrap();
        assert!(matches!(
            stage.state(),
            StageState::Damaged { what, .. } if what.contains("SHA-256")
        ));
        // A stamp of before stamps recorded their outputs: taken as it is.
        let stamp = dir.path().join(".stages/demos.key");
        std::fs::write(&stamp, format!("{}\n3.5\n", key_of(&1))).unwrap();
        assert_eq!(stage.state(), StageState::Done(3.5));
    }

    #[test]
    fn a_stage_begun_again_with_its_key_continues_and_with_another_starts_over() {
        let dir = tempfile::tempdir().unwrap();
        let first = Stage::new(dir.path(), "train", key_of(&1), Vec::new());
        assert!(!first.begin().unwrap(), "never begun");
        assert!(first.begin().unwrap(), "begun with this key: continue");
        let changed = Stage::new(dir.path(), "train", key_of(&2), Vec::new());
        assert!(
            !changed.begin().unwrap(),
            "begun with another key: start over"
        );
        assert!(!first.begin().unwrap());
    }
}
