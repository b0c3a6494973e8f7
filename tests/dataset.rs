//! robomimic-layout datasets through the bridge (`engine::dataset`, h5py): exact round trip,
//! files recorded elsewhere read through the study's key mapping, bad files as clear errors.

use std::path::{Path, PathBuf};

use legible::engine::dataset::{self, Dataset, Demonstration};
use legible::engine::interpreter::with_python;
use legible::settings::DatasetKeys;
use legible::tasks::Task;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A demo of `steps` rows of seeded random values.
fn demo(steps: usize, seed: u64, target: &str) -> Demonstration {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut row = || -> [f64; 3] { std::array::from_fn(|_| rng.random_range(-1.0..1.0)) };
    let ee_position = (0..steps).map(|_| row()).collect();
    let objects = (0..steps).map(|_| [row(), row()].concat()).collect();
    let actions = (0..steps)
        .map(|_| {
            let [x, y, z] = row();
            vec![x, y, z, if x > 0.0 { 1.0 } else { -1.0 }]
        })
        .collect();
    Demonstration {
        target: target.into(),
        mode: Some("toward".into()),
        ee_position,
        gripper_opening: (0..steps).map(|k| 0.08 - 0.001 * k as f64).collect(),
        objects,
        actions,
        goal: None,
    }
}

fn dataset() -> Dataset {
    Dataset {
        demos: vec![
            demo(5, 1, "block_left"),
            demo(8, 2, "block_right"),
            demo(3, 3, "block_left"),
        ],
        env_args: serde_json::json!({ "env_name": "block_reach", "env_kwargs": { "control_hz": 20.0 } }),
    }
}

fn folder() -> PathBuf {
    tempfile::tempdir().unwrap().keep()
}

fn listing(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_dataset_round_trips_exactly() {
    let folder = folder();
    let path = folder.join("dataset.hdf5");
    let written = dataset();
    dataset::write(&path, &written).unwrap();
    let back = dataset::read(&path, &DatasetKeys::default()).unwrap();
    assert_eq!(back, written);
    assert_eq!(listing(&folder), ["dataset.hdf5"]);
}

#[test]
fn actions_with_a_wrist_angle_round_trip_and_other_widths_are_refused() {
    let folder = folder();
    let path = folder.join("wrist.hdf5");
    let mut written = dataset();
    for demo in &mut written.demos {
        for (t, action) in demo.actions.iter_mut().enumerate() {
            action.push(-0.1 * t as f64);
        }
    }
    dataset::write(&path, &written).unwrap();
    let back = dataset::read(&path, &DatasetKeys::default()).unwrap();
    assert_eq!(back, written);
    assert_eq!(back.demos[1].actions[7].len(), 5);

    let mut narrow = dataset();
    for demo in &mut narrow.demos {
        for action in &mut demo.actions {
            action.truncate(3);
        }
    }
    let path = folder.join("narrow.hdf5");
    dataset::write(&path, &narrow).unwrap();
    let error = dataset::read(&path, &DatasetKeys::default())
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("demo for \"block_left\": actions have 3 columns; an action is the end-effector position, the gripper command and possibly a wrist angle (4 or 5)"),
        "{error}"
    );
}

#[test]
fn a_file_recorded_elsewhere_is_read_through_the_studys_key_mapping() {
    let folder = folder();
    let path = folder.join("recorded.hdf5");
    // Written by h5py as robomimic's tools would: other names, (T, 1) finger widths,
    // targets only in masks, no env_args, extra datasets.
    with_python("writing a foreign file", |py| {
        let locals = PyDict::new(py);
        locals.set_item("path", path.to_string_lossy().as_ref())?;
        py.run(
            cr#"
import h5py, numpy as np
with h5py.File(path, "w") as f:
    for i, steps in [(0, 4), (1, 3)]:
        g = f.create_group(f"data/demo_{i}")
        g.attrs["num_samples"] = steps
        g["obs/eef"] = np.arange(steps * 3, dtype=float).reshape(steps, 3) + 100 * i
        g["obs/width"] = np.full((steps, 1), 0.05)
        g["obs/cubes"] = np.ones((steps, 6)) * i
        g["commands"] = np.zeros((steps, 4))
        g["rewards"] = np.zeros(steps)
    f["mask/red"] = np.array([b"demo_1"])
    f["mask/blue"] = np.array([b"demo_0"])
"#,
            None,
            Some(&locals),
        )
    })
    .unwrap();
    let study_file = folder.join("study.toml");
    let text = r#"
[dataset]
ee_position = "eef"
gripper_opening = "width"
blocks = "cubes"
actions = "commands"
target_masks = ["red", "blue"]
"#;
    let study = legible::tasks::registry::parse_study(text, &study_file).unwrap();
    let read = dataset::read(&path, &study.dataset).unwrap();
    assert_eq!(read.env_args, serde_json::Value::Null);
    let demos = &read.demos;
    assert_eq!(demos.len(), 2);
    assert_eq!((demos[0].target.as_str(), demos[0].steps()), ("blue", 4));
    assert_eq!((demos[1].target.as_str(), demos[1].steps()), ("red", 3));
    assert_eq!(demos[1].ee_position[2], [106.0, 107.0, 108.0]);
    assert_eq!(demos[1].objects[0], [1.0; 6]);
    assert_eq!(demos[0].gripper_opening, [0.05; 4]);
    assert_eq!(demos[0].mode, None);
    // The default mapping (robomimic's names) does not find these keys.
    let error = dataset::read(&path, &DatasetKeys::default())
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("data/demo_0: no 'actions'; its obs/ holds ['cubes', 'eef', 'width']"),
        "{error}"
    );
}

#[test]
fn non_finite_values_are_refused_naming_demo_and_key_and_nothing_is_written() {
    for (value, shown) in [(f64::NAN, "nan"), (f64::INFINITY, "inf")] {
        let folder = folder();
        let path = folder.join("dataset.hdf5");
        let mut bad = dataset();
        bad.demos[2].objects[1][3] = value;
        let error = dataset::write(&path, &bad).unwrap_err().to_string();
        // objects row 1 = [left xyz, right xyz]: right x is column 3.
        assert!(
            error.contains(&format!(
                "data/demo_2/obs/object: {shown} at step 1, column 3"
            )),
            "{error}"
        );
        assert!(listing(&folder).is_empty(), "{:?}", listing(&folder));
    }
}

#[test]
fn a_refused_write_leaves_the_previous_dataset_intact() {
    let folder = folder();
    let path = folder.join("dataset.hdf5");
    dataset::write(&path, &dataset()).unwrap();
    let before = std::fs::read(&path).unwrap();
    let mut bad = dataset();
    bad.demos[0].actions[4][3] = f64::NEG_INFINITY;
    let error = dataset::write(&path, &bad).unwrap_err().to_string();
    assert!(
        error.contains("data/demo_0/actions: -inf at step 4, column 3"),
        "{error}"
    );
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(listing(&folder), ["dataset.hdf5"]);
}

#[test]
fn missing_keys_and_shape_mismatches_name_the_demo_and_the_key() {
    let folder = folder();
    let path = folder.join("dataset.hdf5");
    dataset::write(&path, &dataset()).unwrap();
    let keys = DatasetKeys {
        gripper_opening: "robot0_gripper_width".into(),
        ..DatasetKeys::default()
    };
    let error = dataset::read(&path, &keys).unwrap_err().to_string();
    assert!(
        error.contains("data/demo_0: no 'obs/robot0_gripper_width'; its obs/ holds ['object', 'robot0_eef_pos', 'robot0_gripper_qpos']"),
        "{error}"
    );
    // The objects key pointed at the (T, 3) end-effector positions: the scene's two blocks
    // need (T, 6).
    let keys = DatasetKeys {
        objects: "robot0_eef_pos".into(),
        ..DatasetKeys::default()
    };
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/block_reach.xml");
    let task = Task::of_scene("block_reach", &scene).unwrap();
    let error = task.read_dataset(&path, &keys).unwrap_err().to_string();
    assert!(
        error.contains(
            "data/demo_0/obs/robot0_eef_pos: 3 values a step, where the scene's objects \
             (block_left, block_right) need 6"
        ),
        "{error}"
    );
}

#[test]
fn empty_truncated_and_missing_files_are_clear_errors() {
    let folder = folder();
    let keys = DatasetKeys::default();
    let empty = folder.join("empty.hdf5");
    std::fs::write(&empty, b"").unwrap();
    let error = dataset::read(&empty, &keys).unwrap_err().to_string();
    assert!(
        error.contains("empty.hdf5: the file is empty (0 bytes)"),
        "{error}"
    );

    let path = folder.join("dataset.hdf5");
    let mut long = dataset();
    long.demos.push(demo(2000, 4, "block_right"));
    dataset::write(&path, &long).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let truncated = folder.join("truncated.hdf5");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let error = dataset::read(&truncated, &keys).unwrap_err().to_string();
    assert!(
        error.contains("truncated.hdf5") && error.contains("truncated"),
        "{error}"
    );

    let error = dataset::read(&folder.join("absent.hdf5"), &keys)
        .unwrap_err()
        .to_string();
    assert!(error.contains("absent.hdf5: no such file"), "{error}");
}
