//! The study as a graph of stages, as data: each stage its name, key, the stages it reads, the
//! files it writes and the work it does, built from the task (its rollout groups and plans) ×
//! the learned methods × the arms. `legible study` runs it in order ([`super::run_study`]);
//! `legible report` reads the rollout files it names, `legible evaluate` writes its arm's files
//! where it names them, `legible replay`/`export` read a group's files from it and `legible
//! sweep` samples the checkpoint its training stage writes, so none of them can disagree with
//! the study about a task's groups, keys or files.

use std::path::Path;

use super::StudyError;
use super::stage::{Stage, StageKeys, key_of};
use crate::arms::{Arm, Source};
use crate::policy::{LearnedMethod, method_of};
use crate::run_dir::RunDir;
use crate::settings::Study;
use crate::tasks::{RolloutGroup, Task};

/// What a stage does when it runs.
#[derive(Clone, Copy)]
pub enum Work {
    /// The task's scripted demos recorded into `dataset.hdf5`.
    Demos,
    /// A learned method trained on the dataset into its checkpoint.
    Train(&'static dyn LearnedMethod),
    /// The oracle's plans, one per target (`TaskKind::plan_paths`).
    Oracle,
    /// One arm's rollouts over one rollout group's episodes (`group`: an index into
    /// [`StudyGraph::groups`]); `method` the learned method whose checkpoint it samples.
    Rollouts {
        group: usize,
        arm: &'static Arm,
        method: Option<&'static dyn LearnedMethod>,
    },
}

/// One node of the graph.
pub struct StageNode {
    /// Its name, key, outputs and stamp.
    pub stage: Stage,
    /// The names of the stages whose outputs it reads (their keys are in its key).
    pub reads: Vec<String>,
    pub work: Work,
}

/// A study's stages in the order they run (every stage after the stages it reads).
pub struct StudyGraph {
    pub keys: StageKeys,
    /// The task's rollout groups (`TaskKind::rollout_groups`: block reach's one, each kitchen
    /// difficulty with its own study).
    pub groups: Vec<RolloutGroup>,
    pub nodes: Vec<StageNode>,
}

impl StudyGraph {
    /// The graph of `study` on `task` in `run_dir`: demos; one training per learned method
    /// the arms sample (in the arms' run order); the oracle's plans; then, group after group,
    /// one rollout stage per arm that runs there ([`crate::arms::run_order`]; the tuned row
    /// only where the group has its guidance).
    pub fn of(study: &Study, task: &Task, run_dir: &Path) -> Result<Self, StudyError> {
        let keys = super::stage_keys(study, task)?;
        let run = RunDir::new(run_dir);
        let mut nodes = vec![StageNode {
            stage: Stage::new(run_dir, "demos", keys.demos.clone(), vec![run.dataset()]),
            reads: Vec::new(),
            work: Work::Demos,
        }];
        for method in crate::arms::run_order().into_iter().filter_map(method_of) {
            if nodes.iter().any(|node| node.stage.name == method.stage()) {
                continue;
            }
            let key = keys.train(&method.training_settings(study));
            let checkpoint = run.checkpoint(method.checkpoint_file());
            nodes.push(StageNode {
                stage: Stage::new(run_dir, method.stage(), key, vec![checkpoint]),
                reads: vec!["demos".into()],
                work: Work::Train(method),
            });
        }
        nodes.push(StageNode {
            stage: Stage::new(
                run_dir,
                "oracle",
                keys.oracle.clone(),
                task.plan_paths(run_dir),
            ),
            reads: Vec::new(),
            work: Work::Oracle,
        });
        let groups = task.rollout_groups(study);
        for (index, group) in groups.iter().enumerate() {
            for arm in crate::arms::run_order() {
                if let Some(arm_study) = group.study_of(arm) {
                    let node = rollout_node(&nodes, &keys, run_dir, group, &arm_study, index, arm);
                    nodes.push(node);
                }
            }
        }
        Ok(Self {
            keys,
            groups,
            nodes,
        })
    }

    /// The node called `name`.
    pub fn node(&self, name: &str) -> Option<&StageNode> {
        self.nodes.iter().find(|node| node.stage.name == name)
    }

    /// The rollout stages, in the order they run, each with its group and arm.
    pub fn rollouts(&self) -> impl Iterator<Item = (&RolloutGroup, &'static Arm, &StageNode)> {
        self.nodes.iter().filter_map(|node| match node.work {
            Work::Rollouts { group, arm, .. } => Some((&self.groups[group], arm, node)),
            _ => None,
        })
    }

    /// The rollouts file of `arm` in the group called `group` (`None`: the task's one unnamed
    /// group), if the study runs that arm there.
    pub fn rollouts_file(&self, group: Option<&str>, arm: &str) -> Option<&Path> {
        self.rollouts()
            .find(|(g, a, _)| g.name.as_deref() == group && a.name == arm)
            .map(|(_, _, node)| node.stage.outputs[0].as_path())
    }
}

/// The rollout stage of `arm` in `group` (the `index`-th): named `rollouts-<arm>`, or
/// `rollouts-<group>-<arm>` in a named group; keyed by what made its motion (the oracle's
/// plans, the demos, its method's training), the study it runs with there (`arm_study`,
/// [`RolloutGroup::study_of`]) and the group's own key.
fn rollout_node(
    nodes: &[StageNode],
    keys: &StageKeys,
    run_dir: &Path,
    group: &RolloutGroup,
    arm_study: &Study,
    index: usize,
    arm: &'static Arm,
) -> StageNode {
    let arm_stage = arm.stage.expect("the arms the study runs have a stage");
    let name = match &group.name {
        None => arm_stage.to_string(),
        Some(group) => arm_stage.replacen("rollouts-", &format!("rollouts-{group}-"), 1),
    };
    let method = method_of(arm);
    let upstream = match (arm.source, method) {
        (Source::Optimizer, _) => "oracle",
        (Source::DemoReplay, _) => "demos",
        (_, Some(method)) => method.stage(),
        (source, None) => unreachable!("{source:?} has no rollouts"),
    };
    let upstream_key = &nodes
        .iter()
        .find(|node| node.stage.name == upstream)
        .expect("a rollout's upstream stage comes before it")
        .stage
        .key;
    let learned = method.map(|_| arm.name);
    let key = keys.rollouts(arm_study, upstream_key, learned);
    let key = match &group.key {
        serde_json::Value::Null => key,
        extra => key_of(&(key, extra)),
    };
    let file = RunDir::new(run_dir).rollouts_in(group.name.as_deref(), arm.name);
    StageNode {
        stage: Stage::new(run_dir, name, key, vec![file]),
        reads: vec![upstream.to_string()],
        work: Work::Rollouts {
            group: index,
            arm,
            method,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stage_reads_only_stages_before_it_and_the_names_are_unique() {
        let study = crate::tasks::registry::load_study(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/kitchen.toml"
        )))
        .unwrap();
        let task = Task::of_study(&study).unwrap();
        let graph = StudyGraph::of(&study, &task, Path::new("run")).unwrap();
        let mut seen: Vec<&str> = Vec::new();
        for node in &graph.nodes {
            for read in &node.reads {
                assert!(
                    seen.contains(&read.as_str()),
                    "{} reads {read}",
                    node.stage.name
                );
            }
            assert!(
                !seen.contains(&node.stage.name.as_str()),
                "{}",
                node.stage.name
            );
            seen.push(&node.stage.name);
        }
        let groups = graph.groups.len();
        assert!(groups > 1, "the kitchen has a group per difficulty");
        // Every arm in every group, the tuned row only where its guidance is set.
        let tuned = graph.groups.iter().filter(|g| g.tuned.is_some()).count();
        assert_eq!(
            graph.rollouts().count(),
            groups * (crate::arms::run_order().len() - 1) + tuned
        );
        let group = graph.groups[0].name.clone();
        assert_eq!(
            graph.rollouts_file(group.as_deref(), "oracle"),
            Some(
                RunDir::new("run")
                    .rollouts_in(group.as_deref(), "oracle")
                    .as_path()
            )
        );
        assert_eq!(
            graph.rollouts_file(None, "oracle"),
            None,
            "no unnamed group"
        );
    }

    #[test]
    fn the_tuned_row_runs_where_its_guidance_is_set_and_moves_no_other_stage() {
        let mut study = crate::tasks::registry::load_study(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/kitchen.toml"
        )))
        .unwrap();
        use crate::tasks::kitchen::settings::{KitchenSettings, SECTION, TunedGuidance};
        // The study with its `[kitchen]` edited by `edit`.
        let edited = |study: &Study, edit: &dyn Fn(&mut KitchenSettings)| {
            let mut kitchen = SECTION.of(study).unwrap().unwrap();
            edit(&mut kitchen);
            let mut study = study.clone();
            let value = toml::Value::try_from(&kitchen).unwrap();
            study.sections.insert("kitchen".into(), value);
            study
        };
        let names: Vec<String> = SECTION
            .of(&study)
            .unwrap()
            .unwrap()
            .difficulties
            .into_keys()
            .collect();
        study = edited(&study, &|kitchen| {
            for difficulty in kitchen.difficulties.values_mut() {
                difficulty.tuned = None;
            }
        });
        let keys = |study: &Study| -> Vec<(String, String)> {
            let task = Task::of_study(study).unwrap();
            let graph = StudyGraph::of(study, &task, Path::new("run")).unwrap();
            graph
                .nodes
                .iter()
                .map(|node| (node.stage.name.clone(), node.stage.key.clone()))
                .collect()
        };
        let without = keys(&study);
        let tuned = |name: &str| format!("rollouts-{name}-legibility-diffuser-tuned");
        assert!(without.iter().all(|(name, _)| !name.ends_with("-tuned")));
        let tuned_at = |w: f64| {
            edited(&study, &|kitchen| {
                kitchen.difficulties.get_mut(&names[0]).unwrap().tuned = Some(TunedGuidance {
                    w,
                    alpha: 0.9,
                    gamma: 0.25,
                });
            })
        };
        let with = keys(&tuned_at(1.0));
        let added: Vec<&String> = with
            .iter()
            .filter(|stage| !without.contains(stage))
            .map(|(name, _)| name)
            .collect();
        assert_eq!(
            added,
            [&tuned(&names[0])],
            "one stage more, every other key kept"
        );
        assert_eq!(with.len(), without.len() + 1);
        // Its key is its guidance's: another tuned w is another stage key.
        let other = keys(&tuned_at(2.0));
        let key_of = |keys: &[(String, String)]| {
            keys.iter()
                .find(|(name, _)| *name == tuned(&names[0]))
                .unwrap()
                .1
                .clone()
        };
        assert_ne!(key_of(&other), key_of(&with));
    }

    #[test]
    fn ddims_eta_and_clipping_key_no_ddpm_rollout_but_key_a_ddim_one() {
        let study = crate::tasks::registry::load_study(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/block_reach.toml"
        )))
        .unwrap();
        let keys = |study: &Study| -> Vec<String> {
            let task = Task::of_study(study).unwrap();
            let graph = StudyGraph::of(study, &task, Path::new("run")).unwrap();
            graph
                .nodes
                .iter()
                .map(|node| node.stage.key.clone())
                .collect()
        };
        let with = |steps: usize, eta: f64| {
            let mut study = study.clone();
            study.guidance.ddim_steps = steps;
            study.guidance.ddim_eta = eta;
            study.guidance.ddim_clip = crate::diffusion::DdimClip::Off;
            study
        };
        assert_eq!(
            study.guidance.ddim_steps, 0,
            "block reach samples with DDPM"
        );
        assert_eq!(keys(&with(0, 1.0)), keys(&study));
        assert_ne!(keys(&with(10, 1.0)), keys(&with(10, 0.0)));
    }
}
