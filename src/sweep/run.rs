//! `legible sweep STUDY [--shard i/n]`: one slice of the grid evaluated with the study's
//! trained checkpoint, in a shard directory of its own. A kitchen study sweeps the episodes of
//! `kitchen.sweep_difficulty` (the paper's Kitchen Medium), the grid holding α or γ at that
//! difficulty's Table III values; `config.toml` records the study with them as `[guidance]`.
//!
//! ```text
//! <shard dir>/                 default <run dir>/sweep/shard-<i>-of-<n>
//!   manifest.json              what the shard is (see [`Manifest`]); written first
//!   config.toml                the resolved study
//!   rollouts/<point id>.jsonl  one per grid point of the slice, episodes as the study's
//! ```
//!
//! Each point's file is written atomically when all its episodes are done, so a killed shard
//! run again goes on with the points it has not finished. A shard directory made with other
//! settings or another checkpoint is refused, never mixed.

use std::path::{Path, PathBuf};

use indicatif::{MultiProgress, ProgressBar};

use crate::progress::style;

use super::SweepError;
use super::grid::{GridPoint, Shard, grid};
use crate::eval::schedule::episode_rngs;
use crate::eval::write_episodes;
use crate::files::write_atomic;
use crate::policy::diffusion::DIFFUSION;
use crate::policy::{GuidedDiffusion, LearnedMethod};
use crate::run_dir::{DirLock, RunDir};
use crate::settings::Study;
use crate::study::{default_run_dir, load_study, stage_keys};

/// The trained network of `checkpoint` on the study's `training.device` (the sweep samples
/// Legibility Diffuser at settings of its own, so it needs the network itself).
fn load_model(
    study: &Study,
    checkpoint: &Path,
) -> Result<crate::diffusion::TrainedModel, SweepError> {
    let failed = |source: crate::learning::LearningError| {
        crate::study::StudyError::from(crate::policy::MethodError::from(source))
    };
    let device = crate::learning::resume::device(&study.training.device).map_err(failed)?;
    Ok(crate::diffusion::TrainedModel::load(checkpoint, device).map_err(failed)?)
}

/// The format tag of `manifest.json`.
pub const MANIFEST_FORMAT: &str = "legible-sweep-shard/1";

/// `manifest.json` of a shard directory: which slice of which grid, made from which
/// checkpoint. Shards merge only when everything but `shard` agrees.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    pub format: String,
    /// The study's name (its file's stem).
    pub study: String,
    /// This slice, `i/n`.
    pub shard: Shard,
    /// SHA-256 of every setting the results depend on: scene (content), demos, dataset keys,
    /// score, evaluation, guidance, sweep and training.
    pub settings_key: String,
    /// SHA-256 of `checkpoint.safetensors`.
    pub checkpoint_sha256: String,
    /// The whole grid, in order.
    pub grid: Vec<GridPoint>,
    /// Indices into `grid` of the points this shard evaluates.
    pub points: Vec<usize>,
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The study's run directory, with its `checkpoint.safetensors` and `dataset.hdf5`
    /// (default `runs/<study>/full`, or `.../quick`).
    pub run_dir: Option<PathBuf>,
    /// The `--quick` profile of the study (its checkpoint in `runs/<study>/quick`).
    pub quick: bool,
    pub shard: Shard,
    /// The shard directory (default `<run dir>/sweep/shard-<i>-of-<n>`).
    pub out: Option<PathBuf>,
    pub quiet: bool,
}

/// What a shard run left.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ShardRun {
    pub shard_dir: PathBuf,
    pub run_dir: PathBuf,
    pub manifest: Manifest,
    /// Ids of the points evaluated now (the others were already done).
    pub evaluated: Vec<String>,
}

/// `rollouts/<id>.jsonl` of `point` in `shard_dir`.
pub fn point_file(shard_dir: &Path, point: &GridPoint) -> PathBuf {
    RunDir::new(shard_dir).rollouts(&point.id())
}

/// Runs the slice `options.shard` of the sweep of the study at `path`.
pub fn run_shard(path: &Path, options: &SweepOptions) -> Result<ShardRun, SweepError> {
    let (mut study, name) = load_study(path)?;
    if options.quick {
        crate::study::apply_quick(&mut study, crate::progress::Output::of(options.quiet));
    }
    study.evaluation.seeds = study.sweep.seeds;
    // The kitchen sweeps one difficulty, with that difficulty's [guidance] as the tuned values
    // the grid holds fixed.
    let task = crate::tasks::Task::of_study(&study)?;
    let run_dir = options
        .run_dir
        .clone()
        .unwrap_or_else(|| default_run_dir(&name, options.quick));
    // The checkpoint the study's graph trains the diffusion network into.
    let graph = crate::study::graph::StudyGraph::of(&study, &task, &run_dir)?;
    let checkpoint = graph
        .node(DIFFUSION.stage())
        .expect("a study trains the diffusion network")
        .stage
        .outputs[0]
        .clone();
    let group = task.sweep_group(&study)?;
    let (study, specs) = (group.study, group.specs);
    let shard = options.shard;
    let shard_dir = options
        .out
        .clone()
        .unwrap_or_else(|| RunDir::new(&run_dir).sweep().join(shard.dir_name()));
    if !checkpoint.exists() {
        return Err(SweepError::NoCheckpoint { checkpoint });
    }
    // The run is read beside other shards; the shard has one writer.
    let _run_lock = DirLock::shared(&run_dir)?;
    let _shard_lock = DirLock::exclusive(&shard_dir)?;
    let model = load_model(&study, &checkpoint)?;
    check_trained_with(&study, &checkpoint, model.meta())?;

    let points = grid(&study);
    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        study: name,
        shard,
        settings_key: settings_key(&study, &task)?,
        checkpoint_sha256: file_sha256(&checkpoint)?,
        points: shard.points(points.len()),
        grid: points.clone(),
    };
    let manifest_path = shard_dir.join("manifest.json");
    if let Ok(text) = std::fs::read_to_string(&manifest_path) {
        let existing: Option<Manifest> = serde_json::from_str(&text).ok();
        if existing.as_ref() != Some(&manifest) {
            return Err(SweepError::Mismatch {
                dir: shard_dir,
                message: "it holds a shard of another sweep (other settings, checkpoint or \
                          slice); remove it or pass another --out"
                    .into(),
            });
        }
    }
    write_atomic(
        &manifest_path,
        serde_json::to_string_pretty(&manifest)
            .expect("a manifest serializes")
            .as_bytes(),
    )?;
    write_atomic(
        &RunDir::new(&shard_dir).config(),
        toml::to_string(&study).unwrap_or_default().as_bytes(),
    )?;

    let dataset_path = RunDir::new(&run_dir).dataset();
    let dataset = task.read_dataset(&dataset_path, &study.dataset)?;
    let (_, normalization) = task.score_demos(&dataset.demos, &dataset_path, &study)?;

    let output = crate::progress::Output::of(options.quiet);
    let bars = MultiProgress::with_draw_target(output.target());
    let overall = bars.add(
        ProgressBar::new(manifest.points.len() as u64).with_style(style(
            "sweep {prefix} {bar:30} {pos}/{len} settings {elapsed} (eta {eta}) {msg}",
        )),
    );
    overall.set_prefix(shard.to_string());
    let mut evaluated = Vec::new();
    for &index in &manifest.points {
        let point = &points[index];
        let file = point_file(&shard_dir, point);
        overall.set_message(point.id());
        if !file.exists() {
            let bar = bars.add(ProgressBar::new(0).with_style(style(
                "  {prefix} {bar:30} {pos}/{len} control steps {elapsed} (eta {eta})",
            )));
            bar.set_prefix(point.id());
            let mut policy = GuidedDiffusion::new(
                crate::arms::LEGIBILITY_DIFFUSER,
                &model,
                point.schedule(&study.guidance),
                point.sampler(&study.guidance),
                episode_rngs(&specs),
            );
            let episodes = task.policy_rollouts(
                &study,
                &mut policy,
                &specs,
                &dataset.demos,
                &normalization,
                &bar,
            )?;
            bar.finish_and_clear();
            write_episodes(&file, &episodes)?;
            evaluated.push(point.id());
        }
        overall.inc(1);
    }
    overall.finish_and_clear();
    Ok(ShardRun {
        shard_dir,
        run_dir,
        manifest,
        evaluated,
    })
}

/// The checkpoint must be the finished training of this study's `[training]`.
fn check_trained_with(
    study: &Study,
    checkpoint: &Path,
    meta: &crate::diffusion::checkpoint::CheckpointMeta,
) -> Result<(), SweepError> {
    let mismatch = |message: String| SweepError::Mismatch {
        dir: checkpoint.to_path_buf(),
        message,
    };
    let mut trained = meta.training.clone();
    trained.device = study.training.device.clone();
    if trained != study.training {
        return Err(mismatch(
            "was trained with other [training] settings than the study's; run `legible study` \
             first"
                .into(),
        ));
    }
    if meta.step < meta.training.steps {
        return Err(mismatch(format!(
            "is at step {} of {}: training is not finished; run `legible study` first",
            meta.step, meta.training.steps
        )));
    }
    Ok(())
}

/// The key of everything a sweep's numbers depend on ([`crate::study::stage::StageKeys::sweep`]).
fn settings_key(study: &Study, task: &crate::tasks::Task) -> Result<String, SweepError> {
    Ok(stage_keys(study, task)?.sweep(study, task))
}

fn file_sha256(path: &Path) -> Result<String, SweepError> {
    crate::files::file_sha256(path).map_err(|error| SweepError::Read {
        path: path.to_path_buf(),
        message: error.to_string(),
    })
}
