//! Helpers the integration tests share: running the `legible` binary and reading what it
//! wrote. Each test binary uses only some of them.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

use legible::eval::Episode;

/// The `legible` binary of this build.
pub fn legible() -> Command {
    Command::new(env!("CARGO_BIN_EXE_legible"))
}

/// Asserts that `output` is a success (showing its stderr if not).
pub fn assert_success(output: &Output) {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The JSON a successful `--json` run printed.
pub fn json_of(output: Output) -> serde_json::Value {
    assert_success(&output);
    serde_json::from_slice(&output.stdout).unwrap()
}

/// `studies/block_reach.toml`'s text with the scene by absolute path, so that the study can
/// be written (and edited) anywhere.
pub fn study_text() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(root.join("studies/block_reach.toml"))
        .unwrap()
        .replace(
            "mjcf = \"scenes/block_reach.xml\"",
            &format!(
                "mjcf = \"{}\"",
                root.join("studies/scenes/block_reach.xml").display()
            ),
        )
}

/// The episodes of a `rollouts/<arm>.jsonl` file.
pub fn episodes(path: &Path) -> Vec<Episode> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect()
}
