//! The arms, as data: one registry ([`ARMS`]) that the study, the sweep, the CLI's value lists
//! and the report read. An arm is its name (the `arm` of `rollouts/<name>.jsonl`), its colour
//! in the figures, where its motion comes from ([`Source`], which says whether it is trained,
//! what its rollouts' stage key depends on and how the study builds it) and its rollout stage.
//! The paper's numbers for each arm are in `report::paper`, keyed by the same names.
//!
//! To add an arm: an entry here, in reading order, and the code that builds its [`Source`].

/// The legibility optimizer (no counterpart in the paper).
pub const ORACLE: &str = "oracle";
/// The guided diffusion policy (the paper's method), at the paper's guidance (Table III).
pub const LEGIBILITY_DIFFUSER: &str = "legibility-diffuser";
/// The same, at our own guidance where a task sets one (the kitchen's
/// `kitchen.difficulties.<name>.tuned`, [`crate::tasks::RolloutGroup::tuned`]); it runs
/// only in the rollout groups that have it.
pub const LEGIBILITY_DIFFUSER_TUNED: &str = "legibility-diffuser-tuned";
/// The same network without guidance (w = 0).
pub const DIFFUSION_POLICY: &str = "diffusion-policy";
/// A replay of the most legible demo (the paper's "Classical Legibility (Oracle)").
pub const DATASET_BEST: &str = "dataset-best";
/// The demonstrations themselves, scored as episodes (the paper's "Dataset" row).
pub const DATASET: &str = "dataset";
/// The paper's other learned baselines: Implicit BC and the goal-conditioned Behavior
/// Transformer (`crate::baselines`).
pub const IBC: &str = "ibc";
pub const C_BET: &str = "c-bet";

/// Where an arm's motion comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The training demonstrations, scored as episodes (no rollouts).
    Demonstrations,
    /// The optimizer's plans executed open loop; its rollouts depend on the oracle's settings.
    Optimizer,
    /// The most legible demo per target replayed open loop; depends on the demos.
    DemoReplay,
    /// A learned method's checkpoint (the method whose `arms()` name it, `crate::policy::
    /// method_of`: the diffusion network, IBC, C-BeT); depends on its training and on how the
    /// method samples it (the diffusion arms: the `[guidance]`).
    Learned,
}

/// One arm of the study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm {
    pub name: &'static str,
    /// Its colour in every figure but the rollouts overview (where colour means the target);
    /// the objects' colours are left to the objects.
    pub colour: (u8, u8, u8),
    pub source: Source,
    /// The study stage that writes its rollouts (`None`: no rollouts).
    pub stage: Option<&'static str>,
}

impl Arm {
    /// Whether it is learned from the demonstrations (what `learned_vs_optimized` compares
    /// with the oracle): not the optimizer, the replay or the dataset itself.
    pub fn is_learned(&self) -> bool {
        self.source == Source::Learned
    }

    /// Whether the study runs it over its episodes.
    pub fn has_rollouts(&self) -> bool {
        self.stage.is_some()
    }
}

/// Every arm, in reading order: the paper's rows first (IBC, c-BeT, Diffusion Policy,
/// Legibility Diffuser and its tuned row, the demo replay, the dataset), then the optimizer.
pub const ARMS: [Arm; 8] = [
    Arm {
        name: IBC,
        colour: (140, 86, 75),
        source: Source::Learned,
        stage: Some("rollouts-ibc"),
    },
    Arm {
        name: C_BET,
        colour: (227, 119, 194),
        source: Source::Learned,
        stage: Some("rollouts-c-bet"),
    },
    Arm {
        name: DIFFUSION_POLICY,
        colour: (255, 127, 14),
        source: Source::Learned,
        stage: Some("rollouts-diffusion-policy"),
    },
    Arm {
        name: LEGIBILITY_DIFFUSER,
        colour: (44, 160, 44),
        source: Source::Learned,
        stage: Some("rollouts-legibility-diffuser"),
    },
    Arm {
        name: LEGIBILITY_DIFFUSER_TUNED,
        colour: (23, 190, 207),
        source: Source::Learned,
        stage: Some("rollouts-legibility-diffuser-tuned"),
    },
    Arm {
        name: DATASET_BEST,
        colour: (148, 103, 189),
        source: Source::DemoReplay,
        stage: Some("rollouts-dataset-best"),
    },
    Arm {
        name: DATASET,
        colour: (127, 127, 127),
        source: Source::Demonstrations,
        stage: None,
    },
    Arm {
        name: ORACLE,
        colour: (40, 40, 40),
        source: Source::Optimizer,
        stage: Some("rollouts-oracle"),
    },
];

/// The colour of an arm the registry does not know.
pub const UNKNOWN_COLOUR: (u8, u8, u8) = (188, 189, 34);

/// The registry's entry for `name`.
pub fn arm(name: &str) -> Option<&'static Arm> {
    ARMS.iter().find(|arm| arm.name == name)
}

/// The arms the study runs, in the order it runs them: the open-loop arms (they need no
/// training), then the learned ones.
pub fn run_order() -> Vec<&'static Arm> {
    let open_loop = |arm: &&Arm| matches!(arm.source, Source::Optimizer | Source::DemoReplay);
    let (mut first, learned): (Vec<&Arm>, Vec<&Arm>) = ARMS
        .iter()
        .filter(|arm| arm.has_rollouts())
        .partition(open_loop);
    // The optimizer before the replay, as the stages have always run.
    first.sort_by_key(|arm| arm.source != Source::Optimizer);
    first.extend(learned);
    first
}

/// The names of the arms a trained checkpoint samples (`legible evaluate --arm`).
pub fn learned_arms() -> Vec<&'static str> {
    ARMS.iter()
        .filter(|arm| arm.is_learned())
        .map(|arm| arm.name)
        .collect()
}

/// `names` in reading order ([`ARMS`]'s), arms the registry does not know last, by name.
pub fn display_order<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    let rank = |name: &str| {
        ARMS.iter()
            .position(|arm| arm.name == name)
            .unwrap_or(ARMS.len())
    };
    let mut names: Vec<&str> = names.into_iter().collect();
    names.sort_by(|a, b| rank(a).cmp(&rank(b)).then(a.cmp(b)));
    names.dedup();
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_study_runs_its_arms_in_the_order_of_its_stages() {
        let names: Vec<&str> = run_order().iter().map(|arm| arm.name).collect();
        assert_eq!(
            names,
            [
                ORACLE,
                DATASET_BEST,
                IBC,
                C_BET,
                DIFFUSION_POLICY,
                LEGIBILITY_DIFFUSER,
                LEGIBILITY_DIFFUSER_TUNED
            ]
        );
        assert_eq!(
            learned_arms(),
            [
                IBC,
                C_BET,
                DIFFUSION_POLICY,
                LEGIBILITY_DIFFUSER,
                LEGIBILITY_DIFFUSER_TUNED
            ]
        );
        let stages: Vec<_> = ARMS.iter().filter_map(|arm| arm.stage).collect();
        let mut unique = stages.clone();
        unique.dedup();
        assert_eq!(stages, unique, "one stage per arm");
    }

    #[test]
    fn unknown_arms_come_last_by_name() {
        assert_eq!(
            display_order(["zeta", ORACLE, "alpha", DIFFUSION_POLICY, DATASET]),
            [DIFFUSION_POLICY, DATASET, ORACLE, "alpha", "zeta"]
        );
        assert!(arm(LEGIBILITY_DIFFUSER).unwrap().is_learned());
        assert!(!arm(DATASET_BEST).unwrap().is_learned());
        assert!(arm("nobody").is_none());
    }
}
