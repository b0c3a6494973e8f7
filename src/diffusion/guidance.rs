//! Guided sampling of an action chunk: Legibility Diffuser's "g* and not g⁻" composition (the
//! paper's Eq. 6, whose second term prints ε(g*) where ε(g⁻) is meant), at every denoising step k:
//!
//! ```text
//! ε̄ = (1 + w) ε(g*) − α w ε(g⁻) − (1 − α) w ε(∅)
//! ```
//!
//! The conditionings whose coefficient is not zero go through the network as one batch
//! ([g* rows; g⁻ rows; ∅ rows], 3B when w ≠ 0 and 0 < α < 1); with w = 0 only ε(g*) is computed
//! (B rows): that is Diffusion Policy. w is constant over the denoising steps of a chunk; its
//! decay w ← γ w after each executed chunk (Eq. 7) belongs to the caller.
//!
//! ∅ is the null the network was trained with (the goal part of the condition zero in
//! normalized space, `NullGoal::Training`), or, as the authors' kitchen runner passes it
//! (`torch.zeros_like(goal)` through the normalizer), a goal of raw zeros (`NullGoal::RawZeros`).

use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::network::Network;
use super::schedule::{NoiseSchedule, Sampler};
use crate::learning::data::global_condition;
use crate::learning::error::LearningError;
use crate::learning::random::gaussian;

/// Anything that predicts the noise of a noisy chunk: the network, or a test's stub.
pub trait NoisePredictor {
    /// D_a, the width of a chunk's rows.
    fn action_dim(&self) -> i64;
    /// sample (N, τ_p, D_a), diffusion steps (N,) int64, global condition (N, C) → ε̂ (N, τ_p, D_a).
    fn predict_noise(&self, sample: &Tensor, steps: &Tensor, global_cond: &Tensor) -> Tensor;
}

impl NoisePredictor for Network {
    fn action_dim(&self) -> i64 {
        self.config().input_dim
    }

    fn predict_noise(&self, sample: &Tensor, steps: &Tensor, global_cond: &Tensor) -> Tensor {
        self.forward(sample, steps, global_cond)
    }
}

/// w, α and ∅ of Eq. 6 for one chunk.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Guidance {
    /// w_t, the guidance weight of this chunk.
    pub weight: f64,
    /// α, the share of the negative guidance that goes to g⁻ rather than ∅.
    pub alpha: f64,
    /// What ε(∅) is conditioned on.
    pub null: NullGoal,
}

/// The goal of Eq. 6's ε(∅) (`guidance.null = "training" | "raw-zeros"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NullGoal {
    /// The null token of training: the condition's goal part zero in normalized space.
    #[default]
    Training,
    /// A goal of zeros in raw units, normalized like any goal (the authors' kitchen runner's
    /// `torch.zeros_like(goal)`): an "empty goal" the network never saw as ∅.
    RawZeros,
}

impl NullGoal {
    pub fn is_default(&self) -> bool {
        *self == NullGoal::default()
    }

    /// The setting's name in a study file.
    pub fn name(&self) -> &'static str {
        match self {
            NullGoal::Training => "training",
            NullGoal::RawZeros => "raw-zeros",
        }
    }
}

impl Guidance {
    /// w = 0: Diffusion Policy, ε(g*) alone.
    pub const NONE: Guidance = Guidance {
        weight: 0.0,
        alpha: 1.0,
        null: NullGoal::Training,
    };

    /// The coefficients of ε(g*), ε(g⁻), ε(∅).
    pub fn coefficients(&self) -> [f64; 3] {
        let (w, alpha) = (self.weight, self.alpha);
        [1.0 + w, -(alpha * w), -((1.0 - alpha) * w)]
    }

    /// The terms the sampler computes, in batch order, with their coefficients: ε(g*) always,
    /// ε(g⁻) and ε(∅) only where their coefficient is not zero (so with w = 0, ε(g*) alone).
    pub fn weighted_terms(&self) -> Vec<(Term, f64)> {
        let [target, opposing, null] = self.coefficients();
        let mut terms = vec![(Term::Target, target)];
        if opposing != 0.0 {
            terms.push((Term::Opposing, opposing));
        }
        if null != 0.0 {
            terms.push((Term::Null, null));
        }
        terms
    }
}

/// A conditioning of Eq. 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    /// The target goal g*.
    Target,
    /// The opposing goal g⁻.
    Opposing,
    /// The null token ∅.
    Null,
}

/// The normalized conditioning of B chunks.
#[derive(Debug)]
pub struct Conditioning<'a> {
    /// (B, τ_s, D_o) normalized observations.
    pub observations: &'a Tensor,
    /// (B, D_o) normalized target goals g*.
    pub target: &'a Tensor,
    /// (B, D_o) normalized opposing goals g⁻; needed when α w ≠ 0.
    pub opposing: Option<&'a Tensor>,
    /// (B, D_o) the normalized goals of ε(∅) under [`NullGoal::RawZeros`]; needed when
    /// (1 − α) w ≠ 0 there.
    pub null: Option<&'a Tensor>,
}

impl Conditioning<'_> {
    fn batch(&self) -> i64 {
        self.observations.size()[0]
    }

    /// The global conditions of [`Guidance::weighted_terms`], stacked, and their coefficients.
    fn stacked(&self, guidance: Guidance) -> Result<(Tensor, Vec<f64>), LearningError> {
        let mut conditions = Vec::new();
        let mut coefficients = Vec::new();
        for (term, coefficient) in guidance.weighted_terms() {
            let goals = match term {
                Term::Target => Some(self.target),
                Term::Opposing => Some(self.opposing.ok_or_else(|| {
                    LearningError::Input(format!(
                        "guidance w = {}, α = {} needs the opposing goals g⁻",
                        guidance.weight, guidance.alpha
                    ))
                })?),
                Term::Null => match guidance.null {
                    NullGoal::Training => None,
                    NullGoal::RawZeros => Some(self.null.ok_or_else(|| {
                        LearningError::Input(format!(
                            "guidance w = {}, α = {} with the raw-zeros null needs its goals",
                            guidance.weight, guidance.alpha
                        ))
                    })?),
                },
            };
            conditions.push(global_condition(self.observations, goals));
            coefficients.push(coefficient);
        }
        Ok((Tensor::cat(&conditions, 0), coefficients))
    }
}

/// ε̄ for the noisy chunks `sample` (B, τ_p, D_a) at diffusion step `k`: one network call of
/// B rows per conditioning with a non-zero coefficient, all in one batch.
pub fn guided_noise(
    model: &impl NoisePredictor,
    sample: &Tensor,
    k: usize,
    conditioning: &Conditioning<'_>,
    guidance: Guidance,
) -> Result<Tensor, LearningError> {
    let (conditions, coefficients) = conditioning.stacked(guidance)?;
    Ok(combine(model, sample, k, &conditions, &coefficients))
}

fn combine(
    model: &impl NoisePredictor,
    sample: &Tensor,
    k: usize,
    conditions: &Tensor,
    coefficients: &[f64],
) -> Tensor {
    let terms = coefficients.len() as i64;
    let rows = conditions.size()[0];
    let samples = if terms == 1 {
        sample.shallow_clone()
    } else {
        sample.repeat([terms, 1, 1])
    };
    let steps = Tensor::full([rows], k as i64, (Kind::Int64, sample.device()));
    let noise = model.predict_noise(&samples, &steps, conditions);
    if terms == 1 && coefficients[0] == 1.0 {
        return noise;
    }
    let parts = noise.chunk(terms, 0);
    let mut total = &parts[0] * coefficients[0];
    for (part, &coefficient) in parts.iter().zip(coefficients).skip(1) {
        total += part * coefficient;
    }
    total
}

/// Where a chunk's initial and per-step noise comes from.
#[derive(Debug)]
pub enum Noise<'a> {
    /// One generator for the whole batch, drawn row-major.
    Shared(&'a mut ChaCha8Rng),
    /// One generator per row (environment): each row's noise, and so its chunk, does not
    /// depend on which other rows share the batch.
    PerRow(&'a mut [ChaCha8Rng]),
}

impl Noise<'_> {
    fn draw(&mut self, shape: &[i64; 3], kind: Kind, device: tch::Device) -> Tensor {
        match self {
            Noise::Shared(rng) => gaussian(rng, shape, kind, device),
            Noise::PerRow(rngs) => {
                let rows: Vec<Tensor> = rngs
                    .iter_mut()
                    .map(|rng| gaussian(rng, &shape[1..], kind, device))
                    .collect();
                Tensor::stack(&rows, 0)
            }
        }
    }
}

/// Samples B normalized chunks (B, τ_p, D_a) by the reverse process of `sampler`, guided by
/// `guidance` at every step, with the initial and per-step noise from `noise`.
pub fn sample_chunk(
    model: &impl NoisePredictor,
    schedule: &NoiseSchedule,
    sampler: Sampler,
    horizon: i64,
    conditioning: &Conditioning<'_>,
    guidance: Guidance,
    mut noise: Noise<'_>,
) -> Result<Tensor, LearningError> {
    let batch = conditioning.batch();
    if let Noise::PerRow(rngs) = &noise
        && rngs.len() as i64 != batch
    {
        return Err(LearningError::Input(format!(
            "{} noise generators for a batch of {batch}",
            rngs.len()
        )));
    }
    let (conditions, coefficients) = conditioning.stacked(guidance)?;
    let shape = [batch, horizon, model.action_dim()];
    let (kind, device) = (
        conditioning.observations.kind(),
        conditioning.observations.device(),
    );
    tch::no_grad(|| {
        let mut x = noise.draw(&shape, kind, device);
        for (k, previous) in sampler.timesteps(schedule) {
            let epsilon = combine(model, &x, k, &conditions, &coefficients);
            x = sampler.step(schedule, &x, &epsilon, (k, previous), || {
                noise.draw(&shape, kind, device)
            });
        }
        Ok(x)
    })
}
