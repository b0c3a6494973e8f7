//! The binary's commands, run as a user would.

mod common;

use std::path::Path;

use common::{assert_success, legible};

fn scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("studies/scenes/block_reach.xml")
        .display()
        .to_string()
}

#[test]
fn doctor_loads_every_engine_with_the_environments_libpython() {
    // RPATH (not RUNPATH): even a LD_LIBRARY_PATH naming Debian's libpython cannot swap it in.
    let output = legible()
        .args(["doctor", "--json"])
        .env("LD_LIBRARY_PATH", "/usr/lib/x86_64-linux-gnu")
        .output()
        .unwrap();
    let report = common::json_of(output);
    let loaded = report["libpython_loaded"].as_str().unwrap();
    assert!(
        !loaded.starts_with("/usr/lib"),
        "Debian's libpython loaded: {loaded}"
    );
    let engines = report["engines"].as_array().unwrap();
    let version = |name: &str| {
        engines
            .iter()
            .find(|engine| engine["name"] == name)
            .and_then(|engine| engine["version"].as_str())
            .unwrap_or_else(|| panic!("{name} missing: {report}"))
            .to_string()
    };
    assert_eq!(version("drake"), "1.51.1");
    assert_eq!(version("mujoco"), "4.0.1");
    assert_eq!(version("torch (Python)"), "2.15.0");
    assert!(version("libtorch (tch)").starts_with("cuda: "));
}

#[test]
fn doctor_fails_with_the_reason_when_python_is_missing() {
    let output = legible()
        .args(["doctor"])
        .env("LEGIBLE_PYTHON", "/no/such/python")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("FAILED") && stdout.contains("/no/such/python"),
        "{stdout}"
    );
}

#[test]
fn scene_check_reports_the_largest_deviation_and_passes() {
    let output = legible()
        .args(["scene", "check", &scene(), "--json"])
        .output()
        .unwrap();
    let result = common::json_of(output);
    assert_eq!(result["agreement"]["configurations"], 100);
    assert!(result["agreement"]["max_position_error"].as_f64().unwrap() <= 1e-9);
    assert_eq!(result["pass"], true);
}

#[test]
fn scene_check_of_a_missing_file_names_it() {
    let output = legible()
        .args(["scene", "check", "/no/such/scene.xml"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("/no/such/scene.xml"), "{stderr}");
}

#[test]
fn scene_show_writes_both_views_as_png_and_svg() {
    let out = tempfile::tempdir().unwrap();
    let output = legible()
        .args(["scene", "show", &scene(), "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    assert_success(&output);
    for view in ["top", "side"] {
        let png = std::fs::read(out.path().join(format!("block_reach_{view}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg =
            std::fs::read_to_string(out.path().join(format!("block_reach_{view}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("<polygon"),
            "{view}.svg has no shapes"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(out.path())
        .unwrap()
        .filter_map(|entry| entry.ok())
        .filter(|entry| entry.file_name().to_string_lossy().contains(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}
