//! The reporting stage on small, hand-made episodes: `results.json` numbers against
//! independent formulas and scipy, its field names and its bytes, the Fréchet distance to the
//! oracle's plan, every figure file, and the tables beside the paper's numbers.

use std::collections::BTreeMap;
use std::path::Path;

use legible::engine::{Demonstration, Vec3};
use legible::eval::Episode;
use legible::legibility::{ObserverModel, ScoreNormalization};
use legible::report::{Results, compute_results, discrete_frechet, write_results};
use legible::stats::welch_t_test;
use legible::tasks::block_reach::figures::{
    FigureInputs, distance_to_plan, reach_segment, target_belief, write_figures,
};
use legible::tasks::block_reach::tables::write_tables;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const LEFT: Vec3 = [0.55, 0.10, 0.025];
const RIGHT: Vec3 = [0.55, -0.10, 0.025];
const HOME: Vec3 = [0.30, 0.0, 0.45];
const PREGRASP_HEIGHT_M: f64 = 0.10;
const CONTROL_DT: f64 = 0.05;

// Normalized scores per arm; `None` is an episode without a normalization.
const LEGIBILITY_DIFFUSER: [f64; 6] = [1.10, 0.95, 1.25, 1.02, 0.88, 1.17];
const DIFFUSION_POLICY: [f64; 5] = [0.62, 0.91, 0.45, 0.80, 0.71];
const ORACLE: [f64; 3] = [1.30, 1.28, 1.33];
const DATASET: [f64; 4] = [0.20, 0.50, 0.90, 0.35];

// Welch's tests from scipy 1.17.1 (python/test_report_reference.py checks these constants):
//
//     import scipy.stats
//     ld = [1.10, 0.95, 1.25, 1.02, 0.88, 1.17]
//     others = {"dataset": [0.20, 0.50, 0.90, 0.35],
//               "diffusion-policy": [0.62, 0.91, 0.45, 0.80, 0.71],
//               "oracle": [1.30, 1.28, 1.33]}
//     for name, b in others.items():
//         r = scipy.stats.ttest_ind(ld, b, equal_var=False)
//         print(name, repr(float(r.statistic)), repr(float(r.df)), repr(float(r.pvalue)))
//     # and the oracle against the dataset and diffusion-policy, the same way
//
// (a, b, t, df, p)
const SCIPY_LEGIBILITY_DIFFUSER: [(&str, &str, f64, f64, f64); 3] = [
    (
        "legibility-diffuser",
        "dataset",
        3.570983710078309,
        3.8600300892800647,
        0.02478946741896915,
    ),
    (
        "legibility-diffuser",
        "diffusion-policy",
        3.76092878538723,
        7.59490272611973,
        0.006086087128203828,
    ),
    (
        "legibility-diffuser",
        "oracle",
        -4.140154250941398,
        5.62102918317704,
        0.006997877474947478,
    ),
];
const SCIPY_ORACLE: [(&str, &str, f64, f64, f64); 2] = [
    (
        "oracle",
        "dataset",
        5.395024493834714,
        3.0557705446381775,
        0.01189962676193848,
    ),
    (
        "oracle",
        "diffusion-policy",
        7.587375796673231,
        4.2690969810276895,
        0.0012417396622202805,
    ),
];

fn pregrasp(block: Vec3) -> Vec3 {
    [block[0], block[1], block[2] + PREGRASP_HEIGHT_M]
}

/// A reach from HOME to the pre-grasp pose over `block` (40 steps, bowing sideways by
/// `swing_m` at mid-way), then the descent to the block (10 steps) and a 5 cm lift (5 steps).
fn reach_and_lift(block: Vec3, swing_m: f64) -> Vec<Vec3> {
    let goal = pregrasp(block);
    let mut path: Vec<Vec3> = (0..=40)
        .map(|step| {
            let s = step as f64 / 40.0;
            let bow = swing_m * (std::f64::consts::PI * s).sin();
            std::array::from_fn(|axis| {
                HOME[axis] + s * (goal[axis] - HOME[axis]) + if axis == 1 { bow } else { 0.0 }
            })
        })
        .collect();
    let grasp_z = block[2] + 0.005;
    path.extend((1..=10).map(|k| {
        [
            goal[0],
            goal[1],
            goal[2] + k as f64 / 10.0 * (grasp_z - goal[2]),
        ]
    }));
    path.extend((1..=5).map(|k| [goal[0], goal[1], grasp_z + 0.01 * k as f64]));
    path
}

fn episode(arm: &str, index: usize, legibility: Option<f64>, success: bool) -> Episode {
    let (target, goal, opposing_goal, away) = if index.is_multiple_of(2) {
        ("block_left", LEFT, RIGHT, 1.0)
    } else {
        ("block_right", RIGHT, LEFT, -1.0)
    };
    let ee_path = reach_and_lift(goal, away * 0.02 * index as f64);
    Episode {
        arm: arm.to_string(),
        seed: index as u64,
        target: target.to_string(),
        goal,
        opposing_goal,
        success_step: success.then_some(ee_path.len() - 1),
        ee_path,
        joint_path: Vec::new(),
        object_states: Vec::new(),
        control_dt: CONTROL_DT,
        success,
        dragan_legibility: None,
        dragan_goals: None,
        dragan_end_step: None,
        scored: None,
        legibility_raw: legibility.unwrap_or(0.0) * 3.0 + 1.0,
        legibility,
        legibility_variant: legibility.map(|l| l / 2.0),
        settings: serde_json::json!({}),
        task_fields: Default::default(),
    }
}

/// Every arm's episodes: legibility-diffuser fails once, diffusion-policy once and has one
/// episode without a normalized score.
fn arms() -> BTreeMap<String, Vec<Episode>> {
    let scored = |arm: &str, scores: &[f64], failures: &[usize]| -> Vec<Episode> {
        scores
            .iter()
            .enumerate()
            .map(|(i, &score)| episode(arm, i, Some(score), !failures.contains(&i)))
            .collect()
    };
    let mut arms = BTreeMap::new();
    arms.insert(
        "legibility-diffuser".to_string(),
        scored("legibility-diffuser", &LEGIBILITY_DIFFUSER, &[3]),
    );
    let mut diffusion = scored("diffusion-policy", &DIFFUSION_POLICY, &[2]);
    diffusion.push(episode("diffusion-policy", 5, None, true));
    arms.insert("diffusion-policy".to_string(), diffusion);
    arms.insert("oracle".to_string(), scored("oracle", &ORACLE, &[]));
    arms.insert("dataset".to_string(), scored("dataset", &DATASET, &[]));
    arms
}

fn normalization() -> BTreeMap<String, ScoreNormalization> {
    BTreeMap::from([
        (
            "block_left".to_string(),
            ScoreNormalization { min: 1.5, max: 4.0 },
        ),
        (
            "block_right".to_string(),
            ScoreNormalization { min: 1.2, max: 3.8 },
        ),
    ])
}

fn results(arms: &BTreeMap<String, Vec<Episode>>, seed: u64) -> Results {
    let stages = BTreeMap::from([("demos".to_string(), 12.5), ("train".to_string(), 301.25)]);
    compute_results(
        arms,
        &normalization(),
        stages,
        2000,
        legible::report::results::EQ8,
        &mut ChaCha8Rng::seed_from_u64(seed),
    )
}

/// |actual − expected| ≤ tolerance × max(|expected|, 1). The means and deviations below are a
/// few dozen operations on ≤ 6 values, written out here in another order (1e-12 is thousands
/// of ε); the t-tests are statrs against scipy's constants (1e-9: two incomplete-beta
/// algorithms, `src/stats/welch.rs`).
fn assert_close(actual: f64, expected: f64, tolerance: f64) {
    assert!(
        (actual - expected).abs() <= tolerance * expected.abs().max(1.0),
        "{actual} vs {expected}"
    );
}

#[test]
fn arm_statistics_match_independent_formulas() {
    let results = results(&arms(), 3);
    for (arm, scores, successes, n) in [
        ("legibility-diffuser", &LEGIBILITY_DIFFUSER[..], 5, 6),
        ("diffusion-policy", &DIFFUSION_POLICY[..], 5, 6),
        ("oracle", &ORACLE[..], 3, 3),
        ("dataset", &DATASET[..], 4, 4),
    ] {
        let arm_result = &results.arms[arm];
        // Written out again: mean Σv/k and std √(Σ(v − mean)²/(k − 1)) over the k scores.
        let k = scores.len() as f64;
        let mean = scores.iter().sum::<f64>() / k;
        let std = (scores.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (k - 1.0)).sqrt();
        assert_eq!(arm_result.n, n, "{arm}");
        assert_close(arm_result.legibility_mean.unwrap(), mean, 1e-12);
        assert_close(arm_result.legibility_std.unwrap(), std, 1e-12);
        assert_close(
            arm_result.success_rate.unwrap(),
            successes as f64 / n as f64,
            1e-15,
        );
        let [lo, hi] = arm_result.legibility_ci95.unwrap();
        let (smallest, largest) = scores
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
        assert!(
            smallest <= lo && lo < mean && mean < hi && hi <= largest,
            "{arm}: [{lo}, {hi}]"
        );
    }
    // By hand for one arm: Legibility Diffuser's mean 6.37 / 6 = 1.061666…, a failure in 6.
    assert_close(
        results.arms["legibility-diffuser"].legibility_mean.unwrap(),
        6.37 / 6.0,
        1e-12,
    );
    assert_close(
        results.arms["legibility-diffuser"].success_rate.unwrap(),
        5.0 / 6.0,
        1e-15,
    );
    assert_eq!(results.normalization, normalization());
    assert_eq!(results.seconds_per_stage["train"], 301.25);
}

#[test]
fn ttests_compare_legibility_diffuser_with_every_other_arm_as_scipy_does() {
    let results = results(&arms(), 3);
    assert_eq!(results.ttests.len(), SCIPY_LEGIBILITY_DIFFUSER.len());
    for (row, (a, b, t, df, p)) in results.ttests.iter().zip(SCIPY_LEGIBILITY_DIFFUSER) {
        assert_eq!((row.a.as_str(), row.b.as_str()), (a, b));
        assert_close(row.t, t, 1e-9);
        assert_close(row.df, df, 1e-9);
        assert_close(row.p, p, 1e-9);
    }
    // And the same as the statistics module on the same vectors.
    let direct = welch_t_test(&LEGIBILITY_DIFFUSER, &DIFFUSION_POLICY).unwrap();
    let row = &results.ttests[1];
    assert_eq!((row.t, row.df, row.p), (direct.t, direct.df, direct.p));
}

#[test]
fn without_legibility_diffuser_the_oracle_is_the_reference() {
    let mut arms = arms();
    arms.remove("legibility-diffuser");
    let results = results(&arms, 3);
    assert_eq!(results.ttests.len(), SCIPY_ORACLE.len());
    for (row, (a, b, t, df, p)) in results.ttests.iter().zip(SCIPY_ORACLE) {
        assert_eq!((row.a.as_str(), row.b.as_str()), (a, b));
        assert_close(row.t, t, 1e-9);
        assert_close(row.df, df, 1e-9);
        assert_close(row.p, p, 1e-9);
    }
    arms.remove("oracle");
    assert!(self::results(&arms, 3).ttests.is_empty());
}

#[test]
fn results_json_has_exactly_the_documented_fields() {
    let json = serde_json::to_value(results(&arms(), 3)).unwrap();
    let keys = |value: &serde_json::Value| -> Vec<String> {
        let mut keys: Vec<String> = value.as_object().unwrap().keys().cloned().collect();
        keys.sort();
        keys
    };
    assert_eq!(
        keys(&json),
        ["arms", "normalization", "seconds_per_stage", "ttests"]
    );
    let arm = &json["arms"]["legibility-diffuser"];
    assert_eq!(
        keys(arm),
        [
            "dragan_legibility_mean",
            "dragan_legibility_std",
            "legibility_ci95",
            "legibility_mean",
            "legibility_std",
            "legibility_success_mean",
            "legibility_variant_mean",
            "legibility_variant_std",
            "n",
            "success_rate"
        ]
    );
    assert_eq!(arm["legibility_ci95"].as_array().unwrap().len(), 2);
    assert_eq!(arm["n"], 6);
    assert_eq!(keys(&json["normalization"]["block_left"]), ["max", "min"]);
    assert_eq!(
        keys(&json["ttests"][0]),
        ["a", "b", "df", "measure", "p", "t"]
    );
    assert_eq!(json["seconds_per_stage"]["demos"], 12.5);
    // An arm of one failed, unscored episode: statistics are null, not missing.
    let mut arms = arms();
    arms.insert("ibc".into(), vec![episode("ibc", 0, None, false)]);
    let json = serde_json::to_value(results(&arms, 3)).unwrap();
    assert_eq!(keys(&json["arms"]["ibc"]), keys(arm));
    assert!(json["arms"]["ibc"]["legibility_mean"].is_null());
    assert_eq!(json["arms"]["ibc"]["success_rate"], 0.0);
}

#[test]
fn the_same_seed_writes_the_same_bytes() {
    let folder = tempfile::tempdir().unwrap();
    let write = |name: &str, seed: u64| {
        let path = folder.path().join(name);
        write_results(&path, &results(&arms(), seed)).unwrap();
        std::fs::read(path).unwrap()
    };
    let first = write("first.json", 8);
    assert_eq!(write("again.json", 8), first);
    assert_ne!(
        write("other.json", 9),
        first,
        "the bootstrap follows the seed"
    );
    let parsed: Results = serde_json::from_slice(&first).unwrap();
    assert_eq!(parsed, results(&arms(), 8));
}

#[test]
fn distance_to_the_plan_compares_the_reach_only() {
    // A rollout along the plan itself, then down to the block and up: its reach is the plan,
    // distance 0 up to the 5 mm densification; the descent and lift alone would cost ≥ 5 cm.
    let plan: Vec<Vec3> = reach_and_lift(LEFT, 0.0)[..=40].to_vec();
    let plans = BTreeMap::from([("block_left".to_string(), plan.clone())]);
    let mut replay = episode("diffusion-policy", 0, Some(0.5), true);
    replay.ee_path = reach_and_lift(LEFT, 0.0);
    replay.success_step = Some(replay.ee_path.len() - 1);
    assert_eq!(reach_segment(&replay, PREGRASP_HEIGHT_M), &plan[..]);
    assert!(distance_to_plan(&replay, &plans, PREGRASP_HEIGHT_M).unwrap() < 1e-9);
    assert!(discrete_frechet(&replay.ee_path, &plan).unwrap() > 0.05);
    // Bowing 6 cm sideways at mid-way: d_F is about the bow (the mid-points pair up).
    replay.ee_path = reach_and_lift(LEFT, 0.06);
    let distance = distance_to_plan(&replay, &plans, PREGRASP_HEIGHT_M).unwrap();
    assert!((0.04..=0.06).contains(&distance), "{distance}");
    // No plan for the right block: no distance.
    replay.target = "block_right".into();
    assert_eq!(distance_to_plan(&replay, &plans, PREGRASP_HEIGHT_M), None);
}

#[test]
fn the_observer_grows_sure_of_the_target_along_a_reach() {
    let observer = ObserverModel::uniform(2);
    for index in [0, 1] {
        let belief = target_belief(
            &episode("oracle", index, Some(1.0), true),
            &objects(),
            &observer,
            CONTROL_DT,
            PREGRASP_HEIGHT_M,
        )
        .unwrap();
        // T = 55 steps up to the lift: 55 values, the first at the uniform prior.
        assert_eq!(belief.len(), 55);
        assert!((belief[0] - 0.5).abs() < 1e-12);
        assert!(belief[40] > 0.9 && belief[20] > 0.5, "{:?}", &belief[..41]);
    }
}

/// The scene's blocks, in its order.
fn objects() -> Vec<String> {
    vec!["block_left".into(), "block_right".into()]
}

fn demos() -> Vec<Demonstration> {
    (0..4usize)
        .map(|i| {
            let (target, block) = if i.is_multiple_of(2) {
                ("block_left", LEFT)
            } else {
                ("block_right", RIGHT)
            };
            let ee_position = reach_and_lift(block, 0.03 * i as f64 - 0.04);
            let steps = ee_position.len();
            Demonstration {
                target: target.into(),
                mode: Some("direct".into()),
                gripper_opening: vec![0.04; steps],
                objects: vec![[LEFT, RIGHT].concat(); steps],
                actions: ee_position
                    .iter()
                    .map(|p| vec![p[0], p[1], p[2], -1.0])
                    .collect(),
                ee_position,
                goal: None,
            }
        })
        .collect()
}

fn assert_png_and_svg(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    match path.extension().and_then(|e| e.to_str()) {
        Some("png") => assert!(
            bytes.len() > 1000 && bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{path:?}"
        ),
        Some("svg") => {
            let text = String::from_utf8(bytes).unwrap();
            assert!(
                text.starts_with("<svg") && text.contains("</svg>") && text.len() > 1000,
                "{path:?}"
            );
        }
        other => panic!("unexpected figure file {path:?} ({other:?})"),
    }
}

#[test]
fn every_figure_is_written_as_png_and_svg() {
    let folder = tempfile::tempdir().unwrap();
    let arms = arms();
    let results = results(&arms, 3);
    let plans = BTreeMap::from([
        (
            "block_left".to_string(),
            reach_and_lift(LEFT, 0.05)[..=40].to_vec(),
        ),
        (
            "block_right".to_string(),
            reach_and_lift(RIGHT, -0.05)[..=40].to_vec(),
        ),
    ]);
    let demos = demos();
    let observer = ObserverModel::uniform(2);
    let objects = objects();
    let inputs = FigureInputs {
        episodes: &arms,
        results: &results,
        demos: &demos,
        oracle_paths: &plans,
        objects: &objects,
        blocks: &[LEFT, RIGHT],
        control_dt: CONTROL_DT,
        observer: &observer,
        pregrasp_height_m: PREGRASP_HEIGHT_M,
    };
    let written = write_figures(folder.path(), &inputs).unwrap();
    let mut names: Vec<String> = written
        .iter()
        .map(|path| {
            path.strip_prefix(folder.path())
                .unwrap()
                .display()
                .to_string()
        })
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "figures/learned_vs_optimized.png",
            "figures/learned_vs_optimized.svg",
            "figures/legibility_success.png",
            "figures/legibility_success.svg",
            "figures/observer.png",
            "figures/observer.svg",
            "figures/rollouts.png",
            "figures/rollouts.svg",
        ]
    );
    for path in &written {
        assert_png_and_svg(path);
    }
    // The SVGs carry the arms' names and the dataset's reference line.
    let bars =
        std::fs::read_to_string(folder.path().join("figures/legibility_success.svg")).unwrap();
    assert!(bars.contains("legibility-diffuser") && bars.contains("dataset mean 0.49"));
    // Only learned arms get a distance histogram.
    let histograms =
        std::fs::read_to_string(folder.path().join("figures/learned_vs_optimized.svg")).unwrap();
    assert!(histograms.contains("diffusion-policy") && histograms.contains("legibility-diffuser"));
    assert!(!histograms.contains("oracle:") && !histograms.contains("dataset:"));
    // One arm, the oracle, and no demos: no learned arm, so no distance histogram.
    let only_oracle = BTreeMap::from([("oracle".to_string(), arms["oracle"].clone())]);
    let oracle_results = self::results(&only_oracle, 3);
    let alone = tempfile::tempdir().unwrap();
    let inputs_alone = FigureInputs {
        episodes: &only_oracle,
        results: &oracle_results,
        demos: &[],
        ..inputs
    };
    let written = write_figures(alone.path(), &inputs_alone).unwrap();
    assert_eq!(written.len(), 6);
    assert!(
        written
            .iter()
            .all(|path| !path.to_string_lossy().contains("learned_vs_optimized"))
    );
    for path in &written {
        assert_png_and_svg(path);
    }
    // An observer with three priors for two goals is refused, not a panic.
    let wrong = ObserverModel::uniform(3);
    let inputs = FigureInputs {
        observer: &wrong,
        ..inputs
    };
    assert!(write_figures(folder.path(), &inputs).is_err());
}

#[test]
fn tables_put_our_numbers_beside_the_papers() {
    let folder = tempfile::tempdir().unwrap();
    let results = results(&arms(), 3);
    let written = write_tables(
        folder.path(),
        &results,
        legible::legibility::Eq8Norm::ThreeD,
    )
    .unwrap();
    assert_eq!(written.len(), 4);
    let read =
        |name: &str| std::fs::read_to_string(folder.path().join("tables").join(name)).unwrap();
    let table1 = read("table1_legibility.md");
    // Ours: mean ± std (1.06 ± 0.14 for Legibility Diffuser), beside the paper's Table I.
    let line = |table: &str, arm: &str| -> String {
        table
            .lines()
            .find(|l| l.starts_with(&format!("| {arm} |")))
            .unwrap_or_else(|| panic!("no row {arm}"))
            .to_string()
    };
    let ld = line(&table1, "legibility-diffuser");
    assert!(
        ld.contains("Legibility Diffuser")
            && ld.contains("1.14 ± 0.15")
            && ld.contains("1.06 ± 0.14"),
        "{ld}"
    );
    assert!(ld.contains("(reference)"));
    // Beside ours in 3-D, the same score in xy (here half of it: 0.53 ± 0.07).
    assert!(
        table1.contains("normalized Eq. 8 score in 3-D")
            && table1.contains("| ours | ours, Eq. 8 in xy |")
            && ld.contains("| 1.06 ± 0.14 | 0.53 ± 0.07 |"),
        "{table1}"
    );
    let dp = line(&table1, "diffusion-policy");
    assert!(
        dp.contains("0.77 ± 0.29") && dp.contains("0.70 ± 0.18") && dp.contains("0.006"),
        "{dp}"
    );
    assert!(line(&table1, "dataset").contains("0.45 ± 0.23"));
    // Our optimizer has no paper row.
    let oracle = line(&table1, "oracle");
    assert!(
        oracle.contains("| oracle | — | — | 1.30 ± 0.03 |"),
        "{oracle}"
    );
    // Arms absent from the results are not rows.
    assert!(!table1.contains("IBC") && !table1.contains("dataset-best"));
    let table2 = read("table2_success.md");
    let ld = line(&table2, "legibility-diffuser");
    assert!(ld.contains("| 100% | 83% | 6 |"), "{ld}");
    assert!(line(&table2, "dataset").contains("| Dataset | — | 100% |"));
    let tex = read("table1_legibility.tex");
    assert!(tex.contains("$1.14 \\pm 0.15$") && tex.contains("$1.06 \\pm 0.14$"));
    assert!(tex.contains("\\toprule") && tex.contains("\\end{tabular}"));
    assert!(read("table2_success.tex").contains("100\\% & 83\\%"));
}

/// Eq. 8 and the authors' cut of a failed reach, computed here apart from the scorer, as the
/// paper and `evaluate_legibility.py` state them: the samples s_k = x_{k τ_a}; the block with
/// the nearest sample of the second half is the one approached, the path cut before that
/// sample, and L = Σ_k ‖g⁻ − s_k‖ / k against the block opposing it.
fn eq8_apart(path: &[Vec3], blocks: &[Vec3], tau: usize, three_d: bool) -> (usize, usize, f64) {
    let distance = |a: Vec3, b: Vec3| {
        let (dx, dy, dz) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
        (dx * dx + dy * dy + if three_d { dz * dz } else { 0.0 }).sqrt()
    };
    let samples: Vec<Vec3> = path.iter().skip(tau).step_by(tau).copied().collect();
    let mut best = (f64::INFINITY, 0, 0);
    for (b, &block) in blocks.iter().enumerate() {
        for (i, &sample) in samples.iter().enumerate().skip(samples.len() / 2) {
            if distance(sample, block) < best.0 {
                best = (distance(sample, block), b, i);
            }
        }
    }
    let (_, approached, closest) = best;
    let g_minus = blocks[1 - approached];
    let score = samples[..closest]
        .iter()
        .enumerate()
        .map(|(i, &s)| distance(g_minus, s) / (i + 1) as f64)
        .sum();
    (approached, closest * tau, score)
}

#[test]
fn eq8_in_three_dimensions_and_its_cut_match_a_computation_written_apart() {
    use legible::legibility::Eq8Norm;
    use legible::tasks::Target;
    use legible::tasks::block_reach::episode::eq8_of;
    // Two blocks 20 cm apart. The failed reach passes 33 cm above block 0 (right over it in
    // xy) and ends 4.5 cm from block 1 in 3-D: xy and 3-D disagree on the block approached.
    let blocks = [[0.6, 0.1, 0.02], [0.6, -0.1, 0.02]];
    let path: Vec<Vec3> = vec![
        [0.3, 0.0, 0.5],
        [0.35, 0.0, 0.45],
        [0.4, 0.0, 0.4],
        [0.45, 0.02, 0.35],
        [0.5, 0.04, 0.3],
        [0.6, 0.1, 0.35],
        [0.6, 0.0, 0.2],
        [0.6, -0.08, 0.06],
        [0.6, -0.05, 0.1],
    ];
    for (norm, three_d) in [(Eq8Norm::ThreeD, true), (Eq8Norm::Xy, false)] {
        let (approached, last_step, score) = eq8_apart(&path, &blocks, 1, three_d);
        let scored = eq8_of(&path, &blocks, Target(0), None, 1, norm);
        assert_eq!(scored.approached, Target(approached), "{norm:?}");
        assert_eq!(scored.last_step, last_step, "{norm:?}");
        assert!(
            (scored.raw - score).abs() < 1e-12,
            "{norm:?}: {} {score}",
            scored.raw
        );
    }
    // In 3-D the reach went for block 1 (cut after step 6, scored against block 0); in xy
    // for block 0 (cut after step 4).
    let three_d = eq8_of(&path, &blocks, Target(0), None, 1, Eq8Norm::ThreeD);
    let xy = eq8_of(&path, &blocks, Target(0), None, 1, Eq8Norm::Xy);
    assert_eq!((three_d.approached, three_d.last_step), (Target(1), 6));
    assert_eq!((xy.approached, xy.last_step), (Target(0), 4));
    // With τ_a = 2 (samples at steps 2, 4, 6, 8), a success lifted at step 8: every sample up
    // to the lift, against block 1, the height counting in 3-D only.
    for (norm, three_d) in [(Eq8Norm::ThreeD, true), (Eq8Norm::Xy, false)] {
        let g_minus = blocks[1];
        let expected: f64 = [2usize, 4, 6, 8]
            .iter()
            .enumerate()
            .map(|(i, &step)| {
                let d: Vec<f64> = (0..3).map(|a| g_minus[a] - path[step][a]).collect();
                let z = if three_d { d[2] * d[2] } else { 0.0 };
                (d[0] * d[0] + d[1] * d[1] + z).sqrt() / (i + 1) as f64
            })
            .sum();
        let scored = eq8_of(&path, &blocks, Target(0), Some(8), 2, norm);
        assert!((scored.raw - expected).abs() < 1e-12, "{norm:?}");
    }
}
