//! A trained policy network loaded from a checkpoint, for rollouts: raw observations and goals
//! in, raw action chunks out (normalization inside).

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, Tensor};

use super::checkpoint::CheckpointMeta;
use super::guidance::{Conditioning, Guidance, Noise, NullGoal, sample_chunk};
use super::network::Network;
use super::schedule::{NoiseSchedule, Sampler};
use crate::learning::TensorFile;
use crate::learning::error::LearningError;
use crate::learning::normalizer::Normalizer;

/// The EMA weights of a checkpoint with its normalizer and schedule.
#[derive(Debug)]
pub struct TrainedModel {
    network: Network,
    normalizer: Normalizer,
    schedule: NoiseSchedule,
    meta: CheckpointMeta,
}

/// B chunks of τ_p actions of D_a, in the dataset's units, row-major (B, τ_p, D_a).
#[derive(Debug, Clone, PartialEq)]
pub struct ActionChunk {
    pub batch: usize,
    pub horizon: usize,
    pub action_dim: usize,
    pub values: Vec<f64>,
}

impl ActionChunk {
    /// Action `t` (0-based within the chunk) of chunk `b`.
    pub fn action(&self, b: usize, t: usize) -> &[f64] {
        let start = (b * self.horizon + t) * self.action_dim;
        &self.values[start..start + self.action_dim]
    }

    /// The τ_a actions a policy executes from chunk `b`: rows τ_s − 1 .. τ_s − 1 + τ_a (row
    /// τ_s − 1 is the action at the current time, the chunk starting τ_s − 1 steps back).
    pub fn executed(&self, b: usize, observation_steps: usize, action_steps: usize) -> Vec<&[f64]> {
        (observation_steps - 1..observation_steps - 1 + action_steps)
            .map(|t| self.action(b, t))
            .collect()
    }
}

impl TrainedModel {
    /// Loads the EMA weights, normalizer and settings of `path` onto `device`.
    pub fn load(path: &Path, device: Device) -> Result<Self, LearningError> {
        let file = TensorFile::open(path)?;
        let meta = super::checkpoint::read_meta(&file)?;
        let normalizer = file.normalizer(meta.observation_dim, meta.action_dim)?;
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut network = Network::new(&meta.network, device, Kind::Float, &mut rng);
        network.load(&file, "ema.")?;
        network.freeze();
        Ok(Self {
            network,
            normalizer,
            schedule: NoiseSchedule::squaredcos_cap_v2(meta.training.diffusion_steps),
            meta,
        })
    }

    /// The checkpoint's description: settings, shapes, dataset, step.
    pub fn meta(&self) -> &CheckpointMeta {
        &self.meta
    }

    pub fn normalizer(&self) -> &Normalizer {
        &self.normalizer
    }

    pub fn network(&self) -> &Network {
        &self.network
    }

    pub fn schedule(&self) -> &NoiseSchedule {
        &self.schedule
    }

    /// τ_s.
    pub fn observation_steps(&self) -> usize {
        self.meta.training.observation_steps
    }

    /// τ_p.
    pub fn horizon(&self) -> usize {
        self.meta.training.horizon
    }

    /// τ_a the model was trained for (`score.action_steps` at training time).
    pub fn action_steps(&self) -> usize {
        self.meta.action_steps
    }

    pub fn observation_dim(&self) -> usize {
        self.meta.observation_dim
    }

    pub fn action_dim(&self) -> usize {
        self.meta.action_dim
    }

    /// Samples one chunk per environment.
    ///
    /// - `observations`: (B, τ_s, D_o) row-major, raw units, oldest first;
    /// - `target_goals`: (B, D_o) g*, raw; `opposing_goals`: (B, D_o) g⁻, needed when α w ≠ 0;
    /// - `guidance`: w, α and ∅ of this chunk (w = 0: Diffusion Policy);
    /// - `noise`: the generator(s) of the initial and per-step noise: one for the batch
    ///   (`Noise::Shared`), or one per environment (`Noise::PerRow`, B generators), so that an
    ///   environment's chunk does not depend on which others share the batch.
    pub fn sample(
        &self,
        observations: &[f64],
        target_goals: &[f64],
        opposing_goals: Option<&[f64]>,
        guidance: Guidance,
        sampler: Sampler,
        noise: Noise<'_>,
    ) -> Result<ActionChunk, LearningError> {
        let (steps, dim) = (self.observation_steps(), self.observation_dim());
        let batch = observations.len() / (steps * dim).max(1);
        if batch == 0 || observations.len() != batch * steps * dim {
            return Err(LearningError::Input(format!(
                "observations hold {} values: expected B × τ_s × D_o = B × {steps} × {dim}",
                observations.len()
            )));
        }
        let goals = |values: &[f64], name: &str| -> Result<Tensor, LearningError> {
            if values.len() != batch * dim {
                return Err(LearningError::Input(format!(
                    "{name} hold {} values: expected B × D_o = {batch} × {dim}",
                    values.len()
                )));
            }
            Ok(self.to_model(&self.normalizer.goal, values, &[batch as i64, dim as i64]))
        };
        let target = goals(target_goals, "target goals")?;
        let opposing = opposing_goals
            .map(|values| goals(values, "opposing goals"))
            .transpose()?;
        let null = match guidance.null {
            NullGoal::Training => None,
            NullGoal::RawZeros => Some(goals(&vec![0.0; batch * dim], "null goals")?),
        };
        let observations = self.to_model(
            &self.normalizer.observation,
            observations,
            &[batch as i64, steps as i64, dim as i64],
        );
        let conditioning = Conditioning {
            observations: &observations,
            target: &target,
            opposing: opposing.as_ref(),
            null: null.as_ref(),
        };
        let chunk = sample_chunk(
            &self.network,
            &self.schedule,
            sampler,
            self.horizon() as i64,
            &conditioning,
            guidance,
            noise,
        )?;
        let raw = self
            .normalizer
            .action
            .unnormalize(&chunk.to_kind(Kind::Double).to_device(Device::Cpu));
        Ok(ActionChunk {
            batch,
            horizon: self.horizon(),
            action_dim: self.action_dim(),
            values: Vec::<f64>::try_from(raw.flatten(0, -1))?,
        })
    }

    /// Raw values → normalized tensor of the network's kind on its device.
    fn to_model(
        &self,
        range: &crate::learning::normalizer::MinMax,
        values: &[f64],
        shape: &[i64],
    ) -> Tensor {
        range
            .normalize(&Tensor::from_slice(values).reshape(shape))
            .to_kind(self.network.kind())
            .to_device(self.network.device())
    }
}
