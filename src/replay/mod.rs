//! A run's motion, to watch and to send to an arm: its rollouts chosen by arm and seed
//! (`legible replay`, `legible export`), an oracle plan as a joint trajectory
//! ([`export`]), and the 3-D page of Drake's Meshcat that animates them ([`page`]).

pub mod export;
pub mod page;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::eval::{Episode, read_episodes};
use crate::run_dir::RunDir;
use crate::settings::Study;
use crate::study::graph::StudyGraph;
use crate::tasks::Task;

/// A run's rollouts cannot be had as asked.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("{run} is not a run directory: {message}")]
    NotARun { run: PathBuf, message: String },
    #[error("{run} has no rollouts (no {folder}/*.jsonl): run `legible study` for it first")]
    NoRollouts { run: PathBuf, folder: String },
    #[error(
        "{run} is not a study's run: its {folder}/ holds {files}, which no stage of its study \
         writes (a sweep shard's points?); the arms' files are <arm>.jsonl"
    )]
    OtherRollouts {
        run: PathBuf,
        folder: String,
        files: String,
    },
    #[error("{run} has a group of rollouts per {task} ({groups}): choose one with --group")]
    GroupNeeded {
        run: PathBuf,
        task: String,
        groups: String,
    },
    #[error("--group {group}: {run}'s task has {}", match groups.as_str() {
        "" => "one group of rollouts: leave --group out".to_string(),
        groups => format!("the groups {groups}"),
    })]
    UnknownGroup {
        group: String,
        run: PathBuf,
        groups: String,
    },
    #[error(transparent)]
    Task(#[from] Box<crate::tasks::TaskError>),
    #[error("--arm {arm}: {run} has no rollouts of that arm; it has {arms}")]
    UnknownArm {
        arm: String,
        run: PathBuf,
        arms: String,
    },
    #[error("seed {seed}: {arm} has no episode of that seed in {run}; its seeds are {seeds}")]
    UnknownSeed {
        seed: u64,
        arm: String,
        run: PathBuf,
        seeds: String,
    },
    #[error(
        "{file} was written before rollouts kept their joint paths: run `legible study` for \
         the run again (it reruns only the rollouts)"
    )]
    NoJointPath { file: PathBuf },
    #[error(transparent)]
    Episodes(#[from] crate::eval::EpisodeFileError),
}

/// A run directory's settings, its task, and every arm's rollouts in one rollout group
/// (`tasks::RolloutGroup`: block reach's one, a kitchen difficulty), by arm name.
pub struct RunMotion {
    pub run: RunDir,
    pub study: Study,
    pub task: Task,
    /// The group read (`None`: the task's one unnamed group).
    pub group: Option<String>,
    pub arms: BTreeMap<String, Vec<Episode>>,
}

impl RunMotion {
    /// Reads `run_dir`'s `config.toml` and every `<arm>.jsonl` of the rollout group `group`
    /// (which may be left out where the task has one group).
    pub fn read(run_dir: &Path, group: Option<&str>) -> Result<Self, ReplayError> {
        let run = RunDir::new(run_dir);
        let study = run_study(run_dir)?;
        let task = Task::of_study(&study).map_err(Box::new)?;
        let group = chosen_group(run_dir, &study, &task, group)?;
        let folder = run.group_dir(group.as_deref());
        let relative = folder
            .strip_prefix(run_dir)
            .unwrap_or(&folder)
            .display()
            .to_string();
        // The group's files the study's graph names, those that are there.
        let graph =
            StudyGraph::of(&study, &task, run_dir).map_err(|error| ReplayError::NotARun {
                run: run_dir.to_path_buf(),
                message: error.to_string(),
            })?;
        let mut arms = BTreeMap::new();
        for (_, arm, node) in graph.rollouts().filter(|(g, _, _)| g.name == group) {
            let file = &node.stage.outputs[0];
            if file.exists() {
                arms.insert(arm.name.to_string(), read_episodes(file)?);
            }
        }
        if arms.is_empty() {
            // Rollout files of another layout are said to be so, not "no rollouts".
            let mut others: Vec<String> = std::fs::read_dir(&folder)
                .map(|entries| {
                    entries
                        .flatten()
                        .map(|entry| entry.file_name().to_string_lossy().into_owned())
                        .filter(|name| name.ends_with(".jsonl"))
                        .collect()
                })
                .unwrap_or_default();
            others.sort();
            let run = run_dir.to_path_buf();
            return Err(match others.as_slice() {
                [] => ReplayError::NoRollouts {
                    run,
                    folder: relative,
                },
                [first, rest @ ..] => ReplayError::OtherRollouts {
                    run,
                    folder: relative,
                    files: match rest.len() {
                        0 => first.clone(),
                        n => format!("{first} and {n} more"),
                    },
                },
            });
        }
        Ok(Self {
            run,
            study,
            task,
            group,
            arms,
        })
    }

    /// The rollouts file of `arm` in the group read.
    pub fn file(&self, arm: &str) -> PathBuf {
        self.run.rollouts_in(self.group.as_deref(), arm)
    }

    /// The episodes of `arm` (every arm of the run if `None`, in the report's order) at
    /// `seeds` (each arm's first if empty), in that order; each must have its joint path.
    pub fn select(&self, arm: Option<&str>, seeds: &[u64]) -> Result<Vec<&Episode>, ReplayError> {
        let arms: Vec<&str> = match arm {
            Some(arm) => {
                if !self.arms.contains_key(arm) {
                    return Err(ReplayError::UnknownArm {
                        arm: arm.to_string(),
                        run: self.run.root().to_path_buf(),
                        arms: self.arms.keys().cloned().collect::<Vec<_>>().join(", "),
                    });
                }
                vec![arm]
            }
            None => crate::arms::display_order(self.arms.keys().map(String::as_str)),
        };
        let mut chosen = Vec::new();
        for arm in arms {
            let episodes = &self.arms[arm];
            let first = episodes.first().map(|episode| episode.seed);
            let wanted: Vec<u64> = match seeds {
                [] => first.into_iter().collect(),
                seeds => seeds.to_vec(),
            };
            for seed in wanted {
                let episode = episodes
                    .iter()
                    .find(|episode| episode.seed == seed)
                    .ok_or_else(|| ReplayError::UnknownSeed {
                        seed,
                        arm: arm.to_string(),
                        run: self.run.root().to_path_buf(),
                        seeds: seed_ranges(episodes.iter().map(|episode| episode.seed)),
                    })?;
                if episode.joint_path.is_empty() {
                    return Err(ReplayError::NoJointPath {
                        file: self.file(arm),
                    });
                }
                chosen.push(episode);
            }
        }
        Ok(chosen)
    }
}

/// The settings a run directory was run with (its `config.toml`).
pub fn run_study(run_dir: &Path) -> Result<Study, ReplayError> {
    RunDir::new(run_dir)
        .study()
        .map_err(|error| ReplayError::NotARun {
            run: run_dir.to_path_buf(),
            message: match error {
                crate::settings::SettingsError::NotARun { why, .. } => why,
                other => other.to_string(),
            },
        })
}

/// The rollout group `asked` of `study`'s task, checked against the task's groups; left out,
/// the task's only group.
fn chosen_group(
    run_dir: &Path,
    study: &Study,
    task: &Task,
    asked: Option<&str>,
) -> Result<Option<String>, ReplayError> {
    let names: Vec<String> = task
        .rollout_groups(study)
        .into_iter()
        .filter_map(|group| group.name)
        .collect();
    match asked {
        None if names.is_empty() => Ok(None),
        None => Err(ReplayError::GroupNeeded {
            run: run_dir.to_path_buf(),
            task: task.group_kind().to_string(),
            groups: names.join(", "),
        }),
        Some(asked) if names.iter().any(|name| name == asked) => Ok(Some(asked.to_string())),
        Some(asked) => Err(ReplayError::UnknownGroup {
            group: asked.to_string(),
            run: run_dir.to_path_buf(),
            groups: names.join(", "),
        }),
    }
}

/// Seeds as ranges, `0–49` or `0–3, 7`.
fn seed_ranges(seeds: impl IntoIterator<Item = u64>) -> String {
    let mut seeds: Vec<u64> = seeds.into_iter().collect();
    seeds.sort_unstable();
    let mut ranges: Vec<(u64, u64)> = Vec::new();
    for seed in seeds {
        match ranges.last_mut() {
            Some((_, end)) if *end + 1 == seed => *end = seed,
            _ => ranges.push((seed, seed)),
        }
    }
    ranges
        .iter()
        .map(|&(start, end)| match start == end {
            true => start.to_string(),
            false => format!("{start}–{end}"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    #[test]
    fn seeds_are_shown_as_ranges() {
        assert_eq!(super::seed_ranges([3, 0, 1, 2, 7, 9, 8]), "0–3, 7–9");
        assert_eq!(super::seed_ranges([5]), "5");
        assert_eq!(super::seed_ranges([]), "");
    }
}
