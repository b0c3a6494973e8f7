//! `legible study`: the whole comparison, stage by stage (DESIGN.md "Data flow"): demos →
//! oracle plans → rollouts of every arm over the same seeds → metrics → statistics → figures →
//! tables, in one run directory. Every stage's outputs are keyed by the settings they depend
//! on ([`stage`]) and reused while still valid, so a rerun after an interruption continues
//! where it stopped and a changed setting recomputes only what depends on it.

pub mod arms;
pub mod stage;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

use self::stage::{Stage, key_of};
use crate::demos::DemosError;
use crate::engine::{EngineError, dataset};
use crate::eval::Episode;
use crate::files::{WriteError, write_atomic};
use crate::settings::{SettingsError, Study};

/// A study that could not run to the end.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Settings(#[from] SettingsError),
    #[error(transparent)]
    Demos(#[from] DemosError),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error(transparent)]
    Plan(#[from] crate::oracle::run::PlanError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    #[error("{path}: {message}")]
    Corrupt { path: PathBuf, message: String },
}

/// How to run a study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// The run directory (default `runs/<study name>/full`, or `.../quick`).
    pub out: Option<PathBuf>,
    /// The smoke profile: a few demos, few seeds (see [`quick_profile`]).
    pub quick: bool,
    pub quiet: bool,
}

/// What a finished study leaves.
pub struct StudyRun {
    pub run_dir: PathBuf,
    pub episodes: BTreeMap<String, Vec<Episode>>,
    pub seconds_per_stage: BTreeMap<String, f64>,
    /// Stages skipped because their outputs were still valid.
    pub reused: Vec<&'static str>,
}

/// The `--quick` smoke profile: the same pipeline on 8 demos, 4 seeds and a shorter optimizer.
pub fn quick_profile(study: &mut Study) {
    study.demos.count = 8;
    study.evaluation.seeds = 4;
    study.evaluation.bootstrap_resamples = 1000;
    study.oracle.max_iterations = 60;
}

/// Runs the study at `path`.
pub fn run_study(path: &Path, options: &StudyOptions) -> Result<StudyRun, StudyError> {
    let mut study = Study::load(path)?;
    if options.quick {
        quick_profile(&mut study);
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "study".into());
    let run_dir = options.out.clone().unwrap_or_else(|| {
        Path::new("runs")
            .join(&name)
            .join(if options.quick { "quick" } else { "full" })
    });
    std::fs::create_dir_all(&run_dir).map_err(|source| WriteError {
        path: run_dir.clone(),
        source,
    })?;
    write_atomic(
        &run_dir.join("config.toml"),
        resolved_config(&study).as_bytes(),
    )?;

    let bars = MultiProgress::new();
    if options.quiet {
        bars.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let overall = bars.add(
        ProgressBar::new(arms::STAGES.len() as u64)
            .with_style(style("study {bar:30} {pos}/{len} stages {elapsed} {msg}")),
    );
    let mut run = StudyRun {
        run_dir: run_dir.clone(),
        episodes: BTreeMap::new(),
        seconds_per_stage: BTreeMap::new(),
        reused: Vec::new(),
    };

    // The scene file's content is part of every key: editing the MJCF reruns everything.
    let scene_text =
        std::fs::read_to_string(&study.scene.mjcf).map_err(|error| StudyError::Corrupt {
            path: study.scene.mjcf.clone(),
            message: format!("cannot read the scene: {error}"),
        })?;
    // Keyed by content, not by path: the same scene moved elsewhere is the same scene.
    let scene_settings = crate::settings::SceneSettings {
        mjcf: PathBuf::new(),
        ..study.scene.clone()
    };
    let scene_key = key_of(&(&scene_settings, scene_text));

    // Demonstrations.
    let demos_key = key_of(&(&scene_key, &study.demos));
    let dataset_path = run_dir.join("dataset.hdf5");
    let demos_stage = Stage::new(
        &run_dir,
        "demos",
        demos_key.clone(),
        vec![dataset_path.clone()],
    );
    timed(&mut run, &overall, &demos_stage, || {
        let bar = bars.add(ProgressBar::new(0).with_style(style(
            "  demos {bar:30} {pos}/{len} {elapsed} (eta {eta}) {msg}",
        )));
        crate::demos::run(&study, &run_dir, &bar)?;
        Ok(())
    })?;
    let dataset = dataset::read(&dataset_path, &study.dataset)?;
    let (dataset_episodes, normalization) = arms::dataset_episodes(&dataset.demos, &study)?;

    // Oracle plans, one per target.
    let oracle_key = key_of(&(&scene_key, study.demos.pregrasp_height_m, &study.oracle));
    let plan_paths = arms::plan_paths(&run_dir);
    let oracle_stage = Stage::new(&run_dir, "oracle", oracle_key.clone(), plan_paths.to_vec());
    timed(&mut run, &overall, &oracle_stage, || {
        let bar = bars.add(
            ProgressBar::new(2)
                .with_style(style("  oracle plans {bar:30} {pos}/{len} {elapsed} {msg}")),
        );
        arms::plan_both(&study, &run_dir, &bar)
    })?;

    // Rollouts of every arm over the same episodes.
    let rollout_key = |upstream: &str| {
        key_of(&(
            upstream,
            &scene_key,
            &study.demos,
            &study.evaluation,
            &study.score,
        ))
    };
    for (arm, upstream) in [("oracle", &oracle_key), ("dataset-best", &demos_key)] {
        let file = run_dir.join("rollouts").join(format!("{arm}.jsonl"));
        let stage = Stage::new(
            &run_dir,
            arms::rollout_stage(arm),
            rollout_key(upstream),
            vec![file.clone()],
        );
        timed(&mut run, &overall, &stage, || {
            let bar = bars.add(
                ProgressBar::new(study.evaluation.seeds as u64).with_style(style(
                    "  rollouts {prefix} {bar:30} {pos}/{len} {elapsed} {msg}",
                )),
            );
            bar.set_prefix(arm);
            let episodes = match arm {
                "oracle" => arms::oracle_rollouts(&study, &plan_paths, &normalization)?,
                _ => arms::dataset_best_rollouts(
                    &study,
                    &dataset.demos,
                    &dataset_episodes,
                    &normalization,
                )?,
            };
            bar.finish_and_clear();
            arms::write_episodes(&file, &episodes)
        })?;
        run.episodes
            .insert(arm.to_string(), arms::read_episodes(&file)?);
    }
    run.episodes.insert("dataset".into(), dataset_episodes);
    overall.finish_and_clear();
    Ok(run)
}

/// Runs `body` unless `stage` is done; records its wall time and marks it done.
fn timed(
    run: &mut StudyRun,
    overall: &ProgressBar,
    stage: &Stage,
    body: impl FnOnce() -> Result<(), StudyError>,
) -> Result<(), StudyError> {
    overall.set_message(stage.name);
    if stage.is_done() {
        run.reused.push(stage.name);
    } else {
        let started = Instant::now();
        body()?;
        stage.mark_done()?;
        run.seconds_per_stage
            .insert(stage.name.to_string(), started.elapsed().as_secs_f64());
    }
    overall.inc(1);
    Ok(())
}

fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template).expect("a valid progress template")
}

/// The settings as run, with the project version and git commit.
fn resolved_config(study: &Study) -> String {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|output| output.status.success())
        .map(|output| String::from_utf8_lossy(&output.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    format!(
        "# legible {} (commit {commit}): the settings this run used\n{}",
        env!("CARGO_PKG_VERSION"),
        toml::to_string(study).unwrap_or_default()
    )
}

/// The summary printed at the end: per arm, episodes, success rate and Eq. 8 (normalized)
/// mean ± std; then the time of each stage that ran.
pub fn summary_table(run: &StudyRun) -> String {
    use crate::stats::{mean, sample_std, success_rate};
    let mut text = format!(
        "{:<22} {:>4} {:>9} {:>20}\n",
        "arm", "n", "success", "legibility (Eq. 8)"
    );
    for (arm, episodes) in &run.episodes {
        let scores: Vec<f64> = episodes.iter().filter_map(|e| e.legibility).collect();
        let successes: Vec<bool> = episodes.iter().map(|e| e.success).collect();
        text += &format!(
            "{:<22} {:>4} {:>8.0}% {:>11.3} ± {:<6.3}\n",
            arm,
            episodes.len(),
            100.0 * success_rate(&successes).unwrap_or(f64::NAN),
            mean(&scores).unwrap_or(f64::NAN),
            sample_std(&scores).unwrap_or(f64::NAN),
        );
    }
    for (stage, seconds) in &run.seconds_per_stage {
        text += &format!("stage {stage}: {seconds:.1} s\n");
    }
    if !run.reused.is_empty() {
        text += &format!("reused: {}\n", run.reused.join(", "));
    }
    text
}
