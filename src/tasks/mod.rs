//! The study's task, kept apart from the machinery every task shares (recording in MuJoCo,
//! the controller, the optimizer, the learned methods): a [`TaskKind`] that a task's folder
//! implements, found by the name the study file gives in `[scene] task` in the [`registry`].
//! The generic layers (study, eval, sweep, report, cli) reach a task only through
//! [`TaskKind`]; to add one, implement it in a folder of its own and add one line to
//! [`registry::BUILT_IN`] (or, from outside the crate, call [`registry::register`]).

pub mod block_reach;
pub mod kitchen;
pub mod registry;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use indicatif::ProgressBar;

use crate::arms::Arm;
use crate::demos::DemosError;
use crate::engine::{Dataset, Demonstration, EngineError, MujocoSim, Vec3, dataset};
use crate::eval::policy_rollout::GoalsAtReset;
use crate::eval::schedule::EpisodeSpec;
pub use crate::eval::schedule::Target;
use crate::eval::{Episode, Recording};
use crate::legibility::ScoreNormalization;
use crate::policy::Policy;
use crate::report::RunReport;
use crate::settings::{DatasetKeys, EvaluationSettings, GuidanceSettings, Study};

/// Target name → the normalization of its scores, fitted on the demos (empty for a task whose
/// scores need none).
pub type Normalization = BTreeMap<String, ScoreNormalization>;

/// Target name → the oracle's planned end-effector path; and the objects' nominal positions.
pub type FigureScene = (BTreeMap<String, Vec<Vec3>>, Vec<Vec3>);

/// What a task's `legible demos` or `legible plan` reports: its text and its JSON (`--json`).
pub struct Summary {
    pub text: String,
    pub json: serde_json::Value,
}

/// One group of a study's rollouts ([`Task::rollout_groups`]).
#[derive(Debug, Clone)]
pub struct RolloutGroup {
    /// Its folder under `rollouts/` and its stages' infix (`None`: a task's one group).
    pub name: Option<String>,
    /// The study its arms run with.
    pub study: Study,
    /// The guidance of the tuned Legibility Diffuser row here (`None`: that arm does not run
    /// in this group).
    pub tuned: Option<GuidanceSettings>,
    pub specs: Vec<EpisodeSpec>,
    /// What else its rollouts depend on (the group's own settings, the tuned guidance left
    /// out: the tuned arm's key has it through its study).
    pub key: serde_json::Value,
}

impl RolloutGroup {
    /// The study `arm` runs with in this group: the group's, or for the tuned row the group's
    /// with its tuned guidance; `None` if `arm` does not run here.
    pub fn study_of(&self, arm: &Arm) -> Option<Study> {
        match arm.name {
            crate::arms::LEGIBILITY_DIFFUSER_TUNED => self.tuned.clone().map(|guidance| Study {
                guidance,
                ..self.study.clone()
            }),
            _ => Some(self.study.clone()),
        }
    }
}

/// The observation and action layout every task shares: the end effector (3, m) and the
/// gripper opening (1, m), then the task's objects' states; the action is the controller's
/// end-effector position target (3, m) and gripper command.
pub const ROBOT_STATE_DIM: usize = 4;
pub use crate::engine::ACTION_DIM;

/// A study's task, built from its scene by its registry entry; it derefs to its
/// [`TaskKind`].
#[derive(Debug, Clone)]
pub struct Task {
    kind: Arc<dyn TaskKind>,
    /// D_a of the scene's controller ([`crate::engine::mjcf::action_dim`]).
    action_dim: usize,
}

impl std::ops::Deref for Task {
    type Target = dyn TaskKind;
    fn deref(&self) -> &Self::Target {
        &*self.kind
    }
}

impl Task {
    /// `policy` (a learned arm's) over the episodes `specs`, all in one batch of environments
    /// of the study's scene: conditioned on the task's goals ([`TaskKind::rollout_goals`]),
    /// scored by the task ([`TaskKind::score_rollouts`]); `demos` are the training demos. The
    /// one rollout of a learned arm, whatever the task.
    pub fn policy_rollouts(
        &self,
        study: &Study,
        policy: &mut dyn Policy,
        specs: &[EpisodeSpec],
        demos: &[Demonstration],
        normalization: &Normalization,
        progress: &ProgressBar,
    ) -> Result<Vec<Episode>, TaskError> {
        let goals = self.rollout_goals(study, demos);
        let target_name = |target: Target| self.target_name(target).to_string();
        let rollout = crate::eval::policy_rollout::RolloutGoals {
            target_name: &target_name,
            goals: &*goals,
        };
        let (sim, recordings) = crate::eval::policy_rollout::rollout_in_scene(
            study,
            &self.observed_objects(),
            policy,
            &rollout,
            specs,
            progress,
        )?;
        let settings = policy.settings();
        self.score_rollouts(
            policy.name(),
            recordings,
            specs,
            &sim,
            study,
            demos,
            normalization,
            &settings,
        )
    }
}

/// What a task is to the generic layers. A task's folder implements it; every method that a
/// task may lack has a default that refuses or does nothing.
pub trait TaskKind: std::fmt::Debug + Send + Sync {
    /// Its registry name (`[scene] task`).
    fn name(&self) -> &'static str;

    /// The scene objects the simulator observes, in observation order.
    fn objects(&self) -> &[String];

    /// The objects as the simulator observes them, in [`TaskKind::objects`]'s order: by
    /// default each by its body's own state.
    fn observed_objects(&self) -> Vec<crate::engine::SceneObject> {
        crate::engine::SceneObject::bodies(self.objects())
    }

    /// The objects as the task uses them, for [`crate::scene::fitness`]: by default each
    /// observed object, its origin the point the robot goes for, with no goal state.
    fn scene_objects(&self) -> Vec<crate::scene::fitness::TaskObject> {
        self.objects()
            .iter()
            .map(|name| crate::scene::fitness::TaskObject {
                name: name.clone(),
                point: None,
                goal: None,
            })
            .collect()
    }

    /// The width of the observation's object part (D_o − [`ROBOT_STATE_DIM`]).
    fn objects_dim(&self) -> usize;

    /// The target `name` names, or an error listing the targets.
    fn target_named(&self, name: &str) -> Result<Target, TaskError>;

    /// The name of `target`.
    fn target_name(&self, target: Target) -> &str;

    /// `legible plan`: the oracle's plan to `target` into `out`, run once in MuJoCo.
    fn plan(&self, _study: &Study, _target: Target, _out: &Path) -> Result<Summary, TaskError> {
        Err(TaskError::Lacks {
            task: self.name(),
            what: "single plan",
            instead: "`legible study` plans every target",
        })
    }

    /// Records the study's demos into `out/dataset.hdf5`, draws and summarizes them.
    fn record_demos(
        &self,
        study: &Study,
        out: &Path,
        progress: &ProgressBar,
    ) -> Result<Summary, DemosError>;

    /// The study's episodes, in seed order: each one's seed and target.
    fn episode_specs(&self, evaluation: &EvaluationSettings) -> Vec<EpisodeSpec>;

    /// The groups of rollouts a study runs, each its own files and stages, every arm over the
    /// group's episodes. One group named `None` (`rollouts/<arm>.jsonl`) unless the task
    /// splits its episodes.
    fn rollout_groups(&self, study: &Study) -> Vec<RolloutGroup> {
        vec![RolloutGroup {
            name: None,
            study: study.clone(),
            tuned: None,
            specs: self.episode_specs(&study.evaluation),
            key: serde_json::Value::Null,
        }]
    }

    /// The index in [`TaskKind::rollout_groups`] of the group `legible sweep` evaluates.
    fn sweep_group_index(&self) -> Result<usize, TaskError> {
        Ok(0)
    }

    /// How its sweep of the rollout group `group` ([`TaskKind::sweep_group_index`]) is named.
    fn sweep_naming(&self, _group: Option<&str>) -> SweepNaming {
        let name = self.name();
        SweepNaming {
            file_prefix: format!("{name}_"),
            figures: format!("figures/{name}"),
            label: name.replace('_', " "),
            title: String::new(),
            study: name.to_string(),
            notes: String::new(),
            count: self.success_count().is_some(),
            table3: vec![Table3Column {
                md: format!("{} (ours)", name.replace('_', " ")),
                tex: format!("{name} (ours)"),
                paper: None,
            }],
        }
    }

    /// What one of its rollout groups stands for, in messages.
    fn group_kind(&self) -> &'static str {
        "group"
    }

    /// The equation its episodes' `legibility` is (`Eq. 8`, `Eq. 9`).
    fn score_name(&self) -> &'static str;

    /// Completes a dataset read through the task's keys (the goal of each demo, where the
    /// task builds it).
    fn complete_dataset(&self, _dataset: &mut Dataset) {}

    /// The demos (read from `dataset_path`, named in errors) scored as the `dataset` arm's
    /// episodes, and the scores' normalization fitted on them.
    fn score_demos(
        &self,
        demos: &[Demonstration],
        dataset_path: &Path,
        study: &Study,
    ) -> Result<(Vec<Episode>, Normalization), TaskError>;

    /// The oracle's plan files in a run directory, one per target.
    fn plan_paths(&self, run_dir: &Path) -> Vec<PathBuf>;

    /// Plans every target into [`TaskKind::plan_paths`] (and their figures).
    fn plan_all(&self, study: &Study, run_dir: &Path, bar: &ProgressBar) -> Result<(), TaskError>;

    /// The rollouts of an arm that needs no training ([`Source::Optimizer`] from the plans in
    /// `run_dir`, [`Source::DemoReplay`] from the demos and their scores) over the episodes
    /// `specs` of one [`RolloutGroup`].
    #[allow(clippy::too_many_arguments)]
    fn open_loop_rollouts(
        &self,
        arm: &Arm,
        study: &Study,
        specs: &[EpisodeSpec],
        run_dir: &Path,
        demos: &[Demonstration],
        scored: &[Episode],
        normalization: &Normalization,
    ) -> Result<Vec<Episode>, TaskError>;

    /// The goal observations `[g*, g⁻]` of an episode from its environment's observation at
    /// reset: what a learned arm is conditioned on ([`Task::policy_rollouts`]); `demos` are the
    /// training demos.
    fn rollout_goals<'a>(
        &'a self,
        study: &'a Study,
        demos: &'a [Demonstration],
    ) -> Box<GoalsAtReset<'a>>;

    /// A learned arm's recordings (one per episode of `specs`, in `sim`'s environments) scored
    /// as its episodes; `settings` what the arm sampled with, recorded on each line.
    #[allow(clippy::too_many_arguments)]
    fn score_rollouts(
        &self,
        arm: &str,
        recordings: Vec<Recording>,
        specs: &[EpisodeSpec],
        sim: &MujocoSim,
        study: &Study,
        demos: &[Demonstration],
        normalization: &Normalization,
        settings: &serde_json::Value,
    ) -> Result<Vec<Episode>, TaskError>;

    /// Every line of a run (arm → its lines, the `dataset` arm's included) scored again from
    /// what it records with the study's `[score]`, so that the report's scores follow the
    /// settings and the scorer whatever wrote the lines; `demos` the training demos, read from
    /// `dataset_path`. The default keeps the lines as written.
    fn rescore(
        &self,
        _study: &Study,
        _demos: &[Demonstration],
        _dataset_path: &Path,
        _episodes: &mut BTreeMap<String, Vec<Episode>>,
    ) -> Result<(), TaskError> {
        Ok(())
    }

    /// The objects a replay marks in `episode`: its target and the other goal.
    fn marked_objects<'a>(&'a self, episode: &'a Episode) -> Result<(&'a str, &'a str), TaskError>;

    /// The rollout group `episode` belongs to, in a report (`None`: the task's one group).
    fn group_of(&self, _episode: &Episode) -> Option<String> {
        None
    }

    /// Its success as a count, where it has one beside the rate (its name in the summary,
    /// and the episode's count).
    fn success_count(&self) -> Option<SuccessCount> {
        None
    }

    /// The part of its own settings a stage's key holds (`None`: none, the default); its JSON
    /// is hashed as written.
    fn key_part(&self, _stage: KeyedStage) -> Option<Box<serde_json::value::RawValue>> {
        None
    }

    /// The report stage: `results.json`, figures and tables of a run from its episodes (arm
    /// → its episodes of every group); the bootstrap draws from `rng`.
    #[allow(clippy::too_many_arguments)]
    fn report(
        &self,
        run_dir: &Path,
        study: &Study,
        episodes: &BTreeMap<String, Vec<Episode>>,
        normalization: &Normalization,
        demos: &[Demonstration],
        seconds_per_stage: BTreeMap<String, f64>,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Box<dyn RunReport>, TaskError>;
}

/// How a task's merged sweep names and describes what it writes (`legible report SHARDS`):
/// its figures, Table III and ablations page.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepNaming {
    /// The prefix of its figure, table and page names, so that tasks' files lie side by side.
    pub file_prefix: String,
    /// Where `--publish` puts its figures, relative to the repository.
    pub figures: String,
    /// What was swept, in the page's title (`kitchen medium`).
    pub label: String,
    /// The same at the start of a figure's title (empty, or `kitchen medium; `).
    pub title: String,
    /// The study file's stem, in the page (`studies/<study>.toml`).
    pub study: String,
    /// Sentences the page adds on what legibility and success are.
    pub notes: String,
    /// Whether its success is the task's count ([`SuccessCount`]) rather than the rate.
    pub count: bool,
    /// Table III's columns: ours first, then the paper's settings to compare with.
    pub table3: Vec<Table3Column>,
}

/// A column of Table III: its Markdown and LaTeX headers, and the paper's (w, α, γ) where it
/// is the paper's (`None`: ours).
#[derive(Debug, Clone, PartialEq)]
pub struct Table3Column {
    pub md: String,
    pub tex: String,
    pub paper: Option<(f64, f64, f64)>,
}

/// The stages whose keys a task's settings may enter ([`TaskKind::key_part`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyedStage {
    /// The demos (what the demonstrator reads).
    Demos,
    /// The oracle's plans.
    Oracle,
    /// A sweep's numbers (the manifest's `settings_key`).
    Sweep,
}

/// A task's success counted per episode, beside the rate: each line's
/// [`crate::eval::episode::SUCCESS_COUNT`] ([`Episode::success_count`]).
#[derive(Debug, Clone, Copy)]
pub struct SuccessCount {
    /// Its column in the summary (`objects done`).
    pub name: &'static str,
}

/// A task that cannot be built from the study, or a task's part of a stage that failed.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    #[error("[scene] task = {name:?} is not a task; the tasks are {}", known.join(", "))]
    Unknown { name: String, known: Vec<String> },
    /// A task's own error (its scene, settings or oracle), as its folder words it.
    #[error(transparent)]
    Task(Box<dyn std::error::Error + Send + Sync>),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Rollout(#[from] crate::eval::policy_rollout::RolloutError),
    #[error(transparent)]
    Write(#[from] crate::files::WriteError),
    /// Boxed: a figure's error names its file and the backend's message.
    #[error(transparent)]
    Plot(Box<crate::plot::PlotError>),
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
    #[error("the {task} task has no {what}: {instead}")]
    Lacks {
        task: &'static str,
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

impl From<crate::plot::PlotError> for TaskError {
    fn from(error: crate::plot::PlotError) -> Self {
        Self::Plot(Box::new(error))
    }
}

impl TaskError {
    /// `arm` refused as an open-loop arm.
    pub fn not_open_loop(arm: &Arm) -> Self {
        Self::NotOpenLoop {
            arm: arm.name.to_string(),
            kind: format!("{:?}", arm.source),
        }
    }
}

impl Task {
    /// The task `study.scene.task` names (its [`registry`] entry), with its objects from the
    /// study's scene; refused when `scene.control_hz` does not divide the scene's physics
    /// rate.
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
        Self::build(study)
    }

    /// The task named `name` in the scene `mjcf`, every other setting its default (for a task
    /// whose objects the scene alone defines).
    pub fn of_scene(name: &str, mjcf: &Path) -> Result<Self, TaskError> {
        let mut study = Study::default();
        study.scene.task = name.to_string();
        study.scene.mjcf = mjcf.to_path_buf();
        Self::build(&study)
    }

    fn build(study: &Study) -> Result<Self, TaskError> {
        let entry = registry::entry(&study.scene.task).ok_or_else(|| TaskError::Unknown {
            name: study.scene.task.clone(),
            known: registry::names(),
        })?;
        Ok(Self {
            kind: Arc::from((entry.build)(study)?),
            action_dim: crate::engine::mjcf::action_dim(&study.scene.mjcf)?,
        })
    }

    /// D_o: the robot's state and every object's.
    pub fn observation_dim(&self) -> usize {
        ROBOT_STATE_DIM + self.objects_dim()
    }

    /// D_a: the end-effector position and the gripper, and the wrist angle where the
    /// scene's controller has one.
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// The rollouts `legible sweep` evaluates ([`TaskKind::sweep_group_index`]).
    pub fn sweep_group(&self, study: &Study) -> Result<RolloutGroup, TaskError> {
        let mut groups = self.rollout_groups(study);
        let index = self.sweep_group_index()?;
        Ok(groups.swap_remove(index))
    }

    /// Reads the dataset at `path` through `keys` (the target masks defaulting to the task's
    /// objects), checks that every demo's object part fits the task's objects, and lets the
    /// task complete it ([`TaskKind::complete_dataset`]).
    pub fn read_dataset(&self, path: &Path, keys: &DatasetKeys) -> Result<Dataset, TaskError> {
        let mut dataset = dataset::read(path, &keys.with_masks_of(self.objects()))?;
        let expected = self.objects_dim();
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
        self.complete_dataset(&mut dataset);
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
