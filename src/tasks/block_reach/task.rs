//! Block reach as a [`TaskKind`]: its registry entry, and each part of a study it owns
//! delegated to the module that does it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;

use super::{BLOCK_STATE_DIM, Blocks, arms, demos, opposing_object, plan, report};
use crate::arms::{Arm, Source};
use crate::demos::DemosError;
use crate::engine::Demonstration;
use crate::engine::MujocoSim;
use crate::eval::Episode;
use crate::eval::Recording;
use crate::eval::policy_rollout::GoalsAtReset;
use crate::eval::schedule::EpisodeSpec;
use crate::report::RunReport;
use crate::settings::{EvaluationSettings, Study};
use crate::tasks::registry::TaskEntry;
use crate::tasks::{
    Normalization, Summary, SweepNaming, Table3Column, Target, TaskError, TaskKind,
};

/// The paper's Table III, block reach: (w, α, γ) for the real robot and for simulation.
const PAPER_REAL: (f64, f64, f64) = (5.0, 0.9, 0.5);
const PAPER_SIM: (f64, f64, f64) = (7.5, 1.0, 0.5);

/// The task's registry name.
pub const NAME: &str = "block_reach";

/// Its registry entry: the blocks are the scene's free bodies; no settings section of its own.
pub const ENTRY: TaskEntry = TaskEntry {
    name: NAME,
    build: |study| Ok(Box::new(Blocks::of_study(study)?)),
    section: None,
};

impl From<super::BlocksError> for TaskError {
    fn from(error: super::BlocksError) -> Self {
        Self::Task(Box::new(error))
    }
}

impl From<plan::PlanError> for TaskError {
    fn from(error: plan::PlanError) -> Self {
        Self::Task(Box::new(error))
    }
}

impl TaskKind for Blocks {
    fn name(&self) -> &'static str {
        NAME
    }

    fn objects(&self) -> &[String] {
        self.names()
    }

    fn objects_dim(&self) -> usize {
        BLOCK_STATE_DIM * self.len()
    }

    fn target_named(&self, name: &str) -> Result<Target, TaskError> {
        Blocks::target_named(self, name).ok_or_else(|| TaskError::UnknownTarget {
            name: name.to_string(),
            targets: self.targets().map(|t| self.short_name(t).into()).collect(),
        })
    }

    fn target_name(&self, target: Target) -> &str {
        self.name(target)
    }

    fn plan(&self, study: &Study, target: Target, out: &Path) -> Result<Summary, TaskError> {
        Ok(plan::plan_study(study, self, target, out)?
            .summary(&plan::goal_names(self), self.name(target)))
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

    fn episode_specs(&self, evaluation: &EvaluationSettings) -> Vec<EpisodeSpec> {
        crate::eval::schedule::episode_specs(evaluation, |seed| self.episode_target(seed))
    }

    /// Its files unprefixed (`fig5_alpha_legibility`, `table3_tuned`, `ablations.md`), beside
    /// the paper's Table III settings for the real robot and for simulation.
    fn sweep_naming(&self, _group: Option<&str>) -> SweepNaming {
        let paper = |md: &str, tex: &str, values| Table3Column {
            md: md.into(),
            tex: tex.into(),
            paper: Some(values),
        };
        SweepNaming {
            file_prefix: String::new(),
            figures: "figures".into(),
            label: "block reach".into(),
            title: String::new(),
            study: NAME.into(),
            notes: String::new(),
            count: false,
            table3: vec![
                Table3Column {
                    md: "block reach, sim (ours)".into(),
                    tex: "Block Reach Sim (ours)".into(),
                    paper: None,
                },
                paper(
                    "block reach, real (paper)",
                    "Block Reach Real (paper)",
                    PAPER_REAL,
                ),
                paper(
                    "block reach, sim (paper)",
                    "Block Reach Sim (paper)",
                    PAPER_SIM,
                ),
            ],
        }
    }

    fn score_name(&self) -> &'static str {
        "Eq. 8"
    }

    fn score_demos(
        &self,
        demos: &[Demonstration],
        dataset_path: &Path,
        study: &Study,
    ) -> Result<(Vec<Episode>, Normalization), TaskError> {
        arms::dataset_episodes(demos, dataset_path, self, study)
    }

    fn rescore(
        &self,
        study: &Study,
        demos: &[Demonstration],
        dataset_path: &Path,
        episodes: &mut BTreeMap<String, Vec<Episode>>,
    ) -> Result<(), TaskError> {
        super::episode::rescore(self, study, demos, dataset_path, episodes)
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
        _specs: &[EpisodeSpec],
        run_dir: &Path,
        demos: &[Demonstration],
        scored: &[Episode],
        normalization: &Normalization,
    ) -> Result<Vec<Episode>, TaskError> {
        match arm.source {
            Source::Optimizer => {
                arms::oracle_rollouts(study, self, &self.plan_paths(run_dir), normalization)
            }
            Source::DemoReplay => {
                arms::dataset_best_rollouts(study, self, demos, scored, normalization)
            }
            Source::Demonstrations | Source::Learned => Err(TaskError::not_open_loop(arm)),
        }
    }

    fn rollout_goals<'a>(
        &'a self,
        study: &'a Study,
        demos: &'a [Demonstration],
    ) -> Box<GoalsAtReset<'a>> {
        arms::rollout_goals(study, self, demos)
    }

    fn score_rollouts(
        &self,
        arm: &str,
        recordings: Vec<Recording>,
        specs: &[EpisodeSpec],
        _sim: &MujocoSim,
        study: &Study,
        _demos: &[Demonstration],
        normalization: &Normalization,
        settings: &serde_json::Value,
    ) -> Result<Vec<Episode>, TaskError> {
        Ok(arms::score_rollouts(
            arm,
            recordings,
            specs,
            study,
            self,
            normalization,
            settings,
        ))
    }

    fn marked_objects<'a>(&'a self, episode: &'a Episode) -> Result<(&'a str, &'a str), TaskError> {
        Ok((&episode.target, opposing_object(episode, self.names())?))
    }

    fn report(
        &self,
        run_dir: &Path,
        study: &Study,
        episodes: &BTreeMap<String, Vec<Episode>>,
        normalization: &Normalization,
        demos: &[Demonstration],
        seconds_per_stage: BTreeMap<String, f64>,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Box<dyn RunReport>, TaskError> {
        let results = report::write(
            run_dir,
            study,
            self,
            episodes,
            normalization,
            demos,
            seconds_per_stage,
            rng,
        )?;
        Ok(Box::new(results))
    }
}
