//! The study file: one TOML per study (see `studies/README.md` for every key), read into
//! [`Study`]. Every section has a `Default` for every field, so a study file names only what it
//! changes; unknown keys are errors (a typo must not silently fall back to a default).
//!
//! Loading parses, deserializes, resolves paths relative to the file and then validates; every
//! error names the file, the line and the dotted key (`studies/x.toml:12: demos.count: ...`).
//!
//! Adding a section is one field on [`Study`] (a type with `Default`, `Deserialize` and a
//! `validate(&self, &mut Problems)` that reports keys relative to its table), plus its line in [`Study::validate`].

mod baselines;
mod dataset;
mod demos;
mod evaluation;
mod guidance;
mod kitchen;
mod locate;
mod oracle;
mod problems;
mod scene;
mod score;
mod sweep;
mod training;

use std::path::{Path, PathBuf};

pub use baselines::{CBetSettings, IbcSettings, Selection};
pub use dataset::DatasetKeys;
pub use demos::{DemoModes, DemoSettings, ModeSettings};
pub use evaluation::{EvaluationSettings, GoalSource};
pub use guidance::GuidanceSettings;
pub use kitchen::{DemoOrder, Difficulty, KitchenSettings, ObjectSettings};
pub use oracle::{FiniteDifference, OracleSettings, QpBackend};
pub use problems::{Problem, Problems};
pub use scene::{SceneSettings, TASKS};
pub use score::ScoreSettings;
pub use sweep::{FAMILIES, SweepSettings};
pub use training::{NullTokenPer, TrainingSettings};

/// A whole study file.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Study {
    /// `[scene]`: the MJCF file and the simulation around it.
    pub scene: SceneSettings,
    /// `[demos]`: the scripted demonstrator.
    pub demos: DemoSettings,
    /// `[dataset]`: how to read a robomimic-layout HDF5 file.
    pub dataset: DatasetKeys,
    /// `[score]`: the paper's automatic legibility score.
    pub score: ScoreSettings,
    /// `[oracle]`: the legible-motion optimizer.
    pub oracle: OracleSettings,
    /// `[evaluation]`: the episodes every arm is scored on.
    pub evaluation: EvaluationSettings,
    /// `[guidance]`: Legibility Diffuser's w, α, γ.
    pub guidance: GuidanceSettings,
    /// `[training]`: the learned arms' network, schedule and optimizer.
    pub training: TrainingSettings,
    /// `[ibc]`: the Implicit BC baseline.
    pub ibc: IbcSettings,
    /// `[c_bet]`: the C-BeT baseline.
    pub c_bet: CBetSettings,
    /// `[sweep]`: the ablation grid of `legible sweep`.
    pub sweep: SweepSettings,
    /// `[kitchen]`: the selective-interaction task's objects, demonstrator and difficulties;
    /// only in a study whose task is `kitchen`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kitchen: Option<KitchenSettings>,
}

/// A study file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Syntax errors, unknown keys, wrong types and invalid values, each located.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<LocatedProblem>),
}

/// A [`Problem`] with the file and line it comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct LocatedProblem {
    pub path: PathBuf,
    /// 1-based; `None` when the key is not in the file (an invalid default combination).
    pub line: Option<usize>,
    /// Dotted key, `demos.modes.wide.lateral_m`.
    pub key: String,
    pub message: String,
}

impl std::fmt::Display for LocatedProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(
                f,
                "{}:{line}: {}: {}",
                self.path.display(),
                self.key,
                self.message
            ),
            None => write!(
                f,
                "{}: {} (not set in the file; default): {}",
                self.path.display(),
                self.key,
                self.message
            ),
        }
    }
}

impl Study {
    /// Reads, resolves and validates the study file at `path`.
    pub fn load(path: &Path) -> Result<Self, SettingsError> {
        let text = std::fs::read_to_string(path).map_err(|source| SettingsError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses `text` as the study file at `path` (relative paths inside resolve against its
    /// folder) and validates it.
    pub fn parse(text: &str, path: &Path) -> Result<Self, SettingsError> {
        let locate = |problems: Vec<Problem>| {
            SettingsError::Invalid(
                problems
                    .into_iter()
                    .map(|problem| locate::locate(text, path, problem))
                    .collect(),
            )
        };
        let mut study: Study = toml::from_str(text).map_err(|error| {
            SettingsError::Invalid(vec![locate::locate_parse_error(text, path, &error)])
        })?;
        let folder = path.parent().unwrap_or(Path::new(""));
        study.scene.mjcf = folder.join(&study.scene.mjcf);
        let problems = study.validate();
        if problems.is_empty() {
            Ok(study)
        } else {
            Err(locate(problems))
        }
    }

    /// Every invalid value or combination, by dotted key.
    pub fn validate(&self) -> Vec<Problem> {
        let mut found = Vec::new();
        let mut problems = Problems::new(&mut found);
        self.scene.validate(&mut problems.section("scene"));
        self.demos
            .validate(&self.scene, &mut problems.section("demos"));
        self.dataset.validate(&mut problems.section("dataset"));
        self.score.validate(&mut problems.section("score"));
        self.training
            .validate(&self.score, &mut problems.section("training"));
        self.ibc.validate(&mut problems.section("ibc"));
        self.c_bet.validate(&mut problems.section("c_bet"));
        self.oracle.validate(&mut problems.section("oracle"));
        self.evaluation
            .validate(&mut problems.section("evaluation"));
        self.guidance.validate(
            self.training.diffusion_steps,
            &mut problems.section("guidance"),
        );
        self.sweep.validate(
            self.training.diffusion_steps,
            &mut problems.section("sweep"),
        );
        match (&self.kitchen, self.scene.task == "kitchen") {
            (Some(kitchen), true) => kitchen.validate(&mut problems.section("kitchen")),
            (None, true) => problems.section("scene").invalid(
                "task",
                "the kitchen task needs a [kitchen] section (its objects and difficulties)",
            ),
            (Some(_), false) => problems.section("kitchen").invalid(
                "sequence",
                format!(
                    "[kitchen] is for the kitchen task, not {:?}",
                    self.scene.task
                ),
            ),
            (None, false) => {}
        }
        found
    }
}

/// The keys of a settings section (as JSON objects) that `trained` sets otherwise than
/// `asked`, but those in `skip`: (key, trained value, asked value, "nothing" where `asked` has
/// no such key).
pub fn differing_keys(
    trained: &serde_json::Value,
    asked: &serde_json::Value,
    skip: &[&str],
) -> Vec<(String, String, String)> {
    let empty = serde_json::Map::new();
    let asked = asked.as_object().unwrap_or(&empty);
    trained
        .as_object()
        .unwrap_or(&empty)
        .iter()
        .filter(|(key, value)| !skip.contains(&key.as_str()) && asked.get(*key) != Some(value))
        .map(|(key, value)| {
            let now = asked.get(key).map_or("nothing".into(), ToString::to_string);
            (key.clone(), value.to_string(), now)
        })
        .collect()
}
