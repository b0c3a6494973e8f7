//! `legible study --quick` end to end (slow-ish: about 10 s): every file of the run layout
//! that exists so far, stage reuse, and the written scores recomputed from the written paths.

mod common;

use std::path::{Path, PathBuf};

use common::{episodes, legible};
use legible::engine::DrakeArm;
use legible::legibility::{Eq8Norm, ObserverModel, eq8_score, failure_cut, legibility};

fn study_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/block_reach.toml")
}

/// One study at a time: two libtorch processes spinning their OpenMP threads on 2 cores slow
/// each other down by orders of magnitude.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn run_quick(out: &Path, study: &Path) -> serde_json::Value {
    let output = run_quick_with(out, study, &["--json"]);
    common::json_of(output)
}

/// `legible study --quick` with `flags`.
fn run_quick_with(out: &Path, study: &Path, flags: &[&str]) -> std::process::Output {
    legible()
        .args(["study", "--quick"])
        .args(flags)
        .arg("--out")
        .arg(out)
        .arg(study)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// What a run wrote to stderr (not a terminal: the log's plain progress lines), if it
/// succeeded.
fn log_of(output: std::process::Output) -> String {
    common::assert_success(&output);
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn a_quick_study_writes_its_files_and_reuses_them() {
    let _serial = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let log = log_of(run_quick_with(&out, &study_file(), &[]));
    // Progress in a log: a plain line as each stage begins and ends, and the bars' lines.
    for line in [
        // What the profile overrides of the study file, said first.
        "--quick sets demos.count 200 → 8, oracle.max_iterations 200 → 60, evaluation.seeds 50 → 4",
        "stage demos: begun",
        "stage train: begun",
        "stage rollouts-legibility-diffuser: done in ",
    ] {
        assert!(
            log.lines().any(|l| l.starts_with(line)),
            "no {line:?} in\n{log}"
        );
    }
    assert!(
        log.lines()
            .any(|l| l.trim_start().starts_with("train") && l.contains("/20")),
        "no line of the training bar in\n{log}"
    );
    assert!(
        !log.contains('\r') && !log.contains('\u{1b}'),
        "terminal codes in\n{log}"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let drake = DrakeArm::load(
        &root.join("studies/scenes/block_reach.xml"),
        &["block_left".to_string(), "block_right".to_string()],
    )
    .unwrap();
    for file in [
        "config.toml",
        "dataset.hdf5",
        "checkpoint.safetensors",
        "checkpoint-ibc.safetensors",
        "checkpoint-c-bet.safetensors",
        "oracle/plan_left.json",
        "oracle/plan_right.json",
        "rollouts/oracle.jsonl",
        "rollouts/dataset-best.jsonl",
        "figures/dataset.png",
        "figures/plan_left.svg",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    // The rollout lines: DESIGN.md's fields, and Eq. 8 recomputed from the written path.
    for arm in [
        "oracle",
        "dataset-best",
        "ibc",
        "c-bet",
        "diffusion-policy",
        "legibility-diffuser",
    ] {
        let written = episodes(&out.join("rollouts").join(format!("{arm}.jsonl")));
        assert_eq!(written.len(), 4, "{arm}: one line per seed");
        let line: serde_json::Value = serde_json::from_str(
            std::fs::read_to_string(out.join("rollouts").join(format!("{arm}.jsonl")))
                .unwrap()
                .lines()
                .next()
                .unwrap(),
        )
        .unwrap();
        for field in [
            "arm",
            "seed",
            "target",
            "goal",
            "opposing_goal",
            "ee_path",
            "joint_path",
            "object_states",
            "control_dt",
            "success",
            "success_step",
            "legibility_raw",
            "legibility",
            "dragan_legibility",
            "dragan_goals",
            "dragan_end_step",
            "scored",
            "settings",
        ] {
            assert!(line.get(field).is_some(), "{arm}: no field {field}");
        }
        for episode in &written {
            assert_eq!(episode.arm, arm);
            // Eq. 8 until the lift, or for a failure until the authors' cut, against the
            // block opposing the one approached.
            let blocks = [episode.goal, episode.opposing_goal];
            let (approached, last_step) = match episode.success_step {
                Some(step) => (0, step),
                None => {
                    let cut = failure_cut(&episode.ee_path, &blocks, 8, Eq8Norm::ThreeD).unwrap();
                    (cut.block, cut.last_step)
                }
            };
            let recomputed = eq8_score(
                &episode.ee_path,
                blocks[1 - approached],
                Some(last_step),
                8,
                Eq8Norm::ThreeD,
            );
            assert!((recomputed - episode.legibility_raw).abs() < 1e-12);
            let scored = episode.scored.as_ref().unwrap();
            assert_eq!(scored.last_step, last_step);
            assert_eq!(scored.approached == episode.target, approached == 0);
            // Dragan's legibility of the reach to its first arrival above the target.
            let goals = episode.dragan_goals.unwrap();
            let end = episode.dragan_end_step.unwrap();
            let distance = |p: &[f64; 3]| {
                (0..3)
                    .map(|i| (p[i] - goals.target[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            let first = episode.ee_path.iter().position(|p| distance(p) <= 0.02);
            assert_eq!(end, first.unwrap_or(episode.ee_path.len() - 1).max(1));
            let observer = ObserverModel {
                rationality: 150.0,
                priors: vec![1.0, 1.0],
            };
            let dragan = legibility(
                &observer,
                &[goals.target, goals.other],
                0,
                &episode.ee_path[..=end],
                episode.control_dt,
            );
            assert!((dragan - episode.dragan_legibility.unwrap()).abs() < 1e-12);
            assert!(episode.legibility.is_some());
            replayable(episode, &drake);
        }
    }
    // The plan file: DESIGN.md's plan fields.
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("oracle/plan_left.json")).unwrap())
            .unwrap();
    for field in [
        "target",
        "goals",
        "joint_path",
        "ee_path",
        "duration",
        "observer_rationality",
        "legibility",
        "predictable_legibility",
        "predictability_cost",
        "budget",
        "status",
        "iterations",
        "seconds",
        "max_violation",
    ] {
        assert!(plan.get(field).is_some(), "plan has no field {field}");
    }

    // A second run reuses every stage and writes the same results.json, byte for byte.
    let results = std::fs::read(out.join("results.json")).unwrap();
    let second = run_quick(&out, &study_file());
    assert_eq!(second["reused"].as_array().unwrap().len(), 11, "{second}");
    assert_eq!(std::fs::read(out.join("results.json")).unwrap(), results);
    let log = log_of(run_quick_with(&out, &study_file(), &["--quiet"]));
    assert!(!log.contains("stage "), "--quiet, yet\n{log}");
    for file in [
        "results.json",
        "tables/table1_legibility.md",
        "tables/table2_success.tex",
        "figures/rollouts.png",
        "figures/observer.svg",
        "figures/legibility_success.png",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }

    replay_and_export(&out, dir.path());

    // A changed evaluation setting reruns only the rollouts.
    let changed = common::study_text().replace("first_seed = 0", "first_seed = 100");
    let changed_file = dir.path().join("block_reach.toml");
    std::fs::write(&changed_file, changed).unwrap();
    let third = run_quick(&out, &changed_file);
    assert_eq!(
        reused(&third),
        ["demos", "train-ibc", "train-c-bet", "train", "oracle"],
        "{third}"
    );
    let seeds: Vec<u64> = episodes(&out.join("rollouts/oracle.jsonl"))
        .iter()
        .map(|e| e.seed)
        .collect();
    assert!(seeds.iter().all(|&seed| seed >= 100), "{seeds:?}");

    // A changed training setting trains again from scratch (the old checkpoint is not
    // resumed) and reruns only the learned arms.
    let retrained = std::fs::read_to_string(&changed_file).unwrap().replace(
        "checkpoint_every = 1000\nseed = 0",
        "checkpoint_every = 1000\nseed = 1",
    );
    std::fs::write(&changed_file, retrained).unwrap();
    let fourth = run_quick(&out, &changed_file);
    assert_eq!(
        reused(&fourth),
        [
            "demos",
            "train-ibc",
            "train-c-bet",
            "oracle",
            "rollouts-oracle",
            "rollouts-dataset-best",
            "rollouts-ibc",
            "rollouts-c-bet"
        ],
        "{fourth}"
    );
}

/// A rollout's joint path and object states are the motion its `ee_path` shows: aligned step
/// for step, Drake's FK of every recorded joint row at the recorded end effector, the goals at
/// the objects' first poses, and each block's orientation a unit quaternion.
fn replayable(episode: &legible::eval::Episode, drake: &DrakeArm) {
    let steps = episode.ee_path.len();
    assert_eq!(episode.joint_path.len(), steps, "{}", episode.arm);
    assert_eq!(episode.object_states.len(), steps, "{}", episode.arm);
    let q: Vec<[f64; 7]> = episode
        .joint_path
        .iter()
        .map(|row| std::array::from_fn(|joint| row[joint]))
        .collect();
    for (k, kinematics) in drake.fk_jacobian(&q).unwrap().iter().enumerate() {
        for axis in 0..3 {
            let error = (kinematics.position[axis] - episode.ee_path[k][axis]).abs();
            assert!(error < 1e-6, "{} step {k}: FK off by {error}", episode.arm);
        }
        let opening = episode.joint_path[k][7];
        assert!(
            (0.0..=0.081).contains(&opening),
            "gripper opening {opening}"
        );
    }
    let (target, other) = match episode.target.as_str() {
        "block_left" => (0, 1),
        _ => (1, 0),
    };
    let first = &episode.object_states[0];
    assert_eq!(first[target][..3], episode.goal);
    assert_eq!(first[other][..3], episode.opposing_goal);
    for state in episode.object_states.iter().flatten() {
        assert_eq!(state.len(), 7);
        let norm: f64 = state[3..].iter().map(|x| x * x).sum();
        assert!((norm - 1.0).abs() < 1e-9, "quaternion norm² {norm}");
    }
}

/// `legible replay` and `legible export` on the quick run `run`: the page of each arm's first
/// seed, a rollout's and a plan's CSV with the recorded joints, and every bad input named.
fn replay_and_export(run: &Path, scratch: &Path) {
    let legible_in = |args: &[&str]| {
        legible()
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap()
    };
    let run_arg = run.to_str().unwrap();
    let page = scratch.join("replay.html");
    let replayed = common::json_of(legible_in(&[
        "replay",
        run_arg,
        "--json",
        "--out",
        page.to_str().unwrap(),
    ]));
    // One per arm with rollouts: the oracle, the replay, IBC, C-BeT and the two diffusion arms.
    assert_eq!(
        replayed["rollouts"].as_array().unwrap().len(),
        6,
        "{replayed}"
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.len() > 1_000_000 && html.contains("oracle · seed 0"));

    let csv = scratch.join("ld.csv");
    common::json_of(legible_in(&[
        "export",
        run_arg,
        "--json",
        "--arm",
        "legibility-diffuser",
        "--seed",
        "2",
        "--out",
        csv.to_str().unwrap(),
    ]));
    let episode = episodes(&run.join("rollouts/legibility-diffuser.jsonl"))
        .into_iter()
        .find(|e| e.seed == 2)
        .unwrap();
    let (header, rows) = csv_rows(&csv);
    assert!(header.starts_with("time_s,joint1_rad,"));
    assert_eq!(rows.len(), episode.joint_path.len());
    for (k, row) in rows.iter().enumerate() {
        assert!((row[0] - k as f64 * episode.control_dt).abs() < 1e-9);
        assert_eq!(row[1..], episode.joint_path[k]);
    }

    let plan_csv = scratch.join("plan.csv");
    common::json_of(legible_in(&[
        "export",
        run_arg,
        "--json",
        "--plan",
        "right",
        "--out",
        plan_csv.to_str().unwrap(),
    ]));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("oracle/plan_right.json")).unwrap())
            .unwrap();
    let waypoints = plan["joint_path"].as_array().unwrap();
    let (_, rows) = csv_rows(&plan_csv);
    let last = rows.last().unwrap();
    assert_eq!(rows.len(), waypoints.len());
    assert!((last[0] - plan["duration"].as_f64().unwrap()).abs() < 1e-12);
    let planned: Vec<f64> = serde_json::from_value(waypoints.last().unwrap().clone()).unwrap();
    assert_eq!(last[1..8], planned[..]);
    assert_eq!(last[8], 0.08, "the gripper open, as at home");

    // Bad input: each named.
    let empty = scratch.join("no_rollouts");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::copy(run.join("config.toml"), empty.join("config.toml")).unwrap();
    let html_out = page.to_str().unwrap();
    for (args, message) in [
        (
            vec!["replay", empty.to_str().unwrap(), "--out", html_out],
            "has no rollouts",
        ),
        (
            vec!["replay", run_arg, "--arm", "nobody", "--out", html_out],
            "--arm nobody: ",
        ),
        (
            vec!["replay", run_arg, "--seeds", "0,99", "--out", html_out],
            "seed 99: ibc has no episode of that seed",
        ),
        (
            vec!["replay", run_arg, "--out", "/proc/no/page.html"],
            "cannot write /proc/no/page.html",
        ),
        (
            vec!["export", run_arg, "--plan", "middle", "--out", html_out],
            "--plan \"middle\" is not a target",
        ),
        (
            vec![
                "export", run_arg, "--arm", "oracle", "--seed", "4", "--out", html_out,
            ],
            "its seeds are 0–3",
        ),
    ] {
        let output = legible_in(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
}

/// An exported CSV: its header row and its rows of numbers.
fn csv_rows(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|line| line.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The stages a study's `--json` summary says it reused.
/// The proof that block reach's objects come from the scene: a third block in the MJCF and
/// nothing else changed gives a study whose demos, plans and episodes span the three blocks,
/// each episode scored against the block nearest its target (g⁻).
#[test]
fn a_three_block_scene_runs_the_quick_study_end_to_end() {
    let _serial = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let study =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/three_blocks/three_blocks.toml");
    run_quick(&out, &study);
    let names = ["block_left", "block_middle", "block_right"];
    for short in ["left", "middle", "right"] {
        let plan = out.join("oracle").join(format!("plan_{short}.json"));
        let plan: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
        assert_eq!(plan["target"], short);
        assert_eq!(plan["goals"].as_object().unwrap().len(), 3, "{plan}");
    }
    let dataset = legible::engine::dataset::read(
        &out.join("dataset.hdf5"),
        &legible::settings::DatasetKeys::default(),
    )
    .unwrap();
    // 8 demos, block i mod 3: 3, 3 and 2, each row holding the three blocks' centres.
    let per_target: Vec<usize> = names
        .iter()
        .map(|name| dataset.demos.iter().filter(|d| d.target == *name).count())
        .collect();
    assert_eq!(per_target, [3, 3, 2]);
    assert!(dataset.demos.iter().all(|d| d.objects[0].len() == 9));
    for arm in [
        "oracle",
        "dataset-best",
        "diffusion-policy",
        "legibility-diffuser",
    ] {
        for episode in episodes(&out.join("rollouts").join(format!("{arm}.jsonl"))) {
            assert!(
                names.contains(&episode.target.as_str()),
                "{arm}: {}",
                episode.target
            );
            // g⁻ is the nearest other block: the middle one for an outer target, an outer one
            // for the middle target (the blocks are 15 cm apart, jittered by 2 cm at most).
            let across = (episode.goal[1] - episode.opposing_goal[1]).abs();
            assert!((0.10..0.20).contains(&across), "{arm}: {across}");
            if episode.target != "block_middle" {
                assert!(
                    episode.opposing_goal[1].abs() < 0.03,
                    "{arm}: {:?}",
                    episode.opposing_goal
                );
            }
        }
    }
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let normalization = results["normalization"].as_object().unwrap();
    assert_eq!(normalization.len(), 3, "one Eq. 8 normalization per block");
}

/// One writer per run directory: a second study on the same `--out` is refused at once, naming
/// the first one's PID and command, and the first finishes undisturbed.
#[test]
fn a_second_writer_of_a_run_directory_is_refused_naming_the_first() {
    let _serial = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut first = legible()
        .args(["study", "--quick", "--quiet", "--out"])
        .arg(&out)
        .arg(study_file())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .spawn()
        .unwrap();
    // The lock is taken before the first stage; wait until it is written.
    let lock = out.join(".lock");
    for _ in 0..200 {
        if std::fs::read_to_string(&lock).is_ok_and(|text| text.starts_with("PID")) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(25));
    }
    let second = legible()
        .args(["study", "--quick", "--quiet", "--out"])
        .arg(&out)
        .arg(study_file())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(second.status.code(), Some(1));
    let error = String::from_utf8(second.stderr).unwrap();
    assert!(
        error.contains(&format!("is in use by PID {} (", first.id())) && error.contains("study"),
        "{error}"
    );
    // The first need not finish: what it leaves is a killed run's (tested below).
    first.kill().unwrap();
    first.wait().unwrap();
}

fn reused(summary: &serde_json::Value) -> Vec<&str> {
    summary["reused"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect()
}

/// Without the time per stage, which differs between runs.
fn results_without_times(path: &Path) -> serde_json::Value {
    let mut results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    results.as_object_mut().unwrap().remove("seconds_per_stage");
    results
}

#[test]
fn a_study_killed_mid_run_resumes_to_the_same_results() {
    let _serial = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let dir = tempfile::tempdir().unwrap();
    // The shared quick run, made once for the tests that only read it.
    let (study_file, clean, _) = common::quick_sweep_run(&dir.path().join("clean"));
    let study_file = || study_file.clone();
    let killed = dir.path().join("killed");
    for delay_ms in [1500, 4000] {
        let mut child = legible()
            .args(["study", "--quick", "--quiet", "--out"])
            .arg(&killed)
            .arg(study_file())
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
    }
    run_quick(&killed, &study_file());
    assert_eq!(
        results_without_times(&killed.join("results.json")),
        results_without_times(&clean.join("results.json"))
    );
    let leftovers: Vec<_> = walk(&killed)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".partial"))
        .collect();
    assert!(
        leftovers.is_empty(),
        "half-written files left: {leftovers:?}"
    );
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            found.extend(walk(&path));
        } else {
            found.push(path);
        }
    }
    found
}

/// With the blocks where the plan expects them (jitter 0), the oracle's executed reach, scored
/// by Dragan's legibility like every rollout, scores within 2% of its plan's legibility: the
/// rollout measure and the optimizer's objective are the same functional.
#[test]
fn the_oracles_executed_reach_scores_its_plans_dragan_legibility() {
    let _serial = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("still.toml");
    let text = common::study_text().replace("jitter_m = 0.02", "jitter_m = 0.0");
    assert!(text.contains("jitter_m = 0.0\n"));
    std::fs::write(&study, text).unwrap();
    let out = dir.path().join("run");
    run_quick(&out, &study);
    for episode in episodes(&out.join("rollouts/oracle.jsonl")) {
        let short = episode.target.trim_start_matches("block_");
        let plan: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("oracle/plan_{short}.json"))).unwrap(),
        )
        .unwrap();
        let planned = plan["legibility"].as_f64().unwrap();
        let executed = episode.dragan_legibility.unwrap();
        println!(
            "seed {} ({short}): executed {executed:.4} to step {}, planned {planned:.4}",
            episode.seed,
            episode.dragan_end_step.unwrap()
        );
        assert!(
            (executed - planned).abs() <= 0.02 * planned,
            "seed {}: executed {executed}, planned {planned}",
            episode.seed
        );
    }
}

/// `legible report RUN` redoes a run's `results.json` from the rollout files its study's
/// stage graph names, and refuses a run that lost an episode (a line deleted) or a whole
/// file, naming the file and its stage.
#[test]
fn report_redoes_a_run_and_refuses_one_missing_a_rollouts_file() {
    let _serial = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (_, run_dir, _) = common::quick_sweep_run(dir.path());
    let before = results_without_times(&run_dir.join("results.json"));
    common::assert_success(&common::run(&["report", "--quiet"], &[&run_dir]));
    assert_eq!(results_without_times(&run_dir.join("results.json")), before);
    let ibc = run_dir.join("rollouts/ibc.jsonl");
    let text = std::fs::read_to_string(&ibc).unwrap();
    let shorter: String = text
        .lines()
        .skip(1)
        .map(|line| format!("{line}\n"))
        .collect();
    std::fs::write(&ibc, &shorter).unwrap();
    let output = common::run(&["report", "--quiet"], &[&run_dir]);
    assert_eq!(output.status.code(), Some(1));
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains(&format!(
            "rollouts/ibc.jsonl: is {} bytes; the stage wrote {}: the run lost or changed data \
             since its stage rollouts-ibc wrote it",
            shorter.len(),
            text.len()
        )),
        "{message}"
    );
    std::fs::remove_file(&ibc).unwrap();
    let output = common::run(&["report", "--quiet"], &[&run_dir]);
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains("rollouts/ibc.jsonl: missing") && message.contains("rollouts-ibc"),
        "{message}"
    );
}

/// A rerun on a run whose dataset was truncated after its stage finished does not reuse it:
/// it says which file is not what the stage wrote, makes it again and ends with the same
/// results; the stages after it, whose outputs are intact, are reused.
#[test]
fn a_damaged_output_is_made_again_not_reused() {
    let _serial = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (study, run_dir, _) = common::quick_sweep_run(dir.path());
    let before = results_without_times(&run_dir.join("results.json"));
    let dataset = run_dir.join("dataset.hdf5");
    let bytes = std::fs::read(&dataset).unwrap();
    std::fs::write(&dataset, &bytes[..bytes.len() / 2]).unwrap();
    let log = log_of(run_quick_with(&run_dir, &study, &[]));
    assert!(
        log.contains(&format!(
            "stage demos: {} is {} bytes; the stage wrote {}: made again",
            dataset.display(),
            bytes.len() / 2,
            bytes.len()
        )),
        "{log}"
    );
    assert!(log.contains("stage train: reused"), "{log}");
    assert_eq!(std::fs::read(&dataset).unwrap(), bytes);
    assert_eq!(results_without_times(&run_dir.join("results.json")), before);
}
