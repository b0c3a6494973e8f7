//! C-BeT (Cui et al. 2022) as play-to-policy's goal-conditioned Behavior Transformer: the
//! actions binned by k-means ([`super::kmeans`]), a minGPT ([`super::gpt`]) over the goal
//! repeated as W tokens and then the W observations of the window ("prepend", play-to-policy's
//! goal mode), and at each observation position k bin logits and k offsets of D_a each.
//! Everything is in the normalized ranges.
//!
//! ```text
//! out = GPT([g, …, g, s_{t−W+1}, …, s_t])[W..2W]      (B, W, k (1 + D_a))
//! bin(a) = argmin_j ‖a − c_j‖,  offset(a) = a − c_bin(a)
//! loss = mean −(1 − p_bin)^γ log p_bin  +  λ · mean ‖offset_θ[bin] − offset(a)‖² / D_a
//! act:   j ~ softmax(logits at s_t),  a = c_j + offset_θ[j]
//! ```

use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor, nn};

use super::gpt::{Gpt, GptShape};
use super::kmeans;
use super::train::{Dims, Optimization};
use crate::learning::LearningError;
use crate::learning::checkpoint::TensorFile;
use crate::learning::data::{WindowShape, Windows};
use crate::learning::parameters::for_file;
use crate::learning::random::{self, multinomial};
use crate::settings::{CBetSettings, Study};

/// The network and its bins.
#[derive(Debug)]
pub struct BehaviorTransformer {
    gpt: Gpt,
    /// (k, D_a) normalized bin centres.
    centres: Tensor,
}

/// The shape of a Behavior Transformer.
#[derive(Debug, Clone, Copy)]
pub struct BetShape {
    pub observation_dim: i64,
    pub window: i64,
    pub width: i64,
    pub heads: i64,
    pub layers: i64,
}

impl BehaviorTransformer {
    /// `centres` (k, D_a) on the path's device and kind.
    pub fn new(
        path: &nn::Path,
        shape: BetShape,
        centres: Tensor,
        dropout: f64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let size = centres.size();
        let (bins, action_dim) = (size[0], size[1]);
        let gpt = Gpt::new(
            path,
            GptShape {
                input_dim: shape.observation_dim,
                output_dim: bins * (1 + action_dim),
                width: shape.width,
                heads: shape.heads,
                layers: shape.layers,
                block: 2 * shape.window,
            },
            dropout,
            rng,
        );
        Self { gpt, centres }
    }

    /// observations (B, W, D_o), goals (B, D_o) → logits (B, W, k), offsets (B, W, k, D_a);
    /// dropout with masks from `rng` (training) or none.
    pub fn forward(
        &self,
        observations: &Tensor,
        goals: &Tensor,
        rng: Option<&mut ChaCha8Rng>,
    ) -> (Tensor, Tensor) {
        let size = observations.size();
        let (batch, window) = (size[0], size[1]);
        let goal_tokens = goals.unsqueeze(1).expand([batch, window, -1], false);
        let tokens = Tensor::cat(&[goal_tokens, observations.shallow_clone()], 1);
        let out = self.gpt.forward(&tokens, rng).narrow(1, window, window);
        let centres = self.centres.size();
        let (bins, action_dim) = (centres[0], centres[1]);
        let logits = out.narrow(2, 0, bins);
        let offsets = out
            .narrow(2, bins, bins * action_dim)
            .reshape([batch, window, bins, action_dim]);
        (logits, offsets)
    }

    /// The nearest centre of each action (N, D_a) → (N,) int64.
    pub fn bins_of(&self, actions: &Tensor) -> Tensor {
        (actions.unsqueeze(1) - self.centres.unsqueeze(0))
            .square()
            .sum_dim_intlist(2, false, actions.kind())
            .argmin(1, false)
    }

    /// Focal loss (γ) on the true bins plus `offset_scale` × the MSE of the true bin's offset,
    /// for actions (B, W, D_a) at every position.
    pub fn loss(
        &self,
        observations: &Tensor,
        goals: &Tensor,
        actions: &Tensor,
        focal_gamma: f64,
        offset_scale: f64,
        rng: Option<&mut ChaCha8Rng>,
    ) -> Tensor {
        let (logits, offsets) = self.forward(observations, goals, rng);
        let centres = self.centres.size();
        let (bins, action_dim) = (centres[0], centres[1]);
        let flat = actions.reshape([-1, action_dim]);
        let target = self.bins_of(&flat);
        let target_offsets = &flat - self.centres.index_select(0, &target);
        let rows = flat.size()[0];
        let offsets = offsets.reshape([rows, bins, action_dim]);
        let chosen = offsets
            .gather(
                1,
                &target
                    .view([rows, 1, 1])
                    .expand([rows, 1, action_dim], false),
                false,
            )
            .squeeze_dim(1);
        let log_p = logits
            .reshape([rows, bins])
            .log_softmax(-1, logits.kind())
            .gather(1, &target.view([rows, 1]), false)
            .view([rows]);
        let weight = log_p
            .exp()
            .neg()
            .g_add_scalar(1.0)
            .pow_tensor_scalar(focal_gamma);
        let focal = (-(weight * &log_p)).mean(None);
        focal + offset_scale * chosen.mse_loss(&target_offsets, tch::Reduction::Mean)
    }

    /// One normalized action per row (B, D_a) from the last position's prediction: a bin
    /// drawn from its softmax with `rngs[b]`, plus that bin's offset.
    pub fn sample_actions(
        &self,
        observations: &Tensor,
        goals: &Tensor,
        rngs: &mut [ChaCha8Rng],
    ) -> Vec<Vec<f64>> {
        tch::no_grad(|| {
            let (logits, offsets) = self.forward(observations, goals, None);
            let last = logits.size()[1] - 1;
            let cpu = |t: Tensor| t.to_kind(Kind::Double).to_device(tch::Device::Cpu);
            let probabilities = cpu(logits.select(1, last).softmax(-1, Kind::Double));
            let offsets = cpu(offsets.select(1, last));
            let centres = cpu(self.centres.shallow_clone());
            rngs.iter_mut()
                .enumerate()
                .map(|(b, rng)| {
                    let row: Vec<f64> =
                        Vec::try_from(probabilities.get(b as i64)).expect("doubles");
                    let bin = multinomial(&row, 1, rng)[0] as i64;
                    let action = centres.get(bin) + offsets.get(b as i64).get(bin);
                    Vec::try_from(action).expect("doubles")
                })
                .collect()
        })
    }
}

impl super::train::Baseline for BehaviorTransformer {
    const NAME: &'static str = crate::arms::C_BET;
    const CHECKPOINT: &'static str = "checkpoint-c-bet.safetensors";
    const SECTION: &'static str = "c_bet";
    const STAGE: &'static str = "train-c-bet";
    const ACTING_KEYS: &'static [&'static str] = &[];
    type Settings = CBetSettings;

    fn settings(study: &Study) -> &CBetSettings {
        &study.c_bet
    }

    fn settings_mut(study: &mut Study) -> &mut CBetSettings {
        &mut study.c_bet
    }

    fn quick(c_bet: &mut CBetSettings) {
        c_bet.layers = 1;
        c_bet.width = 16;
        c_bet.batch_size = 16;
        c_bet.steps = 20;
        c_bet.checkpoint_every = 10;
    }

    fn optimization(settings: &CBetSettings) -> Optimization {
        Optimization {
            batch_size: settings.batch_size,
            steps: settings.steps,
            learning_rate: settings.learning_rate,
            cosine_warmup: None,
            weight_decay: settings.weight_decay,
            adam_betas: settings.adam_betas,
            grad_clip: Some(settings.grad_clip),
            checkpoint_every: settings.checkpoint_every,
            seed: settings.seed,
        }
    }

    fn window_shape(settings: &CBetSettings) -> WindowShape {
        WindowShape {
            horizon: settings.window,
            observation_steps: settings.window,
            action_steps: 1,
        }
    }

    /// The bins first: k-means over every demo step's normalized action (each window's last
    /// row, which visits every step once).
    fn fresh(
        settings: &CBetSettings,
        dims: Dims,
        windows: &Windows,
        path: &nn::Path,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self, LearningError> {
        let actions = windows
            .actions
            .select(1, settings.window as i64 - 1)
            .to_kind(Kind::Double)
            .to_device(tch::Device::Cpu);
        let values: Vec<f64> = Vec::try_from(actions.flatten(0, -1)).expect("doubles");
        let points: Vec<Vec<f64>> = values.chunks(dims.action).map(<[f64]>::to_vec).collect();
        if points.len() < settings.bins {
            return Err(LearningError::Input(format!(
                "c_bet.bins = {}: more bins than the dataset's {} actions",
                settings.bins,
                points.len()
            )));
        }
        let initial = kmeans::initial_centres(&points, settings.bins, rng);
        let (centres, _) = kmeans::lloyd(&points, initial, settings.kmeans_iterations, rng);
        let centres = Tensor::from_slice(&centres.concat())
            .reshape([settings.bins as i64, dims.action as i64])
            .to_kind(path.kind())
            .to_device(path.device());
        Ok(Self::new(
            path,
            shape_of(settings, dims.observation),
            centres,
            settings.dropout,
            rng,
        ))
    }

    fn restored(
        settings: &CBetSettings,
        dims: Dims,
        file: &TensorFile,
        path: &nn::Path,
    ) -> Result<Self, LearningError> {
        let shape = [settings.bins as i64, dims.action as i64];
        let centres = Tensor::from_slice(&file.values(CENTRES, &shape)?)
            .reshape(shape)
            .to_kind(path.kind())
            .to_device(path.device());
        let mut rng = random::generator(settings.seed, random::Stream::Weights);
        Ok(Self::new(
            path,
            shape_of(settings, dims.observation),
            centres,
            settings.dropout,
            &mut rng,
        ))
    }

    fn extra_tensors(&self) -> Vec<(String, Tensor)> {
        vec![(CENTRES.into(), for_file(&self.centres))]
    }

    /// minGPT's groups: the linear layers' weights decay; biases, LayerNorms and the position
    /// embedding do not.
    fn decayed(name: &str) -> bool {
        name.ends_with(".weight") && !name.contains("ln")
    }

    fn loss(
        &self,
        settings: &CBetSettings,
        windows: &Windows,
        index: &Tensor,
        rng: &mut ChaCha8Rng,
    ) -> Tensor {
        self.loss(
            &windows.observations.index_select(0, index),
            &windows.goals.index_select(0, index),
            &windows.actions.index_select(0, index),
            settings.focal_gamma,
            settings.offset_loss_scale,
            Some(rng),
        )
    }

    fn act(
        &self,
        _settings: &CBetSettings,
        observations: &Tensor,
        goals: &Tensor,
        _previous: &[Vec<f64>],
        rngs: &mut [ChaCha8Rng],
    ) -> Vec<Vec<f64>> {
        self.sample_actions(observations, goals, rngs)
    }
}

/// The name of the bin centres in a checkpoint.
const CENTRES: &str = "bins.centres";

fn shape_of(settings: &CBetSettings, observation_dim: usize) -> BetShape {
    BetShape {
        observation_dim: observation_dim as i64,
        window: settings.window as i64,
        width: settings.width as i64,
        heads: settings.heads as i64,
        layers: settings.layers as i64,
    }
}
