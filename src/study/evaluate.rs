//! `legible evaluate`: one learned arm of a study from a checkpoint, over every rollout group
//! of the study's task (`tasks::RolloutGroup`: block reach's one, each kitchen difficulty with
//! its own `[guidance]`), into `<out>/rollouts/<arm>.jsonl` or
//! `<out>/rollouts/<group>/<arm>.jsonl` as a study writes them (`--group`: only those).
//! Flags given for the guidance replace that key in every group's.

use std::path::{Path, PathBuf};

use indicatif::ProgressBar;

use super::{StudyError, load_study};
use crate::diffusion::{DdimClip, NullGoal};
use crate::eval::schedule::episode_rngs;
use crate::eval::{Episode, write_episodes};
use crate::policy::{GuidanceSchedule, LearnedArm, method_of};
use crate::run_dir::RunDir;
use crate::settings::{Problems, Study};
use crate::tasks::{RolloutGroup, Task};

/// The guidance of `legible evaluate`: each `None` keeps the group's `[guidance]` value.
#[derive(Debug, Clone, Copy, Default)]
pub struct GuidanceFlags {
    pub w: Option<f64>,
    pub alpha: Option<f64>,
    pub gamma: Option<f64>,
    pub ddim_steps: Option<usize>,
    pub ddim_eta: Option<f64>,
    pub ddim_clip: Option<DdimClip>,
    pub null: Option<NullGoal>,
}

impl GuidanceFlags {
    fn any(&self) -> bool {
        self.w.is_some()
            || self.alpha.is_some()
            || self.gamma.is_some()
            || self.ddim_steps.is_some()
            || self.ddim_eta.is_some()
            || self.ddim_clip.is_some()
            || self.null.is_some()
    }
}

/// What to evaluate.
pub struct EvaluateRequest<'a> {
    /// The study file.
    pub study: &'a Path,
    pub checkpoint: &'a Path,
    /// The training dataset (default: `dataset.hdf5` beside the checkpoint).
    pub dataset: Option<PathBuf>,
    /// A learned arm of the registry.
    pub arm: &'a str,
    pub flags: GuidanceFlags,
    /// The rollout groups to evaluate, by name (empty: all of them).
    pub groups: &'a [String],
    /// Episodes (default: the study's `evaluation.seeds`).
    pub seeds: Option<usize>,
    pub out: &'a Path,
}

/// One rollout group's evaluation.
pub struct GroupEvaluation {
    /// `None`: the task's one unnamed group.
    pub group: Option<String>,
    pub file: PathBuf,
    pub episodes: Vec<Episode>,
    /// The guidance it sampled with (the arms that take guidance).
    pub schedule: Option<GuidanceSchedule>,
}

/// What `legible evaluate` did.
pub struct Evaluation {
    /// The equation of the episodes' `legibility` (`Task::score_name`).
    pub score_name: &'static str,
    pub groups: Vec<GroupEvaluation>,
}

/// A request that cannot be run as asked: one line naming the flag.
fn refused(message: String) -> StudyError {
    StudyError::Input(message)
}

/// Runs `request`, reporting control steps on a bar made by `bar` for each group's label;
/// `differences` hears, before any rollout, the keys the checkpoint was trained with that the
/// study sets otherwise (none: not called).
pub fn evaluate(
    request: &EvaluateRequest<'_>,
    bar: impl Fn(&str) -> ProgressBar,
    differences: impl FnOnce(&[String]),
) -> Result<Evaluation, StudyError> {
    let (mut study, _) = load_study(request.study)?;
    if let Some(seeds) = request.seeds {
        // Checked as the study key is.
        study.evaluation.seeds = seeds;
        let mut problems = Vec::new();
        study.evaluation.validate(&mut Problems::new(&mut problems));
        if let Some(problem) = problems.iter().find(|problem| problem.key == "seeds") {
            return Err(refused(format!("--seeds {seeds}: {}", problem.message)));
        }
    }
    let task = Task::of_study(&study)?;
    let arm_name = request.arm;
    let arm = crate::arms::arm(arm_name)
        .filter(|arm| arm.is_learned())
        .ok_or_else(|| {
            refused(format!(
                "--arm {arm_name}: not a learned arm; the learned arms are {}",
                crate::arms::learned_arms().join(", ")
            ))
        })?;
    let method = method_of(arm).expect("a learned arm has its method");
    let guided = method.guided(arm_name);
    let flags = request.flags;
    if guided.is_none() && flags.any() {
        return Err(refused(format!(
            "--arm {arm_name} is not a diffusion arm: --w, --alpha, --gamma, --ddim-steps, \
             --ddim-eta, --ddim-clip and --null apply to the diffusion arms only"
        )));
    }
    if guided == Some(false) && flags.w.is_some_and(|w| w != 0.0) {
        let guided = method
            .arms()
            .iter()
            .find(|name| method.guided(name) == Some(true))
            .map_or("", |name| name);
        return Err(refused(format!(
            "--arm {arm_name} samples with w = 0; pass --arm {guided} for w > 0"
        )));
    }
    // The study's graph in `out`: its groups, and where each group's file of the arm goes.
    let graph = super::graph::StudyGraph::of(&study, &task, request.out)?;
    let names: Vec<String> = graph
        .groups
        .iter()
        .filter_map(|group| group.name.clone())
        .collect();
    if let Some(unknown) = request.groups.iter().find(|name| !names.contains(name)) {
        return Err(refused(match names.is_empty() {
            true => format!("--group {unknown}: this study's task has one unnamed rollout group"),
            false => format!(
                "--group {unknown}: not a rollout group of this study; its groups are {}",
                names.join(", ")
            ),
        }));
    }
    let groups: Vec<(&RolloutGroup, Study)> = graph
        .groups
        .iter()
        .filter(|group| {
            request.groups.is_empty()
                || group
                    .name
                    .as_ref()
                    .is_some_and(|name| request.groups.contains(name))
        })
        .filter_map(|group| match group.study_of(arm) {
            Some(arm_study) => Some(with_flags(arm_study, flags).map(|study| (group, study))),
            // The tuned row where the study gives it no guidance: refused if asked for by name.
            None if request.groups.is_empty() => None,
            None => Some(Err(refused(format!(
                "--arm {arm_name} --group {}: the study sets no tuned guidance for this group \
                 (the kitchen: kitchen.difficulties.{0}.tuned)",
                group.name.as_deref().unwrap_or_default()
            )))),
        })
        .collect::<Result<_, StudyError>>()?;
    if groups.is_empty() {
        return Err(refused(format!(
            "--arm {arm_name}: the study sets no tuned guidance, so this arm runs nowhere (the \
             kitchen: kitchen.difficulties.<name>.tuned = {{ w, alpha, gamma }})"
        )));
    }
    // Eq. 8's normalization comes from the demos the network was trained on.
    let dataset_path = request.dataset.clone().unwrap_or_else(|| {
        RunDir::new(request.checkpoint.parent().unwrap_or(Path::new("."))).dataset()
    });
    let demos = task
        .read_dataset(&dataset_path, &study.dataset)
        .map_err(|error| {
            refused(format!(
                "{error} (pass the training dataset with --dataset)"
            ))
        })?
        .demos;
    let (_, normalization) = task.score_demos(&demos, &dataset_path, &study)?;
    let trained = method.load(&study, request.checkpoint, task.observation_dim())?;
    let trained_with = trained.differences(&study);
    if !trained_with.is_empty() {
        differences(&trained_with);
    }
    let _lock = crate::run_dir::DirLock::exclusive(request.out)?;
    let mut evaluations = Vec::new();
    for (group, group_study) in groups {
        let learned = LearnedArm::of_study(&group_study, arm);
        let label = match &group.name {
            None => arm_name.to_string(),
            Some(name) => format!("{name} {arm_name}"),
        };
        let progress = bar(&label);
        let mut policy = trained.policy(arm, &group_study, episode_rngs(&group.specs));
        let episodes = task.policy_rollouts(
            &group_study,
            policy.as_mut(),
            &group.specs,
            &demos,
            &normalization,
            &progress,
        )?;
        progress.finish_and_clear();
        let file = graph
            .rollouts_file(group.name.as_deref(), arm_name)
            .expect("the study's graph has every learned arm in every group")
            .to_path_buf();
        write_episodes(&file, &episodes)?;
        evaluations.push(GroupEvaluation {
            group: group.name.clone(),
            file,
            episodes,
            schedule: guided.map(|_| learned.schedule),
        });
    }
    Ok(Evaluation {
        score_name: task.score_name(),
        groups: evaluations,
    })
}

/// `study` with the flags given in its `[guidance]`, checked as the study's keys are.
fn with_flags(mut study: Study, flags: GuidanceFlags) -> Result<Study, StudyError> {
    let guidance = &mut study.guidance;
    guidance.w = flags.w.unwrap_or(guidance.w);
    guidance.alpha = flags.alpha.unwrap_or(guidance.alpha);
    guidance.gamma = flags.gamma.unwrap_or(guidance.gamma);
    guidance.ddim_steps = flags.ddim_steps.unwrap_or(guidance.ddim_steps);
    guidance.ddim_eta = flags.ddim_eta.unwrap_or(guidance.ddim_eta);
    guidance.ddim_clip = flags.ddim_clip.unwrap_or(guidance.ddim_clip);
    guidance.null = flags.null.unwrap_or(guidance.null);
    let mut problems = Vec::new();
    guidance.validate(
        study.training.diffusion_steps,
        &mut Problems::new(&mut problems),
    );
    match problems.first() {
        // The flag as typed: `ddim_steps` is `--ddim-steps`.
        Some(problem) => Err(refused(format!(
            "--{}: {}",
            problem.key.replace('_', "-"),
            problem.message
        ))),
        None => Ok(study),
    }
}
