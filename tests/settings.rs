//! The study file: the shipped one, its documentation, and errors that name file, line and key.

use std::path::{Path, PathBuf};

use legible::settings::{SettingsError, Study};

fn studies() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("studies")
}

/// The error message of parsing `text` as `/studies/x.toml`.
fn error_of(text: &str) -> String {
    match legible::tasks::registry::parse_study(text, Path::new("/studies/x.toml")) {
        Err(error @ SettingsError::Invalid(_)) => error.to_string(),
        other => panic!("expected an invalid study, got {other:?}"),
    }
}

#[test]
fn the_shipped_study_spells_out_the_defaults() {
    let path = studies().join("block_reach.toml");
    let study = legible::tasks::registry::load_study(&path).unwrap();
    let mut defaults = Study::default();
    defaults.scene.mjcf = studies().join("scenes/block_reach.xml");
    assert_eq!(study, defaults);
    assert!(study.scene.mjcf.is_file());
    // An empty file is the defaults too, the scene resolved against the file's folder.
    let empty = legible::tasks::registry::parse_study("", &path).unwrap();
    assert_eq!(empty, defaults);
    assert_eq!((study.scene.max_steps(), study.demos.count), (200, 200));
}

/// Every dotted key of `value`, tables included.
fn keys(value: &toml::Value, prefix: &str, found: &mut Vec<String>) {
    if let toml::Value::Table(table) = value {
        for (key, inner) in table {
            let dotted = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            keys(inner, &dotted, found);
            found.push(dotted);
        }
    }
}

#[test]
fn every_key_is_documented_in_the_studies_readme() {
    let readme = std::fs::read_to_string(studies().join("README.md")).unwrap();
    let mut found = Vec::new();
    keys(
        &toml::Value::try_from(Study::default()).unwrap(),
        "",
        &mut found,
    );
    assert!(found.len() > 30, "{found:?}");
    let missing: Vec<&String> = found
        .iter()
        .filter(|key| !readme.contains(&format!("`{key}`")))
        .collect();
    assert!(missing.is_empty(), "not in studies/README.md: {missing:?}");
}

#[test]
fn an_unknown_key_names_file_line_and_key() {
    let error = error_of("[scene]\ncontrol_hz = 20.0\n\n[demos]\ncount = 10\ncuont = 3\n");
    assert!(
        error.starts_with("/studies/x.toml:6: demos.cuont: unknown field `cuont`"),
        "{error}"
    );
    let error = error_of("[demos.modes.wide]\nweight = 1.0\nlateral = [0.1, 0.2]\n");
    assert!(
        error.starts_with("/studies/x.toml:3: demos.modes.wide.lateral: unknown field"),
        "{error}"
    );
    let error = error_of("[scenery]\n");
    assert!(
        error.starts_with("/studies/x.toml:1: scenery: unknown field `scenery`"),
        "{error}"
    );
}

#[test]
fn an_unknown_task_names_the_key_and_the_tasks() {
    let error = error_of("[scene]\ntask = \"kitchen_sink\"\n");
    assert!(
        error.starts_with(
            "/studies/x.toml:2: scene.task: \"kitchen_sink\" is not a task; the tasks are \
             block_reach"
        ),
        "{error}"
    );
}

#[test]
fn ddim_steps_beyond_the_networks_steps_are_refused() {
    let error = error_of("[guidance]\nddim_steps = 1000\n");
    assert!(
        error.starts_with(
            "/studies/x.toml:2: guidance.ddim_steps: must be 0 (DDPM) or 1 ..= \
             training.diffusion_steps (100), got 1000"
        ),
        "{error}"
    );
    let error = error_of("[training]\ndiffusion_steps = 50\n\n[sweep]\nddim_steps = 60\n");
    assert!(
        error.starts_with("/studies/x.toml:5: sweep.ddim_steps: must be 0 (DDPM)"),
        "{error}"
    );
}

#[test]
fn the_samplers_variants_and_the_null_are_checked_and_left_out_of_keys_at_their_defaults() {
    let error = error_of("[guidance]\nddim_eta = -0.5\n");
    assert!(
        error.starts_with("/studies/x.toml:2: guidance.ddim_eta: must lie in [0, 1], got -0.5"),
        "{error}"
    );
    let error = match legible::tasks::registry::parse_study(
        "[guidance]\nnull = \"empty\"\n",
        Path::new("/studies/x.toml"),
    ) {
        Err(error) => error.to_string(),
        Ok(_) => panic!("an unknown null was accepted"),
    };
    assert!(
        error.contains("unknown variant `empty`, expected `training` or `raw-zeros`"),
        "{error}"
    );
    // At their defaults they are not serialized, so the stage keys of older runs stay valid;
    // set, they are.
    let defaults = toml::to_string(&Study::default().guidance).unwrap();
    assert!(
        !defaults.contains("ddim_eta") && !defaults.contains("null"),
        "{defaults}"
    );
    let study = legible::tasks::registry::parse_study(
        "[guidance]\nddim_eta = 0.5\nddim_clip = \"off\"\nnull = \"raw-zeros\"\n",
        Path::new("/studies/x.toml"),
    )
    .unwrap();
    let set = toml::to_string(&study.guidance).unwrap();
    for key in [
        "ddim_eta = 0.5",
        "ddim_clip = \"off\"",
        "null = \"raw-zeros\"",
    ] {
        assert!(set.contains(key), "{set}");
    }
}

#[test]
fn a_bad_list_entry_is_reported_at_its_lists_line() {
    let error = error_of("[sweep]\nseeds = 4\nw = [0.0, -1.0]\n");
    assert!(
        error.starts_with("/studies/x.toml:3: sweep.w[1]: "),
        "{error}"
    );
}

#[test]
fn a_wrong_type_or_a_syntax_error_names_file_line_and_key() {
    let error = error_of("[demos]\nseed = 1\ncount = \"many\"\n");
    assert!(
        error.starts_with("/studies/x.toml:3: demos.count: invalid type: string"),
        "{error}"
    );
    let error = error_of("[demos]\ntransit_s = [1.0]\n");
    assert!(
        error.starts_with("/studies/x.toml:2: demos.transit_s: "),
        "{error}"
    );
    let error = error_of("[scene]\njitter_m = 0.02\nt_max_s = \n");
    assert!(error.starts_with("/studies/x.toml:3: t_max_s: "), "{error}");
}

#[test]
fn invalid_values_are_all_reported_at_their_lines() {
    let text = "\
[scene]
control_hz = 0.0
jitter_m = 0.1

[demos]
count = 0
transit_s = [3.0, 1.0]

[demos.modes.wide]
raise_m = [-0.1, 0.1]
";
    let error = error_of(text);
    let lines: Vec<&str> = error.lines().collect();
    let expected = [
        "/studies/x.toml:2: scene.control_hz: must be a positive number, got 0",
        "/studies/x.toml:3: scene.jitter_m: must be below 0.075 m",
        "/studies/x.toml:6: demos.count: must be at least 1",
        "/studies/x.toml:10: demos.modes.wide.raise_m: must lie within [0, 0.35], got [-0.1, 0.1]",
        "/studies/x.toml:7: demos.transit_s: must be [low, high] with low ≤ high, got [3, 1]",
    ];
    for wanted in expected {
        assert!(
            lines.iter().any(|line| line.starts_with(wanted)),
            "{wanted}\nin\n{error}"
        );
    }
    assert_eq!(lines.len(), expected.len(), "{error}");
}

#[test]
fn a_bad_combination_of_defaults_says_the_key_is_not_in_the_file() {
    // t_max_s = 4 s is shorter than the default demo (3 + 1 + 0.6 + 1 + 0.3 = 5.9 s).
    let error = error_of("[scene]\nt_max_s = 4.0\n");
    assert!(
        error.starts_with(
            "/studies/x.toml: demos.transit_s (not set in the file; default): the longest demo"
        ),
        "{error}"
    );
}

#[test]
fn a_missing_file_is_a_read_error_naming_it() {
    let error = legible::tasks::registry::load_study(Path::new("/no/such/study.toml")).unwrap_err();
    assert!(matches!(error, SettingsError::Read { .. }));
    assert!(
        error
            .to_string()
            .starts_with("cannot read /no/such/study.toml"),
        "{error}"
    );
}

#[test]
fn a_negative_seed_count_and_an_empty_evaluation_are_errors_at_their_lines() {
    let negative = error_of("[evaluation]\nseeds = -3\n");
    assert!(
        negative.starts_with("/studies/x.toml:2: evaluation.seeds:"),
        "{negative}"
    );
    let zero = error_of("[evaluation]\nseeds = 0\n");
    assert!(
        zero.contains("evaluation.seeds") && zero.contains("at least 1"),
        "{zero}"
    );
    let budget = error_of("[oracle]\nbudget = -1.0\n");
    assert!(
        budget.starts_with("/studies/x.toml:2: oracle.budget:"),
        "{budget}"
    );
}

#[test]
fn a_missing_scene_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("x.toml");
    std::fs::write(&study, "[scene]\nmjcf = \"no_such_scene.xml\"\n").unwrap();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_legible"))
        .args(["study", "--quick", "--quiet", "--out"])
        .arg(dir.path().join("run"))
        .arg(&study)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("no_such_scene.xml"), "{stderr}");
}
