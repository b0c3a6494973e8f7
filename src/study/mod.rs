//! `legible study`: the whole comparison, stage by stage (DESIGN.md "Data flow"): demos →
//! oracle plans → rollouts of every arm over the same seeds → metrics → statistics → figures →
//! tables, in one run directory. Every stage's outputs are keyed by the settings they depend
//! on ([`stage`]) and reused while still valid, so a rerun after an interruption continues
//! where it stopped and a changed setting recomputes only what depends on it.

pub mod evaluate;
pub mod graph;
pub mod stage;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar};

use crate::progress::style;

use self::graph::{StageNode, StudyGraph, Work};
use self::stage::{Stage, StageKeys, StageState};
use crate::demos::DemosError;
use crate::engine::{Dataset, EngineError};
use crate::eval::schedule::episode_rngs;
use crate::eval::{Episode, EpisodeFileError, read_episodes, write_episodes};
use crate::files::{WriteError, write_atomic};
use crate::policy::TrainedMethod;
use crate::run_dir::{DirLock, LockError, RunDir};
use crate::settings::{SettingsError, Study};
use crate::tasks::{Normalization, Task, TaskError};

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
    Plot(#[from] crate::plot::PlotError),
    /// Boxed: the task's errors carry the names and values they report.
    #[error(transparent)]
    Task(Box<TaskError>),
    #[error(transparent)]
    Episodes(#[from] EpisodeFileError),
    /// A learned method that could not train (boxed, as the others: libtorch's errors are
    /// large).
    #[error(transparent)]
    Method(Box<crate::policy::MethodError>),
    #[error(transparent)]
    Lock(#[from] LockError),
    #[error(transparent)]
    Scene(#[from] crate::scene::fitness::FitnessError),
    #[error("{path}: {message}")]
    Corrupt { path: PathBuf, message: String },
    /// A command-line request that cannot run as asked (the message names the flag).
    #[error("{0}")]
    Input(String),
}

impl From<TaskError> for StudyError {
    fn from(error: TaskError) -> Self {
        Self::Task(Box::new(error))
    }
}

impl From<crate::policy::MethodError> for StudyError {
    fn from(error: crate::policy::MethodError) -> Self {
        Self::Method(Box::new(error))
    }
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
    pub reused: Vec<String>,
    /// Where the stages' progress went.
    pub output: crate::progress::Output,
    pub task: Task,
}

/// The `--quick` smoke profile: the same pipeline on 8 demos, 4 seeds, a shorter optimizer,
/// and every learned method's own quick settings (`LearnedMethod::quick`: tiny models trained
/// for 20 steps, the diffusion network sampled with 10 DDIM steps). It checks the plumbing,
/// not the learned arms' skill.
pub fn quick_profile(study: &mut Study) {
    study.demos.count = 8;
    study.evaluation.seeds = 4;
    study.evaluation.bootstrap_resamples = 1000;
    study.oracle.max_iterations = 60;
    for method in crate::policy::METHODS {
        method.quick(study);
    }
}

/// The keys the `--quick` profile sets to another value than `study` has, each as
/// `table.key was → now` (the values as the study file writes them), in the file's order.
pub fn quick_changes(study: &Study) -> Vec<String> {
    let mut quick = study.clone();
    quick_profile(&mut quick);
    let table = |study: &Study| toml::Value::try_from(study).expect("a study serializes");
    let mut changes = Vec::new();
    changed_keys("", &table(study), &table(&quick), &mut changes);
    changes
}

/// The leaves of `before` that differ in `after`, under `prefix`.
fn changed_keys(prefix: &str, before: &toml::Value, after: &toml::Value, out: &mut Vec<String>) {
    match (before, after) {
        (toml::Value::Table(before), toml::Value::Table(after)) => {
            for (key, was) in before {
                let name = match prefix {
                    "" => key.clone(),
                    prefix => format!("{prefix}.{key}"),
                };
                match after.get(key) {
                    Some(now) => changed_keys(&name, was, now, out),
                    None => out.push(format!("{name} {was} → (none)")),
                }
            }
        }
        (was, now) if was != now => out.push(format!("{prefix} {was} → {now}")),
        _ => {}
    }
}

/// Applies the `--quick` profile to `study`, saying on `output` which keys of the study file
/// it overrides ([`quick_changes`]) before anything runs.
pub fn apply_quick(study: &mut Study, output: crate::progress::Output) {
    let changes = quick_changes(study);
    quick_profile(study);
    output.say(&match changes.as_slice() {
        [] => "--quick changes none of the study file's settings".to_string(),
        changes => format!("--quick sets {}", changes.join(", ")),
    });
}

/// The study at `path` as it runs, the scene by absolute path (so `config.toml` finds it from
/// anywhere); and its name (the file's stem).
pub fn load_study(path: &Path) -> Result<(Study, String), StudyError> {
    let mut study = crate::tasks::registry::load_study(path)?;
    study.scene.mjcf =
        std::fs::canonicalize(&study.scene.mjcf).map_err(|error| StudyError::Corrupt {
            path: path.to_path_buf(),
            message: format!(
                "scene.mjcf: cannot find the scene {}: {error}",
                study.scene.mjcf.display()
            ),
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

/// The keys of the study's stages ([`StageKeys`]): the scene by its settings and the MJCF
/// file's content, not its path (the same scene moved elsewhere is the same scene; an edited
/// MJCF reruns everything).
pub fn stage_keys(study: &Study, task: &Task) -> Result<StageKeys, StudyError> {
    let scene_text =
        std::fs::read_to_string(&study.scene.mjcf).map_err(|error| StudyError::Corrupt {
            path: study.scene.mjcf.clone(),
            message: format!("cannot read the scene: {error}"),
        })?;
    Ok(StageKeys::of(study, &scene_text, task))
}

/// Runs the study at `path`: the stages of its [`StudyGraph`] in order, each skipped while its
/// outputs are valid, then the report.
pub fn run_study(path: &Path, options: &StudyOptions) -> Result<StudyRun, StudyError> {
    let (mut study, name) = load_study(path)?;
    let output = crate::progress::Output::of(options.quiet);
    if options.quick {
        apply_quick(&mut study, output);
    }
    let run_dir = options
        .out
        .clone()
        .unwrap_or_else(|| default_run_dir(&name, options.quick));
    // A study that fails before any stage finishes leaves no run directory it made.
    let fresh = !run_dir.exists();
    let run = run_in(&study, &run_dir, output);
    if run.is_err() && fresh && !any_stage_done(&run_dir) {
        let _ = std::fs::remove_dir_all(&run_dir);
    }
    run
}

/// Whether a stage of the run in `run_dir` has finished (its stamp is there).
fn any_stage_done(run_dir: &Path) -> bool {
    std::fs::read_dir(RunDir::new(run_dir).stages()).is_ok_and(|entries| {
        entries
            .flatten()
            .any(|entry| entry.path().extension().is_some_and(|e| e == "key"))
    })
}

/// [`run_study`] in `run_dir`, the study's settings and output resolved.
fn run_in(
    study: &Study,
    run_dir: &Path,
    output: crate::progress::Output,
) -> Result<StudyRun, StudyError> {
    let run_dir = run_dir.to_path_buf();
    crate::files::create_dir_all(&run_dir).map_err(|source| WriteError {
        path: run_dir.clone(),
        source,
    })?;
    // One writer per run directory, for the whole study.
    let _lock = DirLock::exclusive(&run_dir)?;
    write_atomic(
        &RunDir::new(&run_dir).config(),
        resolved_config(study).as_bytes(),
    )?;

    let task = Task::of_study(study)?;
    // Before any stage: a scene the task cannot use is refused here, naming the object.
    crate::scene::fitness::check(study, task.name(), &task.scene_objects())?;
    let graph = StudyGraph::of(study, &task, &run_dir)?;
    let bars = MultiProgress::with_draw_target(output.target());
    let overall = bars.add(
        ProgressBar::new(graph.nodes.len() as u64)
            .with_style(style("study {bar:30} {pos}/{len} stages {elapsed} {msg}")),
    );
    let mut run = StudyRun {
        run_dir: run_dir.clone(),
        episodes: BTreeMap::new(),
        seconds_per_stage: BTreeMap::new(),
        reused: Vec::new(),
        output,
        task: task.clone(),
    };
    let context = StudyContext {
        study,
        task: &task,
        run_dir: &run_dir,
        graph: &graph,
        bars: &bars,
        overall: &overall,
    };
    let mut state = RunState::default();
    for node in &graph.nodes {
        run_node(&context, &mut run, &mut state, node)?;
    }
    state.scored(&context)?;
    let dataset = state.dataset.as_ref().expect("read by the demos stage");
    let (dataset_episodes, normalization) = state.scored.as_ref().expect("scored above");
    run.episodes
        .insert(crate::arms::DATASET.into(), dataset_episodes.clone());

    // Metrics, statistics, figures, tables: always redone (seconds), from the files above.
    overall.set_message("report");
    let started = Instant::now();
    report(
        &run_dir,
        study,
        &task,
        &mut run.episodes,
        normalization,
        &dataset.demos,
        run.seconds_per_stage.clone(),
    )?;
    run.seconds_per_stage
        .insert("report".into(), started.elapsed().as_secs_f64());
    overall.finish_and_clear();
    Ok(run)
}

/// What every stage of one study run shares.
struct StudyContext<'a> {
    study: &'a Study,
    task: &'a Task,
    run_dir: &'a Path,
    graph: &'a StudyGraph,
    bars: &'a MultiProgress,
    overall: &'a ProgressBar,
}

impl StudyContext<'_> {
    /// A stage's bar (of length 0 until the stage sets it), under the study's.
    fn bar(&self, template: &str) -> ProgressBar {
        self.bars
            .add(ProgressBar::new(0).with_style(style(template)))
    }
}

/// What the stages of a run hand on: the dataset (read back once its stage is done), the demos
/// scored as the `dataset` arm's episodes with the scores' normalization fitted on them, and
/// each learned method's loaded checkpoint.
#[derive(Default)]
struct RunState {
    dataset: Option<Dataset>,
    scored: Option<(Vec<Episode>, Normalization)>,
    loaded: BTreeMap<&'static str, Box<dyn TrainedMethod>>,
}

impl RunState {
    /// The dataset of the `demos` stage, read back (checked against the task).
    fn dataset(&mut self, context: &StudyContext<'_>) -> Result<&Dataset, StudyError> {
        if self.dataset.is_none() {
            let path = RunDir::new(context.run_dir).dataset();
            let dataset = context.task.read_dataset(&path, &context.study.dataset)?;
            self.dataset = Some(dataset);
        }
        Ok(self.dataset.as_ref().expect("read above"))
    }

    /// The demos scored as episodes, and the normalization fitted on them.
    fn scored(
        &mut self,
        context: &StudyContext<'_>,
    ) -> Result<(&[Episode], &Normalization), StudyError> {
        if self.scored.is_none() {
            let path = RunDir::new(context.run_dir).dataset();
            let demos = &self.dataset(context)?.demos;
            let scored = context.task.score_demos(demos, &path, context.study)?;
            self.scored = Some(scored);
        }
        let (episodes, normalization) = self.scored.as_ref().expect("scored above");
        Ok((episodes, normalization))
    }
}

/// Runs `node` (or reuses its outputs): demos, a training, the oracle's plans, or an arm's
/// rollouts over a group, whose episodes are read back into `run.episodes`.
fn run_node(
    context: &StudyContext<'_>,
    run: &mut StudyRun,
    state: &mut RunState,
    node: &StageNode,
) -> Result<(), StudyError> {
    let (study, task, run_dir) = (context.study, context.task, context.run_dir);
    let stage = &node.stage;
    match node.work {
        Work::Demos => {
            timed(run, context.overall, stage, || {
                let bar = context.bar("  demos {bar:30} {pos}/{len} {elapsed} (eta {eta}) {msg}");
                task.record_demos(study, run_dir, &bar)?;
                Ok(())
            })?;
            state.dataset(context)?;
        }
        // An interrupted training resumes from its last checkpoint; a checkpoint left by other
        // settings of its method is removed and training starts over.
        Work::Train(method) => {
            let dataset = state.dataset(context)?;
            let dataset_path = RunDir::new(run_dir).dataset();
            let checkpoint = &stage.outputs[0];
            timed(run, context.overall, stage, || {
                let bar = context.bar(&format!(
                    "  {} {{bar:30}} {{pos}}/{{len}} {{elapsed}} (eta {{eta}}) {{msg}}",
                    method.stage()
                ));
                if !stage.begin()? {
                    remove_if_there(checkpoint)?;
                }
                let resume = crate::learning::TrainOptions {
                    resume: true,
                    stop_after: None,
                };
                method.train(study, dataset, &dataset_path, run_dir, resume, &bar)?;
                bar.finish_and_clear();
                Ok(())
            })?;
        }
        Work::Oracle => {
            // The demos are scored before the plans, as the study always has.
            state.scored(context)?;
            timed(run, context.overall, stage, || {
                let bar = context.bar("  oracle plans {bar:30} {pos}/{len} {elapsed} {msg}");
                bar.set_length(stage.outputs.len() as u64);
                Ok(task.plan_all(study, run_dir, &bar)?)
            })?;
        }
        Work::Rollouts { group, arm, method } => {
            let group = &context.graph.groups[group];
            let group_study = &group
                .study_of(arm)
                .expect("the graph runs an arm only in the groups it runs in");
            if let Some(method) = method
                && !state.loaded.contains_key(method.name())
            {
                let checkpoint = &context
                    .graph
                    .node(method.stage())
                    .expect("a learned arm's training is in the graph")
                    .stage
                    .outputs[0];
                let trained = method.load(study, checkpoint, task.observation_dim())?;
                state.loaded.insert(method.name(), trained);
            }
            state.scored(context)?;
            let demos = &state
                .dataset
                .as_ref()
                .expect("read by the demos stage")
                .demos;
            let (episodes, normalization) = state.scored.as_ref().expect("scored above");
            let file = &stage.outputs[0];
            timed(run, context.overall, stage, || {
                let template = match method {
                    Some(_) => {
                        "  rollouts {prefix} {bar:30} {pos}/{len} control steps {elapsed} (eta {eta})"
                    }
                    None => "  rollouts {prefix} {bar:30} {pos}/{len} {elapsed} {msg}",
                };
                let bar = context.bar(template);
                bar.set_prefix(match &group.name {
                    None => arm.name.to_string(),
                    Some(name) => format!("{name} {}", arm.name),
                });
                let rolled = match method {
                    Some(method) => {
                        let trained = &state.loaded[method.name()];
                        let mut policy =
                            trained.policy(arm, group_study, episode_rngs(&group.specs));
                        task.policy_rollouts(
                            group_study,
                            policy.as_mut(),
                            &group.specs,
                            demos,
                            normalization,
                            &bar,
                        )?
                    }
                    None => {
                        bar.set_length(group.specs.len() as u64);
                        task.open_loop_rollouts(
                            arm,
                            group_study,
                            &group.specs,
                            run_dir,
                            demos,
                            episodes,
                            normalization,
                        )?
                    }
                };
                bar.finish_and_clear();
                Ok(write_episodes(file, &rolled)?)
            })?;
            run.episodes
                .entry(arm.name.to_string())
                .or_default()
                .extend(read_episodes(file)?);
        }
    }
    Ok(())
}

/// What a run's report found: its task's [`RunReport`].
pub type RunResults = Box<dyn crate::report::RunReport>;

/// `results.json`, `figures/` and `tables/` of a run from its episodes, as its task reports
/// them (DESIGN.md). The episodes are first scored again in place as the study's `[score]`
/// says, from what the lines record, so that what the caller prints of them afterwards (the
/// study's summary) is what the report reports, also for lines an earlier scorer wrote. The
/// bootstrap's generator is seeded with `evaluation.first_seed`, so the same run gives the
/// same `results.json` byte for byte.
pub fn report(
    run_dir: &Path,
    study: &Study,
    task: &Task,
    episodes: &mut BTreeMap<String, Vec<Episode>>,
    normalization: &Normalization,
    demos: &[crate::engine::Demonstration],
    seconds_per_stage: BTreeMap<String, f64>,
) -> Result<RunResults, StudyError> {
    use rand::SeedableRng;
    task.rescore(study, demos, &RunDir::new(run_dir).dataset(), episodes)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(study.evaluation.first_seed);
    Ok(task.report(
        run_dir,
        study,
        episodes,
        normalization,
        demos,
        seconds_per_stage,
        &mut rng,
    )?)
}

/// Runs `body` unless `stage` is done and marks it done; records its wall time (for a reused
/// stage, the time it took when it ran). A stage whose outputs are not what it wrote
/// ([`StageState::Damaged`]) is said so, its outputs removed, and run again.
fn timed(
    run: &mut StudyRun,
    overall: &ProgressBar,
    stage: &Stage,
    body: impl FnOnce() -> Result<(), StudyError>,
) -> Result<(), StudyError> {
    overall.set_message(stage.name.clone());
    let state = stage.state();
    let seconds = match state {
        StageState::Done(seconds) => {
            run.output.note(&format!(
                "stage {}: reused (made in {seconds:.1} s)",
                stage.name
            ));
            run.reused.push(stage.name.clone());
            seconds
        }
        StageState::NotDone | StageState::Damaged { .. } => {
            if let StageState::Damaged { path, what } = state {
                run.output.note(&format!(
                    "stage {}: {} {what}: made again",
                    stage.name,
                    path.display()
                ));
                for output in &stage.outputs {
                    remove_if_there(output)?;
                }
            }
            run.output.note(&format!("stage {}: begun", stage.name));
            let started = Instant::now();
            body()?;
            let seconds = started.elapsed().as_secs_f64();
            stage.mark_done(seconds)?;
            run.output
                .note(&format!("stage {}: done in {seconds:.1} s", stage.name));
            seconds
        }
    };
    run.seconds_per_stage
        .insert(stage.name.to_string(), seconds);
    overall.inc(1);
    Ok(())
}

/// Removes the file at `path`, if there is one.
fn remove_if_there(path: &Path) -> Result<(), WriteError> {
    match std::fs::remove_file(path) {
        Err(error) if error.kind() != std::io::ErrorKind::NotFound => Err(WriteError {
            path: path.to_path_buf(),
            source: error,
        }),
        _ => Ok(()),
    }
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

/// The summary printed at the end: per arm (and rollout group, where the task has several),
/// episodes, success rate and the task's score (mean ± std), and its success count where it
/// has one; then the time of each stage that ran.
pub fn summary_table(run: &StudyRun) -> String {
    use crate::stats::{mean, sample_std, success_rate};
    let task = &run.task;
    let mut by_group: BTreeMap<Option<String>, BTreeMap<&str, Vec<&Episode>>> = BTreeMap::new();
    for (arm, episodes) in &run.episodes {
        for episode in episodes {
            by_group
                .entry(task.group_of(episode))
                .or_default()
                .entry(arm)
                .or_default()
                .push(episode);
        }
    }
    let grouped = by_group.keys().any(Option::is_some);
    let measure = format!("legibility ({})", task.score_name());
    let count = task.success_count();
    let width = if grouped { 29 } else { 22 };
    let mut text = format!(
        "{:<width$} {:>4} {:>9} {:>20}{}\n",
        "arm",
        "n",
        "success",
        measure,
        count.map_or(String::new(), |count| format!("   {}", count.name))
    );
    for (group, arms) in &by_group {
        for (arm, episodes) in arms {
            let label = match group {
                Some(group) => format!("{group} {arm}"),
                None => arm.to_string(),
            };
            let scores: Vec<f64> = episodes.iter().filter_map(|e| e.legibility).collect();
            let successes: Vec<bool> = episodes.iter().map(|e| e.success).collect();
            let done: Vec<f64> = episodes.iter().filter_map(|e| e.success_count()).collect();
            text += &format!(
                "{:<width$} {:>4} {:>8.0}% {:>11.3} ± {:<6.3}{}\n",
                label,
                episodes.len(),
                100.0 * success_rate(&successes).unwrap_or(f64::NAN),
                mean(&scores).unwrap_or(f64::NAN),
                sample_std(&scores).unwrap_or(f64::NAN),
                match mean(&done) {
                    Some(m) =>
                        format!(" {m:>6.2} ± {:<5.2}", sample_std(&done).unwrap_or(f64::NAN)),
                    None => String::new(),
                }
            );
        }
    }
    for (stage, seconds) in &run.seconds_per_stage {
        let reused = if run.reused.contains(stage) {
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

/// The episodes of a rollout `stage` of `group` and `arm`, refused (naming the file and what
/// to do) unless the stage finished it and it is as the stage wrote it, each seed once, of the
/// group's seeds, and, for a learned arm (which rolls out every episode), all of them.
fn checked_rollouts(
    stage: &Stage,
    group: &crate::tasks::RolloutGroup,
    arm: &crate::arms::Arm,
) -> Result<Vec<Episode>, StudyError> {
    let file = &stage.outputs[0];
    let refused = |message: String| StudyError::Corrupt {
        path: file.clone(),
        message,
    };
    let rerun = "rerun `legible study` on this run to make it again";
    match stage.state() {
        StageState::Done(_) => {}
        StageState::Damaged { what, .. } => {
            return Err(refused(format!(
                "{what}: the run lost or changed data since its stage {} wrote it; {rerun}",
                stage.name
            )));
        }
        StageState::NotDone if !file.exists() => {
            return Err(refused(format!(
                "missing: the run's stage {} has not written it (rerun `legible study` on \
                 this run to finish it)",
                stage.name
            )));
        }
        StageState::NotDone => {
            return Err(refused(format!(
                "its stage {} did not finish it with this run's settings (no stamp of its key \
                 in .stages/); {rerun}",
                stage.name
            )));
        }
    }
    let episodes = read_episodes(file)?;
    let asked: std::collections::BTreeSet<u64> = group.specs.iter().map(|s| s.seed).collect();
    let mut seen = std::collections::BTreeSet::new();
    for episode in &episodes {
        if !asked.contains(&episode.seed) {
            return Err(refused(format!(
                "seed {} is not one of the study's episodes",
                episode.seed
            )));
        }
        if !seen.insert(episode.seed) {
            return Err(refused(format!("seed {} is there twice", episode.seed)));
        }
    }
    let missing: Vec<String> = asked.difference(&seen).map(u64::to_string).collect();
    if arm.is_learned() && !missing.is_empty() {
        return Err(refused(format!(
            "{} of the study's {} episodes missing (seeds {}); {rerun}",
            missing.len(),
            asked.len(),
            missing.join(", ")
        )));
    }
    Ok(episodes)
}

/// `legible report RUN`: the report stage again from a run directory's files (its
/// `config.toml`, `dataset.hdf5`, `oracle/` and every rollouts file its [`StudyGraph`] names; a
/// missing one is refused, naming it and its stage); the time per stage is kept from the run's
/// `results.json`.
pub fn report_run(run_dir: &Path) -> Result<RunResults, StudyError> {
    let run = RunDir::new(run_dir);
    // Before the lock, which would make the directory.
    let study = run.study()?;
    let _lock = DirLock::exclusive(run_dir)?;
    let task = Task::of_study(&study)?;
    let dataset = task.read_dataset(&run.dataset(), &study.dataset)?;
    let (dataset_episodes, normalization) =
        task.score_demos(&dataset.demos, &run.dataset(), &study)?;
    let mut episodes = BTreeMap::from([(crate::arms::DATASET.to_string(), dataset_episodes)]);
    // Every rollout file the study's graph names, and only those, each as its stage wrote it.
    let graph = StudyGraph::of(&study, &task, run_dir)?;
    for (group, arm, node) in graph.rollouts() {
        let read = checked_rollouts(&node.stage, group, arm)?;
        episodes
            .entry(arm.name.to_string())
            .or_default()
            .extend(read);
    }
    let seconds_per_stage = std::fs::read_to_string(run.results())
        .ok()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .and_then(|results| serde_json::from_value(results["seconds_per_stage"].clone()).ok())
        .unwrap_or_default();
    report(
        run_dir,
        &study,
        &task,
        &mut episodes,
        &normalization,
        &dataset.demos,
        seconds_per_stage,
    )
}
