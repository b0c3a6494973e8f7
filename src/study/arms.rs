//! The arms of a study that need no training: the dataset's own demos (the reference row), the
//! oracle's plans executed over the study's episodes, and `dataset-best` (the paper's oracle:
//! the most legible demo per target, replayed).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;

use super::StudyError;
use crate::demos::outcome::Criteria;
use crate::demos::script::grasp_and_lift;
use crate::demos::task::Target;
use crate::diffusion::{Sampler, TrainedModel};
use crate::engine::{Demonstration, Joints, MujocoSim};
use crate::eval::Episode;
use crate::eval::episode::EpisodeContext;
use crate::eval::open_loop::{Reach, episodes, execute_reach};
use crate::eval::schedule::{EpisodeSpec, episode_specs, seeds_for};
use crate::files::write_atomic;
use crate::legibility::ScoreNormalization;
use crate::oracle::run::write_plan;
use crate::policy::{GuidanceSchedule, GuidedDiffusion, Policy};
use crate::settings::Study;

/// The stages in the order a study runs them (for the overall progress bar).
pub const STAGES: [&str; 7] = [
    "demos",
    "train",
    "oracle",
    "rollouts-oracle",
    "rollouts-dataset-best",
    "rollouts-diffusion-policy",
    "rollouts-legibility-diffuser",
];

/// The stage that writes `rollouts/<arm>.jsonl`.
pub fn rollout_stage(arm: &str) -> &'static str {
    match arm {
        "oracle" => STAGES[3],
        "dataset-best" => STAGES[4],
        "diffusion-policy" => STAGES[5],
        _ => STAGES[6],
    }
}

/// A learned arm: the trained network sampled with one guidance schedule and sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnedArm<'a> {
    /// The `arm` field of its episodes.
    pub name: &'a str,
    pub schedule: GuidanceSchedule,
    pub sampler: Sampler,
}

impl<'a> LearnedArm<'a> {
    /// `arm` as `study` runs it: `diffusion-policy` is w = 0 (one conditioning, no decay),
    /// anything else the study's `[guidance]`.
    pub fn of_study(study: &Study, arm: &'a str) -> Self {
        let guidance = &study.guidance;
        let schedule = match arm {
            "diffusion-policy" => GuidanceSchedule {
                w: 0.0,
                alpha: guidance.alpha,
                gamma: 1.0,
            },
            _ => GuidanceSchedule {
                w: guidance.w,
                alpha: guidance.alpha,
                gamma: guidance.gamma,
            },
        };
        Self {
            name: arm,
            schedule,
            sampler: sampler_of(guidance.ddim_steps),
        }
    }
}

/// The sampler of `ddim_steps` (0: DDPM over every training step; k: DDIM with k steps).
pub fn sampler_of(ddim_steps: usize) -> Sampler {
    match ddim_steps {
        0 => Sampler::Ddpm,
        steps => Sampler::Ddim { steps },
    }
}

/// The trained network of `checkpoint` on the study's `training.device`.
pub fn load_model(study: &Study, checkpoint: &Path) -> Result<TrainedModel, StudyError> {
    let corrupt = |message: String| StudyError::Corrupt {
        path: checkpoint.to_path_buf(),
        message,
    };
    let device = crate::diffusion::train::device(&study.training.device)
        .map_err(|error| corrupt(error.to_string()))?;
    TrainedModel::load(checkpoint, device).map_err(|error| corrupt(error.to_string()))
}

/// `arm` over the episodes `specs`, all in one batch of environments, scored with
/// `normalization` (`demos` give the closed gripper's opening of the goals).
pub fn learned_rollouts(
    study: &Study,
    model: &TrainedModel,
    arm: &LearnedArm<'_>,
    specs: &[EpisodeSpec],
    demos: &[Demonstration],
    normalization: &BTreeMap<String, ScoreNormalization>,
    progress: &ProgressBar,
) -> Result<Vec<Episode>, StudyError> {
    use rand::SeedableRng;
    // One generator per episode, the same for both arms: they differ only by the guidance.
    let rngs = specs
        .iter()
        .map(|spec| rand_chacha::ChaCha8Rng::seed_from_u64(spec.seed))
        .collect();
    let mut policy = GuidedDiffusion::new(arm.name, model, arm.schedule, arm.sampler, rngs);
    // The closed gripper's opening in a goal: the demos' mean final opening.
    let closed = demos
        .iter()
        .filter_map(|demo| demo.gripper_opening.last())
        .sum::<f64>()
        / demos.len().max(1) as f64;
    let sim = MujocoSim::load(
        &study.scene.mjcf,
        specs.len(),
        study.scene.control_hz,
        study.scene.jitter_m,
    )?;
    let recordings = crate::eval::policy_rollout::rollout_policy(
        &sim,
        &mut policy,
        specs,
        study,
        closed,
        progress,
    )?;
    let settings = policy.settings();
    let mut all = Vec::new();
    for (spec, recording) in specs.iter().zip(&recordings) {
        let normalization = normalization.get(spec.target.name());
        all.extend(episodes(
            arm.name,
            std::slice::from_ref(recording),
            spec.target,
            &[spec.seed],
            study,
            normalization,
            &settings,
        ));
    }
    Ok(all)
}

/// The demos scored as episodes of the `dataset` arm (seed = demo index), and Eq. 8's
/// normalization per target fitted on the successful ones (the paper: min and max over the
/// training data), with which their `legibility` is filled in.
pub fn dataset_episodes(
    demos: &[Demonstration],
    study: &Study,
) -> Result<(Vec<Episode>, BTreeMap<String, ScoreNormalization>), StudyError> {
    let criteria = Criteria::of(study);
    let mut scored = Vec::with_capacity(demos.len());
    for (index, demo) in demos.iter().enumerate() {
        let target = Target::from_name(&demo.target).ok_or_else(|| StudyError::Corrupt {
            path: PathBuf::from("dataset.hdf5"),
            message: format!("demo {index} has the unknown target {:?}", demo.target),
        })?;
        let context = EpisodeContext {
            arm: "dataset",
            seed: index as u64,
            control_dt: study.scene.control_dt(),
            criteria: &criteria,
            action_steps: study.score.action_steps,
            normalization: None,
            settings: serde_json::Value::Null,
        };
        scored.push(Episode::from_recording(demo, target, context));
    }
    let mut normalization = BTreeMap::new();
    for target in Target::ALL {
        let raw: Vec<f64> = scored
            .iter()
            .filter(|e| e.success && e.target == target.name())
            .map(|e| e.legibility_raw)
            .collect();
        let fitted = ScoreNormalization::fit(&raw).ok_or_else(|| StudyError::Corrupt {
            path: PathBuf::from("dataset.hdf5"),
            message: format!(
                "no spread of Eq. 8 scores among the successful demos of {} to normalize by",
                target.name()
            ),
        })?;
        normalization.insert(target.name().to_string(), fitted);
    }
    for episode in &mut scored {
        episode.legibility = Some(normalization[&episode.target].normalize(episode.legibility_raw));
    }
    Ok((scored, normalization))
}

/// `oracle/plan_left.json`, `oracle/plan_right.json`.
pub fn plan_paths(run_dir: &Path) -> [PathBuf; 2] {
    Target::ALL.map(|target| {
        run_dir
            .join("oracle")
            .join(format!("plan_{}.json", short(target)))
    })
}

fn short(target: Target) -> &'static str {
    target.name().trim_start_matches("block_")
}

/// Plans both targets (files of [`plan_paths`], figures `figures/plan_<target>`).
pub fn plan_both(study: &Study, run_dir: &Path, bar: &ProgressBar) -> Result<(), StudyError> {
    for (target, path) in Target::ALL.into_iter().zip(plan_paths(run_dir)) {
        bar.set_message(target.name());
        let figure = run_dir
            .join("figures")
            .join(format!("plan_{}", short(target)));
        write_plan(study, target, &path, &figure)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(())
}

/// One field of a written plan file (`joint_path`, `ee_path`, ...).
pub fn read_plan_field<T: serde::de::DeserializeOwned>(
    path: &Path,
    field: &str,
) -> Result<T, StudyError> {
    let corrupt = |message: String| StudyError::Corrupt {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|error| corrupt(error.to_string()))?;
    let plan: serde_json::Value =
        serde_json::from_str(&text).map_err(|error| corrupt(error.to_string()))?;
    serde_json::from_value(plan[field].clone())
        .map_err(|error| corrupt(format!("{field}: {error}")))
}

/// The oracle's plans executed over the study's episodes (each target's plan in that target's
/// episodes, block jitter per seed), in seed order.
pub fn oracle_rollouts(
    study: &Study,
    plan_paths: &[PathBuf; 2],
    normalization: &BTreeMap<String, ScoreNormalization>,
) -> Result<Vec<Episode>, StudyError> {
    let settings = serde_json::to_value(&study.oracle).unwrap_or_default();
    let mut all = Vec::new();
    for (target, path) in Target::ALL.into_iter().zip(plan_paths) {
        let joint_path: Vec<Joints> = read_plan_field(path, "joint_path")?;
        if joint_path.len() < 2 {
            // No plan (unreachable target): nothing to execute; the plan file says why.
            continue;
        }
        all.extend(run_open_loop(
            study,
            "oracle",
            Reach::Joints(&joint_path[1..]),
            target,
            normalization,
            &settings,
        )?);
    }
    all.sort_by_key(|episode| episode.seed);
    Ok(all)
}

/// The most legible successful demo of each target (highest raw Eq. 8), its reach replayed
/// over the study's episodes, then the grasp at each episode's block.
pub fn dataset_best_rollouts(
    study: &Study,
    demos: &[Demonstration],
    scored: &[Episode],
    normalization: &BTreeMap<String, ScoreNormalization>,
) -> Result<Vec<Episode>, StudyError> {
    let tail = grasp_and_lift([0.0; 3], &study.demos, study.scene.control_dt()).len();
    let mut all = Vec::new();
    for target in Target::ALL {
        let best = scored
            .iter()
            .enumerate()
            .filter(|(_, e)| e.success && e.target == target.name())
            .max_by(|a, b| a.1.legibility_raw.total_cmp(&b.1.legibility_raw))
            .map(|(index, _)| index);
        let Some(best) = best else { continue };
        let actions = &demos[best].actions;
        let reach = &actions[..actions.len().saturating_sub(tail)];
        let settings =
            serde_json::json!({ "demo": best, "legibility_raw": scored[best].legibility_raw });
        all.extend(run_open_loop(
            study,
            "dataset-best",
            Reach::Actions(reach),
            target,
            normalization,
            &settings,
        )?);
    }
    all.sort_by_key(|episode| episode.seed);
    Ok(all)
}

/// `reach` run in one environment per episode of `target`.
fn run_open_loop(
    study: &Study,
    arm: &str,
    reach: Reach<'_>,
    target: Target,
    normalization: &BTreeMap<String, ScoreNormalization>,
    settings: &serde_json::Value,
) -> Result<Vec<Episode>, StudyError> {
    let seeds = seeds_for(&episode_specs(&study.evaluation), target);
    if seeds.is_empty() {
        return Ok(Vec::new());
    }
    let sim = MujocoSim::load(
        &study.scene.mjcf,
        seeds.len(),
        study.scene.control_hz,
        study.scene.jitter_m,
    )?;
    let recordings = execute_reach(&sim, reach, target, &seeds, study)?;
    Ok(episodes(
        arm,
        &recordings,
        target,
        &seeds,
        study,
        normalization.get(target.name()),
        settings,
    ))
}

/// `rollouts/<arm>.jsonl`: one episode a line, written atomically.
pub fn write_episodes(path: &Path, episodes: &[Episode]) -> Result<(), StudyError> {
    let mut text = String::new();
    for episode in episodes {
        text += &serde_json::to_string(episode).map_err(|error| StudyError::Corrupt {
            path: path.to_path_buf(),
            message: error.to_string(),
        })?;
        text.push('\n');
    }
    Ok(write_atomic(path, text.as_bytes())?)
}

/// Reads `rollouts/<arm>.jsonl` back.
pub fn read_episodes(path: &Path) -> Result<Vec<Episode>, StudyError> {
    let corrupt = |message: String| StudyError::Corrupt {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|error| corrupt(error.to_string()))?;
    text.lines()
        .enumerate()
        .map(|(line, json)| {
            serde_json::from_str(json)
                .map_err(|error| corrupt(format!("line {}: {error}", line + 1)))
        })
        .collect()
}
