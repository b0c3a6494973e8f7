//! What a command uses when told nothing: the paper's first task, its study file and its
//! scene (the README's main command, `legible study`, runs this study). The one place outside
//! `tasks/` that names a task; the task itself is found by this name in `tasks::registry`.

/// The task of a study file whose `[scene]` names none.
pub const TASK: &str = "block_reach";

/// The study file of `legible study`, `sweep`, `bench diffusion` and `bench training` when
/// none is given.
pub const STUDY: &str = "studies/block_reach.toml";

/// The scene of `legible bench oracle` when none is given (the oracle's benchmark problem is
/// this task's reach).
pub const SCENE: &str = "studies/scenes/block_reach.xml";
