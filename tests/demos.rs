//! The scripted demonstrator in MuJoCo: determinism, what a kept demo does, and the modes
//! showing up as separate clusters in the recorded paths. A few demos each, so it stays fast.

mod common;

use std::path::Path;

use indicatif::ProgressBar;
use legible::demos::DemosError;
use legible::engine::{Demonstration, dataset};
use legible::settings::{DatasetKeys, Study};
use legible::tasks::block_reach::record::record;
use legible::tasks::block_reach::summary::{midway_lateral_deviation, target_of};
use legible::tasks::block_reach::{Blocks, positions};

/// The block-reach study with `count` demos on `environments` environments.
fn study(count: usize, environments: usize, seed: u64) -> Study {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/block_reach.toml");
    let mut study = legible::tasks::registry::load_study(&path).unwrap();
    study.demos.count = count;
    study.demos.environments = environments;
    study.demos.seed = seed;
    study
}

fn blocks(study: &Study) -> Blocks {
    Blocks::of_study(study).unwrap()
}

fn demos(study: &Study) -> Vec<Demonstration> {
    record(study, &blocks(study), &ProgressBar::hidden())
        .unwrap()
        .demos
}

#[test]
fn the_same_seed_gives_the_same_arrays_whatever_the_batch() {
    let first = demos(&study(4, 4, 11));
    assert_eq!(first.len(), 4);
    // Same seed, other batch size: every array identical, bit for bit.
    assert_eq!(demos(&study(4, 3, 11)), first);
    let other = demos(&study(4, 4, 12));
    for (a, b) in first.iter().zip(&other) {
        assert_eq!(a.target, b.target, "targets alternate, whatever the seed");
        assert_ne!(a.actions, b.actions);
        assert_ne!(
            a.objects[0], b.objects[0],
            "the block jitter follows the seed"
        );
    }
}

#[test]
fn every_kept_demo_lifts_its_target_and_leaves_the_other_block() {
    let study = study(6, 6, 3);
    let kept = demos(&study);
    let targets: Vec<&str> = kept.iter().map(|demo| demo.target.as_str()).collect();
    assert_eq!(targets.iter().filter(|&&t| t == "block_left").count(), 3);
    for demo in &kept {
        let target = target_of(demo, &blocks(&study)).unwrap();
        let start = positions(&demo.objects[0]);
        let end = positions(demo.objects.last().unwrap());
        let rise = end[target.index()][2] - start[target.index()][2];
        assert!(rise >= 0.04, "{}: lifted {rise} m", demo.target);
        let other = 1 - target.index();
        for row in demo.objects.iter().map(|row| positions(row)) {
            let moved = (0..3)
                .map(|i| (row[other][i] - start[other][i]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(moved <= 0.01, "the other block moved {moved} m");
        }
        // Recorded at 20 Hz: one row of every array per control step, gripper closing once.
        let steps = demo.steps();
        assert_eq!(demo.ee_position.len(), steps);
        assert_eq!(demo.objects.len(), steps);
        let closes = demo
            .actions
            .windows(2)
            .filter(|w| w[0][3] < w[1][3])
            .count();
        assert_eq!(closes, 1);
        // The fingers close on the 5 cm block: the opening ends near 5 cm, not at 0.
        let opening = *demo.gripper_opening.last().unwrap();
        assert!((0.045..0.055).contains(&opening), "opening {opening}");
    }
}

/// Groups sorted values into runs whose neighbours are less than `gap` apart.
fn clusters(mut values: Vec<f64>, gap: f64) -> Vec<Vec<f64>> {
    values.sort_by(f64::total_cmp);
    let mut groups: Vec<Vec<f64>> = Vec::new();
    for value in values {
        match groups.last_mut() {
            Some(group) if value - group.last().unwrap() < gap => group.push(value),
            _ => groups.push(vec![value]),
        }
    }
    groups
}

#[test]
fn the_modes_form_separate_clusters_at_mid_way() {
    let study = study(24, 12, 5);
    let kept = demos(&study);
    let deviations: Vec<(f64, String)> = kept
        .iter()
        .map(|demo| {
            let target = target_of(demo, &blocks(&study)).unwrap();
            let deviation = midway_lateral_deviation(demo, target).unwrap();
            (deviation, demo.mode.clone().unwrap())
        })
        .collect();
    let groups = clusters(deviations.iter().map(|(d, _)| *d).collect(), 0.05);
    let sizes: Vec<usize> = groups.iter().map(Vec::len).collect();
    assert!(
        groups.len() >= 3 && sizes.iter().filter(|&&n| n >= 2).count() >= 3,
        "clusters of the mid-way deviation: {groups:?}"
    );
    // Each cluster is a mode: toward < −8 cm, direct and high arc within ±4 cm, wide > 10 cm.
    for (deviation, mode) in &deviations {
        let expected = match mode.as_str() {
            "toward" => (-0.30, -0.08),
            "direct" | "high_arc" => (-0.04, 0.04),
            "wide" => (0.10, 0.30),
            other => panic!("unknown mode {other}"),
        };
        assert!(
            (expected.0..expected.1).contains(deviation),
            "{mode}: {deviation}"
        );
    }
}

#[test]
fn a_demonstrator_that_misses_the_block_fails_and_counts_its_failures() {
    // Closing 7 cm above the block's centre, the fingertips pass over its top face.
    let mut study = study(2, 2, 1);
    study.demos.grasp_height_m = 0.07;
    let error = record(&study, &blocks(&study), &ProgressBar::hidden()).unwrap_err();
    match &error {
        DemosError::TooManyFailures {
            target,
            kept,
            wanted,
            attempts,
            failures,
        } => {
            assert_eq!(
                (target.as_str(), *kept, *wanted, *attempts),
                ("block_left", 0, 1, 3)
            );
            // 3 attempts per demo: 3 for each target, all failed.
            assert_eq!(failures.get("not lifted"), Some(&6), "{failures:?}");
        }
        other => panic!("{other}"),
    }
    assert!(
        error
            .to_string()
            .contains("only 0 of the 1 demos for block_left succeeded in 3 attempts"),
        "{error}"
    );
}

#[test]
fn the_stage_writes_a_dataset_its_figure_and_a_summary() {
    let out = tempfile::tempdir().unwrap();
    let output = common::legible()
        .args([
            "demos",
            "studies/block_reach.toml",
            "--demos",
            "3",
            "--seed",
            "4",
            "--json",
        ])
        .arg("--out")
        .arg(out.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let report = common::json_of(output);
    let summary = &report["summary"];
    assert_eq!(summary["demos"], 3);
    assert_eq!(summary["targets"]["block_left"]["demos"], 2);
    assert_eq!(summary["targets"]["block_right"]["demos"], 1);
    let legibility = &summary["targets"]["block_left"]["legibility_raw"];
    assert!(legibility["min"].as_f64().unwrap() > 0.0);
    assert!(legibility["min"].as_f64() <= legibility["max"].as_f64());
    let figures = out.path().join("figures");
    let png = std::fs::metadata(figures.join("dataset.png"))
        .unwrap()
        .len();
    assert!(png > 10_000, "dataset.png: {png} bytes");
    let svg = std::fs::read_to_string(figures.join("dataset.svg")).unwrap();
    assert!(svg.contains("target block_left (2 demos)"), "{svg}");
    assert!(svg.contains("target block_right (1 demo)"));
    let written = dataset::read(&out.path().join("dataset.hdf5"), &DatasetKeys::default()).unwrap();
    assert_eq!(written.demos.len(), 3);
    let kwargs = &written.env_args["env_kwargs"];
    assert_eq!(kwargs["scene"]["control_hz"], 20.0);
    assert_eq!(kwargs["controller"]["max_step_m"], 0.04);
    assert_eq!(written.env_args["demos"]["seed"], 4);
    // The same seed as a library call: the same demos.
    assert_eq!(written.demos, demos(&study(3, 2, 4)));
}
