//! The study's task: what makes a study block reach or the kitchen, kept apart from
//! the machinery every task shares (recording in MuJoCo, the controller, the optimizer, the
//! learned methods). The study file names its task in `[scene] task`; [`Task::of_study`]
//! builds it from the scene. To add a task: a folder beside [`block_reach`], a variant of
//! [`Task`], its name in [`TASKS`], and its report and sweep naming (the README's "Adding a
//! task" lists every place).

pub mod block_reach;
pub mod kitchen;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;

use crate::arms::{Arm, Source};
use crate::demos::DemosError;
use crate::engine::{Dataset, Demonstration, EngineError, Vec3, dataset};
use crate::eval::Episode;
use crate::eval::schedule::EpisodeSpec;
pub use crate::eval::schedule::Target;
use crate::legibility::ScoreNormalization;
use crate::policy::Policy;
use crate::settings::{DatasetKeys, EvaluationSettings, Study};

/// Target name → the normalization of its Eq. 8 scores (block reach's; fitted on the demos).
pub type Normalization = BTreeMap<String, ScoreNormalization>;

/// Target name → the oracle's planned end-effector path; and the objects' nominal positions.
pub type FigureScene = (BTreeMap<String, Vec<Vec3>>, Vec<Vec3>);

/// What a task's `legible demos` stage reports: its text and its JSON (`--json`).
pub struct DemosSummary {
    pub text: String,
    pub json: serde_json::Value,
}

/// One group of a study's rollouts ([`Task::rollout_groups`]).
#[derive(Debug, Clone)]
pub struct RolloutGroup {
    /// Its folder under `rollouts/` and its stages' infix (`None`: block reach's one group).
    pub name: Option<String>,
    /// The study its arms run with.
    pub study: Study,
    pub specs: Vec<EpisodeSpec>,
    /// What else its rollouts depend on (the kitchen: the difficulty's settings).
    pub key: serde_json::Value,
}

/// The tasks a study file may name in `[scene] task`.
pub use crate::settings::TASKS;

/// The observation and action layout every task shares: the end effector (3, m) and the
/// gripper opening (1, m), then the task's objects' states; the action is the controller's
/// end-effector position target (3, m) and gripper command.
pub const ROBOT_STATE_DIM: usize = 4;
pub use crate::engine::ACTION_DIM;

/// A study's task, built from its scene.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    BlockReach(block_reach::Blocks),
    /// Boxed: it holds its settings.
    Kitchen(Box<kitchen::Kitchen>),
}

/// A task that cannot be built from the study.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    #[error("[scene] task = {name:?} is not a task; the tasks are {}", TASKS.join(", "))]
    Unknown { name: String },
    #[error(transparent)]
    BlockReach(#[from] block_reach::BlocksError),
    /// Boxed: its errors list the scene's bodies and geoms.
    #[error(transparent)]
    Kitchen(Box<kitchen::KitchenError>),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Rollout(#[from] crate::eval::policy_rollout::RolloutError),
    #[error(transparent)]
    Plan(#[from] block_reach::plan::PlanError),
    #[error("{path}: {message}")]
    Corrupt { path: PathBuf, message: String },
    #[error(transparent)]
    Scene(#[from] crate::engine::MjcfError),
    #[error(
        "scene.control_hz = {control_hz} does not divide the physics rate of {} ({physics_hz} Hz, \
         its <option timestep>): a control step must be a whole number of physics steps",
        path.display()
    )]
    ControlRate {
        path: PathBuf,
        control_hz: f64,
        physics_hz: f64,
    },
    #[error("{name:?} is not a target of the scene; the targets are {}", targets.join(", "))]
    UnknownTarget { name: String, targets: Vec<String> },
    #[error(
        "an open-loop kitchen arm runs one difficulty's episodes at a time; these ask for {}",
        difficulties.join(", ")
    )]
    MixedDifficulties { difficulties: Vec<String> },
    #[error("the kitchen task has no {what}: {instead}")]
    KitchenHasNo {
        what: &'static str,
        instead: &'static str,
    },
    #[error("{arm} seed {seed}: the rollout line has no {field}")]
    MissingField {
        arm: String,
        seed: u64,
        field: &'static str,
    },
    #[error("{arm} seed {seed}: no object starts at the opposing goal {goal:?}")]
    NoOpposingObject {
        arm: String,
        seed: u64,
        goal: [f64; 3],
    },
    #[error("arm {arm} ({kind}) is not an open-loop arm")]
    NotOpenLoop { arm: String, kind: String },
    #[error(
        "{path}: data/{demo}/obs/{key}: {found} values a step, where the scene's objects ({}) \
         need {expected}", objects.join(", ")
    )]
    ObjectWidth {
        path: PathBuf,
        demo: String,
        key: String,
        found: usize,
        expected: usize,
        objects: Vec<String>,
    },
}

impl From<kitchen::KitchenError> for TaskError {
    fn from(error: kitchen::KitchenError) -> Self {
        Self::Kitchen(Box::new(error))
    }
}

impl Task {
    /// The task `study.scene.task` names, with its objects from the study's scene; refused
    /// when `scene.control_hz` does not divide the scene's physics rate.
    pub fn of_study(study: &Study) -> Result<Self, TaskError> {
        let mjcf = &study.scene.mjcf;
        crate::engine::mjcf::validate(mjcf)?;
        let timestep = crate::engine::mjcf::physics_timestep(mjcf)?;
        let substeps = 1.0 / (study.scene.control_hz * timestep);
        if (substeps - substeps.round()).abs() > 1e-9 || substeps.round() < 1.0 {
            return Err(TaskError::ControlRate {
                path: mjcf.clone(),
                control_hz: study.scene.control_hz,
                physics_hz: 1.0 / timestep,
            });
        }
        match study.scene.task.as_str() {
            "kitchen" => Ok(Self::Kitchen(Box::new(kitchen::Kitchen::of_study(study)?))),
            name => Self::of_scene(name, mjcf),
        }
    }

    /// The task named `name` (one of [`TASKS`] whose objects the scene alone defines: block
    /// reach) in the scene `mjcf`.
    pub fn of_scene(name: &str, mjcf: &Path) -> Result<Self, TaskError> {
        match name {
            "block_reach" => Ok(Self::BlockReach(block_reach::Blocks::from_scene(mjcf)?)),
            name => Err(TaskError::Unknown {
                name: name.to_string(),
            }),
        }
    }

    /// The target `name` names (block reach: a block's body name or short name), or an error
    /// listing the targets.
    pub fn target_named(&self, name: &str) -> Result<Target, TaskError> {
        match self {
            Self::BlockReach(blocks) => {
                blocks
                    .target_named(name)
                    .ok_or_else(|| TaskError::UnknownTarget {
                        name: name.to_string(),
                        targets: blocks
                            .targets()
                            .map(|t| blocks.short_name(t).into())
                            .collect(),
                    })
            }
            // The kitchen's targets are its difficulties.
            Self::Kitchen(kitchen) => Ok(Target(kitchen.difficulty_index("difficulty", name)?)),
        }
    }

    /// The name of `target` (block reach: the block's body name).
    pub fn target_name(&self, target: Target) -> &str {
        match self {
            Self::BlockReach(blocks) => blocks.name(target),
            Self::Kitchen(kitchen) => &kitchen.difficulties()[target.0].name,
        }
    }

    /// `legible plan`: the oracle's plan to `target` into `out` (`plan.json`, its figure), run
    /// once in MuJoCo; with the goals' names in the plan file's order.
    pub fn plan(
        &self,
        study: &Study,
        target: Target,
        out: &Path,
    ) -> Result<(block_reach::plan::PlanReport, Vec<String>), TaskError> {
        match self {
            Self::BlockReach(blocks) => Ok((
                block_reach::plan::plan_study(study, blocks, target, out)?,
                block_reach::plan::goal_names(blocks),
            )),
            Self::Kitchen(_) => Err(TaskError::KitchenHasNo {
                what: "single plan",
                instead: "`legible study` plans every difficulty's reach into oracle/plan_<difficulty>.json",
            }),
        }
    }

    /// Records the study's demos into `out/dataset.hdf5`, draws and summarizes them.
    pub fn record_demos(
        &self,
        study: &Study,
        out: &Path,
        progress: &ProgressBar,
    ) -> Result<DemosSummary, DemosError> {
        match self {
            Self::BlockReach(blocks) => {
                let report = block_reach::demos::run(study, blocks, out, progress)?;
                Ok(DemosSummary {
                    text: report.to_string(),
                    json: serde_json::to_value(&report).unwrap_or_default(),
                })
            }
            Self::Kitchen(kitchen) => {
                let report = kitchen::demos::run(study, kitchen, out, progress)?;
                Ok(DemosSummary {
                    text: report.to_string(),
                    json: serde_json::to_value(&report).unwrap_or_default(),
                })
            }
        }
    }

    /// The groups of rollouts a study runs, each its own files and stages, every arm over the
    /// group's episodes: block reach one (every episode, `rollouts/<arm>.jsonl`); the kitchen
    /// one per difficulty (`rollouts/<difficulty>/<arm>.jsonl`), its study with the
    /// difficulty's `[guidance]` (Table III).
    pub fn rollout_groups(&self, study: &Study) -> Vec<RolloutGroup> {
        let specs = self.episode_specs(&study.evaluation);
        match self {
            Self::BlockReach(_) => vec![RolloutGroup {
                name: None,
                study: study.clone(),
                specs,
                key: serde_json::Value::Null,
            }],
            Self::Kitchen(kitchen) => kitchen
                .difficulties()
                .iter()
                .enumerate()
                .map(|(index, difficulty)| RolloutGroup {
                    name: Some(difficulty.name.clone()),
                    study: Study {
                        guidance: difficulty.guidance.clone(),
                        ..study.clone()
                    },
                    specs: specs
                        .iter()
                        .copied()
                        .filter(|spec| spec.target == Target(index))
                        .collect(),
                    key: serde_json::to_value(&kitchen.settings().difficulties[&difficulty.name])
                        .unwrap_or_default(),
                })
                .collect(),
        }
    }

    /// The rollouts `legible sweep` evaluates: block reach's one group; the kitchen's group of
    /// `kitchen.sweep_difficulty`.
    pub fn sweep_group(&self, study: &Study) -> Result<RolloutGroup, TaskError> {
        let mut groups = self.rollout_groups(study);
        let index = match self {
            Self::BlockReach(_) => 0,
            Self::Kitchen(kitchen) => kitchen.difficulty_index(
                "kitchen.sweep_difficulty",
                &kitchen.settings().sweep_difficulty,
            )?,
        };
        Ok(groups.swap_remove(index))
    }

    /// The study's episodes, in seed order: each one's seed and target.
    pub fn episode_specs(&self, evaluation: &EvaluationSettings) -> Vec<EpisodeSpec> {
        match self {
            Self::BlockReach(blocks) => {
                crate::eval::schedule::episode_specs(evaluation, |seed| blocks.episode_target(seed))
            }
            // Every difficulty's episodes over the same seeds, difficulty after difficulty.
            Self::Kitchen(kitchen) => (0..kitchen.difficulties().len())
                .flat_map(|d| crate::eval::schedule::episode_specs(evaluation, move |_| Target(d)))
                .collect(),
        }
    }

    /// The demos (read from `dataset_path`, named in errors) scored as the `dataset` arm's
    /// episodes, and the scores' normalization fitted on them.
    pub fn score_demos(
        &self,
        demos: &[Demonstration],
        dataset_path: &Path,
        study: &Study,
    ) -> Result<(Vec<Episode>, Normalization), TaskError> {
        match self {
            Self::BlockReach(blocks) => {
                block_reach::arms::dataset_episodes(demos, dataset_path, blocks, study)
            }
            Self::Kitchen(kitchen) => Ok((
                kitchen::arms::dataset_episodes(study, kitchen, demos)?,
                Normalization::new(),
            )),
        }
    }

    /// The oracle's plan files in a run directory, one per target.
    pub fn plan_paths(&self, run_dir: &Path) -> Vec<PathBuf> {
        match self {
            Self::BlockReach(blocks) => block_reach::arms::plan_paths(run_dir, blocks),
            Self::Kitchen(kitchen) => kitchen::arms::plan_paths(run_dir, kitchen),
        }
    }

    /// Plans every target into [`Task::plan_paths`] (and their figures).
    pub fn plan_all(
        &self,
        study: &Study,
        run_dir: &Path,
        bar: &ProgressBar,
    ) -> Result<(), TaskError> {
        match self {
            Self::BlockReach(blocks) => block_reach::arms::plan_all(study, blocks, run_dir, bar),
            Self::Kitchen(kitchen) => kitchen::arms::plan_all(study, kitchen, run_dir, bar),
        }
    }

    /// The rollouts of an arm that needs no training ([`Source::Optimizer`] from the plans in
    /// `run_dir`, [`Source::DemoReplay`] from the demos and their scores) over the episodes
    /// `specs` of one [`RolloutGroup`] (block reach's: all of them).
    #[allow(clippy::too_many_arguments)]
    pub fn open_loop_rollouts(
        &self,
        arm: &Arm,
        study: &Study,
        specs: &[EpisodeSpec],
        run_dir: &Path,
        demos: &[Demonstration],
        scored: &[Episode],
        normalization: &Normalization,
    ) -> Result<Vec<Episode>, TaskError> {
        let blocks = match self {
            Self::BlockReach(blocks) => blocks,
            Self::Kitchen(kitchen) => {
                return match arm.source {
                    Source::Optimizer => {
                        kitchen::arms::oracle_rollouts(study, kitchen, specs, run_dir, demos)
                    }
                    Source::DemoReplay => {
                        kitchen::arms::dataset_best_rollouts(study, kitchen, specs, demos, scored)
                    }
                    kind => Err(TaskError::NotOpenLoop {
                        arm: arm.name.to_string(),
                        kind: format!("{kind:?}"),
                    }),
                };
            }
        };
        match arm.source {
            Source::Optimizer => block_reach::arms::oracle_rollouts(
                study,
                blocks,
                &self.plan_paths(run_dir),
                normalization,
            ),
            Source::DemoReplay => block_reach::arms::dataset_best_rollouts(
                study,
                blocks,
                demos,
                scored,
                normalization,
            ),
            kind => Err(TaskError::NotOpenLoop {
                arm: arm.name.to_string(),
                kind: format!("{kind:?}"),
            }),
        }
    }

    /// `policy` (a learned arm's) over the episodes `specs`, all in one batch of
    /// environments; `demos` are the training demos.
    pub fn policy_rollouts(
        &self,
        study: &Study,
        policy: &mut dyn Policy,
        specs: &[EpisodeSpec],
        demos: &[Demonstration],
        normalization: &Normalization,
        progress: &ProgressBar,
    ) -> Result<Vec<Episode>, TaskError> {
        match self {
            Self::BlockReach(blocks) => block_reach::arms::policy_rollouts(
                study,
                blocks,
                policy,
                specs,
                demos,
                normalization,
                progress,
            ),
            Self::Kitchen(kitchen) => {
                kitchen::arms::policy_rollouts(study, kitchen, policy, specs, demos, progress)
            }
        }
    }

    /// What the figures draw of the scene: target name → the oracle's planned end-effector
    /// path (from `run_dir`'s plans), and the objects' nominal positions.
    pub fn figure_scene(&self, study: &Study, run_dir: &Path) -> Result<FigureScene, TaskError> {
        match self {
            Self::BlockReach(blocks) => block_reach::arms::figure_scene(study, blocks, run_dir),
            Self::Kitchen(_) => Err(TaskError::KitchenHasNo {
                what: "block-reach figures",
                instead: "its report draws each difficulty's timeline (report::kitchen)",
            }),
        }
    }

    /// What one of its rollout groups stands for, in messages (the kitchen: a `difficulty`).
    pub fn group_kind(&self) -> &'static str {
        match self {
            Self::BlockReach(_) => "group",
            Self::Kitchen(_) => "difficulty",
        }
    }

    /// The equation its episodes' `legibility` is (block reach: `Eq. 8`; the kitchen: `Eq. 9`).
    pub fn score_name(&self) -> &'static str {
        match self {
            Self::BlockReach(_) => "Eq. 8",
            Self::Kitchen(_) => "Eq. 9",
        }
    }

    /// The objects a replay marks in `episode`: its target and the other goal (block reach:
    /// the target block and the block that starts at g⁻; the kitchen: o* and o⁻).
    pub fn marked_objects<'a>(
        &'a self,
        episode: &'a Episode,
    ) -> Result<(&'a str, &'a str), TaskError> {
        match self {
            Self::BlockReach(blocks) => Ok((
                &episode.target,
                block_reach::opposing_object(episode, blocks.names())?,
            )),
            Self::Kitchen(_) => {
                let outcome = episode
                    .kitchen
                    .as_ref()
                    .ok_or_else(|| TaskError::MissingField {
                        arm: episode.arm.clone(),
                        seed: episode.seed,
                        field: "o_star and o_minus",
                    })?;
                Ok((&outcome.o_star, &outcome.o_minus))
            }
        }
    }

    /// The scene objects the simulator observes, in observation order.
    pub fn objects(&self) -> &[String] {
        match self {
            Self::BlockReach(blocks) => blocks.names(),
            Self::Kitchen(kitchen) => kitchen.names(),
        }
    }

    /// D_o: the robot's state and every object's.
    pub fn observation_dim(&self) -> usize {
        match self {
            Self::BlockReach(blocks) => {
                ROBOT_STATE_DIM + block_reach::BLOCK_STATE_DIM * blocks.len()
            }
            Self::Kitchen(kitchen) => ROBOT_STATE_DIM + kitchen.objects_dim(),
        }
    }

    /// D_a.
    pub fn action_dim(&self) -> usize {
        ACTION_DIM
    }

    /// Reads the dataset at `path` through `keys` (the target masks defaulting to the task's
    /// objects) and checks that every demo's object part fits the task's objects.
    pub fn read_dataset(&self, path: &Path, keys: &DatasetKeys) -> Result<Dataset, TaskError> {
        let mut dataset = dataset::read(path, &keys.with_masks_of(self.objects()))?;
        let expected = self.observation_dim() - ROBOT_STATE_DIM;
        for (index, demo) in dataset.demos.iter().enumerate() {
            let found = demo.objects.first().map_or(0, Vec::len);
            if found != expected {
                return Err(TaskError::ObjectWidth {
                    path: path.to_path_buf(),
                    demo: format!("demo_{index}"),
                    key: keys.objects.clone(),
                    found,
                    expected,
                    objects: self.objects().to_vec(),
                });
            }
        }
        if let Self::Kitchen(kitchen) = self {
            for demo in &mut dataset.demos {
                demo.goal = demo.objects.last().map(|last| kitchen.demo_goal(last));
            }
        }
        Ok(dataset)
    }
}

/// One field of a written plan file (`joint_path`, `ee_path`, ...).
pub fn read_plan_field<T: serde::de::DeserializeOwned>(
    path: &Path,
    field: &str,
) -> Result<T, TaskError> {
    let corrupt = |message: String| TaskError::Corrupt {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|error| corrupt(error.to_string()))?;
    let plan: serde_json::Value =
        serde_json::from_str(&text).map_err(|error| corrupt(error.to_string()))?;
    serde_json::from_value(plan[field].clone())
        .map_err(|error| corrupt(format!("{field}: {error}")))
}
