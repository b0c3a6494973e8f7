//! The learned arms' core on libtorch (`tch`): Diffusion Policy's ConditionalUnet1D as a
//! goal-conditioned noise predictor, its DDPM/DDIM schedule, training, and Legibility
//! Diffuser's guided sampling.
//!
//! Symbols (the paper's, Diffusion Policy's names in brackets):
//!
//! | symbol | meaning | here |
//! |---|---|---|
//! | τ_p | actions predicted per chunk [`horizon`] | `training.horizon` (16) |
//! | τ_s | observations conditioned on [`n_obs_steps`] | `training.observation_steps` (2) |
//! | τ_a | actions executed per chunk [`n_action_steps`] | `score.action_steps` (8) |
//! | K | diffusion steps | `training.diffusion_steps` (100) |
//! | D_o, D_a | observation, action width | 10, 4 (`crate::learning::data`) |
//! | g*, g⁻, ∅ | target goal, opposing goal, null token | [`guidance::Conditioning`] |
//! | w, α | guidance weight and its split between g⁻ and ∅ (Eq. 6) | [`Guidance`] |
//!
//! Shapes: a chunk is (B, τ_p, D_a), an observation window (B, τ_s, D_o), a goal (B, D_o);
//! the network's global condition is `[s_1..s_τs, g × τ_s]`, normalized to [−1, 1] per
//! dimension (`crate::learning::normalizer`). Randomness comes only from seeded ChaCha8 generators passed in
//! (`crate::learning::random`).
//!
//! For rollouts: [`TrainedModel::load`] a checkpoint, then [`TrainedModel::sample`] one chunk
//! per environment from raw observations and goals; execute [`ActionChunk::executed`] and decay
//! w between chunks (Eq. 7).

pub mod blocks;
pub mod checkpoint;
pub mod guidance;
pub mod model;
pub mod network;
pub mod schedule;
pub mod train;
pub mod unet;

pub use checkpoint::CheckpointMeta;
pub use guidance::{
    Conditioning, Guidance, Noise, NoisePredictor, NullGoal, Term, guided_noise, sample_chunk,
};
pub use model::{ActionChunk, TrainedModel};
pub use network::Network;
pub use schedule::{DdimClip, NoiseSchedule, Sampler};
pub use train::train;
pub use unet::{ConditionalUnet1D, UnetConfig};
