//! Legibility Diffuser and Diffusion Policy: one trained network, guided sampling (the paper's
//! Eq. 6, typo corrected: ε̄ = (1 + w_t) ε(g*) − α w_t ε(g⁻) − (1 − α) w_t ε(∅)) with the weight
//! decayed once per executed chunk (Eq. 7: w_t = γ w_{t−τ_a}, w_0 = w). w = 0 is Diffusion
//! Policy: one conditioning, no wasted passes. The network as a learned method ([`DIFFUSION`]):
//! section `[training]`, stage `train`, `checkpoint.safetensors`, its two arms.

use std::path::Path;

use indicatif::ProgressBar;

use rand_chacha::ChaCha8Rng;

use super::method::{
    LearnedMethod, MethodError, TrainedMethod, check_observation_dim, differences,
};
use super::{Goals, Policy, PolicyError};
use crate::arms::{Arm, DIFFUSION_POLICY, LEGIBILITY_DIFFUSER, LEGIBILITY_DIFFUSER_TUNED};
use crate::diffusion::guidance::Noise;
use crate::diffusion::{DdimClip, Guidance, NullGoal, Sampler, TrainedModel};
use crate::engine::{Action, Dataset};
use crate::learning::{TrainOptions, TrainingReport};
use crate::settings::Study;

/// w, α, γ of the paper (Eq. 6, 7), and the goal of its ε(∅).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GuidanceSchedule {
    pub w: f64,
    pub alpha: f64,
    pub gamma: f64,
    #[serde(skip_serializing_if = "NullGoal::is_default")]
    pub null: NullGoal,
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
        observations: &[Vec<Vec<f64>>],
        goals: &Goals<'_>,
    ) -> Result<Vec<Vec<Action>>, PolicyError> {
        let flat: Vec<f64> = observations.iter().flatten().flatten().copied().collect();
        let target: Vec<f64> = goals.target.iter().flatten().copied().collect();
        let opposing: Vec<f64> = goals.opposing.iter().flatten().copied().collect();
        let guidance = Guidance {
            weight: self.weight,
            alpha: self.schedule.alpha,
            null: self.schedule.null,
        };
        let chunk = self.model.sample(
            &flat,
            &target,
            Some(&opposing),
            guidance,
            self.sampler,
            Noise::PerRow(&mut self.rngs),
        )?;
        // Eq. 7: decay once per executed chunk.
        self.weight *= self.schedule.gamma;
        let (steps, executed) = (self.model.observation_steps(), self.model.action_steps());
        Ok((0..chunk.batch)
            .map(|b| {
                chunk
                    .executed(b, steps, executed)
                    .into_iter()
                    .map(<[f64]>::to_vec)
                    .collect()
            })
            .collect())
    }

    fn settings(&self) -> serde_json::Value {
        // Keys at their defaults (η 0, raw ε, the training null) are left out, as runs made
        // before they existed wrote these settings.
        let sampler = match self.sampler {
            Sampler::Ddpm => serde_json::json!({ "sampler": "ddpm" }),
            Sampler::Ddim { steps, eta, clip } => {
                let mut sampler = serde_json::json!({ "sampler": "ddim", "steps": steps });
                if eta != 0.0 {
                    sampler["eta"] = eta.into();
                }
                if !clip.is_default() {
                    sampler["clip"] = clip.name().into();
                }
                sampler
            }
        };
        let mut settings = serde_json::json!({
            "w": self.schedule.w,
            "alpha": self.schedule.alpha,
            "gamma": self.schedule.gamma,
            "scheduler": sampler,
            "diffusion_steps": self.model.meta().training.diffusion_steps,
        });
        if !self.schedule.null.is_default() {
            settings["null"] = self.schedule.null.name().into();
        }
        settings
    }
}

/// A learned arm: the trained network sampled with one guidance schedule and sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnedArm<'a> {
    /// The `arm` field of its episodes.
    pub name: &'a str,
    pub schedule: GuidanceSchedule,
    pub sampler: Sampler,
}

impl<'a> LearnedArm<'a> {
    /// `arm` as `study` runs it: unguided (Diffusion Policy) is w = 0 (one conditioning, no
    /// decay), guided the study's `[guidance]`.
    pub fn of_study(study: &Study, arm: &'a Arm) -> Self {
        let guidance = &study.guidance;
        let guided = DIFFUSION.guided(arm.name) == Some(true);
        let schedule = if guided {
            GuidanceSchedule {
                w: guidance.w,
                alpha: guidance.alpha,
                gamma: guidance.gamma,
                null: guidance.null,
            }
        } else {
            GuidanceSchedule {
                w: 0.0,
                alpha: guidance.alpha,
                gamma: 1.0,
                null: guidance.null,
            }
        };
        Self {
            name: arm.name,
            schedule,
            sampler: sampler_of(guidance.ddim_steps, guidance.ddim_eta, guidance.ddim_clip),
        }
    }
}

/// The sampler of `ddim_steps` (0: DDPM over every training step; k: DDIM with k steps, η
/// `eta` and the clipping `clip`).
pub fn sampler_of(ddim_steps: usize, eta: f64, clip: DdimClip) -> Sampler {
    match ddim_steps {
        0 => Sampler::Ddpm,
        steps => Sampler::Ddim { steps, eta, clip },
    }
}

/// The goal-conditioned diffusion network of Legibility Diffuser and Diffusion Policy.
pub struct Diffusion;

/// The diffusion method.
pub static DIFFUSION: Diffusion = Diffusion;

impl LearnedMethod for Diffusion {
    fn name(&self) -> &'static str {
        "diffusion"
    }

    fn section(&self) -> &'static str {
        "training"
    }

    fn stage(&self) -> &'static str {
        "train"
    }

    fn arms(&self) -> &'static [&'static str] {
        &[
            DIFFUSION_POLICY,
            LEGIBILITY_DIFFUSER,
            LEGIBILITY_DIFFUSER_TUNED,
        ]
    }

    fn guided(&self, arm: &str) -> Option<bool> {
        Some(matches!(
            arm,
            LEGIBILITY_DIFFUSER | LEGIBILITY_DIFFUSER_TUNED
        ))
    }

    /// A tiny network trained for 20 steps, sampled with 10 DDIM steps.
    fn quick(&self, study: &mut Study) {
        let training = &mut study.training;
        training.steps = 20;
        training.batch_size = 16;
        training.down_dims = vec![16, 32, 64];
        training.diffusion_step_embed_dim = 16;
        training.warmup_steps = 2;
        training.validation_every = 10;
        training.checkpoint_every = 10;
        study.guidance.ddim_steps = 10;
    }

    fn checkpoint_file(&self) -> &'static str {
        crate::diffusion::checkpoint::FILE_NAME
    }

    fn training_settings(&self, study: &Study) -> serde_json::Value {
        serde_json::json!([study.training, study.score.action_steps])
    }

    fn train(
        &self,
        study: &Study,
        dataset: &Dataset,
        dataset_path: &Path,
        out: &Path,
        options: TrainOptions,
        progress: &ProgressBar,
    ) -> Result<TrainingReport, MethodError> {
        Ok(crate::diffusion::train(
            study,
            dataset,
            dataset_path,
            out,
            options,
            progress,
        )?)
    }

    fn load(
        &self,
        study: &Study,
        checkpoint: &Path,
        observation_dim: usize,
    ) -> Result<Box<dyn TrainedMethod>, MethodError> {
        let device = crate::learning::resume::device(&study.training.device)?;
        let model = TrainedModel::load(checkpoint, device)?;
        check_observation_dim(checkpoint, model.observation_dim(), observation_dim)?;
        Ok(Box::new(model))
    }
}

impl TrainedMethod for TrainedModel {
    fn observation_dim(&self) -> usize {
        TrainedModel::observation_dim(self)
    }

    fn differences(&self, study: &Study) -> Vec<String> {
        let json = |settings| serde_json::to_value(settings).expect("settings serialize");
        differences(
            "training",
            &json(&self.meta().training),
            &json(&study.training),
            &["device"],
        )
    }

    fn policy<'a>(
        &'a self,
        arm: &Arm,
        study: &Study,
        rngs: Vec<ChaCha8Rng>,
    ) -> Box<dyn Policy + 'a> {
        let learned = LearnedArm::of_study(study, arm);
        Box::new(GuidedDiffusion::new(
            learned.name,
            self,
            learned.schedule,
            learned.sampler,
            rngs,
        ))
    }
}
