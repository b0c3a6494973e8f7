//! Stage outputs keyed by the settings they depend on: a stage whose key matches the stamp it
//! left, and whose outputs all exist, is skipped; anything else reruns it. A stamp is written
//! (atomically) only after the stage's outputs are complete, so an interrupted stage — even by
//! `kill -9` — has no stamp and reruns.

use std::path::{Path, PathBuf};

use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::files::{WriteError, write_atomic};

/// The key of a stage: SHA-256 of the JSON of everything it depends on, including the keys of
/// the stages it reads.
pub fn key_of(inputs: &impl Serialize) -> String {
    let json = serde_json::to_string(inputs).expect("settings serialize to JSON");
    Sha256::digest(json.as_bytes())
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect()
}

/// One stage of a run: its name, key and the files it writes.
pub struct Stage {
    pub name: &'static str,
    pub key: String,
    pub outputs: Vec<PathBuf>,
    stamp: PathBuf,
}

impl Stage {
    pub fn new(run_dir: &Path, name: &'static str, key: String, outputs: Vec<PathBuf>) -> Self {
        let stamp = run_dir.join(".stages").join(format!("{name}.key"));
        Self {
            name,
            key,
            outputs,
            stamp,
        }
    }

    /// Whether the stage's outputs are complete and were made with these settings.
    pub fn is_done(&self) -> bool {
        std::fs::read_to_string(&self.stamp).is_ok_and(|stamp| stamp == self.key)
            && self.outputs.iter().all(|path| path.exists())
    }

    /// Records that the outputs are complete.
    pub fn mark_done(&self) -> Result<(), WriteError> {
        write_atomic(&self.stamp, self.key.as_bytes())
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
        assert!(!stage.is_done());
        std::fs::write(&output, "x").unwrap();
        assert!(!stage.is_done(), "no stamp yet");
        stage.mark_done().unwrap();
        assert!(stage.is_done());
        let changed = Stage::new(dir.path(), "demo", key_of(&("a", 2)), vec![output.clone()]);
        assert!(!changed.is_done(), "another key");
        std::fs::remove_file(&output).unwrap();
        assert!(!stage.is_done(), "an output is missing");
        assert_eq!(key_of(&("a", 1)).len(), 64);
    }
}
