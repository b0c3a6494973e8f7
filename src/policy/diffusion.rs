//! Legibility Diffuser and Diffusion Policy: one trained network, guided sampling (the paper's
//! Eq. 6, typo corrected: ε̄ = (1 + w_t) ε(g*) − α w_t ε(g⁻) − (1 − α) w_t ε(∅)) with the weight
//! decayed once per executed chunk (Eq. 7: w_t = γ w_{t−τ_a}, w_0 = w). w = 0 is Diffusion
//! Policy: one conditioning, no wasted passes.

use rand_chacha::ChaCha8Rng;

use super::{ACTION_DIM, Goals, OBSERVATION_DIM, Policy};
use crate::diffusion::guidance::Noise;
use crate::diffusion::{Guidance, Sampler, TrainedModel};
use crate::engine::EngineError;

/// w, α, γ of the paper (Eq. 6, 7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GuidanceSchedule {
    pub w: f64,
    pub alpha: f64,
    pub gamma: f64,
}

/// A trained model sampled with guidance; the weight decays chunk by chunk.
pub struct GuidedDiffusion<'a> {
    name: String,
    model: &'a TrainedModel,
    schedule: GuidanceSchedule,
    sampler: Sampler,
    /// w_t of the next chunk.
    weight: f64,
    /// One generator per environment: an episode's chunks do not depend on its batch mates.
    rngs: Vec<ChaCha8Rng>,
}

impl<'a> GuidedDiffusion<'a> {
    /// `rngs`: one generator per environment of the batch it will act for.
    pub fn new(
        name: &str,
        model: &'a TrainedModel,
        schedule: GuidanceSchedule,
        sampler: Sampler,
        rngs: Vec<ChaCha8Rng>,
    ) -> Self {
        Self {
            name: name.to_string(),
            model,
            schedule,
            sampler,
            weight: schedule.w,
            rngs,
        }
    }
}

impl Policy for GuidedDiffusion<'_> {
    fn name(&self) -> &str {
        &self.name
    }

    fn observation_steps(&self) -> usize {
        self.model.observation_steps()
    }

    fn act(
        &mut self,
        observations: &[Vec<[f64; OBSERVATION_DIM]>],
        goals: &Goals<'_>,
    ) -> Result<Vec<Vec<[f64; ACTION_DIM]>>, EngineError> {
        let torch = |error: crate::diffusion::DiffusionError| EngineError::Torch(error.to_string());
        let flat: Vec<f64> = observations.iter().flatten().flatten().copied().collect();
        let target: Vec<f64> = goals.target.iter().flatten().copied().collect();
        let opposing: Vec<f64> = goals.opposing.iter().flatten().copied().collect();
        let guidance = Guidance {
            weight: self.weight,
            alpha: self.schedule.alpha,
        };
        let chunk = self
            .model
            .sample(
                &flat,
                &target,
                Some(&opposing),
                guidance,
                self.sampler,
                Noise::PerRow(&mut self.rngs),
            )
            .map_err(torch)?;
        // Eq. 7: decay once per executed chunk.
        self.weight *= self.schedule.gamma;
        let (steps, executed) = (self.model.observation_steps(), self.model.action_steps());
        Ok((0..chunk.batch)
            .map(|b| {
                chunk
                    .executed(b, steps, executed)
                    .into_iter()
                    .map(|action| std::array::from_fn(|i| action[i]))
                    .collect()
            })
            .collect())
    }

    fn settings(&self) -> serde_json::Value {
        let sampler = match self.sampler {
            Sampler::Ddpm => serde_json::json!({ "sampler": "ddpm" }),
            Sampler::Ddim { steps } => serde_json::json!({ "sampler": "ddim", "steps": steps }),
        };
        serde_json::json!({
            "w": self.schedule.w,
            "alpha": self.schedule.alpha,
            "gamma": self.schedule.gamma,
            "scheduler": sampler,
            "diffusion_steps": self.model.meta().training.diffusion_steps,
        })
    }
}
