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
use crate::demos::task::Target;
use crate::engine::Vec3;
use crate::engine::{EngineError, dataset};
use crate::eval::Episode;
use crate::files::{WriteError, write_atomic};
use crate::legibility::{ObserverModel, ScoreNormalization};
use crate::report::{FigureInputs, compute_results, write_figures, write_results, write_tables};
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

/// The `--quick` smoke profile: the same pipeline on 8 demos, 4 seeds, a shorter optimizer, a
/// tiny network trained for 20 steps and sampled with 10 DDIM steps. It checks the plumbing, not
/// the learned arms' skill.
pub fn quick_profile(study: &mut Study) {
    study.demos.count = 8;
    study.evaluation.seeds = 4;
    study.evaluation.bootstrap_resamples = 1000;
    study.oracle.max_iterations = 60;
    study.training.steps = 20;
    study.training.batch_size = 16;
    study.training.down_dims = vec![16, 32, 64];
    study.training.diffusion_step_embed_dim = 16;
    study.training.warmup_steps = 2;
    study.training.validation_every = 10;
    study.training.checkpoint_every = 10;
    study.guidance.ddim_steps = 10;
}

/// The study at `path` as it runs: with the `--quick` profile if asked, the scene by absolute
/// path (so `config.toml` finds it from anywhere); and its name (the file's stem).
pub fn load_study(path: &Path, quick: bool) -> Result<(Study, String), StudyError> {
    let mut study = Study::load(path)?;
    if quick {
        quick_profile(&mut study);
    }
    study.scene.mjcf =
        std::fs::canonicalize(&study.scene.mjcf).map_err(|error| StudyError::Corrupt {
            path: study.scene.mjcf.clone(),
            message: format!("cannot find the scene: {error}"),
        })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "study".into());
    Ok((study, name))
}

/// The default run directory of study `name`: `runs/<name>/full`, or `runs/<name>/quick`.
pub fn default_run_dir(name: &str, quick: bool) -> PathBuf {
    Path::new("runs")
        .join(name)
        .join(if quick { "quick" } else { "full" })
}

/// The key of the scene: its settings and the MJCF file's content, not its path (the same
/// scene moved elsewhere is the same scene; an edited MJCF reruns everything).
pub fn scene_key(study: &Study) -> Result<String, StudyError> {
    let scene_text =
        std::fs::read_to_string(&study.scene.mjcf).map_err(|error| StudyError::Corrupt {
            path: study.scene.mjcf.clone(),
            message: format!("cannot read the scene: {error}"),
        })?;
    let scene_settings = crate::settings::SceneSettings {
        mjcf: PathBuf::new(),
        ..study.scene.clone()
    };
    Ok(key_of(&(&scene_settings, scene_text)))
}

/// Runs the study at `path`.
pub fn run_study(path: &Path, options: &StudyOptions) -> Result<StudyRun, StudyError> {
    let (study, name) = load_study(path, options.quick)?;
    let run_dir = options
        .out
        .clone()
        .unwrap_or_else(|| default_run_dir(&name, options.quick));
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

    let scene_key = scene_key(&study)?;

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

    // Training: the network both learned arms share. An interrupted run resumes from its last
    // checkpoint; a checkpoint left by other training settings is removed and training starts
    // over.
    let train_key = key_of(&(&demos_key, &study.training, study.score.action_steps));
    let checkpoint = run_dir.join("checkpoint.safetensors");
    let train_stage = Stage::new(
        &run_dir,
        "train",
        train_key.clone(),
        vec![checkpoint.clone()],
    );
    timed(&mut run, &overall, &train_stage, || {
        let bar = bars.add(ProgressBar::new(0).with_style(style(
            "  train {bar:30} {pos}/{len} {elapsed} (eta {eta}) {msg}",
        )));
        if !train_stage.begin()? && checkpoint.exists() {
            std::fs::remove_file(&checkpoint).map_err(|source| WriteError {
                path: checkpoint.clone(),
                source,
            })?;
        }
        let resume = crate::diffusion::TrainOptions {
            resume: true,
            stop_after: None,
        };
        crate::diffusion::train(&study, &dataset_path, &run_dir, resume, &bar).map_err(
            |error| StudyError::Corrupt {
                path: checkpoint.clone(),
                message: error.to_string(),
            },
        )?;
        bar.finish_and_clear();
        Ok(())
    })?;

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
    let model = arms::load_model(&study, &checkpoint)?;
    for arm in ["diffusion-policy", "legibility-diffuser"] {
        let file = run_dir.join("rollouts").join(format!("{arm}.jsonl"));
        let key = key_of(&(rollout_key(&train_key), &study.guidance, arm));
        let stage = Stage::new(&run_dir, arms::rollout_stage(arm), key, vec![file.clone()]);
        timed(&mut run, &overall, &stage, || {
            let bar = bars.add(ProgressBar::new(0).with_style(style(
                "  rollouts {prefix} {bar:30} {pos}/{len} control steps {elapsed} (eta {eta})",
            )));
            bar.set_prefix(arm);
            let episodes = arms::learned_rollouts(
                &study,
                &model,
                &arms::LearnedArm::of_study(&study, arm),
                &crate::eval::schedule::episode_specs(&study.evaluation),
                &dataset.demos,
                &normalization,
                &bar,
            )?;
            bar.finish_and_clear();
            arms::write_episodes(&file, &episodes)
        })?;
        run.episodes
            .insert(arm.to_string(), arms::read_episodes(&file)?);
    }
    run.episodes.insert("dataset".into(), dataset_episodes);

    // Metrics, statistics, figures, tables: always redone (seconds), from the files above.
    overall.set_message("report");
    let started = Instant::now();
    report(
        &run_dir,
        &study,
        &run.episodes,
        &normalization,
        &dataset.demos,
        run.seconds_per_stage.clone(),
    )?;
    run.seconds_per_stage
        .insert("report".into(), started.elapsed().as_secs_f64());
    overall.finish_and_clear();
    Ok(run)
}

/// `results.json`, `figures/` and `tables/` of a run from its episodes (DESIGN.md). The
/// bootstrap's generator is seeded with `evaluation.first_seed`, so the same run gives the same
/// `results.json` byte for byte.
pub fn report(
    run_dir: &Path,
    study: &Study,
    episodes: &BTreeMap<String, Vec<Episode>>,
    normalization: &BTreeMap<String, ScoreNormalization>,
    demos: &[crate::engine::Demonstration],
    seconds_per_stage: BTreeMap<String, f64>,
) -> Result<crate::report::Results, StudyError> {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(study.evaluation.first_seed);
    let results = compute_results(
        episodes,
        normalization,
        seconds_per_stage,
        study.evaluation.bootstrap_resamples,
        &mut rng,
    );
    write_results(&run_dir.join("results.json"), &results)?;
    let mut oracle_paths = BTreeMap::new();
    for (target, path) in Target::ALL.into_iter().zip(arms::plan_paths(run_dir)) {
        oracle_paths.insert(
            target.name().to_string(),
            arms::read_plan_field::<Vec<Vec3>>(&path, "ee_path")?,
        );
    }
    let blocks = crate::engine::DrakeArm::load(&study.scene.mjcf)?.block_positions()?;
    let observer = ObserverModel {
        rationality: study.oracle.observer_rationality,
        priors: vec![1.0, 1.0],
    };
    let inputs = FigureInputs {
        episodes,
        results: &results,
        demos,
        oracle_paths: &oracle_paths,
        blocks,
        control_dt: study.scene.control_dt(),
        observer: &observer,
        pregrasp_height_m: study.demos.pregrasp_height_m,
    };
    write_figures(run_dir, &inputs)?;
    write_tables(run_dir, &results)?;
    Ok(results)
}

/// Runs `body` unless `stage` is done and marks it done; records its wall time (for a reused
/// stage, the time it took when it ran).
fn timed(
    run: &mut StudyRun,
    overall: &ProgressBar,
    stage: &Stage,
    body: impl FnOnce() -> Result<(), StudyError>,
) -> Result<(), StudyError> {
    overall.set_message(stage.name);
    let seconds = match stage.done_in() {
        Some(seconds) => {
            run.reused.push(stage.name);
            seconds
        }
        None => {
            let started = Instant::now();
            body()?;
            let seconds = started.elapsed().as_secs_f64();
            stage.mark_done(seconds)?;
            seconds
        }
    };
    run.seconds_per_stage
        .insert(stage.name.to_string(), seconds);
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
        let reused = if run.reused.contains(&stage.as_str()) {
            " (reused)"
        } else {
            ""
        };
        text += &format!("stage {stage}: {seconds:.1} s{reused}\n");
    }
    if !run.reused.is_empty() {
        text += &format!("reused: {}\n", run.reused.join(", "));
    }
    text
}

/// `legible report RUN`: the report stage again from a run directory's files (its
/// `config.toml`, `dataset.hdf5`, `oracle/` and every `rollouts/*.jsonl`); the time per stage is
/// kept from the run's `results.json`.
pub fn report_run(run_dir: &Path) -> Result<crate::report::Results, StudyError> {
    let study = Study::load(&run_dir.join("config.toml"))?;
    let dataset = dataset::read(&run_dir.join("dataset.hdf5"), &study.dataset)?;
    let (dataset_episodes, normalization) = arms::dataset_episodes(&dataset.demos, &study)?;
    let mut episodes = BTreeMap::from([("dataset".to_string(), dataset_episodes)]);
    let rollouts = run_dir.join("rollouts");
    let entries = std::fs::read_dir(&rollouts).map_err(|error| StudyError::Corrupt {
        path: rollouts.clone(),
        message: error.to_string(),
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "jsonl"))
        .collect();
    files.sort();
    for file in files {
        let arm = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        episodes.insert(arm, arms::read_episodes(&file)?);
    }
    let seconds_per_stage = std::fs::read_to_string(run_dir.join("results.json"))
        .ok()
        .and_then(|text| serde_json::from_str::<crate::report::Results>(&text).ok())
        .map(|results| results.seconds_per_stage)
        .unwrap_or_default();
    report(
        run_dir,
        &study,
        &episodes,
        &normalization,
        &dataset.demos,
        seconds_per_stage,
    )
}
