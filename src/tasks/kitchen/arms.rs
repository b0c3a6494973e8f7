//! How the kitchen builds each arm of the registry (`crate::arms`) for one difficulty:
//!
//! - `dataset`: the demos themselves, scored by Eq. 9 for the difficulty (seed = demo index);
//! - the learned arms: sampled with the goal observations of g* and g⁻
//!   ([`Kitchen::goal_observation`]), the same for every episode, and with the difficulty's
//!   guidance (the study passes a copy whose `[guidance]` is the difficulty's, Table III);
//! - `oracle` (the paper's: "an agent whose first interaction is with o*"): the reach from home
//!   to above o*'s handle planned by the optimizer against o⁻'s with Dragan's functional
//!   (`oracle::plan_reach` over those two goals), executed as end-effector targets through the
//!   same controller as every rollout, then the demonstrator's script doing o* and then g*'s
//!   other objects in sequence order;
//! - `dataset-best`: the demo with the highest Eq. 9 score for the difficulty, its actions
//!   replayed open loop (the kettle's jitter differs from the demo's; the replay does not adapt).
//!
//! Every rollout lasts `scene.t_max_s`; an open-loop script that ends earlier holds its last
//! action.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use indicatif::ProgressBar;
use rand::SeedableRng;

use super::episode::{EpisodeContext, Scoring, episode};
use super::script::{GRIPPER_OPEN, Start, grasp_point, script};
use super::{Difficulty, Kitchen};
use crate::demos::{Playing, play_scripts};
use crate::engine::{Action, Demonstration, DrakeArm, EngineError, MujocoSim, Vec3};
use crate::eval::policy_rollout::GoalsAtReset;
use crate::eval::schedule::{EpisodeSpec, Target};
use crate::eval::{Episode, Recording, Trajectory};
use crate::files::write_atomic;
use crate::oracle::plan_reach;
use crate::plot::plan_view::PlanView;
use crate::run_dir::RunDir;
use crate::settings::Study;
use crate::tasks::block_reach::plan::PlanError;
use crate::tasks::{TaskError, read_plan_field};

/// Where the gripper closes on each object (sequence order) when the objects' part of the
/// observation is `objects`: a handle at the grasp height, the kettle's centre.
pub fn grasp_points(
    kitchen: &Kitchen,
    objects: &[f64],
    sim: &MujocoSim,
) -> Result<Vec<Vec3>, EngineError> {
    let start = Start {
        ee_position: [0.0; 3],
        objects: objects.to_vec(),
    };
    let mut handle_path = handle_path_of(kitchen, sim);
    kitchen
        .objects()
        .iter()
        .enumerate()
        .map(|(index, object)| {
            grasp_point(
                object,
                index,
                &start,
                kitchen.settings().grasp_height_m,
                &mut handle_path,
            )
        })
        .collect()
}

/// The scene's handle paths as the script asks for them ([`super::script::HandlePath`]:
/// object index, joint positions; a free object's handle offset).
pub(super) fn handle_path_of<'a>(
    kitchen: &'a Kitchen,
    sim: &'a MujocoSim,
) -> impl FnMut(usize, &[f64]) -> Result<Vec<Vec3>, EngineError> + 'a {
    move |index, positions| {
        let object = &kitchen.objects()[index];
        if object.free {
            return Ok(vec![sim.handle_offset(&object.body, &object.handle)?]);
        }
        sim.handle_path(&object.body, &object.handle, positions)
    }
}

fn simulator(
    study: &Study,
    kitchen: &Kitchen,
    environments: usize,
) -> Result<MujocoSim, EngineError> {
    MujocoSim::load(
        &study.scene.mjcf,
        &kitchen.observed(),
        environments,
        study.scene.control_hz,
        study.scene.jitter_m,
    )
}

/// The demos scored by Eq. 9 for every difficulty, difficulty after difficulty, as the
/// `dataset` arm's episodes.
pub fn dataset_episodes(
    study: &Study,
    kitchen: &Kitchen,
    demos: &[Demonstration],
) -> Result<Vec<Episode>, TaskError> {
    let sim = simulator(study, kitchen, 1)?;
    let scoring = Scoring::of(kitchen, study, demos);
    let grasps: Vec<Vec<Vec3>> = demos
        .iter()
        .map(|demo| grasp_points(kitchen, demo.objects.first().map_or(&[][..], |o| o), &sim))
        .collect::<Result<_, _>>()?;
    let mut all = Vec::new();
    for difficulty in kitchen.difficulties() {
        for (index, (demo, grasp)) in demos.iter().zip(&grasps).enumerate() {
            all.push(episode(
                demo,
                Trajectory::default(),
                EpisodeContext {
                    arm: crate::arms::DATASET,
                    seed: index as u64,
                    kitchen,
                    difficulty,
                    grasp_points: grasp,
                    scoring: &scoring,
                    control_dt: study.scene.control_dt(),
                    settings: serde_json::Value::Null,
                },
            ));
        }
    }
    Ok(all)
}

/// The difficulty all of `specs` ask for, with its index in [`Kitchen::difficulties`] (an
/// open-loop arm plays one difficulty's plan or demo: a study's group); an error if they ask
/// for several.
fn difficulty_of<'a>(
    kitchen: &'a Kitchen,
    specs: &[EpisodeSpec],
) -> Result<(usize, &'a Difficulty), TaskError> {
    let first = specs.first().map_or(0, |spec| spec.target.index());
    if specs.iter().any(|spec| spec.target.index() != first) {
        let mut difficulties: Vec<String> = specs
            .iter()
            .map(|spec| kitchen.difficulties()[spec.target.index()].name.clone())
            .collect();
        difficulties.dedup();
        return Err(super::KitchenError::MixedDifficulties { difficulties }.into());
    }
    Ok((first, &kitchen.difficulties()[first]))
}

/// The goals `[g*, g⁻]` of an episode: its difficulty's goal states of o* and o⁻.
pub fn rollout_goals(kitchen: &Kitchen) -> Box<GoalsAtReset<'_>> {
    Box::new(
        move |_: &crate::engine::Observation, _: usize, target: Target| {
            let difficulty = &kitchen.difficulties()[target.index()];
            [
                kitchen.goal_observation(&difficulty.g_star),
                kitchen.goal_observation(&difficulty.g_minus),
            ]
        },
    )
}

/// A learned arm's recordings, each scored for its own episode's difficulty (a study's group
/// has one; any batch works).
pub fn score_rollouts(
    arm: &str,
    recordings: Vec<Recording>,
    specs: &[EpisodeSpec],
    sim: &MujocoSim,
    (study, kitchen, demos): (&Study, &Kitchen, &[Demonstration]),
    settings: &serde_json::Value,
) -> Result<Vec<Episode>, TaskError> {
    let mut all = Vec::new();
    for (spec, recording) in specs.iter().zip(recordings) {
        let difficulty = &kitchen.difficulties()[spec.target.index()];
        all.extend(episodes(
            arm,
            vec![recording],
            &[spec.seed],
            (study, kitchen, difficulty, sim),
            &Scoring::of(kitchen, study, demos),
            settings,
        )?);
    }
    Ok(all)
}

/// Recordings scored as one difficulty's episodes of `arm`, one per seed.
fn episodes(
    arm: &str,
    recordings: Vec<Recording>,
    seeds: &[u64],
    (study, kitchen, difficulty, sim): (&Study, &Kitchen, &Difficulty, &MujocoSim),
    scoring: &Scoring,
    settings: &serde_json::Value,
) -> Result<Vec<Episode>, TaskError> {
    recordings
        .into_iter()
        .zip(seeds)
        .map(|(recording, &seed)| {
            let start = recording.rows.objects.first().cloned().unwrap_or_default();
            let grasps = grasp_points(kitchen, &start, sim)?;
            Ok(episode(
                &recording.rows,
                recording.trajectory,
                EpisodeContext {
                    arm,
                    seed,
                    kitchen,
                    difficulty,
                    grasp_points: &grasps,
                    scoring,
                    control_dt: study.scene.control_dt(),
                    settings: settings.clone(),
                },
            ))
        })
        .collect()
}

/// `oracle/plan_<difficulty>.json`, one per difficulty, in the difficulties' order.
pub fn plan_paths(run_dir: &Path, kitchen: &Kitchen) -> Vec<PathBuf> {
    kitchen
        .difficulties()
        .iter()
        .map(|difficulty| RunDir::new(run_dir).oracle_plan(&difficulty.name))
        .collect()
}

/// The observer's goals of a difficulty's oracle reach: above o*'s and o⁻'s grasp points at
/// the transit height, in that order.
fn reach_goals(kitchen: &Kitchen, difficulty: &Difficulty, grasps: &[Vec3]) -> [Vec3; 2] {
    let above = |index: usize| {
        let [x, y, _] = grasps[index];
        [x, y, kitchen.settings().transit_height_m]
    };
    [above(difficulty.o_star), above(difficulty.o_minus)]
}

/// Plans every difficulty's reach (files of [`plan_paths`], figures `figures/plan_<difficulty>`).
pub fn plan_all(
    study: &Study,
    kitchen: &Kitchen,
    run_dir: &Path,
    bar: &ProgressBar,
) -> Result<(), TaskError> {
    let sim = simulator(study, kitchen, 1)?;
    let start = sim.reset(&[0])?;
    let grasps = grasp_points(kitchen, &start.objects[0], &sim)?;
    let bodies: Vec<String> = kitchen.objects().iter().map(|o| o.body.clone()).collect();
    let arm = Arc::new(DrakeArm::load(&study.scene.mjcf, &bodies)?);
    for (difficulty, path) in kitchen
        .difficulties()
        .iter()
        .zip(plan_paths(run_dir, kitchen))
    {
        bar.set_message(difficulty.name.clone());
        let goals = reach_goals(kitchen, difficulty, &grasps);
        let plan = plan_reach(&arm, &goals, 0, &study.oracle).map_err(PlanError::from)?;
        let names = [
            kitchen.names()[difficulty.o_star].clone(),
            kitchen.names()[difficulty.o_minus].clone(),
        ];
        let text =
            serde_json::to_string_pretty(&plan.file(&names)).map_err(|source| PlanError::Json {
                what: "plan.json",
                source,
            })?;
        write_atomic(&path, text.as_bytes()).map_err(PlanError::from)?;
        let figure = PlanView {
            optimized: &plan.outcome.ee_path,
            predictable: &plan.predictable_ee_path,
            objects: &[grasps[difficulty.o_star], grasps[difficulty.o_minus]],
            target: 0,
            title: format!(
                "kitchen {}: legible reach to {} against {}: legibility {:.3} (straight line {:.3}), {:?}",
                difficulty.name,
                names[0],
                names[1],
                plan.outcome.legibility,
                plan.predictable_legibility,
                plan.outcome.status
            ),
        };
        let base = RunDir::new(run_dir).figure(&format!("plan_{}", difficulty.name));
        crate::plot::save(&figure, &base).map_err(PlanError::from)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(())
}

/// The oracle's objects in the order it does them: o*, then g*'s others in sequence order.
pub fn oracle_order(difficulty: &Difficulty) -> Vec<usize> {
    let mut rest: Vec<usize> = difficulty
        .g_star
        .iter()
        .copied()
        .filter(|&index| index != difficulty.o_star)
        .collect();
    rest.sort_unstable();
    std::iter::once(difficulty.o_star).chain(rest).collect()
}

/// A planned end-effector path (waypoints `plan_dt` apart from t = 0) sampled at the control
/// steps `dt` apart, each an end-effector target with the gripper open; the last target is
/// the path's end.
pub fn reach_actions(ee_path: &[Vec3], plan_dt: f64, dt: f64) -> Vec<Action> {
    if ee_path.len() < 2 {
        return Vec::new();
    }
    let segments = ee_path.len() - 1;
    let steps = (plan_dt * segments as f64 / dt).ceil() as usize;
    (1..=steps)
        .map(|k| {
            let at = (k as f64 * dt / plan_dt).min(segments as f64);
            let i = (at.floor() as usize).min(segments - 1);
            let point = crate::demos::lerp(ee_path[i], ee_path[i + 1], at - i as f64);
            crate::engine::action(point, GRIPPER_OPEN, None)
        })
        .collect()
}

/// Each difficulty's plan executed over its episodes: the reach, then the script of
/// [`oracle_order`] from where the reach ends (durations and noise drawn from a generator
/// seeded with the episode's seed). A difficulty without a plan (unreachable) has no episodes.
pub fn oracle_rollouts(
    study: &Study,
    kitchen: &Kitchen,
    specs: &[EpisodeSpec],
    run_dir: &Path,
    demos: &[Demonstration],
) -> Result<Vec<Episode>, TaskError> {
    let (index, difficulty) = difficulty_of(kitchen, specs)?;
    let path = &plan_paths(run_dir, kitchen)[index];
    let ee_path: Vec<Vec3> = read_plan_field(path, "ee_path")?;
    if ee_path.len() < 2 {
        return Ok(Vec::new());
    }
    let reach = reach_actions(&ee_path, study.oracle.dt_secs(), study.scene.control_dt());
    let order = oracle_order(difficulty);
    let settings = serde_json::to_value(&study.oracle).unwrap_or_default();
    open_loop(
        crate::arms::ORACLE,
        (study, kitchen, difficulty),
        specs,
        demos,
        &settings,
        |sim, objects, seed| {
            let end = reach.last().expect("a plan of two waypoints has a reach");
            let start = Start {
                ee_position: [end[0], end[1], end[2]],
                objects: objects.to_vec(),
            };
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut handle_path = handle_path_of(kitchen, sim);
            let rest = script(kitchen, &order, &start, study, &mut handle_path, &mut rng)?;
            Ok(reach.iter().cloned().chain(rest).collect())
        },
    )
}

/// The most legible demo of the difficulty (highest Eq. 9; the first on ties) among the
/// `dataset` episodes `scored`, replayed over its episodes.
pub fn dataset_best_rollouts(
    study: &Study,
    kitchen: &Kitchen,
    specs: &[EpisodeSpec],
    demos: &[Demonstration],
    scored: &[Episode],
) -> Result<Vec<Episode>, TaskError> {
    let (_, difficulty) = difficulty_of(kitchen, specs)?;
    let best =
        scored
            .iter()
            .filter(|e| e.target == difficulty.name)
            .fold(None::<&Episode>, |best, e| match best {
                Some(b) if b.legibility_raw >= e.legibility_raw => Some(b),
                _ => Some(e),
            });
    let Some(best) = best else {
        return Ok(Vec::new());
    };
    let demo = &demos[best.seed as usize];
    let settings = serde_json::json!({ "demo": best.seed, "legibility_raw": best.legibility_raw });
    open_loop(
        crate::arms::DATASET_BEST,
        (study, kitchen, difficulty),
        specs,
        demos,
        &settings,
        |_, _, _| Ok(demo.actions.clone()),
    )
}

/// One script per episode (from its simulator, its start's objects and its seed), played for
/// the episode's whole length in one environment each, and scored.
fn open_loop(
    arm: &str,
    (study, kitchen, difficulty): (&Study, &Kitchen, &Difficulty),
    specs: &[EpisodeSpec],
    demos: &[Demonstration],
    settings: &serde_json::Value,
    mut make_script: impl FnMut(&MujocoSim, &[f64], u64) -> Result<Vec<Action>, EngineError>,
) -> Result<Vec<Episode>, TaskError> {
    if specs.is_empty() {
        return Ok(Vec::new());
    }
    let seeds: Vec<u64> = specs.iter().map(|spec| spec.seed).collect();
    let sim = simulator(study, kitchen, seeds.len())?;
    let observation = sim.reset(&seeds)?;
    let scripts: Vec<Vec<Action>> = seeds
        .iter()
        .enumerate()
        .map(|(env, &seed)| make_script(&sim, &observation.objects[env], seed))
        .collect::<Result<_, _>>()?;
    let mut recordings: Vec<Recording> = seeds
        .iter()
        .map(|_| Recording::empty(&difficulty.name))
        .collect();
    play_scripts(
        &sim,
        observation,
        &scripts,
        &mut recordings,
        Playing::Steps(study.scene.max_steps()),
    )?;
    episodes(
        arm,
        recordings,
        &seeds,
        (study, kitchen, difficulty, &sim),
        &Scoring::of(kitchen, study, demos),
        settings,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plan_is_resampled_at_the_control_rate_and_ends_at_its_end() {
        // 5 waypoints 0.05 s apart along x (0 .. 0.4 m), sampled every 0.08 s.
        let path: Vec<Vec3> = (0..5).map(|i| [0.1 * i as f64, 0.0, 0.3]).collect();
        let actions = reach_actions(&path, 0.05, 0.08);
        assert_eq!(actions.len(), 3, "0.2 s at 0.08 s a step: 3 steps");
        assert!((actions[0][0] - 0.16).abs() < 1e-12, "{:?}", actions[0]);
        assert!((actions[1][0] - 0.32).abs() < 1e-12);
        assert!((actions[2][0] - 0.4).abs() < 1e-12, "clamped to the end");
        assert!(actions.iter().all(|a| a[3] == GRIPPER_OPEN && a[2] == 0.3));
    }

    #[test]
    fn the_oracle_does_o_star_first_then_the_shared_objects_in_order() {
        let difficulty = Difficulty {
            name: "hard".into(),
            g_star: vec![0, 1, 2, 3, 5],
            g_minus: vec![0, 1, 2, 3, 4],
            o_star: 5,
            o_minus: 4,
            guidance: Default::default(),
            tuned: None,
        };
        assert_eq!(oracle_order(&difficulty), [5, 0, 1, 2, 3]);
    }
}
