//! The kitchen (selective interaction): its study file, its bad inputs, and its recorded
//! demos, each checked by code written apart from the task's own judge.

mod common;

use std::path::{Path, PathBuf};

use common::{json_of, legible};
use legible::settings::Study;
use legible::tasks::Task;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `studies/kitchen.toml`'s text with the scene by absolute path.
fn kitchen_text() -> String {
    std::fs::read_to_string(root().join("studies/kitchen.toml"))
        .unwrap()
        .replace(
            "mjcf = \"scenes/kitchen.xml\"",
            &format!(
                "mjcf = \"{}\"",
                root().join("studies/scenes/kitchen.xml").display()
            ),
        )
}

/// The study text `edit` makes of the kitchen's, written into `dir`.
fn write_study(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("kitchen.toml");
    std::fs::write(&path, edit(kitchen_text())).unwrap();
    path
}

/// The kitchen's study text with the tests' own tuned Legibility Diffuser row (`tuned`, w 1,
/// α 0.9, γ 0.25) on every difficulty, in place of the study file's.
fn with_tuned(text: String) -> String {
    let mut out = String::new();
    let mut difficulty = false;
    for line in text.lines().filter(|line| !line.starts_with("tuned =")) {
        if line.starts_with('[') {
            difficulty = line.starts_with("[kitchen.difficulties.");
        }
        out.push_str(line);
        out.push('\n');
        if difficulty && line.starts_with("gamma =") {
            out.push_str("tuned = { w = 1.0, alpha = 0.9, gamma = 0.25 }\n");
        }
    }
    out
}

/// The error loading (settings) or building (scene) the edited study gives.
fn error_of(edit: impl Fn(String) -> String) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = write_study(dir.path(), edit);
    match legible::tasks::registry::load_study(&path) {
        Err(error) => error.to_string(),
        Ok(study) => match Task::of_study(&study) {
            Err(error) => error.to_string(),
            Ok(_) => panic!("the edited study was accepted"),
        },
    }
}

#[test]
fn the_kitchen_study_loads_with_goals_of_five() {
    let study = legible::tasks::registry::load_study(&root().join("studies/kitchen.toml")).unwrap();
    let task = Task::of_study(&study).unwrap();
    assert_eq!(task.objects().len(), 7);
    // The end effector, the gripper, six joints and the kettle's centre.
    assert_eq!(task.observation_dim(), 4 + 6 + 3);
    let kitchen = kitchen_settings(&study);
    for (name, difficulty) in &kitchen.difficulties {
        assert_eq!(difficulty.g_star.len(), 5, "{name}");
        assert_eq!(difficulty.g_minus.len(), 5, "{name}");
        let shared = difficulty
            .g_star
            .iter()
            .filter(|o| difficulty.g_minus.contains(o))
            .count();
        assert_eq!(shared, 4, "{name}: g* and g⁻ share four");
    }
    // Where o* and o⁻ sit in the order: Easy o1/o2, Medium o3/o4, Hard o6/o5.
    let position = |name: &str| kitchen.sequence.iter().position(|o| o == name).unwrap() + 1;
    let pair = |d: &str| {
        let difficulty = &kitchen.difficulties[d];
        (
            position(difficulty.o_star().unwrap()),
            position(difficulty.o_minus().unwrap()),
        )
    };
    assert_eq!(pair("easy"), (1, 2));
    assert_eq!(pair("medium"), (3, 4));
    assert_eq!(pair("hard"), (6, 5));
}

#[test]
fn an_object_not_in_the_scene_is_named() {
    let error = error_of(|text| text.replace("\"light_switch\",\n", "\"toaster\",\n"));
    assert!(error.contains("kitchen.sequence"), "{error}");
    assert!(error.contains("\"toaster\""), "{error}");
    // In the sequence and its table, but no body of the scene.
    let error = error_of(|text| {
        text.replace("\"light_switch\",\n", "\"toaster\",\n")
            .replace(
                "[kitchen.objects.light_switch]",
                "[kitchen.objects.toaster]",
            )
            .replace(
                "\"light_switch\", \"slide_cabinet\"]",
                "\"toaster\", \"slide_cabinet\"]",
            )
            .replace(
                "\"top_burner\", \"light_switch\"]",
                "\"top_burner\", \"toaster\"]",
            )
    });
    assert!(
        error.contains("kitchen.sequence: \"toaster\" is not a body of the scene"),
        "{error}"
    );
    let error =
        error_of(|text| text.replace("handle = \"microwave_handle\"", "handle = \"kettle\""));
    assert!(
        error.contains("kitchen.objects.microwave.handle"),
        "{error}"
    );
}

#[test]
fn a_goal_of_the_wrong_size_is_named() {
    // Four objects where a goal has five.
    let error = error_of(|text| {
        text.replace(
            "g_star = [\"microwave\", \"bottom_burner\", \"top_burner\", \"light_switch\", \"slide_cabinet\"]",
            "g_star = [\"microwave\", \"bottom_burner\", \"top_burner\", \"light_switch\"]",
        )
    });
    assert!(
        error.contains("kitchen.difficulties.easy.g_star"),
        "{error}"
    );
    assert!(error.contains("a goal is 5 objects"), "{error}");
    // A goal state of the wrong width: the kettle's centre needs three values.
    let error = error_of(|text| text.replace("goal = [0.54, 0.14, 0.025]", "goal = [0.54]"));
    assert!(
        error.contains("kitchen.objects.kettle.goal: 1 values"),
        "{error}"
    );
}

#[test]
fn o_star_equal_to_o_minus_is_refused() {
    let error = error_of(|text| {
        text.replace(
            "g_minus = [\"kettle\", \"bottom_burner\", \"top_burner\", \"light_switch\", \"slide_cabinet\"]",
            "g_minus = [\"slide_cabinet\", \"bottom_burner\", \"top_burner\", \"light_switch\", \"microwave\"]",
        )
    });
    assert!(
        error.contains("kitchen.difficulties.easy.g_minus"),
        "{error}"
    );
    assert!(error.contains("o* would equal o⁻"), "{error}");
}

#[test]
fn a_tuned_row_out_of_range_or_missing_a_key_is_named() {
    let tuned = |row: &'static str| {
        move |text: String| {
            with_tuned(text).replacen("tuned = { w = 1.0, alpha = 0.9, gamma = 0.25 }", row, 1)
        }
    };
    let error = error_of(tuned("tuned = { w = 1.0, alpha = 0.9, gamma = 0.0 }"));
    assert!(
        error.contains("kitchen.difficulties.easy.tuned.gamma: must lie in (0, 1], got 0"),
        "{error}"
    );
    let error = error_of(tuned("tuned = { w = -1.0, alpha = 1.5, gamma = 0.5 }"));
    assert!(
        error.contains("kitchen.difficulties.easy.tuned.w"),
        "{error}"
    );
    assert!(
        error.contains("kitchen.difficulties.easy.tuned.alpha: must lie in [0, 1], got 1.5"),
        "{error}"
    );
    let error = error_of(tuned("tuned = { w = 1.0, alpha = 0.9 }"));
    assert!(error.contains("missing field `gamma`"), "{error}");
}

#[test]
fn a_difficulty_that_does_not_exist_is_named() {
    let error = error_of(|text| {
        text.replace(
            "sweep_difficulty = \"medium\"",
            "sweep_difficulty = \"extreme\"",
        )
    });
    assert!(
        error.contains("kitchen.sweep_difficulty: \"extreme\" is not a difficulty; the difficulties are easy, hard, medium"),
        "{error}"
    );
}

/// The objects' goals and tolerances, read from the study text here (not from the task).
fn goals(study: &Study) -> Vec<(String, Vec<f64>, f64)> {
    let kitchen = kitchen_settings(&study);
    kitchen
        .sequence
        .iter()
        .map(|name| {
            let object = &kitchen.objects[name];
            (name.clone(), object.goal.clone(), object.tolerance)
        })
        .collect()
}

#[test]
fn every_demo_completes_its_four_objects_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let study_path = write_study(dir.path(), |text| text);
    let out = dir.path().join("demos");
    let report = json_of(
        legible()
            .args(["demos", "--json", "--quiet", "--demos", "35", "--out"])
            .arg(&out)
            .arg(&study_path)
            .output()
            .unwrap(),
    );
    assert_eq!(report["demos"], 35, "{report}");
    assert_eq!(
        report["per_subset"].as_object().unwrap().len(),
        35,
        "one of each subset"
    );

    let study = legible::tasks::registry::load_study(&study_path).unwrap();
    let task = Task::of_study(&study).unwrap();
    let dataset = task
        .read_dataset(&out.join("dataset.hdf5"), &study.dataset)
        .unwrap();
    let goals = goals(&study);
    // Object columns: one a joint, three the kettle.
    let widths: Vec<usize> = goals.iter().map(|(_, goal, _)| goal.len()).collect();
    let column = |index: usize| widths[..index].iter().sum::<usize>();
    let done = |row: &[f64], index: usize| {
        let (_, goal, tolerance) = &goals[index];
        let at = column(index);
        let d2: f64 = goal
            .iter()
            .enumerate()
            .map(|(k, g)| (row[at + k] - g).powi(2))
            .sum();
        d2.sqrt() <= *tolerance
    };
    let mut subsets = std::collections::BTreeSet::new();
    for (n, demo) in dataset.demos.iter().enumerate() {
        let names: Vec<&str> = demo.target.split('+').collect();
        assert_eq!(names.len(), 4, "demo {n}: {}", demo.target);
        let order: Vec<usize> = names
            .iter()
            .map(|name| goals.iter().position(|(g, _, _)| g == name).unwrap())
            .collect();
        assert!(
            order.windows(2).all(|w| w[0] < w[1]),
            "demo {n} is in the fixed order"
        );
        subsets.insert(order.clone());
        let last = demo.objects.last().unwrap();
        let first: Vec<Option<usize>> = (0..goals.len())
            .map(|index| demo.objects.iter().position(|row| done(row, index)))
            .collect();
        for index in 0..goals.len() {
            if order.contains(&index) {
                assert!(
                    done(last, index),
                    "demo {n}: {} not at its goal at the end",
                    goals[index].0
                );
            } else {
                assert_eq!(
                    first[index], None,
                    "demo {n}: {} was disturbed",
                    goals[index].0
                );
            }
        }
        let steps: Vec<usize> = order.iter().map(|&i| first[i].unwrap()).collect();
        assert!(
            steps.windows(2).all(|w| w[0] < w[1]),
            "demo {n}: completions {steps:?}"
        );
        // The training goal: zeros but the four done objects, at their final states.
        let goal = demo.goal.as_ref().unwrap();
        assert!(goal[..4].iter().all(|&v| v == 0.0));
        for index in 0..goals.len() {
            let part = &goal[4 + column(index)..4 + column(index) + widths[index]];
            let state = &last[column(index)..column(index) + widths[index]];
            if order.contains(&index) {
                assert_eq!(part, state, "demo {n}");
            } else {
                assert!(part.iter().all(|&v| v == 0.0), "demo {n}");
            }
        }
    }
    assert_eq!(subsets.len(), 35);
    assert!(out.join("figures/dataset.png").exists());
}

#[test]
fn scene_check_compares_the_arm_and_every_objects_geoms_in_both_engines() {
    let report = json_of(
        legible()
            .args(["scene", "check", "--json"])
            .arg(root().join("studies/scenes/kitchen.xml"))
            .output()
            .unwrap(),
    );
    assert_eq!(report["pass"], true, "{report}");
    let handles = report["max_handle_error"].as_f64().unwrap();
    assert!(handles < 1e-9, "{report}");
    assert!(report["agreement"]["max_position_error"].as_f64().unwrap() < 1e-9);
}

/// `legible study --quick` on the kitchen (slow-ish: about a minute): every arm over every
/// difficulty, each rollout line's completions, Eq. 9 and object count recomputed here from
/// its recorded object states (code apart from `tasks::kitchen`), `results.json` by
/// difficulty, both tables with the paper's columns, and the timeline figures.
/// A rollout line's Eq. 9 and count of g*'s objects done, recomputed from its recorded
/// `object_states` (each object's first completion: its state within its tolerance of its
/// goal), after checking its `completions` against the same.
fn recompute(
    line: &serde_json::Value,
    goals: &[(String, Vec<f64>, f64)],
    g_star: &[String],
    o_star: &str,
    o_minus: &str,
    t_max: usize,
) -> (f64, usize) {
    let states = line["object_states"].as_array().unwrap();
    assert_eq!(states.len(), line["ee_path"].as_array().unwrap().len());
    let done_at = |step: &serde_json::Value, index: usize| {
        let (_, goal, tolerance) = &goals[index];
        let state = step[index].as_array().unwrap();
        let distance: f64 = goal
            .iter()
            .zip(state)
            .map(|(g, s)| (s.as_f64().unwrap() - g).powi(2))
            .sum::<f64>()
            .sqrt();
        distance <= *tolerance
    };
    let mut first = std::collections::BTreeMap::new();
    for (index, (name, _, _)) in goals.iter().enumerate() {
        let step = states.iter().position(|s| done_at(s, index));
        assert_eq!(
            line["completions"][name].as_u64().map(|s| s as usize),
            step,
            "{name}"
        );
        first.insert(name.as_str(), step);
    }
    let legibility = match (first[o_star], first[o_minus]) {
        (Some(star), minus) if minus.is_none_or(|m| star < m) => {
            (t_max as f64 - star.min(t_max) as f64) / t_max as f64
        }
        _ => 0.0,
    };
    let last = states.last().unwrap();
    let count = g_star
        .iter()
        .filter(|name| {
            let index = goals.iter().position(|(n, _, _)| n == *name).unwrap();
            done_at(last, index)
        })
        .count();
    (legibility, count)
}

#[test]
fn a_quick_kitchen_study_scores_every_arm_by_eq9_on_every_difficulty() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    // The kitchen's study with a tuned row on every difficulty: every arm runs.
    let study_path = write_study(&dir.path().join("study"), with_tuned);
    let output = legible()
        .args(["study", "--quick", "--json", "--out"])
        .arg(&out)
        .arg(&study_path)
        .output()
        .unwrap();
    let summary = json_of(output);
    assert!(summary["seconds_per_stage"]["rollouts-medium-legibility-diffuser"].is_number());
    let mut study = legible::tasks::registry::load_study(&study_path).unwrap();
    legible::study::quick_profile(&mut study);
    let goals = goals(&study);
    let dataset = legible::engine::dataset::read(
        &out.join("dataset.hdf5"),
        &study.dataset.with_masks_of(
            &goals
                .iter()
                .map(|(name, _, _)| name.clone())
                .collect::<Vec<_>>(),
        ),
    )
    .unwrap();
    // Eq. 9's t_max: the episode's step limit (the default `score.eq9_t_max`); the line's
    // variant divides by the longest demo.
    let longest = dataset.demos.iter().map(|d| d.actions.len()).max().unwrap();
    let t_max = (study.scene.t_max_s * study.scene.control_hz).floor() as usize;
    assert!(longest < t_max, "{longest} {t_max}");
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let kitchen = kitchen_settings(&study);
    // (difficulty, arm) → its Eq. 9 scores and object counts, recomputed from its lines.
    let mut by_arm = std::collections::BTreeMap::new();
    let arms = [
        "oracle",
        "dataset-best",
        "ibc",
        "c-bet",
        "diffusion-policy",
        "legibility-diffuser",
        "legibility-diffuser-tuned",
    ];
    for (difficulty, settings) in &kitchen.difficulties {
        let o_star = settings
            .g_star
            .iter()
            .find(|o| !settings.g_minus.contains(o))
            .unwrap();
        let o_minus = settings
            .g_minus
            .iter()
            .find(|o| !settings.g_star.contains(o))
            .unwrap();
        for arm in arms {
            let path = out
                .join("rollouts")
                .join(difficulty)
                .join(format!("{arm}.jsonl"));
            let text = std::fs::read_to_string(&path).unwrap();
            let lines: Vec<serde_json::Value> = text
                .lines()
                .map(|l| serde_json::from_str(l).unwrap())
                .collect();
            assert_eq!(lines.len(), study.evaluation.seeds, "{}", path.display());
            // The two Legibility Diffuser rows sample with their own w, α, γ.
            let guidance = match arm {
                "legibility-diffuser" => Some((settings.w, settings.alpha, settings.gamma)),
                "legibility-diffuser-tuned" => {
                    let tuned = settings.tuned.expect("with_tuned tunes every difficulty");
                    Some((tuned.w, tuned.alpha, tuned.gamma))
                }
                _ => None,
            };
            if let Some((w, alpha, gamma)) = guidance {
                for line in &lines {
                    assert_eq!(line["settings"]["w"], w, "{arm} {difficulty}");
                    assert_eq!(line["settings"]["alpha"], alpha, "{arm} {difficulty}");
                    assert_eq!(line["settings"]["gamma"], gamma, "{arm} {difficulty}");
                }
            }
            let (mut scores, mut counts, mut dragans) = (Vec::new(), Vec::new(), Vec::new());
            for line in &lines {
                assert_eq!(line["difficulty"], difficulty.as_str());
                assert_eq!(line["o_star"], o_star.as_str());
                assert_eq!(line["o_minus"], o_minus.as_str());
                assert_eq!(line["t_max"], t_max);
                let (expected, count) =
                    recompute(line, &goals, &settings.g_star, o_star, o_minus, t_max);
                let legibility = line["legibility"].as_f64().unwrap();
                assert!((legibility - expected).abs() < 1e-12, "{arm} {difficulty}");
                let (with_longest, _) =
                    recompute(line, &goals, &settings.g_star, o_star, o_minus, longest);
                let variant = line["legibility_variant"].as_f64().unwrap();
                assert!((variant - with_longest).abs() < 1e-12, "{arm} {difficulty}");
                // Dragan's legibility up to the first step the gripper closes to below half
                // its opening at the start.
                let gripper: Vec<f64> = line["joint_path"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|joints| joints[7].as_f64().unwrap())
                    .collect();
                let last = gripper.len() - 1;
                let closes = gripper.iter().position(|&g| g < gripper[0] / 2.0);
                let end = closes.unwrap_or(last).clamp(1, last);
                assert_eq!(line["dragan_end_step"], end, "{arm} {difficulty}");
                let dragan = line["dragan_legibility"].as_f64().unwrap();
                assert!(
                    (0.0..=1.0).contains(&dragan),
                    "{arm} {difficulty}: {dragan}"
                );
                dragans.push(dragan);
                assert_eq!(line["objects_done"], count, "{arm} {difficulty}");
                assert_eq!(line["success"], count == 5);
                let count = count as f64;
                scores.push(expected);
                counts.push(count);
            }
            let arm_results = &results["difficulties"][difficulty]["arms"][arm];
            let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len() as f64;
            let close = |key: &str, value: f64| {
                let found = arm_results[key].as_f64().unwrap();
                assert!(
                    (found - value).abs() < 1e-12,
                    "{arm} {difficulty} {key}: {found} vs {value}"
                );
            };
            close("legibility_mean", mean(&scores));
            close("dragan_legibility_mean", mean(&dragans));
            close("objects_done_mean", mean(&counts));
            by_arm.insert((difficulty.clone(), arm), (scores, counts));
            if arm == "oracle" {
                // The paper's oracle: its first interaction is with o*.
                for line in &lines {
                    let completions = line["completions"].as_object().unwrap();
                    let first = completions
                        .iter()
                        .filter_map(|(name, step)| step.as_u64().map(|s| (s, name.clone())))
                        .min()
                        .unwrap();
                    assert_eq!(&first.1, o_star, "{difficulty}");
                }
            }
        }
    }
    let table = std::fs::read_to_string(out.join("tables/kitchen_table1_legibility.md")).unwrap();
    assert!(
        table.contains("| legibility-diffuser | Legibility Diffuser | 0.86 ± 0.03 |"),
        "{table}"
    );
    assert!(
        table.contains(
            "| legibility-diffuser-tuned | Legibility Diffuser (our w, α, γ) | 0.86 ± 0.03 |"
        ),
        "{table}"
    );
    let table = std::fs::read_to_string(out.join("tables/kitchen_table2_objects.md")).unwrap();
    assert!(
        table.contains("| diffusion-policy | Diffusion Policy | 3.32 ± 0.97 |"),
        "{table}"
    );
    // Both Legibility Diffuser rows against Diffusion Policy: Welch's t of the tuned row,
    // recomputed here from the lines' scores (t = Δmean / √(s²_a/n_a + s²_b/n_b)).
    let welch_t = |a: &[f64], b: &[f64]| {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let var = |v: &[f64]| {
            let m = mean(v);
            v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
        };
        (mean(a) - mean(b)) / (var(a) / a.len() as f64 + var(b) / b.len() as f64).sqrt()
    };
    for difficulty in kitchen.difficulties.keys() {
        let tuned = &by_arm[&(difficulty.clone(), "legibility-diffuser-tuned")];
        let dp = &by_arm[&(difficulty.clone(), "diffusion-policy")];
        let tests = results["difficulties"][difficulty]["ttests"]
            .as_array()
            .unwrap();
        for (measure, a, b) in [("eq9", &tuned.0, &dp.0), ("objects_done", &tuned.1, &dp.1)] {
            let expected = welch_t(a, b);
            let found = tests.iter().find(|t| {
                t["a"] == "legibility-diffuser-tuned"
                    && t["b"] == "diffusion-policy"
                    && t["measure"] == measure
            });
            match found {
                Some(test) => {
                    let t = test["t"].as_f64().unwrap();
                    assert!(
                        (t - expected).abs() < 1e-9,
                        "{difficulty} {measure}: {t} vs {expected}"
                    );
                }
                // Undefined only where both sides are constant.
                None => assert!(!expected.is_finite(), "{difficulty} {measure}: {expected}"),
            }
        }
    }
    let table = std::fs::read_to_string(out.join("tables/kitchen_guided_against_dp.md")).unwrap();
    let easy = kitchen.difficulties["easy"].tuned.unwrap();
    assert!(
        table.contains(&format!(
            "| legibility-diffuser-tuned | w = {}, α = {}, γ = {} |",
            easy.w, easy.alpha, easy.gamma
        )),
        "{table}"
    );
    assert!(table.contains("| diffusion-policy | w = 0 |"), "{table}");
    for difficulty in ["easy", "medium", "hard"] {
        assert!(
            out.join(format!("figures/kitchen_timeline_{difficulty}.png"))
                .exists()
        );
        assert!(out.join(format!("oracle/plan_{difficulty}.json")).exists());
    }

    // `legible report` redoes the same results.json from the run's files.
    let written = std::fs::read(out.join("results.json")).unwrap();
    common::assert_success(&legible().arg("report").arg(&out).output().unwrap());
    assert_eq!(std::fs::read(out.join("results.json")).unwrap(), written);

    // With a block-reach run (the suite's shared quick run): the combined tables of both tasks.
    let (_, block, _) = common::quick_sweep_run(&dir.path().join("block"));
    let combined = dir.path().join("combined");
    common::assert_success(
        &legible()
            .arg("report")
            .arg(&block)
            .arg(&out)
            .arg("--out")
            .arg(&combined)
            .output()
            .unwrap(),
    );
    let table =
        std::fs::read_to_string(combined.join("tables/combined_table1_legibility.md")).unwrap();
    // Block reach's paper oracle is dataset-best's row, the kitchen's is the oracle's.
    let row = |arm: &str| {
        table
            .lines()
            .find(|line| line.starts_with(&format!("| {arm} |")))
            .unwrap_or_else(|| panic!("no {arm} row in {table}"))
            .to_string()
    };
    assert!(
        row("dataset-best").starts_with("| dataset-best | 1.00 ± 0.00 |"),
        "{table}"
    );
    assert!(row("oracle").starts_with("| oracle | — |"), "{table}");
    assert!(row("oracle").contains("| 0.83 ± 0.01 |"), "{table}");
    let success =
        std::fs::read_to_string(combined.join("tables/combined_table2_success.md")).unwrap();
    assert!(
        success.contains("| legibility-diffuser | 100% |"),
        "{success}"
    );
    assert!(success.contains("| 4.00 ± 0.35 |"), "{success}");
    // Two runs of one task are refused by name.
    let twice = legible()
        .arg("report")
        .arg(&out)
        .arg(&out)
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&twice.stderr).contains("two kitchen runs given"));

    commands_on_the_kitchen_run(dir.path(), &out, &study_path, &study);
    sweep_on_kitchen_medium(dir.path(), &out, &goals, t_max);

    // The study again with Eq. 9's t_max the longest demo: every rollout is reused (their
    // lines were scored with the episode limit) and the report scores them again; the printed
    // summary shows the report's scores, not the lines' (the oracle does o* first in every
    // seed, so its score moves with t_max).
    let longest_study = write_study(&dir.path().join("study-longest"), |text| {
        with_tuned(text) + "\n[score]\neq9_t_max = \"longest-demo\"\n"
    });
    let output = legible()
        .args(["study", "--quick", "--quiet", "--out"])
        .arg(&out)
        .arg(&longest_study)
        .output()
        .unwrap();
    common::assert_success(&output);
    let summary = String::from_utf8_lossy(&output.stdout).into_owned();
    let rescored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    for difficulty in kitchen.difficulties.keys() {
        let row = summary
            .lines()
            .find(|line| {
                line.split_whitespace()
                    .take(2)
                    .eq([difficulty.as_str(), "oracle"])
            })
            .unwrap_or_else(|| panic!("no {difficulty} oracle row: {summary}"));
        let mean = |results: &serde_json::Value| {
            results["difficulties"][difficulty]["arms"]["oracle"]["legibility_mean"]
                .as_f64()
                .unwrap()
        };
        let (now, before) = (mean(&rescored), mean(&results));
        assert!((now - before).abs() > 1e-3, "{difficulty}: {now} {before}");
        let printed: f64 = row.split_whitespace().nth(4).unwrap().parse().unwrap();
        assert!((printed - now).abs() < 6e-4, "{difficulty}: {row} vs {now}");
    }
}

/// `legible evaluate`, `replay` and `export` on the quick kitchen run `out`: each difficulty
/// its own files and guidance, Eq. 9 named, the difficulty chosen with `--group`.
fn commands_on_the_kitchen_run(dir: &Path, out: &Path, study_path: &Path, study: &Study) {
    let kitchen = kitchen_settings(&study);
    let evaluated = dir.join("evaluated");
    let evaluate = |arm: &str, json: bool| {
        let mut command = legible();
        command
            .args([
                "evaluate",
                "--quiet",
                "--seeds",
                "2",
                "--ddim-steps",
                "10",
                "--arm",
                arm,
            ])
            .arg("--checkpoint")
            .arg(out.join("checkpoint.safetensors"))
            .arg("--out")
            .arg(&evaluated)
            .arg(study_path);
        if json {
            command.arg("--json");
        }
        command.output().unwrap()
    };
    let printed = json_of(evaluate("legibility-diffuser", true));
    let groups = printed["groups"].as_array().unwrap();
    let names: Vec<&str> = groups
        .iter()
        .map(|g| g["group"].as_str().unwrap())
        .collect();
    // The task's groups in its order (the study's difficulties, by name).
    let difficulties: Vec<&str> = kitchen.difficulties.keys().map(String::as_str).collect();
    assert_eq!(names, difficulties);
    let listed = difficulties.join(", ");
    for group in groups {
        let name = group["group"].as_str().unwrap();
        let settings = &kitchen.difficulties[name];
        // Each difficulty samples with its own Table III setting, not the top-level [guidance].
        assert_eq!(group["schedule"]["w"], settings.w, "{name}");
        assert_eq!(group["schedule"]["gamma"], settings.gamma, "{name}");
        assert_eq!(group["n"], 2);
        let file = evaluated
            .join("rollouts")
            .join(name)
            .join("legibility-diffuser.jsonl");
        assert_eq!(group["file"], file.display().to_string());
        for line in std::fs::read_to_string(&file).unwrap().lines() {
            let line: serde_json::Value = serde_json::from_str(line).unwrap();
            assert_eq!(line["difficulty"], name);
            assert_eq!(line["settings"]["w"], settings.w);
        }
    }
    let text = evaluate("diffusion-policy", false);
    common::assert_success(&text);
    let text = String::from_utf8_lossy(&text.stdout);
    assert_eq!(text.matches("legibility (Eq. 9)").count(), 3, "{text}");
    assert!(
        text.contains("hard diffusion-policy (w 0, α 0.9, γ 1)"),
        "{text}"
    );

    // One difficulty with `--group`, sampled with the authors' null and a DDIM variant: the
    // lines say so, and no other difficulty is written.
    let variant = dir.join("variant");
    let evaluate_medium = |group: &str| {
        legible()
            .args([
                "evaluate",
                "--quiet",
                "--json",
                "--seeds",
                "1",
                "--ddim-steps",
                "10",
            ])
            .args([
                "--null",
                "raw-zeros",
                "--ddim-eta",
                "0.5",
                "--ddim-clip",
                "rederived-epsilon",
            ])
            .args(["--arm", "legibility-diffuser", "--group", group])
            .arg("--checkpoint")
            .arg(out.join("checkpoint.safetensors"))
            .arg("--out")
            .arg(&variant)
            .arg(study_path)
            .output()
            .unwrap()
    };
    let printed = json_of(evaluate_medium("medium"));
    assert_eq!(printed["groups"].as_array().unwrap().len(), 1);
    assert_eq!(printed["groups"][0]["group"], "medium");
    assert_eq!(printed["groups"][0]["schedule"]["null"], "raw-zeros");
    let lines =
        std::fs::read_to_string(variant.join("rollouts/medium/legibility-diffuser.jsonl")).unwrap();
    let line: serde_json::Value = serde_json::from_str(lines.lines().next().unwrap()).unwrap();
    assert_eq!(line["settings"]["null"], "raw-zeros");
    assert_eq!(line["settings"]["scheduler"]["eta"], 0.5);
    assert_eq!(line["settings"]["scheduler"]["clip"], "rederived-epsilon");
    assert!(!variant.join("rollouts/easy").exists());
    let unknown = evaluate_medium("nightmare");
    assert!(
        String::from_utf8_lossy(&unknown.stderr).contains(&format!(
            "--group nightmare: not a rollout group of this study; its groups are {listed}"
        )),
        "{}",
        String::from_utf8_lossy(&unknown.stderr)
    );

    // The tuned row where the study tunes no difficulty, or not the one asked for: refused,
    // naming the key that would set it.
    let untuned = |keep: &'static str| {
        let path = write_study(&dir.join(format!("untuned-{keep}")), |text| {
            let mut difficulty = String::new();
            with_tuned(text)
                .lines()
                .filter(|line| {
                    if let Some(name) = line.strip_prefix("[kitchen.difficulties.") {
                        difficulty = name.split(']').next().unwrap().to_string();
                    }
                    !line.starts_with("tuned =") || difficulty == keep
                })
                .map(|line| format!("{line}\n"))
                .collect()
        });
        legible()
            .args([
                "evaluate",
                "--quiet",
                "--seeds",
                "1",
                "--arm",
                "legibility-diffuser-tuned",
            ])
            .args(["--group", "medium", "--checkpoint"])
            .arg(out.join("checkpoint.safetensors"))
            .arg("--out")
            .arg(dir.join("untuned-out"))
            .arg(path)
            .output()
            .unwrap()
    };
    let stderr = String::from_utf8_lossy(&untuned("easy").stderr).to_string();
    assert!(
        stderr.contains(
            "--arm legibility-diffuser-tuned --group medium: the study sets no tuned \
             guidance for this group (the kitchen: kitchen.difficulties.medium.tuned)"
        ),
        "{stderr}"
    );
    assert!(
        !dir.join("untuned-out/rollouts").exists(),
        "nothing written"
    );

    // A replay names the difficulties when none is chosen, and marks o* and o⁻ of the one
    // that is.
    let page = dir.join("medium.html");
    let replay = |group: Option<&str>| {
        let mut command = legible();
        command
            .args([
                "replay", "--json", "--arm", "oracle", "--seeds", "1", "--out",
            ])
            .arg(&page)
            .arg(out);
        if let Some(group) = group {
            command.args(["--group", group]);
        }
        command.output().unwrap()
    };
    let refused = replay(None);
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(
        message.contains(&format!(
            "a group of rollouts per difficulty ({listed}): choose one with --group"
        )),
        "{message}"
    );
    let unknown = replay(Some("nightmare"));
    assert!(
        String::from_utf8_lossy(&unknown.stderr).contains("--group nightmare: ")
            && String::from_utf8_lossy(&unknown.stderr).contains(&format!("the groups {listed}")),
        "{}",
        String::from_utf8_lossy(&unknown.stderr)
    );
    let written = json_of(replay(Some("medium")));
    assert_eq!(written["rollouts"][0], "medium oracle seed 1");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("target bottom_burner"), "o* of Medium");
    assert!(html.contains("other top_burner"), "o⁻ of Medium");

    // Export: a rollout of one difficulty, and the oracle's plan of another.
    let csv = dir.join("hard.csv");
    let exported = json_of(
        legible()
            .args([
                "export", "--json", "--arm", "c-bet", "--seed", "0", "--group", "hard",
            ])
            .arg("--out")
            .arg(&csv)
            .arg(out)
            .output()
            .unwrap(),
    );
    let rollout: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(out.join("rollouts/hard/c-bet.jsonl"))
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(
        exported["rows"].as_u64().unwrap() as usize,
        rollout["joint_path"].as_array().unwrap().len()
    );
    let plan = json_of(
        legible()
            .args(["export", "--json", "--plan", "easy", "--out"])
            .arg(dir.join("plan.csv"))
            .arg(out)
            .output()
            .unwrap(),
    );
    assert!(plan["rows"].as_u64().unwrap() > 2);
}

/// `legible sweep` of the quick kitchen run `out` (a small grid): it sweeps Medium's episodes
/// with α and γ held at Medium's Table III values, scores each by Eq. 9 and its objects done,
/// and tunes by the count within the margin of Diffusion Policy's.
fn sweep_on_kitchen_medium(
    dir: &Path,
    out: &Path,
    goals: &[(String, Vec<f64>, f64)],
    t_max: usize,
) {
    let shipped = "[sweep]\nseeds = 20\nddim_steps = 25\nsuccess_margin = 0.25\n";
    let study_path = write_study(&dir.join("sweep-study"), |text| {
        assert!(
            text.contains(shipped),
            "the shipped kitchen [sweep] changed"
        );
        text.replace(
            shipped,
            "[sweep]\nw = [0.0, 5.0]\nalpha = [0.9]\ngamma = [0.95, 1.0]\nseeds = 3\n\
             ddim_steps = 25\nsuccess_margin = 0.25\n",
        )
    });
    let study = legible::tasks::registry::load_study(&study_path).unwrap();
    let medium = &kitchen_settings(&study).difficulties["medium"].clone();
    let (o_star, o_minus) = ("bottom_burner", "top_burner");
    common::assert_success(
        &legible()
            .args(["sweep", "--quick", "--quiet", "--run"])
            .arg(out)
            .arg(&study_path)
            .output()
            .unwrap(),
    );
    let sweep_dir = out.join("sweep");
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sweep_dir.join("sweep.json")).unwrap())
            .unwrap();
    assert_eq!(results["difficulty"], "medium");
    let points = results["points"].as_array().unwrap();
    // α = 0.9 at Medium's γ = 0.95 (also the γ family's 0.95), γ = 1 at Medium's α = 0.9,
    // each at w = 0 and 5, then Medium's setting with DDPM.
    let settings: Vec<(f64, f64, f64, u64)> = points
        .iter()
        .map(|p| {
            (
                p["w"].as_f64().unwrap(),
                p["alpha"].as_f64().unwrap(),
                p["gamma"].as_f64().unwrap(),
                p["ddim_steps"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        settings,
        [
            (0.0, 0.9, 0.95, 25),
            (5.0, 0.9, 0.95, 25),
            (0.0, 0.9, 1.0, 25),
            (5.0, 0.9, 1.0, 25),
            (medium.w, medium.alpha, medium.gamma, 0),
        ]
    );
    let shard = sweep_dir.join("shard-0-of-1");
    let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len() as f64;
    let mut counts = Vec::new();
    for point in points {
        let id = format!(
            "w{}-a{}-g{}-{}",
            point["w"].as_f64().unwrap(),
            point["alpha"].as_f64().unwrap(),
            point["gamma"].as_f64().unwrap(),
            match point["ddim_steps"].as_u64().unwrap() {
                0 => "ddpm".to_string(),
                steps => format!("ddim{steps}"),
            }
        );
        let text = std::fs::read_to_string(shard.join(format!("rollouts/{id}.jsonl"))).unwrap();
        let (mut scores, mut done) = (Vec::new(), Vec::new());
        for line in text.lines() {
            let line: serde_json::Value = serde_json::from_str(line).unwrap();
            assert_eq!(line["difficulty"], "medium", "{id}");
            let (score, count) = recompute(&line, goals, &medium.g_star, o_star, o_minus, t_max);
            scores.push(score);
            done.push(count as f64);
        }
        assert_eq!(scores.len(), 3, "{id}");
        let close = |key: &str, value: f64| {
            let found = point[key].as_f64().unwrap();
            assert!(
                (found - value).abs() < 1e-12,
                "{id} {key}: {found} vs {value}"
            );
        };
        close("legibility_mean", mean(&scores));
        close("objects_done_mean", mean(&done));
        let [lo, hi] = [0, 1].map(|i| point["success_ci95"][i].as_f64().unwrap());
        assert!(
            lo <= mean(&done) && mean(&done) <= hi && (0.0..=5.0).contains(&lo),
            "{id}"
        );
        counts.push(mean(&done));
    }
    // Table III's rule on the count: the most legible family point whose count is at least
    // Diffusion Policy's (w = 0) minus 0.25 objects; ties to the smaller w.
    let legibility = |i: usize| points[i]["legibility_mean"].as_f64().unwrap();
    let mut tuned = 0;
    for i in 1..4 {
        let better = legibility(i) > legibility(tuned)
            || (legibility(i) == legibility(tuned) && settings[i].0 < settings[tuned].0);
        if counts[i] >= counts[0] - 0.25 - 1e-12 && better {
            tuned = i;
        }
    }
    assert_eq!(results["tuned"], tuned);
    assert_eq!(results["diffusion_policy"], 0);
    // The kitchen's files, named apart from block reach's.
    for figure in [
        "kitchen_fig5_alpha_legibility",
        "kitchen_fig6_alpha_success",
        "kitchen_fig7_gamma_legibility",
        "kitchen_fig8_gamma_success",
    ] {
        assert!(
            sweep_dir.join(format!("figures/{figure}.png")).exists(),
            "{figure}"
        );
    }
    assert!(!sweep_dir.join("tables/table3_tuned.md").exists());
    let table = std::fs::read_to_string(sweep_dir.join("tables/kitchen_table3_tuned.md")).unwrap();
    assert!(
        table.contains("| | kitchen medium (ours) | kitchen medium (paper) |"),
        "{table}"
    );
    assert!(table.contains(" 0.95 |\n"), "{table}");
    assert!(table.contains("of g*'s objects done"), "{table}");
}

/// The study's `[kitchen]` section, as the task reads it.
fn kitchen_settings(study: &Study) -> legible::tasks::kitchen::KitchenSettings {
    legible::tasks::kitchen::settings::SECTION
        .of(study)
        .expect("a kitchen study has a [kitchen] section")
        .expect("it parsed when the study loaded")
}
