//! Helpers the integration tests share: running the `legible` binary and reading what it
//! wrote. Each test binary uses only some of them.
#![allow(dead_code)]

pub mod golden;

use std::path::{Path, PathBuf};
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

/// `legible ARGS PATHS…` run from the repository root.
pub fn run(args: &[&str], paths: &[&Path]) -> Output {
    let mut command = legible();
    command.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    for path in paths {
        command.arg(path);
    }
    command.output().unwrap()
}

/// `studies/scenes/block_reach.xml`, by absolute path.
pub fn block_reach_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/block_reach.xml")
}

/// Block reach's movable objects (its two blocks, the scene's free bodies).
pub fn block_reach_objects() -> Vec<String> {
    legible::engine::mjcf::free_bodies(&block_reach_scene()).unwrap()
}

/// The JSON a successful `--json` run printed.
pub fn json_of(output: Output) -> serde_json::Value {
    assert_success(&output);
    serde_json::from_slice(&output.stdout).unwrap()
}

/// `studies/block_reach.toml`'s text with the scene by absolute path, so that the study can
/// be written (and edited) anywhere.
pub fn study_text() -> String {
    study_text_of("block_reach")
}

/// `studies/<name>.toml`'s text with its scene `scenes/<name>.xml` by absolute path.
pub fn study_text_of(name: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(root.join(format!("studies/{name}.toml")))
        .unwrap()
        .replace(
            &format!("mjcf = \"scenes/{name}.xml\""),
            &format!(
                "mjcf = \"{}\"",
                root.join(format!("studies/scenes/{name}.xml")).display()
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

/// The default study with the scene by absolute path and its `[sweep]` replaced by a 4-point
/// sweep over 4 seeds.
pub fn small_sweep_study(dir: &Path) -> std::path::PathBuf {
    let text = study_text();
    let shipped = &text[..text
        .find("\n[sweep]")
        .expect("the study has a [sweep] table")];
    let text = format!(
        "{shipped}\n[sweep]\nw = [0.0, 5.0]\nalpha = [1.0]\ngamma = [0.5, 1.0]\nseeds = 4\n\
         ddim_steps = 10\nddpm_reference = false\n"
    );
    let path = dir.join("block_reach.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The quick run of [`small_sweep_study`] and its whole sweep (`run/sweep`), as the tests that
/// only need such a run share it: made once per build of the binary (in
/// `CARGO_TARGET_TMPDIR`, keyed by the binary's size and time) and copied into `dir` for each
/// test, as `dir/block_reach.toml` and `dir/run`, so that a test may write into its copy.
/// Returns the study file, the run directory and what `legible sweep --json` printed.
pub fn quick_sweep_run(dir: &Path) -> (PathBuf, PathBuf, serde_json::Value) {
    static MAKING: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = MAKING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let binary = std::fs::metadata(env!("CARGO_BIN_EXE_legible")).unwrap();
    let made = binary
        .modified()
        .unwrap()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap();
    let shared = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "quick-sweep-run-{}-{}",
        binary.len(),
        made.as_nanos()
    ));
    if !shared.join("sweep.json").is_file() {
        // Made beside it and renamed, so that a run killed halfway is never taken for one.
        let making = shared.with_extension(format!("making-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&making);
        std::fs::create_dir_all(&making).unwrap();
        let study = small_sweep_study(&making);
        let run_dir = making.join("run");
        json_of(run(
            &["study", "--quick", "--json", "--out"],
            &[&run_dir, &study],
        ));
        let sweep = run(
            &["sweep", "--quick", "--json", "--run"],
            &[&run_dir, &study],
        );
        assert_success(&sweep);
        std::fs::write(making.join("sweep.json"), &sweep.stdout).unwrap();
        if std::fs::rename(&making, &shared).is_err() {
            // Another process made it first.
            std::fs::remove_dir_all(&making).unwrap();
        }
    }
    copy_dir(&shared, dir);
    let printed = std::fs::read(dir.join("sweep.json")).unwrap();
    (
        dir.join("block_reach.toml"),
        dir.join("run"),
        serde_json::from_slice(&printed).unwrap(),
    )
}

/// Copies the files under `from` into `to` (made where missing).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}
