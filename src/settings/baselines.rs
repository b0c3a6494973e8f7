//! `[ibc]` and `[c_bet]`: the paper's two other learned baselines (`crate::baselines`), each
//! trained by the study on the same demos as the diffusion network and run on the device that
//! `training.device` names. Defaults follow the peers' low-dimensional configurations, shrunk so
//! that each trains in about five minutes on a 2-core CPU (studies/README.md says what was
//! shrunk and why).

use super::Problems;

/// Implicit BC (Florence et al. 2021) as diffusion_policy's `IbcDfoLowdimPolicy`, with the goal
/// in the condition as the authors' goal-conditioned variant.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IbcSettings {
    /// Width of the energy MLP's hidden layers (upstream 1024).
    pub width: usize,
    /// Hidden layers (upstream 4: `dense0` .. `dense3`, then `dense4` to one logit).
    pub layers: usize,
    /// Dropout after every hidden layer while training.
    pub dropout: f64,
    /// τ_s: observations the energy is conditioned on (upstream 2).
    pub observation_steps: usize,
    /// Actions the energy scores together and a rollout executes before the next inference
    /// (upstream 1: one action a call); the energy's input is τ_s conditions and this many
    /// actions, and its samples and negatives live in that many times D_a dimensions.
    #[serde(skip_serializing_if = "is_one_step")]
    pub action_steps: usize,
    /// Uniform negatives per positive in the InfoNCE loss (upstream 1024).
    pub negatives: usize,
    pub batch_size: usize,
    pub steps: usize,
    /// Peak AdamW learning rate, after a linear warm-up, then cosine decay (upstream's).
    pub learning_rate: f64,
    pub warmup_steps: usize,
    pub weight_decay: f64,
    pub adam_betas: [f64; 2],
    /// Derivative-free inference: uniform samples per action (upstream 1024) ...
    pub samples: usize,
    /// ... scored, resampled by their softmax and perturbed this many times (upstream 5) ...
    pub iterations: usize,
    /// ... with Gaussian noise of this std in the normalized action range (upstream 0.03) ...
    pub resample_std: f64,
    /// ... multiplied by this after every resampling (1: diffusion_policy's constant std;
    /// google-research/ibc's DFO halves it, 0.5, from 0.33) ...
    #[serde(skip_serializing_if = "is_one")]
    pub resample_shrink: f64,
    /// ... and the action taken from the last pass's samples: drawn from their softmax (the
    /// authors' and upstream's default inference) or the most likely one.
    pub selection: Selection,
    /// The last pass's softmax at this temperature (1: upstream's; lower sharpens it toward
    /// `selection = "argmax"`); the passes before it at 1.
    #[serde(skip_serializing_if = "is_one")]
    pub final_temperature: f64,
    /// The previous control step's action as the first of the first pass's samples (the rest
    /// uniform), so that a draw can stay on the mode it took (issue #32); upstream draws afresh.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub warm_start: bool,
    pub checkpoint_every: usize,
    /// Seed of the weights, the batches, the negatives and the dropout.
    pub seed: u64,
}

impl Default for IbcSettings {
    fn default() -> Self {
        Self {
            width: 256,
            layers: 4,
            dropout: 0.1,
            observation_steps: 2,
            action_steps: 1,
            negatives: 128,
            batch_size: 64,
            steps: 2000,
            learning_rate: 5e-4,
            warmup_steps: 500,
            weight_decay: 1e-6,
            adam_betas: [0.95, 0.999],
            samples: 256,
            iterations: 5,
            resample_std: 0.03,
            resample_shrink: 1.0,
            selection: Selection::Sample,
            final_temperature: 1.0,
            warm_start: false,
            checkpoint_every: 500,
            seed: 0,
        }
    }
}

/// `action_steps`, `resample_shrink`, `final_temperature` and `warm_start` are left out of the
/// serialized settings at their defaults, so that the stage keys and rollout lines of runs
/// made before they existed stay as they were.
fn is_one(value: &f64) -> bool {
    *value == 1.0
}

fn is_one_step(value: &usize) -> bool {
    *value == 1
}

/// How IBC picks its action from the last pass's samples (`ibc.selection`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Selection {
    /// One draw from the samples' softmax.
    Sample,
    /// The sample of the highest energy logit.
    Argmax,
}

/// C-BeT (Cui et al. 2022) as play-to-policy's goal-conditioned Behavior Transformer: k-means
/// bins over the actions, a minGPT over the goal tokens and the observation window.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CBetSettings {
    /// k, the action bins (k-means centres).
    pub bins: usize,
    /// Lloyd iterations of the k-means fit (BeT's 50).
    pub kmeans_iterations: usize,
    /// Observations per sequence; as many goal tokens come before them.
    pub window: usize,
    pub layers: usize,
    pub heads: usize,
    /// Embedding width (a multiple of `heads`).
    pub width: usize,
    /// Dropout of the embedding, the attention and the residuals while training.
    pub dropout: f64,
    /// γ of the focal loss on the bins.
    pub focal_gamma: f64,
    /// Weight of the true bin's offset MSE.
    pub offset_loss_scale: f64,
    pub batch_size: usize,
    pub steps: usize,
    /// AdamW learning rate, constant (BeT's).
    pub learning_rate: f64,
    /// AdamW weight decay of the linear layers' weights (minGPT's groups: none elsewhere).
    pub weight_decay: f64,
    pub adam_betas: [f64; 2],
    /// The gradients' total norm is clipped to this.
    pub grad_clip: f64,
    pub checkpoint_every: usize,
    /// Seed of the k-means start, the weights, the batches and the dropout.
    pub seed: u64,
}

impl Default for CBetSettings {
    fn default() -> Self {
        Self {
            bins: 24,
            kmeans_iterations: 50,
            window: 3,
            layers: 4,
            heads: 4,
            width: 72,
            dropout: 0.1,
            focal_gamma: 2.0,
            offset_loss_scale: 1000.0,
            batch_size: 256,
            steps: 5000,
            learning_rate: 3e-4,
            weight_decay: 0.1,
            adam_betas: [0.9, 0.95],
            grad_clip: 1.0,
            checkpoint_every: 500,
            seed: 0,
        }
    }
}

/// The keys both sections share.
fn validate_optimization(
    problems: &mut Problems,
    counts: &[(&str, usize)],
    learning_rate: f64,
    weight_decay: f64,
    adam_betas: [f64; 2],
    dropout: f64,
) {
    for &(key, value) in counts {
        if value == 0 {
            problems.invalid(key, "must be at least 1");
        }
    }
    problems.positive("learning_rate", learning_rate);
    problems.non_negative("weight_decay", weight_decay);
    if !adam_betas.iter().all(|beta| (0.0..1.0).contains(beta)) {
        problems.invalid(
            "adam_betas",
            format!("both must be in [0, 1), got {adam_betas:?}"),
        );
    }
    if !(0.0..1.0).contains(&dropout) {
        problems.invalid("dropout", format!("must be in [0, 1), got {dropout}"));
    }
}

impl IbcSettings {
    pub fn validate(&self, problems: &mut Problems) {
        validate_optimization(
            problems,
            &[
                ("width", self.width),
                ("layers", self.layers),
                ("observation_steps", self.observation_steps),
                ("action_steps", self.action_steps),
                ("negatives", self.negatives),
                ("batch_size", self.batch_size),
                ("steps", self.steps),
                ("samples", self.samples),
                ("iterations", self.iterations),
                ("checkpoint_every", self.checkpoint_every),
            ],
            self.learning_rate,
            self.weight_decay,
            self.adam_betas,
            self.dropout,
        );
        problems.non_negative("resample_std", self.resample_std);
        problems.positive("resample_shrink", self.resample_shrink);
        problems.positive("final_temperature", self.final_temperature);
    }
}

impl CBetSettings {
    pub fn validate(&self, problems: &mut Problems) {
        validate_optimization(
            problems,
            &[
                ("bins", self.bins),
                ("kmeans_iterations", self.kmeans_iterations),
                ("window", self.window),
                ("layers", self.layers),
                ("heads", self.heads),
                ("width", self.width),
                ("batch_size", self.batch_size),
                ("steps", self.steps),
                ("checkpoint_every", self.checkpoint_every),
            ],
            self.learning_rate,
            self.weight_decay,
            self.adam_betas,
            self.dropout,
        );
        if self.heads > 0 && !self.width.is_multiple_of(self.heads) {
            problems.invalid(
                "width",
                format!("must be a multiple of heads = {}", self.heads),
            );
        }
        problems.non_negative("focal_gamma", self.focal_gamma);
        problems.non_negative("offset_loss_scale", self.offset_loss_scale);
        problems.positive("grad_clip", self.grad_clip);
    }
}
