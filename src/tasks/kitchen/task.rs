//! The kitchen as a [`TaskKind`]: its registry entry, and each part of a study it owns
//! delegated to the module that does it. Its targets are its difficulties; its rollouts are
//! one group per difficulty, each sampled with the difficulty's own `[guidance]` (Table III).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;

use super::{Kitchen, KitchenError, arms, demos, report};
use crate::arms::{Arm, Source};
use crate::demos::DemosError;
use crate::engine::{Dataset, Demonstration};
use crate::eval::Episode;
use crate::eval::schedule::EpisodeSpec;
use crate::policy::Policy;
use crate::report::RunReport;
use crate::settings::{EvaluationSettings, Study};
use crate::tasks::registry::TaskEntry;
use crate::tasks::{
    Normalization, RolloutGroup, SuccessCount, Summary, Target, TaskError, TaskKind,
};

/// The task's registry name.
pub const NAME: &str = "kitchen";

/// Its registry entry: the objects, demonstrator and difficulties of its `[kitchen]` section,
/// checked against the scene.
pub const ENTRY: TaskEntry = TaskEntry {
    name: NAME,
    build: |study| Ok(Box::new(Kitchen::of_study(study)?)),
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
    /// difficulty's `[guidance]` (Table III).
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
                key: serde_json::to_value(&self.settings().difficulties[&difficulty.name])
                    .unwrap_or_default(),
            })
            .collect()
    }

    /// `kitchen.sweep_difficulty`'s group.
    fn sweep_group_index(&self) -> Result<usize, TaskError> {
        Ok(self.difficulty_index("kitchen.sweep_difficulty", &self.settings().sweep_difficulty)?)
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

    fn policy_rollouts(
        &self,
        study: &Study,
        policy: &mut dyn Policy,
        specs: &[EpisodeSpec],
        demos: &[Demonstration],
        _normalization: &Normalization,
        progress: &ProgressBar,
    ) -> Result<Vec<Episode>, TaskError> {
        arms::policy_rollouts(study, self, policy, specs, demos, progress)
    }

    /// o* and o⁻.
    fn marked_objects<'a>(
        &'a self,
        episode: &'a Episode,
    ) -> Result<(&'a str, &'a str), TaskError> {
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

    fn group_of(&self, episode: &Episode) -> Option<String> {
        episode.kitchen.as_ref().map(|k| k.difficulty.clone())
    }

    fn success_count(&self) -> Option<SuccessCount> {
        Some(SuccessCount {
            name: "objects done",
            of: |episode| episode.kitchen.as_ref().map(|k| k.objects_done as f64),
        })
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
