//! Block reach (the paper's Sec. IV-A): blocks on a table, the robot reaches for one and lifts
//! it; an observer should tell early which one.
//!
//! Everything block reach owns lives here, on the generic machinery below it:
//! - the scene's objects: its blocks, the free bodies of the MJCF in document order (any
//!   number, at least two); a block's state is its centre (3, m);
//! - the targets: episode i reaches for a block drawn from its seed ([`Blocks::episode_target`]),
//!   demo i for block i mod K ([`Blocks::demo_target`]); g⁻ is the block nearest the target at
//!   the start ([`opposing`]);
//! - the goal observations g*, g⁻ ([`goal_observation`]), the success rule ([`outcome`]), the
//!   scripted demonstrator ([`modes`], [`script`]), the dataset's summary ([`summary`]); Eq. 8
//!   itself is pure maths in `crate::legibility`.

pub mod arms;
pub mod demos;
pub mod episode;
pub mod figures;
pub mod modes;
pub mod open_loop;
pub mod outcome;
pub mod paper;
pub mod plan;
pub mod record;
pub mod report;
pub mod script;
pub mod summary;
pub mod tables;
pub mod task;

use std::path::{Path, PathBuf};

use crate::engine::{Vec3, mjcf};
use crate::settings::Study;

pub use modes::Mode;
pub use outcome::{Criteria, Failure, judge};

/// The width of a block's state in an observation: its centre (m).
pub const BLOCK_STATE_DIM: usize = 3;

/// Block reach's targets are its blocks, by index in [`Blocks::names`] (the order of the
/// observation's object part).
pub use crate::tasks::Target;

/// The blocks of a block-reach scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocks {
    names: Vec<String>,
}

/// A scene block reach cannot use.
#[derive(Debug, thiserror::Error)]
pub enum BlocksError {
    #[error(transparent)]
    Scene(#[from] mjcf::MjcfError),
    #[error(
        "scene {path}: block reach needs at least two blocks (free bodies) to tell apart, \
         found {found:?}"
    )]
    TooFew { path: PathBuf, found: Vec<String> },
}

impl Blocks {
    /// The free bodies of the scene `mjcf`, in document order.
    pub fn from_scene(mjcf: &Path) -> Result<Self, BlocksError> {
        let names = mjcf::free_bodies(mjcf)?;
        if names.len() < 2 {
            return Err(BlocksError::TooFew {
                path: mjcf.to_path_buf(),
                found: names,
            });
        }
        Ok(Self { names })
    }

    /// The blocks of the study's scene.
    pub fn of_study(study: &Study) -> Result<Self, BlocksError> {
        Self::from_scene(&study.scene.mjcf)
    }

    /// Body names, in observation order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// K, the number of blocks.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Never true for a loaded scene (at least two blocks).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Every target, in observation order.
    pub fn targets(&self) -> impl Iterator<Item = Target> + use<> {
        (0..self.names.len()).map(Target)
    }

    /// The body name of `target`, as a demo's `target` attribute and an episode's `target`.
    pub fn name(&self, target: Target) -> &str {
        &self.names[target.0]
    }

    /// Its name without the `block_` prefix (`left` for `block_left`): file names, the CLI.
    pub fn short_name(&self, target: Target) -> &str {
        let name = self.name(target);
        name.strip_prefix("block_").unwrap_or(name)
    }

    /// The target named `name` (the body name or its short name), if it is a block.
    pub fn target_named(&self, name: &str) -> Option<Target> {
        self.targets()
            .find(|&target| self.name(target) == name || self.short_name(target) == name)
    }

    /// The block episode `seed` reaches for: uniform over the K blocks, from the first draw of
    /// ChaCha8 seeded with `seed`, u ∈ [0, 2⁶⁴), index ⌊u K / 2⁶⁴⌋ (for K = 2, block 0 exactly
    /// when u < 2⁶³, as `random_bool(0.5)` has it).
    pub fn episode_target(&self, seed: u64) -> Target {
        use rand::{Rng, SeedableRng};
        let u: u64 = rand_chacha::ChaCha8Rng::seed_from_u64(seed).random();
        Target(((u as u128 * self.names.len() as u128) >> 64) as usize)
    }

    /// The block demo attempt `index` reaches for: block `index` mod K.
    pub fn demo_target(&self, index: usize) -> Target {
        Target(index % self.names.len())
    }

    /// How many of `count` demos each block gets: an equal share, the remainder one each to
    /// the first blocks.
    pub fn shares(&self, count: usize) -> Vec<usize> {
        crate::demos::equal_shares(count, self.names.len())
    }
}

/// The blocks' centres in an observation's object part `(3 K)`.
pub fn positions(objects: &[f64]) -> Vec<Vec3> {
    objects
        .chunks_exact(BLOCK_STATE_DIM)
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}

/// g⁻ for `target` with the blocks at `start`: the block nearest the target (ties: the first).
pub fn opposing(target: Target, start: &[Vec3]) -> Target {
    let goal = start[target.0];
    let distance = |block: &Vec3| crate::legibility::observer::squared_distance(*block, goal);
    let nearest = (0..start.len())
        .filter(|&index| index != target.0)
        .min_by(|&a, &b| distance(&start[a]).total_cmp(&distance(&start[b])))
        .expect("a block-reach scene has at least two blocks");
    Target(nearest)
}

/// The goal observation for `target` with blocks at `start`: the final observation of a demo
/// that lifted it — the end effector at the lift pose, the gripper closed on the block
/// (`closed_opening_m`, the demos' mean), that block lifted, the others at rest. In the
/// dataset's layout (`crate::learning::data::observation`).
pub fn goal_observation(
    start: &[Vec3],
    target: Target,
    study: &Study,
    closed_opening_m: f64,
) -> Vec<f64> {
    let lifted = study.demos.grasp_height_m + study.demos.lift_height_m;
    let mut moved = start.to_vec();
    moved[target.0][2] += study.demos.lift_height_m;
    let block = start[target.0];
    let objects: Vec<f64> = moved.into_iter().flatten().collect();
    crate::learning::data::observation(
        [block[0], block[1], block[2] + lifted],
        closed_opening_m,
        &objects,
    )
}

/// The object whose first recorded position is the episode's opposing goal (g⁻).
pub fn opposing_object<'a>(
    episode: &crate::eval::Episode,
    objects: &'a [String],
) -> Result<&'a str, super::TaskError> {
    let first = episode
        .object_states
        .first()
        .map(Vec::as_slice)
        .unwrap_or_default();
    objects
        .iter()
        .zip(first)
        .find(|(_, state)| state.len() >= 3 && state[..3] == episode.opposing_goal)
        .map(|(name, _)| name.as_str())
        .ok_or_else(|| super::TaskError::NoOpposingObject {
            arm: episode.arm.clone(),
            seed: episode.seed,
            goal: episode.opposing_goal,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blocks(names: &[&str]) -> Blocks {
        Blocks {
            names: names.iter().map(|name| name.to_string()).collect(),
        }
    }

    #[test]
    fn two_blocks_draw_targets_as_a_fair_coin_did() {
        use rand::{Rng, SeedableRng};
        let two = blocks(&["block_left", "block_right"]);
        for seed in 0..200 {
            let left = rand_chacha::ChaCha8Rng::seed_from_u64(seed).random_bool(0.5);
            assert_eq!(
                two.episode_target(seed),
                Target(usize::from(!left)),
                "{seed}"
            );
        }
        assert_eq!(two.shares(7), [4, 3]);
        assert_eq!(two.demo_target(3), Target(1));
    }

    #[test]
    fn three_blocks_share_demos_and_episodes() {
        let three = blocks(&["block_a", "block_b", "block_c"]);
        assert_eq!(three.shares(8), [3, 3, 2]);
        let mut counts = [0; 3];
        for seed in 0..3000 {
            counts[three.episode_target(seed).0] += 1;
        }
        // 1000 expected each, binomial std ≈ 26: ±130 is 5 std.
        assert!(
            counts.iter().all(|&c| (870..1130).contains(&c)),
            "{counts:?}"
        );
        assert_eq!(three.target_named("b"), Some(Target(1)));
        assert_eq!(three.target_named("block_c"), Some(Target(2)));
        assert_eq!(three.target_named("d"), None);
    }

    #[test]
    fn fifty_seeds_reach_for_both_blocks_repeatably() {
        use crate::eval::schedule::{episode_specs, seeds_for};
        let settings = crate::settings::EvaluationSettings::default();
        let scene = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/scenes/block_reach.xml"
        );
        let two = Blocks::from_scene(Path::new(scene)).unwrap();
        assert_eq!(two.names(), ["block_left", "block_right"]);
        let draw = |seed| two.episode_target(seed);
        let specs = episode_specs(&settings, draw);
        assert_eq!(specs, episode_specs(&settings, draw));
        assert_eq!(specs.len(), 50);
        let left = seeds_for(&specs, Target(0)).len();
        assert!((15..=35).contains(&left), "{left} of 50 reach left");
        assert_eq!(specs[3].seed, 3);
    }

    #[test]
    fn the_opposing_block_is_the_nearest_other() {
        let start = [[0.55, 0.15, 0.0], [0.55, 0.0, 0.0], [0.55, -0.2, 0.0]];
        assert_eq!(opposing(Target(0), &start), Target(1));
        assert_eq!(opposing(Target(2), &start), Target(1));
        assert_eq!(opposing(Target(1), &start), Target(0));
        assert_eq!(opposing(Target(1), &start[1..]), Target(0));
    }
}
