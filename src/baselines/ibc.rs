//! Implicit BC (Florence et al. 2021) as diffusion_policy's `IbcDfoLowdimPolicy`, goal-conditioned
//! as the authors' `ibc_dfo_lowdim_goal_policy.py`: an energy MLP over the condition
//! `[s_1..s_τs, g × τ_s]` (the diffusion network's layout, `learning::data::global_condition`)
//! and one action (`action_steps` K > 1: the next K actions, flattened to K·D_a, executed
//! together), trained with InfoNCE against uniform negatives, sampled by derivative-free
//! optimization. Everything is in the normalized ranges ([−1, 1] per dimension).
//!
//! ```text
//! E(c, a) = dense_L(drop(relu(dense_{L−1}( … drop(relu(dense_0([c, a]))) … ))))   (a logit)
//! loss = −log softmax_j(E(c, a_j))_0,  a_0 = a* + N(0, (10⁻⁴)²),  a_1..a_N ~ U[−1, 1]^D_a
//! inference: a ~ U[−1, 1]^(M × D_a) (`warm_start`: a_0 = the previous step's action);
//!            repeat: p = softmax(E(c, a)) (the last pass: softmax(E / T), T = `final_temperature`);
//!            (not last) a ← a[multinomial(p, M)] + N(0, σ_i²), σ_i = σ · shrink^i
//!            finally one draw of multinomial(p) (`selection = "sample"`), or argmax p
//! ```

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor, nn};

use super::train::{Dims, Optimization};
use crate::learning::LearningError;
use crate::learning::checkpoint::TensorFile;
use crate::learning::data::{WindowShape, Windows, global_condition, global_condition_dim};
use crate::learning::layers::Linear;
use crate::learning::random::{self, gaussian, multinomial};
use crate::settings::{IbcSettings, Selection, Study};

/// Std of the noise added to the positive action (upstream's).
pub const POSITIVE_NOISE: f64 = 1e-4;

/// The energy MLP (`dense0` .. `dense<layers>`).
#[derive(Debug)]
pub struct EnergyMlp {
    hidden: Vec<Linear>,
    output: Linear,
    dropout: f64,
    /// Its input width: the condition's and the K actions' (D_a each).
    inputs: i64,
}

impl EnergyMlp {
    /// `inputs` = condition width + D_a.
    pub fn new(
        path: &nn::Path,
        inputs: i64,
        width: i64,
        layers: usize,
        dropout: f64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let hidden = (0..layers)
            .map(|i| {
                let from = if i == 0 { inputs } else { width };
                Linear::new(&(path / format!("dense{i}")), from, width, rng)
            })
            .collect();
        let output = Linear::new(&(path / format!("dense{layers}")), width, 1, rng);
        Self {
            hidden,
            output,
            dropout,
            inputs,
        }
    }

    /// condition (B, C), actions (B, N, D_a) → logits (B, N); dropout with masks from `rng`
    /// (training) or none.
    pub fn forward(
        &self,
        condition: &Tensor,
        actions: &Tensor,
        mut rng: Option<&mut ChaCha8Rng>,
    ) -> Tensor {
        let size = actions.size();
        let (batch, count) = (size[0], size[1]);
        let condition = condition.unsqueeze(1).expand([batch, count, -1], false);
        let mut x = Tensor::cat(&[condition, actions.reshape([batch, count, -1])], -1)
            .reshape([batch * count, -1]);
        for layer in &self.hidden {
            x = random::dropout(&layer.forward(&x).relu(), self.dropout, rng.as_deref_mut());
        }
        self.output.forward(&x).reshape([batch, count])
    }

    /// InfoNCE: cross-entropy of the positive (B, D_a), at index 0, against `negatives`
    /// (B, N, D_a).
    pub fn info_nce(
        &self,
        condition: &Tensor,
        positive: &Tensor,
        negatives: &Tensor,
        rng: Option<&mut ChaCha8Rng>,
    ) -> Tensor {
        let samples = Tensor::cat(&[positive.unsqueeze(1), negatives.shallow_clone()], 1);
        let logits = self.forward(condition, &samples, rng);
        (logits.logsumexp([1], false) - logits.select(1, 0)).mean(None)
    }
}

/// (rows, count, dim) values uniform in [−1, 1), row by row from `rngs[row]`.
pub fn uniform_actions(rngs: &mut [ChaCha8Rng], count: usize, dim: usize) -> Vec<f64> {
    rngs.iter_mut()
        .flat_map(|rng| {
            (0..count * dim)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect::<Vec<f64>>()
        })
        .collect()
}

/// How derivative-free inference samples.
#[derive(Debug, Clone, Copy)]
pub struct Dfo {
    pub samples: usize,
    pub iterations: usize,
    pub resample_std: f64,
    pub resample_shrink: f64,
    pub selection: Selection,
    pub final_temperature: f64,
}

impl Dfo {
    /// The inference keys of `settings`.
    pub fn of(settings: &IbcSettings) -> Self {
        Self {
            samples: settings.samples,
            iterations: settings.iterations,
            resample_std: settings.resample_std,
            resample_shrink: settings.resample_shrink,
            selection: settings.selection,
            final_temperature: settings.final_temperature,
        }
    }
}

/// One normalized action (B, D_a) per condition row (B, C), environment b drawing only from
/// `rngs[b]`; `previous` (empty, or B normalized actions) replaces each row's first uniform
/// sample (the draws stay the same, so the other M − 1 are those of a cold start).
pub fn sample_actions(
    model: &EnergyMlp,
    condition: &Tensor,
    action_dim: usize,
    dfo: Dfo,
    previous: &[Vec<f64>],
    rngs: &mut [ChaCha8Rng],
) -> Vec<Vec<f64>> {
    let (batch, m) = (rngs.len(), dfo.samples);
    let (kind, device) = (condition.kind(), condition.device());
    let mut samples = uniform_actions(rngs, m, action_dim);
    for (b, action) in previous.iter().enumerate() {
        samples[b * m * action_dim..(b * m + 1) * action_dim].copy_from_slice(action);
    }
    let mut chosen = vec![Vec::new(); batch];
    let mut std = dfo.resample_std;
    tch::no_grad(|| {
        for iteration in 0..dfo.iterations {
            let actions = Tensor::from_slice(&samples)
                .reshape([batch as i64, m as i64, action_dim as i64])
                .to_kind(kind)
                .to_device(device);
            let last = iteration + 1 == dfo.iterations;
            let temperature = if last { dfo.final_temperature } else { 1.0 };
            let logits = model.forward(condition, &actions, None);
            let logits = if temperature == 1.0 {
                logits
            } else {
                logits.to_kind(Kind::Double) / temperature
            };
            let probabilities: Vec<f64> = Vec::try_from(
                logits
                    .softmax(-1, Kind::Double)
                    .to_device(tch::Device::Cpu)
                    .flatten(0, -1),
            )
            .expect("probabilities are doubles");
            let mut next = Vec::with_capacity(samples.len());
            for (b, rng) in rngs.iter_mut().enumerate() {
                let row = &probabilities[b * m..(b + 1) * m];
                let of = |index: usize| {
                    &samples[(b * m + index) * action_dim..(b * m + index + 1) * action_dim]
                };
                if last {
                    let index = match dfo.selection {
                        Selection::Sample => multinomial(row, 1, rng)[0],
                        Selection::Argmax => (0..m)
                            .max_by(|&i, &j| row[i].total_cmp(&row[j]).then(j.cmp(&i)))
                            .expect("at least one sample"),
                    };
                    chosen[b] = of(index).to_vec();
                    continue;
                }
                let picked = multinomial(row, m, rng);
                let noise = gaussian(
                    rng,
                    &[(m * action_dim) as i64],
                    Kind::Double,
                    tch::Device::Cpu,
                );
                let noise: Vec<f64> = Vec::try_from(noise).expect("doubles");
                for (j, &index) in picked.iter().enumerate() {
                    for (d, value) in of(index).iter().enumerate() {
                        next.push(value + std * noise[j * action_dim + d]);
                    }
                }
            }
            if !last {
                samples = next;
                std *= dfo.resample_shrink;
            }
        }
    });
    chosen
}

impl super::train::Baseline for EnergyMlp {
    const NAME: &'static str = crate::arms::IBC;
    const CHECKPOINT: &'static str = "checkpoint-ibc.safetensors";
    const SECTION: &'static str = "ibc";
    const STAGE: &'static str = "train-ibc";
    const ACTING_KEYS: &'static [&'static str] = &[
        "samples",
        "iterations",
        "resample_std",
        "resample_shrink",
        "selection",
        "final_temperature",
        "warm_start",
    ];
    type Settings = IbcSettings;

    fn settings(study: &Study) -> &IbcSettings {
        &study.ibc
    }

    fn settings_mut(study: &mut Study) -> &mut IbcSettings {
        &mut study.ibc
    }

    fn quick(ibc: &mut IbcSettings) {
        ibc.width = 32;
        ibc.negatives = 16;
        ibc.batch_size = 16;
        ibc.steps = 20;
        ibc.warmup_steps = 2;
        ibc.samples = 32;
        ibc.checkpoint_every = 10;
    }

    fn optimization(settings: &IbcSettings) -> Optimization {
        Optimization {
            batch_size: settings.batch_size,
            steps: settings.steps,
            learning_rate: settings.learning_rate,
            cosine_warmup: Some(settings.warmup_steps),
            weight_decay: settings.weight_decay,
            adam_betas: settings.adam_betas,
            grad_clip: None,
            checkpoint_every: settings.checkpoint_every,
            seed: settings.seed,
        }
    }

    fn window_shape(settings: &IbcSettings) -> WindowShape {
        WindowShape {
            horizon: settings.observation_steps + settings.action_steps - 1,
            observation_steps: settings.observation_steps,
            action_steps: settings.action_steps,
        }
    }

    fn fresh(
        settings: &IbcSettings,
        dims: Dims,
        _windows: &Windows,
        path: &nn::Path,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self, LearningError> {
        Ok(Self::of(settings, dims, path, rng))
    }

    fn restored(
        settings: &IbcSettings,
        dims: Dims,
        _file: &TensorFile,
        path: &nn::Path,
    ) -> Result<Self, LearningError> {
        let mut rng = random::generator(settings.seed, random::Stream::Weights);
        Ok(Self::of(settings, dims, path, &mut rng))
    }

    fn extra_tensors(&self) -> Vec<(String, Tensor)> {
        Vec::new()
    }

    fn decayed(_name: &str) -> bool {
        true
    }

    fn loss(
        &self,
        settings: &IbcSettings,
        windows: &Windows,
        index: &Tensor,
        rng: &mut ChaCha8Rng,
    ) -> Tensor {
        let observations = windows.observations.index_select(0, index);
        let goals = windows.goals.index_select(0, index);
        let current = settings.observation_steps as i64 - 1;
        let positive = windows
            .actions
            .index_select(0, index)
            .narrow(1, current, settings.action_steps as i64)
            .flatten(1, -1);
        let (kind, device) = (positive.kind(), positive.device());
        let size = positive.size();
        let positive = &positive + gaussian(rng, &size, kind, device) * POSITIVE_NOISE;
        let negatives = random::uniform(
            rng,
            &[size[0], settings.negatives as i64, size[1]],
            [-1.0, 1.0],
            kind,
            device,
        );
        let condition = global_condition(&observations, Some(&goals));
        self.info_nce(&condition, &positive, &negatives, Some(rng))
    }

    fn act(
        &self,
        settings: &IbcSettings,
        observations: &Tensor,
        goals: &Tensor,
        previous: &[Vec<f64>],
        rngs: &mut [ChaCha8Rng],
    ) -> Vec<Vec<f64>> {
        let condition = global_condition(observations, Some(goals));
        let previous = if settings.warm_start { previous } else { &[] };
        // D_a K: the input width less the condition's.
        let dim = (self.inputs - condition.size()[1]) as usize;
        sample_actions(self, &condition, dim, Dfo::of(settings), previous, rngs)
    }
}

impl EnergyMlp {
    /// The MLP of `settings` over τ_s observations and goals of D_o and K actions of D_a.
    fn of(settings: &IbcSettings, dims: Dims, path: &nn::Path, rng: &mut ChaCha8Rng) -> Self {
        let condition = global_condition_dim(settings.observation_steps, dims.observation);
        Self::new(
            path,
            (condition + dims.action * settings.action_steps) as i64,
            settings.width as i64,
            settings.layers,
            settings.dropout,
            rng,
        )
    }
}
