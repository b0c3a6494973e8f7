//! What the study needs of every arm whatever the task: how many stages it runs.

use crate::arms::ARMS;
use crate::policy::method_of;

/// How many stages a study runs (for the overall progress bar): the demos, one training per
/// learned method, the oracle's plans, then one per arm with rollouts in each of `groups`
/// rollout groups.
pub fn stage_count(groups: usize) -> usize {
    let mut methods: Vec<&str> = ARMS
        .iter()
        .filter(|arm| arm.has_rollouts())
        .filter_map(|arm| method_of(arm).map(|method| method.name()))
        .collect();
    methods.dedup();
    2 + methods.len() + groups * ARMS.iter().filter(|arm| arm.has_rollouts()).count()
}
