//! `[training]`: the learned arms' network, diffusion schedule and optimizer (`legible train`,
//! `crate::diffusion`). Defaults follow Diffusion Policy's low-dimensional configuration except
//! the width, the batch and the schedule, sized so that the default study trains in about half
//! an hour on a 2-core CPU: the paper's `down_dims = [256, 512, 1024]` (65.8 M parameters)
//! takes about 13 s per training step at batch 256 there, and the default `[64, 128, 256]`
//! (4.2 M) about 0.18 s at batch 128. The narrower `[32, 64, 128]` (1.1 M, 0.08 s) trains in
//! half that time but loses a fifth of Legibility Diffuser's successes at the paper's guidance
//! (`paper/experiments.md`). The default schedule, 10 000 steps at a peak learning rate of
//! 3e-4, reaches a lower validation loss than Diffusion Policy's 1e-4 did in 20 000 steps, in
//! under half the time (`legible bench training`, README "Training time").

use super::{Problems, ScoreSettings};

/// Network, schedule and optimization settings of the goal-conditioned diffusion policy.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainingSettings {
    /// Channel widths of the U-Net's levels, top down (Diffusion Policy's `down_dims`).
    pub down_dims: Vec<usize>,
    /// Temporal kernel size of every convolution block.
    pub kernel_size: usize,
    /// GroupNorm groups inside the residual blocks (the final block keeps 8, as upstream).
    pub n_groups: usize,
    /// Width of the diffusion-step embedding (`diffusion_step_embed_dim`).
    pub diffusion_step_embed_dim: usize,
    /// τ_p: actions predicted per chunk.
    pub horizon: usize,
    /// τ_s: observations the policy is conditioned on.
    pub observation_steps: usize,
    /// K: diffusion steps of the training schedule (squaredcos_cap_v2 betas).
    pub diffusion_steps: usize,
    /// p_uncond: probability that a training sample's goal is replaced by the null token.
    pub p_uncond: f64,
    /// What one p_uncond draw drops: each sample's goal on its own (ours), or the whole
    /// batch's at once (the authors' `compute_loss`, branch RAL).
    pub null_token_per: NullTokenPer,
    /// Training windows per optimizer step.
    pub batch_size: usize,
    /// Optimizer steps in total.
    pub steps: usize,
    /// Peak AdamW learning rate, reached after the warm-up.
    pub learning_rate: f64,
    pub weight_decay: f64,
    /// AdamW's β₁, β₂.
    pub adam_betas: [f64; 2],
    /// Linear warm-up steps before the cosine decay.
    pub warmup_steps: usize,
    /// EMA decay warm-up exponent: decay = 1 − (1 + step)^(−power).
    pub ema_power: f64,
    /// The EMA decay never exceeds this.
    pub ema_max_decay: f64,
    /// Share of the demos held out for the validation loss.
    pub validation_fraction: f64,
    /// Validation loss every this many steps (and at the end).
    pub validation_every: usize,
    /// Checkpoint every this many steps (and at the end).
    pub checkpoint_every: usize,
    /// Seed of the weight initialization, the split and every batch, noise and mask.
    pub seed: u64,
    /// `"auto"` (CUDA where available), `"cpu"` or `"cuda"`.
    pub device: String,
}

/// The unit of classifier-free guidance's goal dropout (`null_token_per = "sample" | "batch"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NullTokenPer {
    Sample,
    Batch,
}

impl Default for TrainingSettings {
    fn default() -> Self {
        Self {
            down_dims: vec![64, 128, 256],
            kernel_size: 5,
            n_groups: 8,
            diffusion_step_embed_dim: 64,
            horizon: 16,
            observation_steps: 2,
            diffusion_steps: 100,
            p_uncond: 0.2,
            null_token_per: NullTokenPer::Sample,
            batch_size: 128,
            steps: 10_000,
            learning_rate: 3e-4,
            weight_decay: 1e-6,
            adam_betas: [0.95, 0.999],
            warmup_steps: 500,
            ema_power: 0.75,
            ema_max_decay: 0.9999,
            validation_fraction: 0.1,
            validation_every: 500,
            checkpoint_every: 1000,
            seed: 0,
            device: "auto".into(),
        }
    }
}

impl TrainingSettings {
    /// τ_a comes from `[score]`: the policy executes `score.action_steps` actions per chunk.
    pub fn validate(&self, score: &ScoreSettings, problems: &mut Problems) {
        if self.down_dims.is_empty() || self.down_dims.contains(&0) {
            problems.invalid("down_dims", "must list at least one positive width");
        } else {
            if self
                .down_dims
                .iter()
                .any(|width| !width.is_multiple_of(self.n_groups.max(1)))
            {
                problems.invalid(
                    "down_dims",
                    format!(
                        "every width must be a multiple of n_groups = {}",
                        self.n_groups
                    ),
                );
            }
            if !self.down_dims[0].is_multiple_of(8) {
                problems.invalid(
                    "down_dims",
                    "the first width must be a multiple of 8 (the final block's GroupNorm)",
                );
            }
            let factor = 1usize << (self.down_dims.len() - 1);
            if !self.horizon.is_multiple_of(factor) {
                problems.invalid(
                    "horizon",
                    format!(
                        "must be a multiple of {factor}: the U-Net halves it {} times",
                        self.down_dims.len() - 1
                    ),
                );
            }
        }
        if self.kernel_size.is_multiple_of(2) {
            problems.invalid("kernel_size", "must be odd (same padding)");
        }
        if self.n_groups == 0 {
            problems.invalid("n_groups", "must be at least 1");
        }
        if self.diffusion_step_embed_dim < 4 || !self.diffusion_step_embed_dim.is_multiple_of(2) {
            problems.invalid("diffusion_step_embed_dim", "must be even and at least 4");
        }
        if self.observation_steps == 0 {
            problems.invalid("observation_steps", "must be at least 1");
        }
        if self.observation_steps + score.action_steps > self.horizon + 1 {
            problems.invalid(
                "horizon",
                format!(
                    "must hold τ_s − 1 + τ_a = {} steps (observation_steps − 1 + score.action_steps)",
                    self.observation_steps + score.action_steps - 1
                ),
            );
        }
        if self.diffusion_steps < 2 {
            problems.invalid("diffusion_steps", "must be at least 2");
        }
        if !(0.0..1.0).contains(&self.p_uncond) {
            problems.invalid(
                "p_uncond",
                format!("must be in [0, 1), got {}", self.p_uncond),
            );
        }
        for (key, value) in [
            ("batch_size", self.batch_size),
            ("steps", self.steps),
            ("validation_every", self.validation_every),
            ("checkpoint_every", self.checkpoint_every),
        ] {
            if value == 0 {
                problems.invalid(key, "must be at least 1");
            }
        }
        problems.positive("learning_rate", self.learning_rate);
        problems.non_negative("weight_decay", self.weight_decay);
        if !self.adam_betas.iter().all(|beta| (0.0..1.0).contains(beta)) {
            problems.invalid(
                "adam_betas",
                format!("both must be in [0, 1), got {:?}", self.adam_betas),
            );
        }
        problems.positive("ema_power", self.ema_power);
        if !(0.0..1.0).contains(&self.ema_max_decay) {
            problems.invalid("ema_max_decay", "must be in [0, 1)");
        }
        if !(0.0..0.9).contains(&self.validation_fraction) {
            problems.invalid("validation_fraction", "must be in [0, 0.9)");
        }
        if !["auto", "cpu", "cuda"].contains(&self.device.as_str()) {
            problems.invalid(
                "device",
                format!(
                    "must be \"auto\", \"cpu\" or \"cuda\", got {:?}",
                    self.device
                ),
            );
        }
    }
}
