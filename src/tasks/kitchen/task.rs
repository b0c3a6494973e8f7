//! The kitchen as a [`TaskKind`]: its registry entry, and each part of a study it owns
//! delegated to the module that does it. Its targets are its difficulties; its rollouts are
//! one group per difficulty, each sampled with the difficulty's own `[guidance]` (Table III).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;

use super::{Kitchen, KitchenError, arms, demos, report};
use crate::arms::{Arm, Source};
use crate::demos::DemosError;
use crate::engine::MujocoSim;
use crate::engine::{Dataset, Demonstration};
use crate::eval::Episode;
use crate::eval::Recording;
use crate::eval::policy_rollout::GoalsAtReset;
use crate::eval::schedule::EpisodeSpec;
use crate::report::RunReport;
use crate::settings::{EvaluationSettings, Study};
use crate::tasks::registry::TaskEntry;
use crate::tasks::{
    KeyedStage, Normalization, RolloutGroup, SuccessCount, Summary, SweepNaming, Table3Column,
    Target, TaskError, TaskKind,
};

/// The paper's Table III, selective interaction: (w, α, γ) per difficulty.
const PAPER_TABLE3: [(&str, (f64, f64, f64)); 3] = [
    ("easy", (5.0, 0.9, 0.75)),
    ("medium", (5.0, 0.9, 0.95)),
    ("hard", (1.0, 0.9, 1.0)),
];

/// The task's registry name.
pub const NAME: &str = "kitchen";

/// Its registry entry: the objects, demonstrator and difficulties of its `[kitchen]` section,
/// checked against the scene.
pub const ENTRY: TaskEntry = TaskEntry {
    name: NAME,
    build: |study| Ok(Box::new(Kitchen::of_study(study)?)),
    section: Some(&super::settings::SECTION),
};

impl From<KitchenError> for TaskError {
    fn from(error: KitchenError) -> Self {
        Self::Task(Box::new(error))
    }
}

impl TaskKind for Kitchen {
    fn name(&self) -> &'static str {
        NAME
    }

    fn objects(&self) -> &[String] {
        self.names()
    }

    fn observed_objects(&self) -> Vec<crate::engine::SceneObject> {
        self.observed()
    }

    /// Each object's body, handle and the goal of the body's own joint (a free body's
    /// position; the dragged joint's position where the state has several joints).
    fn scene_objects(&self) -> Vec<crate::scene::fitness::TaskObject> {
        Kitchen::objects(self)
            .iter()
            .map(|object| crate::scene::fitness::TaskObject {
                name: object.body.clone(),
                point: Some(object.handle.clone()),
                goal: Some(if object.free {
                    object.goal[..3].to_vec()
                } else {
                    vec![object.goal[object.dragged]]
                }),
            })
            .collect()
    }

    fn objects_dim(&self) -> usize {
        Kitchen::objects_dim(self)
    }

    fn target_named(&self, name: &str) -> Result<Target, TaskError> {
        Ok(Target(self.difficulty_index("difficulty", name)?))
    }

    fn target_name(&self, target: Target) -> &str {
        &self.difficulties()[target.0].name
    }

    fn plan(&self, _study: &Study, _target: Target, _out: &Path) -> Result<Summary, TaskError> {
        Err(TaskError::Lacks {
            task: NAME,
            what: "single plan",
            instead: "`legible study` plans every difficulty's reach into oracle/plan_<difficulty>.json",
        })
    }

    fn record_demos(
        &self,
        study: &Study,
        out: &Path,
        progress: &ProgressBar,
    ) -> Result<Summary, DemosError> {
        let report = demos::run(study, self, out, progress)?;
        Ok(Summary {
            text: report.to_string(),
            json: serde_json::to_value(&report).unwrap_or_default(),
        })
    }

    /// Every difficulty's episodes over the same seeds, difficulty after difficulty.
    fn episode_specs(&self, evaluation: &EvaluationSettings) -> Vec<EpisodeSpec> {
        (0..self.difficulties().len())
            .flat_map(|d| crate::eval::schedule::episode_specs(evaluation, move |_| Target(d)))
            .collect()
    }

    /// One group per difficulty (`rollouts/<difficulty>/<arm>.jsonl`), its study with the
    /// difficulty's `[guidance]` (Table III), and the tuned row's where the difficulty sets one.
    fn rollout_groups(&self, study: &Study) -> Vec<RolloutGroup> {
        let specs = self.episode_specs(&study.evaluation);
        self.difficulties()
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
                tuned: difficulty.tuned.clone(),
                key: serde_json::to_value(
                    &self.settings().without_tuned().difficulties[&difficulty.name],
                )
                .unwrap_or_default(),
            })
            .collect()
    }

    /// `kitchen.sweep_difficulty`'s group.
    fn sweep_group_index(&self) -> Result<usize, TaskError> {
        Ok(self.difficulty_index(
            "kitchen.sweep_difficulty",
            &self.settings().sweep_difficulty,
        )?)
    }

    /// Its files prefixed `kitchen_` beside its other figures (`figures/kitchen/`), beside
    /// the paper's Table III setting of the difficulty swept.
    fn sweep_naming(&self, group: Option<&str>) -> SweepNaming {
        let difficulty = group.unwrap_or_default();
        let mut table3 = vec![Table3Column {
            md: format!("kitchen {difficulty} (ours)"),
            tex: format!("Kitchen {difficulty} (ours)"),
            paper: None,
        }];
        if let Some((_, paper)) = PAPER_TABLE3.iter().find(|(d, _)| *d == difficulty) {
            table3.push(Table3Column {
                md: format!("kitchen {difficulty} (paper)"),
                tex: format!("Kitchen {difficulty} (paper)"),
                paper: Some(*paper),
            });
        }
        SweepNaming {
            file_prefix: "kitchen_".into(),
            figures: "figures/kitchen".into(),
            label: format!("kitchen {difficulty}"),
            title: format!("kitchen {difficulty}; "),
            study: NAME.into(),
            notes:
                " Legibility is Eq. 9. Success is the mean count of g*'s objects done (of five, \
                    Table II's measure)."
                    .into(),
            count: true,
            table3,
        }
    }

    fn group_kind(&self) -> &'static str {
        "difficulty"
    }

    fn score_name(&self) -> &'static str {
        "Eq. 9"
    }

    /// Each demo's goal: the authors' masked goal of its final state.
    fn complete_dataset(&self, dataset: &mut Dataset) {
        for demo in &mut dataset.demos {
            demo.goal = demo.objects.last().map(|last| self.demo_goal(last));
        }
    }

    fn score_demos(
        &self,
        demos: &[Demonstration],
        _dataset_path: &Path,
        study: &Study,
    ) -> Result<(Vec<Episode>, Normalization), TaskError> {
        Ok((
            arms::dataset_episodes(study, self, demos)?,
            Normalization::new(),
        ))
    }

    fn plan_paths(&self, run_dir: &Path) -> Vec<PathBuf> {
        arms::plan_paths(run_dir, self)
    }

    fn plan_all(&self, study: &Study, run_dir: &Path, bar: &ProgressBar) -> Result<(), TaskError> {
        arms::plan_all(study, self, run_dir, bar)
    }

    fn open_loop_rollouts(
        &self,
        arm: &Arm,
        study: &Study,
        specs: &[EpisodeSpec],
        run_dir: &Path,
        demos: &[Demonstration],
        scored: &[Episode],
        _normalization: &Normalization,
    ) -> Result<Vec<Episode>, TaskError> {
        match arm.source {
            Source::Optimizer => arms::oracle_rollouts(study, self, specs, run_dir, demos),
            Source::DemoReplay => arms::dataset_best_rollouts(study, self, specs, demos, scored),
            Source::Demonstrations | Source::Learned => Err(TaskError::not_open_loop(arm)),
        }
    }

    fn rollout_goals<'a>(
        &'a self,
        _study: &'a Study,
        _demos: &'a [Demonstration],
    ) -> Box<GoalsAtReset<'a>> {
        arms::rollout_goals(self)
    }

    fn score_rollouts(
        &self,
        arm: &str,
        recordings: Vec<Recording>,
        specs: &[EpisodeSpec],
        sim: &MujocoSim,
        study: &Study,
        demos: &[Demonstration],
        _normalization: &Normalization,
        settings: &serde_json::Value,
    ) -> Result<Vec<Episode>, TaskError> {
        arms::score_rollouts(arm, recordings, specs, sim, (study, self, demos), settings)
    }

    fn rescore(
        &self,
        study: &Study,
        demos: &[Demonstration],
        _dataset_path: &Path,
        episodes: &mut BTreeMap<String, Vec<Episode>>,
    ) -> Result<(), TaskError> {
        super::episode::rescore(self, study, demos, episodes)
    }

    /// o* and o⁻.
    fn marked_objects<'a>(&'a self, episode: &'a Episode) -> Result<(&'a str, &'a str), TaskError> {
        let field = |key: &str| episode.task_fields.get(key).and_then(|v| v.as_str());
        match (field("o_star"), field("o_minus")) {
            (Some(o_star), Some(o_minus)) => Ok((o_star, o_minus)),
            _ => Err(TaskError::MissingField {
                arm: episode.arm.clone(),
                seed: episode.seed,
                field: "o_star and o_minus",
            }),
        }
    }

    fn group_of(&self, episode: &Episode) -> Option<String> {
        Some(episode.task_fields.get("difficulty")?.as_str()?.to_string())
    }

    fn success_count(&self) -> Option<SuccessCount> {
        Some(SuccessCount {
            name: "objects done",
        })
    }

    /// The demos by the demonstrator's settings (no difficulties); the plans and a sweep by
    /// the whole section.
    fn key_part(&self, stage: KeyedStage) -> Option<Box<serde_json::value::RawValue>> {
        let part = match stage {
            KeyedStage::Demos => serde_json::value::to_raw_value(&self.settings().demonstrator()),
            KeyedStage::Oracle | KeyedStage::Sweep => {
                serde_json::value::to_raw_value(&self.settings().without_tuned())
            }
        };
        Some(part.expect("the kitchen's settings serialize to JSON"))
    }

    fn report(
        &self,
        run_dir: &Path,
        study: &Study,
        episodes: &BTreeMap<String, Vec<Episode>>,
        _normalization: &Normalization,
        _demos: &[Demonstration],
        seconds_per_stage: BTreeMap<String, f64>,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Box<dyn RunReport>, TaskError> {
        Ok(Box::new(report::write(
            run_dir,
            study,
            self,
            episodes,
            seconds_per_stage,
            rng,
        )?))
    }
}
