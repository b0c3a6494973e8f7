//! How block reach builds each arm of the registry (`crate::arms`) over a study's episodes:
//! the dataset's own demos (the reference row), the oracle's plans executed over the episodes,
//! `dataset-best` (the paper's oracle: the most legible demo per target, replayed), and the
//! goals and scores of the learned arms' rollouts (`Task::policy_rollouts`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;

use super::episode::{DraganObserver, EpisodeContext, episode};
use super::open_loop::{Reach, episodes, execute_reach};
use super::plan::write_plan;
use super::script::grasp_and_lift;
use super::{Blocks, Criteria, Target, goal_observation, opposing, positions};
use crate::engine::{Demonstration, Joints, MujocoSim, Vec3};
use crate::eval::policy_rollout::GoalsAtReset;
use crate::eval::schedule::{EpisodeSpec, episode_specs, seeds_for};
use crate::eval::{Episode, Recording, Trajectory};
use crate::legibility::ScoreNormalization;
use crate::run_dir::RunDir;
use crate::settings::{GoalSource, Study};
use crate::tasks::{TaskError, read_plan_field};

/// The goals `[g*, g⁻]` of an episode from where its blocks lie after the reset: synthesized
/// from the study (the closed gripper's opening the demos' mean final opening), or a demo's
/// final observation (`evaluation.goals`).
pub fn rollout_goals<'a>(
    study: &'a Study,
    blocks: &'a Blocks,
    demos: &'a [Demonstration],
) -> Box<GoalsAtReset<'a>> {
    let closed = demos
        .iter()
        .filter_map(|demo| demo.gripper_opening.last())
        .sum::<f64>()
        / demos.len().max(1) as f64;
    let goal = move |start: &[Vec3], target: Target| match study.evaluation.goals {
        GoalSource::Synthesized => goal_observation(start, target, study, closed),
        source => crate::learning::data::goal(demo_goal(demos, blocks, start, target, source)),
    };
    Box::new(
        move |observation: &crate::engine::Observation, env: usize, target: Target| {
            let start = positions(&observation.objects[env]);
            let other = opposing(target, &start);
            [goal(&start, target), goal(&start, other)]
        },
    )
}

/// A learned arm's recordings scored with `normalization`, one episode per spec.
pub fn score_rollouts(
    arm: &str,
    recordings: Vec<Recording>,
    specs: &[EpisodeSpec],
    study: &Study,
    blocks: &Blocks,
    normalization: &BTreeMap<String, ScoreNormalization>,
    settings: &serde_json::Value,
) -> Vec<Episode> {
    let mut all = Vec::new();
    for (spec, recording) in specs.iter().zip(recordings) {
        all.extend(episodes(
            arm,
            vec![recording],
            blocks,
            spec.target,
            &[spec.seed],
            study,
            Some(normalization),
            settings,
        ));
    }
    all
}

/// The demo to `target` whose final observation is its goal under `source` (not
/// [`GoalSource::Synthesized`]): the first in the dataset, or the one whose blocks started
/// nearest `start`.
fn demo_goal<'a>(
    demos: &'a [Demonstration],
    blocks: &Blocks,
    start: &[Vec3],
    target: Target,
    source: GoalSource,
) -> &'a Demonstration {
    let distance = |demo: &Demonstration| {
        let from = demo
            .objects
            .first()
            .map(|objects| positions(objects))
            .unwrap_or_default();
        from.iter()
            .zip(start)
            .map(|(&a, &b)| crate::legibility::observer::squared_distance(a, b))
            .sum::<f64>()
    };
    let mut to_target = demos
        .iter()
        .filter(|demo| demo.target == blocks.name(target) && !demo.actions.is_empty());
    let chosen = match source {
        GoalSource::NearestDemo => to_target.min_by(|a, b| distance(a).total_cmp(&distance(b))),
        _ => to_target.next(),
    };
    chosen.expect("every block has demos: Eq. 8's normalization was fitted on them per block")
}

/// The demos scored as episodes of the `dataset` arm (seed = demo index), and Eq. 8's
/// normalization per target fitted on the successful ones (the paper: min and max over the
/// training data), with which their `legibility` is filled in.
pub fn dataset_episodes(
    demos: &[Demonstration],
    dataset_path: &Path,
    blocks: &Blocks,
    study: &Study,
) -> Result<(Vec<Episode>, BTreeMap<String, ScoreNormalization>), TaskError> {
    let criteria = Criteria::of(study);
    let mut scored = Vec::with_capacity(demos.len());
    for (index, demo) in demos.iter().enumerate() {
        let target =
            super::summary::target_of(demo, blocks).map_err(|error| TaskError::Corrupt {
                path: dataset_path.to_path_buf(),
                message: format!("demo {index}: {error}"),
            })?;
        let context = EpisodeContext {
            arm: crate::arms::DATASET,
            seed: index as u64,
            blocks,
            control_dt: study.scene.control_dt(),
            criteria: &criteria,
            action_steps: study.score.action_steps,
            norm: study.score.eq8_norm,
            observer: DraganObserver::of(study),
            normalization: None,
            settings: serde_json::Value::Null,
        };
        scored.push(episode(demo, Trajectory::default(), target, context));
    }
    let raw: Vec<(String, bool, f64)> = scored
        .iter()
        .map(|e| (e.target.clone(), e.success, e.legibility_raw))
        .collect();
    let normalization =
        super::episode::fit_normalization(blocks, &raw, study.score.eq8_norm, dataset_path)?;
    for episode in &mut scored {
        let approached = episode
            .scored
            .as_ref()
            .map_or(&episode.target, |s| &s.approached);
        episode.legibility = Some(normalization[approached].normalize(episode.legibility_raw));
    }
    Ok((scored, normalization))
}

/// `oracle/plan_<short name>.json` per block (`plan_left.json`, `plan_right.json`), in the
/// blocks' order.
pub fn plan_paths(run_dir: &Path, blocks: &Blocks) -> Vec<PathBuf> {
    blocks
        .targets()
        .map(|target| RunDir::new(run_dir).oracle_plan(blocks.short_name(target)))
        .collect()
}

/// Plans every target (files of [`plan_paths`], figures `figures/plan_<target>`).
pub fn plan_all(
    study: &Study,
    blocks: &Blocks,
    run_dir: &Path,
    bar: &ProgressBar,
) -> Result<(), TaskError> {
    for (target, path) in blocks.targets().zip(plan_paths(run_dir, blocks)) {
        bar.set_message(blocks.name(target).to_string());
        let figure = RunDir::new(run_dir).figure(&format!("plan_{}", blocks.short_name(target)));
        write_plan(study, blocks, target, &path, &figure)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(())
}

/// The oracle's plans executed over the study's episodes (each target's plan in that target's
/// episodes, block jitter per seed), in seed order.
pub fn oracle_rollouts(
    study: &Study,
    blocks: &Blocks,
    plan_paths: &[PathBuf],
    normalization: &BTreeMap<String, ScoreNormalization>,
) -> Result<Vec<Episode>, TaskError> {
    let settings = serde_json::to_value(&study.oracle).unwrap_or_default();
    let mut all = Vec::new();
    for (target, path) in blocks.targets().zip(plan_paths) {
        let joint_path: Vec<Joints> = read_plan_field(path, "joint_path")?;
        if joint_path.len() < 2 {
            // No plan (unreachable target): nothing to execute; the plan file says why.
            continue;
        }
        all.extend(run_open_loop(
            study,
            blocks,
            crate::arms::ORACLE,
            Reach::Joints(&joint_path),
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
    blocks: &Blocks,
    demos: &[Demonstration],
    scored: &[Episode],
    normalization: &BTreeMap<String, ScoreNormalization>,
) -> Result<Vec<Episode>, TaskError> {
    let tail = grasp_and_lift([0.0; 3], &study.demos, study.scene.control_dt()).len();
    let mut all = Vec::new();
    for target in blocks.targets() {
        let best = scored
            .iter()
            .enumerate()
            .filter(|(_, e)| e.success && e.target == blocks.name(target))
            .max_by(|a, b| a.1.legibility_raw.total_cmp(&b.1.legibility_raw))
            .map(|(index, _)| index);
        let Some(best) = best else { continue };
        let actions = &demos[best].actions;
        let reach = &actions[..actions.len().saturating_sub(tail)];
        let settings =
            serde_json::json!({ "demo": best, "legibility_raw": scored[best].legibility_raw });
        all.extend(run_open_loop(
            study,
            blocks,
            crate::arms::DATASET_BEST,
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
#[allow(clippy::too_many_arguments)]
fn run_open_loop(
    study: &Study,
    blocks: &Blocks,
    arm: &str,
    reach: Reach<'_>,
    target: Target,
    normalization: &BTreeMap<String, ScoreNormalization>,
    settings: &serde_json::Value,
) -> Result<Vec<Episode>, TaskError> {
    let seeds = seeds_for(
        &episode_specs(&study.evaluation, |seed| blocks.episode_target(seed)),
        target,
    );
    if seeds.is_empty() {
        return Ok(Vec::new());
    }
    let sim = MujocoSim::load(
        &study.scene.mjcf,
        &crate::engine::SceneObject::bodies(blocks.names()),
        seeds.len(),
        study.scene.control_hz,
        study.scene.jitter_m,
    )?;
    let recordings = execute_reach(&sim, reach, blocks, target, &seeds, study)?;
    Ok(episodes(
        arm,
        recordings,
        blocks,
        target,
        &seeds,
        study,
        Some(normalization),
        settings,
    ))
}

/// What the figures draw of the scene: target name → the oracle's planned end-effector path
/// (the plans in `run_dir`), and the blocks' nominal centres (as Drake places them).
pub fn figure_scene(
    study: &Study,
    blocks: &Blocks,
    run_dir: &Path,
) -> Result<crate::tasks::FigureScene, TaskError> {
    let mut oracle_paths = BTreeMap::new();
    for (target, path) in blocks.targets().zip(plan_paths(run_dir, blocks)) {
        oracle_paths.insert(
            blocks.name(target).to_string(),
            read_plan_field::<Vec<Vec3>>(&path, "ee_path")?,
        );
    }
    let positions =
        crate::engine::DrakeArm::load(&study.scene.mjcf, blocks.names())?.object_positions()?;
    Ok((oracle_paths, positions))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-step demo to `target` starting with the blocks at `left`, `right` and ending with
    /// the end effector at `end`.
    fn demo(target: &str, left: Vec3, right: Vec3, end: Vec3) -> Demonstration {
        let objects: Vec<f64> = [left, right].into_iter().flatten().collect();
        Demonstration {
            target: target.into(),
            mode: None,
            ee_position: vec![[0.0; 3], end],
            gripper_opening: vec![0.08, 0.05],
            objects: vec![objects.clone(), objects],
            actions: vec![vec![0.0, 0.0, 0.0, -1.0]; 2],
            goal: None,
        }
    }

    #[test]
    fn a_demo_goal_is_the_first_or_the_nearest_started_demo_to_the_block() {
        let blocks = Blocks {
            names: vec!["block_left".into(), "block_right".into()],
        };
        let (left, right) = ([0.5, 0.2, 0.025], [0.5, -0.2, 0.025]);
        let shifted = |block: Vec3, dy: f64| [block[0], block[1] + dy, block[2]];
        let demos = [
            demo("block_right", right, left, [9.0; 3]),
            demo("block_left", shifted(left, 0.03), right, [1.0; 3]),
            demo("block_left", shifted(left, 0.01), right, [2.0; 3]),
            demo("block_left", shifted(left, -0.02), right, [3.0; 3]),
        ];
        let start = [left, right];
        let chosen = |source| demo_goal(&demos, &blocks, &start, Target(0), source).ee_position[1];
        assert_eq!(chosen(GoalSource::FirstDemo), [1.0; 3]);
        assert_eq!(chosen(GoalSource::NearestDemo), [2.0; 3]);
        let right_goal = demo_goal(&demos, &blocks, &start, Target(1), GoalSource::NearestDemo);
        assert_eq!(right_goal.ee_position[1], [9.0; 3]);
    }
}
