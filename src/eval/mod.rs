//! Rollouts in MuJoCo and the record every arm's episodes share: any [`crate::policy::Policy`]
//! run in a batch of environments (`policy_rollout`), the episodes every arm faces
//! (`schedule`), what a rollout records (`recording`) and the rollout line (`episode`). The task judges and scores each recording
//! (block reach: `crate::tasks::block_reach::episode`), so demos, the oracle and the learned
//! policies are all scored by the same code.

pub mod episode;
pub mod policy_rollout;
pub mod recording;
pub mod schedule;

pub use episode::{
    DraganGoals, Episode, EpisodeFileError, ScoredPath, TaskFields, read_episodes, write_episodes,
};
pub use recording::{JointState, Recording, Trajectory};
