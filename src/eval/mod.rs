//! Rollouts in MuJoCo and the record every arm's episodes share, so demos, the oracle and the
//! learned policies are all scored by the same Eq. 8 code (`legibility::block_reach_score`).

pub mod episode;
pub mod open_loop;
pub mod policy_rollout;
pub mod schedule;

pub use episode::Episode;
