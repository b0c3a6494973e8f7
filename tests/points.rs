//! The seam between the generic layers and a task, proved from outside `src/`: a third task,
//! **points**, defined here through the library's public API alone (the `TaskKind` trait, a
//! `Section` of its own and `tasks::registry::register`), runs a quick study end to end and
//! every command that reads a run (`evaluate`, `replay`, `export`, `report`), in this process
//! through `legible::cli::run`.
//!
//! Points: on the block-reach scene, reach the point `height_m` above one of the K blocks
//! (the block-reach demonstrator, oracle and rollouts do the motion); an episode is scored by
//! its closest approach d to that point, `half_score_m / (half_score_m + d)` (1 at the
//! point, ½ at `half_score_m`). Its settings are its own section, `[points]`.
//!
//! A slow test (a quick study: demos, plans, seven arms trained and rolled out, ~2 min).

mod common;

use std::collections::BTreeMap;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use clap::Parser;
use indicatif::ProgressBar;
use legible::arms::Arm;
use legible::demos::DemosError;
use legible::engine::{Demonstration, MujocoSim, Vec3};
use legible::eval::policy_rollout::GoalsAtReset;
use legible::eval::schedule::EpisodeSpec;
use legible::eval::{Episode, Recording};
use legible::report::combined::{Column, Measure, Part, mean_std};
use legible::report::publish::{PublishError, copy_folder};
use legible::report::tables::Cell;
use legible::report::{Results, RunReport, compute_results, write_results};
use legible::settings::{EvaluationSettings, Problems, Section, Study};
use legible::tasks::registry::{self, TaskEntry};
use legible::tasks::{Normalization, Summary, Target, Task, TaskError, TaskKind};

/// `[points]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
struct PointsSettings {
    /// Each point's height above its block's centre at the start (m).
    height_m: f64,
    /// The distance that scores one half (m).
    half_score_m: f64,
}

impl Default for PointsSettings {
    fn default() -> Self {
        Self {
            height_m: 0.10,
            half_score_m: 0.05,
        }
    }
}

impl PointsSettings {
    fn validate(&self, problems: &mut Problems) {
        problems.non_negative("height_m", self.height_m);
        problems.positive("half_score_m", self.half_score_m);
    }

    /// The point of `episode`'s target, and the episode's score and closest approach to it.
    fn score(&self, episode: &Episode) -> (f64, f64) {
        let point: Vec3 = [
            episode.goal[0],
            episode.goal[1],
            episode.goal[2] + self.height_m,
        ];
        let closest = episode
            .ee_path
            .iter()
            .map(|p| {
                ((p[0] - point[0]).powi(2) + (p[1] - point[1]).powi(2) + (p[2] - point[2]).powi(2))
                    .sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        (self.half_score_m / (self.half_score_m + closest), closest)
    }
}

static SECTION: Section<PointsSettings> = Section {
    name: "points",
    validate: PointsSettings::validate,
    kind: PhantomData,
};

/// The task's one registry line.
const ENTRY: TaskEntry = TaskEntry {
    name: "points",
    build: Points::build,
    section: Some(&SECTION),
};

/// The task: block reach's motion, its own targets' points and score.
#[derive(Debug)]
struct Points {
    reach: Task,
    settings: PointsSettings,
}

impl Points {
    #[allow(clippy::result_large_err)] // the registry's signature, as the built-in tasks have it
    fn build(study: &Study) -> Result<Box<dyn TaskKind>, TaskError> {
        let settings = SECTION
            .of(study)
            .ok_or_else(|| TaskError::Task("the study has no [points] section".into()))?
            .map_err(|error| TaskError::Task(Box::new(error)))?;
        let reach = Task::of_scene("block_reach", &study.scene.mjcf)?;
        Ok(Box::new(Self { reach, settings }))
    }

    /// `episodes` scored as this task scores them.
    fn rescored(&self, episodes: Vec<Episode>) -> Vec<Episode> {
        episodes
            .into_iter()
            .map(|mut episode| {
                let (score, closest) = self.settings.score(&episode);
                episode.legibility_raw = closest;
                episode.legibility = Some(score);
                episode.scored = None;
                episode
            })
            .collect()
    }
}

impl TaskKind for Points {
    fn name(&self) -> &'static str {
        "points"
    }
    fn objects(&self) -> &[String] {
        self.reach.objects()
    }
    fn objects_dim(&self) -> usize {
        self.reach.objects_dim()
    }
    fn target_named(&self, name: &str) -> Result<Target, TaskError> {
        self.reach.target_named(name)
    }
    fn target_name(&self, target: Target) -> &str {
        self.reach.target_name(target)
    }
    fn record_demos(
        &self,
        study: &Study,
        out: &Path,
        progress: &ProgressBar,
    ) -> Result<Summary, DemosError> {
        self.reach.record_demos(study, out, progress)
    }
    fn episode_specs(&self, evaluation: &EvaluationSettings) -> Vec<EpisodeSpec> {
        self.reach.episode_specs(evaluation)
    }
    fn score_name(&self) -> &'static str {
        "closeness to the point"
    }
    fn score_demos(
        &self,
        demos: &[Demonstration],
        dataset_path: &Path,
        study: &Study,
    ) -> Result<(Vec<Episode>, Normalization), TaskError> {
        let (episodes, normalization) = self.reach.score_demos(demos, dataset_path, study)?;
        Ok((self.rescored(episodes), normalization))
    }
    fn plan_paths(&self, run_dir: &Path) -> Vec<PathBuf> {
        self.reach.plan_paths(run_dir)
    }
    fn plan_all(&self, study: &Study, run_dir: &Path, bar: &ProgressBar) -> Result<(), TaskError> {
        self.reach.plan_all(study, run_dir, bar)
    }
    fn open_loop_rollouts(
        &self,
        arm: &Arm,
        study: &Study,
        specs: &[EpisodeSpec],
        run_dir: &Path,
        demos: &[Demonstration],
        scored: &[Episode],
        normalization: &Normalization,
    ) -> Result<Vec<Episode>, TaskError> {
        let episodes = self.reach.open_loop_rollouts(
            arm,
            study,
            specs,
            run_dir,
            demos,
            scored,
            normalization,
        )?;
        Ok(self.rescored(episodes))
    }
    fn rollout_goals<'a>(
        &'a self,
        study: &'a Study,
        demos: &'a [Demonstration],
    ) -> Box<GoalsAtReset<'a>> {
        self.reach.rollout_goals(study, demos)
    }
    fn score_rollouts(
        &self,
        arm: &str,
        recordings: Vec<Recording>,
        specs: &[EpisodeSpec],
        sim: &MujocoSim,
        study: &Study,
        demos: &[Demonstration],
        normalization: &Normalization,
        settings: &serde_json::Value,
    ) -> Result<Vec<Episode>, TaskError> {
        let episodes = self.reach.score_rollouts(
            arm,
            recordings,
            specs,
            sim,
            study,
            demos,
            normalization,
            settings,
        )?;
        Ok(self.rescored(episodes))
    }
    fn marked_objects<'a>(&'a self, episode: &'a Episode) -> Result<(&'a str, &'a str), TaskError> {
        self.reach.marked_objects(episode)
    }
    fn key_part(
        &self,
        _stage: legible::tasks::KeyedStage,
    ) -> Option<Box<serde_json::value::RawValue>> {
        serde_json::value::to_raw_value(&self.settings).ok()
    }
    fn report(
        &self,
        run_dir: &Path,
        study: &Study,
        episodes: &BTreeMap<String, Vec<Episode>>,
        _normalization: &Normalization,
        _demos: &[Demonstration],
        seconds_per_stage: BTreeMap<String, f64>,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Box<dyn RunReport>, TaskError> {
        let results = compute_results(
            episodes,
            &BTreeMap::new(),
            seconds_per_stage,
            study.evaluation.bootstrap_resamples,
            "closeness",
            rng,
        );
        write_results(&run_dir.join("results.json"), &results)?;
        Ok(Box::new(PointsReport(results)))
    }
}

/// The task's report: its `results.json`.
#[derive(Debug)]
struct PointsReport(Results);

impl RunReport for PointsReport {
    fn task(&self) -> &'static str {
        "points"
    }
    fn json(&self) -> serde_json::Value {
        serde_json::to_value(&self.0).unwrap()
    }
    fn summary(&self) -> String {
        serde_json::to_string_pretty(&self.0.arms).unwrap()
    }
    fn publish(
        &self,
        run_dir: &Path,
        repository: &Path,
        _study: &Study,
    ) -> Result<Vec<PathBuf>, PublishError> {
        Ok(copy_folder(
            &run_dir.join("tables"),
            &repository.join("points"),
        )?)
    }
    fn combined(&self, measure: Measure) -> Part<'_> {
        let arms = &self.0.arms;
        Part {
            arms: arms.keys().cloned().collect(),
            columns: vec![Column {
                header: "points, ours".into(),
                cell: Box::new(move |arm: &str| {
                    let ours = arms.get(arm);
                    match measure {
                        Measure::Legibility => mean_std(
                            ours.and_then(|o| Some((o.legibility_mean?, o.legibility_std))),
                        ),
                        Measure::Success => ours
                            .and_then(|o| o.success_rate)
                            .map_or(Cell::Missing, Cell::Percent),
                    }
                }),
            }],
            caption: "points: closeness to the point".into(),
            oracle: None,
        }
    }
}

/// `legible ARGS…` in this process, where the task is registered.
fn cli(args: &[&str], paths: &[&Path]) {
    let mut argv: Vec<String> = std::iter::once("legible".to_string())
        .chain(args.iter().map(|a| a.to_string()))
        .collect();
    argv.extend(paths.iter().map(|p| p.display().to_string()));
    let parsed =
        legible::cli::Cli::try_parse_from(&argv).unwrap_or_else(|e| panic!("{argv:?}: {e}"));
    legible::cli::run(parsed).unwrap_or_else(|e| panic!("{argv:?}: {e:#}"));
}

#[test]
fn a_third_task_defined_outside_src_runs_a_study_and_every_command() {
    registry::register(ENTRY);
    let dir = tempfile::tempdir().unwrap();
    let study_path = dir.path().join("points.toml");
    let text = common::study_text().replace("task = \"block_reach\"", "task = \"points\"")
        + "\n[points]\nhalf_score_m = 0.04\n";
    std::fs::write(&study_path, text).unwrap();

    // Its section is its own: parsed and validated by it, located like every key.
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(&study_path)
            .unwrap()
            .replace("half_score_m = 0.04", "half_score_m = -1.0"),
    )
    .unwrap();
    let error = legible::tasks::registry::load_study(&bad)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("points.half_score_m: must be a positive number"),
        "{error}"
    );
    std::fs::write(
        &bad,
        std::fs::read_to_string(&study_path)
            .unwrap()
            .replace("half_score_m", "half_scor_m"),
    )
    .unwrap();
    let error = legible::tasks::registry::load_study(&bad)
        .unwrap_err()
        .to_string();
    assert!(error.contains("unknown field `half_scor_m`"), "{error}");

    let out = dir.path().join("run");
    cli(
        &["study", "--quick", "--quiet", "--out"],
        &[&out, &study_path],
    );
    // The run records the section with its defaults filled in.
    let recorded = legible::tasks::registry::load_study(&out.join("config.toml")).unwrap();
    let settings = SECTION.of(&recorded).unwrap().unwrap();
    assert_eq!(
        settings,
        PointsSettings {
            height_m: 0.10,
            half_score_m: 0.04
        }
    );

    // Every arm's rollouts scored by this task's score, and results.json from them.
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    for arm in ["oracle", "dataset-best", "diffusion-policy"] {
        let episodes = common::episodes(&out.join("rollouts").join(format!("{arm}.jsonl")));
        assert_eq!(episodes.len(), 4, "{arm}");
        let mut scores = Vec::new();
        for episode in &episodes {
            let (score, closest) = settings.score(episode);
            assert_eq!(
                episode.legibility,
                Some(score),
                "{arm} seed {}",
                episode.seed
            );
            assert_eq!(episode.legibility_raw, closest);
            assert!(score > 0.0 && score <= 1.0);
            scores.push(score);
        }
        let mean = scores.iter().sum::<f64>() / scores.len() as f64;
        let reported = results["arms"][arm]["legibility_mean"].as_f64().unwrap();
        assert!(
            (reported - mean).abs() < 1e-12,
            "{arm}: {reported} vs {mean}"
        );
    }
    // The oracle reaches its block's pre-grasp point, 0.10 m above it: it comes close.
    let oracle = common::episodes(&out.join("rollouts/oracle.jsonl"));
    assert!(
        oracle.iter().all(|e| settings.score(e).1 < 0.03),
        "{:?}",
        oracle
            .iter()
            .map(|e| settings.score(e).1)
            .collect::<Vec<_>>()
    );

    // evaluate: the checkpoint again over 2 seeds, scored by the task.
    let evaluated = dir.path().join("evaluated");
    cli(
        &[
            "evaluate",
            "--quiet",
            "--seeds",
            "2",
            "--ddim-steps",
            "10",
            "--arm",
            "diffusion-policy",
            "--checkpoint",
        ],
        &[
            &out.join("checkpoint.safetensors"),
            Path::new("--out"),
            &evaluated,
            &study_path,
        ],
    );
    let again = common::episodes(&evaluated.join("rollouts/diffusion-policy.jsonl"));
    assert_eq!(again.len(), 2);
    for episode in &again {
        assert_eq!(episode.legibility, Some(settings.score(episode).0));
    }

    // replay, export and report read the run through the task.
    let page = dir.path().join("replay.html");
    cli(
        &["replay", "--quiet", "--arm", "oracle", "--out"],
        &[&page, &out],
    );
    assert!(std::fs::metadata(&page).unwrap().len() > 10_000);
    let csv = dir.path().join("oracle.csv");
    let seed = oracle[0].seed.to_string();
    cli(
        &[
            "export", "--quiet", "--arm", "oracle", "--seed", &seed, "--out",
        ],
        &[&csv, &out],
    );
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(
        rows,
        oracle[0].joint_path.len() + 1,
        "a header and one row a control step"
    );
    let before = std::fs::read(out.join("results.json")).unwrap();
    cli(&["report", "--quiet"], &[&out]);
    assert_eq!(
        std::fs::read(out.join("results.json")).unwrap(),
        before,
        "the report is redone byte for byte"
    );
}
