//! The study file: one TOML per study (see `studies/README.md` for every key), read into
//! [`Study`]. Every section has a `Default` for every field, so a study file names only what it
//! changes; unknown keys are errors (a typo must not silently fall back to a default).
//!
//! Loading parses, deserializes, resolves paths relative to the file and then validates; every
//! error names the file, the line and the dotted key (`studies/x.toml:12: demos.count: ...`).
//!
//! Adding a section is one field on [`Study`] (a type with `Default`, `Deserialize` and a
//! `validate(&self, &mut Problems)` that reports keys relative to its table), its line in
//! [`Study::validate`] and in [`FIELDS`]. A task's own section (`[kitchen]`) is the task's: its
//! registry entry names a [`TaskSection`] that parses and validates it, and [`Study::sections`]
//! keeps it as parsed.

mod baselines;
mod dataset;
mod demos;
mod evaluation;
pub mod guidance;
mod locate;
mod oracle;
mod problems;
mod scene;
mod score;
mod section;
mod sweep;
mod training;

use std::path::{Path, PathBuf};

pub use baselines::{CBetSettings, IbcSettings, Selection};
pub use dataset::DatasetKeys;
pub use demos::{DemoModes, DemoSettings, ModeSettings};
pub use evaluation::{EvaluationSettings, GoalSource};
pub use guidance::GuidanceSettings;
pub use oracle::{FiniteDifference, OracleSettings, QpBackend};
pub use problems::{Problem, Problems};
pub use scene::SceneSettings;
pub use score::ScoreSettings;
pub use section::{Section, TaskCatalog, TaskSection};
pub use sweep::{FAMILIES, SweepSettings};
pub use training::{NullTokenPer, TrainingSettings};

/// A whole study file.
#[derive(Debug, Clone, Default, PartialEq)]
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
    /// The task's own section, by table name, as its [`TaskSection`] parsed it (every default
    /// filled in); written after the others.
    pub sections: std::collections::BTreeMap<String, toml::Value>,
}

/// [`FIELDS`], [`Study`]'s serializer and its deserializer, made from one list of its tables.
macro_rules! study_tables {
    ($($table:ident),* $(,)?) => {
        /// The tables of [`Study`] (but the task's own), in the order a study file is written.
        pub const FIELDS: &[&str] = &[$(stringify!($table)),*];

        impl serde::Serialize for Study {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                use serde::ser::SerializeMap;
                let mut map = serializer.serialize_map(None)?;
                $(map.serialize_entry(stringify!($table), &self.$table)?;)*
                for (name, section) in &self.sections {
                    map.serialize_entry(name, section)?;
                }
                map.end()
            }
        }

        /// Every table of [`FIELDS`] by its type (missing ones their default); any other table
        /// is kept whole in [`Study::sections`], for the task's [`TaskSection`] to parse or
        /// refuse ([`Study::validate`]).
        impl<'de> serde::Deserialize<'de> for Study {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct StudyVisitor;
                impl<'de> serde::de::Visitor<'de> for StudyVisitor {
                    type Value = Study;
                    fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
                        formatter.write_str("a study file")
                    }
                    fn visit_map<A: serde::de::MapAccess<'de>>(
                        self,
                        mut map: A,
                    ) -> Result<Study, A::Error> {
                        let mut study = Study::default();
                        while let Some(key) = map.next_key::<String>()? {
                            match key.as_str() {
                                $(stringify!($table) => study.$table = map.next_value()?,)*
                                section => {
                                    let value = map.next_value::<toml::Value>()?;
                                    study.sections.insert(section.to_string(), value);
                                }
                            }
                        }
                        Ok(study)
                    }
                }
                deserializer.deserialize_map(StudyVisitor)
            }
        }
    };
}

study_tables!(
    scene, demos, dataset, score, oracle, evaluation, guidance, training, ibc, c_bet, sweep,
);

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
    /// A directory given as a run that no study has run in.
    #[error("{run} is not a run directory: {why}")]
    NotARun { run: PathBuf, why: String },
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
    /// Reads, resolves and validates the study file at `path`, its task found in `tasks`
    /// (`crate::tasks::registry::load_study` passes the registry).
    pub fn load_with(path: &Path, tasks: &dyn TaskCatalog) -> Result<Self, SettingsError> {
        let text = std::fs::read_to_string(path).map_err(|source| SettingsError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse_with(&text, path, tasks)
    }

    /// Parses `text` as the study file at `path` (relative paths inside resolve against its
    /// folder) and validates it, its task's own section by the task's [`TaskSection`] in
    /// `tasks`.
    pub fn parse_with(
        text: &str,
        path: &Path,
        tasks: &dyn TaskCatalog,
    ) -> Result<Self, SettingsError> {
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
        let mut problems = study.validate_with(tasks);
        if let Some(Some(section)) = tasks.section_of(&study.scene.task) {
            let parsed = section
                .parse(text, &mut Problems::new(&mut problems))
                .map_err(|error| {
                    SettingsError::Invalid(vec![locate::locate_parse_error(text, path, &error)])
                })?;
            match parsed {
                Some(value) => {
                    study.sections.insert(section.name().to_string(), value);
                }
                None => problems.push(Problem {
                    key: "scene.task".into(),
                    message: format!(
                        "the {} task needs a [{}] section",
                        study.scene.task,
                        section.name()
                    ),
                }),
            }
        }
        if problems.is_empty() {
            Ok(study)
        } else {
            Err(locate(problems))
        }
    }

    /// Every invalid value or combination of the study's own sections, by dotted key.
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
        found
    }

    /// [`Study::validate`], and the study's task and tables against `tasks`: `scene.task`
    /// must name one of them, and a table of no section of this study is another task's or
    /// a typo.
    pub fn validate_with(&self, tasks: &dyn TaskCatalog) -> Vec<Problem> {
        let mut found = self.validate();
        let mut problems = Problems::new(&mut found);
        let Some(own) = tasks.section_of(&self.scene.task) else {
            problems.section("scene").invalid(
                "task",
                format!(
                    "{:?} is not a task; the tasks are {}",
                    self.scene.task,
                    tasks.names().join(", ")
                ),
            );
            return found;
        };
        let own = own.map(|section| section.name());
        for name in self
            .sections
            .keys()
            .filter(|name| Some(name.as_str()) != own)
        {
            problems.invalid(
                name,
                match tasks.owner_of(name) {
                    Some(owner) => format!(
                        "[{name}] is for the {owner} task, not {:?}",
                        self.scene.task
                    ),
                    None => format!(
                        "unknown field `{name}`: the sections are {}{}",
                        FIELDS.join(", "),
                        own.map_or(String::new(), |own| format!(" and the task's {own}"))
                    ),
                },
            );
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
