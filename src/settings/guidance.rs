//! `[guidance]`: how Legibility Diffuser samples (the paper's Eq. 6 and 7).

use super::Problems;
use crate::diffusion::{DdimClip, NullGoal};

/// w, α, γ and the sampler of the `legibility-diffuser` arm; `diffusion-policy` is the same
/// network with w = 0.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceSettings {
    /// w_0, the guidance weight of the first chunk (the paper's sim setting: 7.5).
    pub w: f64,
    /// α: the share of the negative guidance that goes to g⁻ rather than ∅ (1.0).
    pub alpha: f64,
    /// γ: w decays by this factor after each executed chunk of τ_a actions (0.5).
    pub gamma: f64,
    /// 0: DDPM over all the training steps; otherwise DDIM with this many steps.
    pub ddim_steps: usize,
    /// DDIM's η ∈ [0, 1]: 0 deterministic (Diffusion Policy's), 1 DDPM's variance.
    #[serde(skip_serializing_if = "is_zero")]
    pub ddim_eta: f64,
    /// DDIM's x̂_0 clipping: `"raw-epsilon"` (diffusers', Diffusion Policy's),
    /// `"rederived-epsilon"` (ε re-derived from the clipped x̂_0) or `"off"`.
    #[serde(skip_serializing_if = "DdimClip::is_default")]
    pub ddim_clip: DdimClip,
    /// The goal of ε(∅): `"training"` (the null token the network was trained with) or
    /// `"raw-zeros"` (the authors' kitchen runner: raw zeros through the normalizer).
    #[serde(skip_serializing_if = "NullGoal::is_default")]
    pub null: NullGoal,
}

/// The three keys after `ddim_steps` are left out of the serialized settings at their
/// defaults, so that the stage keys of runs made before they existed stay valid.
fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

impl Default for GuidanceSettings {
    fn default() -> Self {
        Self {
            w: 7.5,
            alpha: 1.0,
            gamma: 0.5,
            ddim_steps: 0,
            ddim_eta: 0.0,
            ddim_clip: DdimClip::RawEpsilon,
            null: NullGoal::Training,
        }
    }
}

impl GuidanceSettings {
    /// The settings as a rollout's stage key holds them: DDPM (`ddim_steps` 0) reads neither
    /// DDIM's η nor its clipping, so there they are keyed at their defaults (a study may set
    /// them for its sweep's DDIM without rerunning its DDPM rollouts).
    pub fn keyed(&self) -> Self {
        match self.ddim_steps {
            0 => Self {
                ddim_eta: 0.0,
                ddim_clip: DdimClip::default(),
                ..self.clone()
            },
            _ => self.clone(),
        }
    }

    /// `diffusion_steps`: the network's (`training.diffusion_steps`), which DDIM cannot exceed.
    pub fn validate(&self, diffusion_steps: usize, problems: &mut Problems) {
        check_w_alpha_gamma(problems, self.w, self.alpha, self.gamma);
        check_ddim_steps(problems, "ddim_steps", self.ddim_steps, diffusion_steps);
        check_unit_interval(problems, "ddim_eta", self.ddim_eta);
    }
}

/// 0 (DDPM) or 1 ..= `diffusion_steps` (DDIM skips steps; it cannot take more than there are).
pub(super) fn check_ddim_steps(
    problems: &mut Problems,
    key: &str,
    ddim_steps: usize,
    diffusion_steps: usize,
) {
    if ddim_steps > diffusion_steps {
        problems.invalid(
            key,
            format!(
                "must be 0 (DDPM) or 1 ..= training.diffusion_steps ({diffusion_steps}), got \
                 {ddim_steps}"
            ),
        );
    }
}

/// The keys `w`, `alpha`, `gamma` of one guidance setting in the table `problems` names
/// (`[guidance]`, a kitchen difficulty, its tuned row).
pub fn check_w_alpha_gamma(problems: &mut Problems, w: f64, alpha: f64, gamma: f64) {
    check_weight(problems, "w", w);
    check_unit_interval(problems, "alpha", alpha);
    check_gamma(problems, "gamma", gamma);
}

/// w ≥ 0 (Eq. 6).
pub fn check_weight(problems: &mut Problems, key: &str, w: f64) {
    problems.non_negative(key, w);
}

/// A share in [0, 1]: α (Eq. 6), DDIM's η.
pub fn check_unit_interval(problems: &mut Problems, key: &str, value: f64) {
    if !(0.0..=1.0).contains(&value) {
        problems.invalid(key, format!("must lie in [0, 1], got {value}"));
    }
}

/// γ ∈ (0, 1] (Eq. 7).
pub fn check_gamma(problems: &mut Problems, key: &str, gamma: f64) {
    if !(gamma > 0.0 && gamma <= 1.0) {
        problems.invalid(key, format!("must lie in (0, 1], got {gamma}"));
    }
}
