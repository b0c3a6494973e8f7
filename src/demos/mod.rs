//! Demonstrations: the task's scripted, multi-modal demonstrator (block reach's lives in
//! `crate::tasks::block_reach`), recorded in MuJoCo through the controller every rollout
//! uses, written as a robomimic-layout dataset.
//!
//! No public copy of the paper's teleoperated data exists, so the demos imitate a human's:
//! for a target block, an end-effector path from the start to a pre-grasp pose above it,
//! drawn from a mixture of modes (direct, wide away from the other block, toward it, high
//! arc; weights in `[demos.modes]`) with a random via-point, duration, minimum-jerk timing
//! and correlated noise; then descend, grasp and lift. Failed demos are dropped and counted.
//!
//! - [`timing`] (minimum jerk), [`noise`] (Ornstein–Uhlenbeck): what scripts are made of.
//! - The task records its demos in batches of parallel environments and keeps or drops each
//!   by its own rule (block reach: `crate::tasks::block_reach::record`), then writes, draws and
//!   summarizes them (`crate::tasks::block_reach::demos`).

pub mod noise;
pub mod timing;

use std::collections::BTreeMap;

use crate::engine::EngineError;
use crate::plot::PlotError;

/// Why the demonstrations stage could not finish.
#[derive(Debug, thiserror::Error)]
pub enum DemosError {
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The demonstrator fails too often to fill a target's share within
    /// `MAX_ATTEMPTS_PER_DEMO` attempts per demo.
    #[error(
        "only {kept} of the {wanted} demos for {target} succeeded in {attempts} attempts \
         (failures of both targets: {failures:?}): the scripted motions do not work in this \
         scene; check [demos] and [scene] in the study file"
    )]
    TooManyFailures {
        target: String,
        kept: usize,
        wanted: usize,
        attempts: usize,
        failures: BTreeMap<&'static str, usize>,
    },
    /// A dataset names a target that is not one of the scene's objects.
    #[error("a demo's target is {target:?}, not one of the scene's objects ({})", known.join(", "))]
    UnknownTarget { target: String, known: Vec<String> },
}

/// How many of `count` demos each of `parts` groups gets: an equal share, the remainder one
/// each to the first groups.
pub fn equal_shares(count: usize, parts: usize) -> Vec<usize> {
    (0..parts)
        .map(|i| count / parts + usize::from(i < count % parts))
        .collect()
}

/// robomimic's `env_args` of a task's dataset: the environment's name and type, everything
/// needed to recreate it (scene and controller settings), the demonstrator's `[demos]`, and the
/// task's own entry `task_key` (block reach: its modes; the kitchen: `[kitchen]`).
pub fn env_args(
    study: &crate::settings::Study,
    task_key: &str,
    task_value: serde_json::Value,
) -> Result<serde_json::Value, DemosError> {
    let mut args = serde_json::json!({
        "env_name": study.scene.task,
        "type": "legible.mujoco",
        "env_kwargs": {
            "scene": study.scene,
            "controller": crate::engine::dataset::controller_settings()?,
        },
        "demos": study.demos,
        "legible_version": env!("CARGO_PKG_VERSION"),
    });
    args[task_key] = task_value;
    Ok(args)
}

/// A uniform draw from `[low, high]` (low itself when the interval is a point).
pub fn uniform([low, high]: [f64; 2], rng: &mut impl rand::Rng) -> f64 {
    if high > low {
        rng.random_range(low..=high)
    } else {
        low
    }
}

/// The point a fraction `u` of the way from `from` to `to`.
pub fn lerp(from: crate::engine::Vec3, to: crate::engine::Vec3, u: f64) -> crate::engine::Vec3 {
    std::array::from_fn(|axis| from[axis] + u * (to[axis] - from[axis]))
}

/// What a played script is recorded into: a demo's rows, or a rollout's rows and trajectory.
pub trait Records {
    /// Appends what environment `env` observes and the action it is about to take.
    fn record(
        &mut self,
        observation: &crate::engine::Observation,
        env: usize,
        action: crate::engine::Action,
    );
}

impl Records for crate::engine::Demonstration {
    fn record(
        &mut self,
        observation: &crate::engine::Observation,
        env: usize,
        action: crate::engine::Action,
    ) {
        self.push(observation, env, action);
    }
}

impl Records for crate::eval::Recording {
    fn record(
        &mut self,
        observation: &crate::engine::Observation,
        env: usize,
        action: crate::engine::Action,
    ) {
        self.push(observation, env, action);
    }
}

/// How long [`play_scripts`] plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Playing {
    /// Until the longest script ends, each recorded while its own lasts (a demo).
    UntilTheLastEnds,
    /// This many control steps, every one recorded, a script that ended holding its last
    /// action (an open-loop rollout over the episode's whole length).
    Steps(usize),
}

/// Plays `scripts` (one per environment of `sim`, from the observation `observation` the sim
/// was reset to) side by side for `playing` (an environment whose script ended holds its last
/// action), recording each of the first `records.len()` into its record.
pub fn play_scripts(
    sim: &crate::engine::MujocoSim,
    mut observation: crate::engine::Observation,
    scripts: &[Vec<crate::engine::Action>],
    records: &mut [impl Records],
    playing: Playing,
) -> Result<(), EngineError> {
    let steps = match playing {
        Playing::UntilTheLastEnds => scripts[..records.len()]
            .iter()
            .map(Vec::len)
            .max()
            .unwrap_or(0),
        Playing::Steps(steps) => steps,
    };
    let action =
        |script: &[crate::engine::Action], step: usize| script[step.min(script.len() - 1)].clone();
    for step in 0..steps {
        for (env, record) in records.iter_mut().enumerate() {
            if playing != Playing::UntilTheLastEnds || step < scripts[env].len() {
                record.record(&observation, env, action(&scripts[env], step));
            }
        }
        let actions: Vec<crate::engine::Action> =
            scripts.iter().map(|script| action(script, step)).collect();
        observation = sim.step(&actions)?;
    }
    Ok(())
}

/// `figures/dataset.png|svg` of a run directory `out`: `demos`' end-effector paths from above
/// over the study's scene, coloured by target among `objects`.
pub fn draw_dataset(
    study: &crate::settings::Study,
    objects: &[String],
    demos: &[crate::engine::Demonstration],
    title: String,
    out: &std::path::Path,
) -> Result<[std::path::PathBuf; 2], DemosError> {
    // Every geom is drawn; the simulator need observe no object for that.
    let geometry =
        crate::engine::MujocoSim::load(&study.scene.mjcf, &[], 1, study.scene.control_hz, 0.0)?
            .scene_geometry(&[0.0; crate::engine::ARM_JOINTS])?;
    let figure = crate::plot::dataset_view::DatasetView {
        demos,
        geometry: &geometry,
        objects,
        title,
    };
    Ok(crate::plot::save(
        &figure,
        &crate::run_dir::RunDir::new(out).figure("dataset"),
    )?)
}
