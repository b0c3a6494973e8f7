//! `legible train`: fits the goal-conditioned noise predictor on a dataset, as Diffusion Policy
//! trains its low-dimensional U-Net, with the goal dropped for classifier-free guidance:
//!
//! ```text
//! window (s_{i..i+τ_s}, a_{i..i+τ_p}, g) ~ uniform,  k ~ U{0..K−1},  ε ~ N(0, I)
//! g ← ∅ (zeros) with probability p_uncond (per sample, or per batch: `null_token_per`)
//! loss = ‖ε − ε_θ(√ᾱ_k a + √(1 − ᾱ_k) ε, k, [s, g…g])‖² (mean)
//! ```
//!
//! AdamW with a cosine learning rate after a linear warm-up, an EMA of the weights
//! (sampling uses it), a validation loss on held-out demos (EMA weights, fixed noise), and
//! checkpoints written atomically every `checkpoint_every` steps. Every random draw comes from
//! ChaCha8 generators of `training.seed` (weights, split, batches, validation: separate
//! streams), so the same seed gives the same weights on the CPU, and `--resume` from a
//! checkpoint continues exactly the run that wrote it.

use std::path::Path;
use std::time::Instant;

use indicatif::ProgressBar;
use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, Reduction, Tensor};

use super::checkpoint::{CheckpointMeta, FILE_NAME, FORMAT, meta_tensor, read_meta};
use super::network::Network;
use super::schedule::NoiseSchedule;
use super::unet::UnetConfig;
use crate::engine::{ACTION_DIM, Dataset, Demonstration};
use crate::learning::checkpoint::{self, DatasetRecord, TensorFile, normalizer_tensors};
use crate::learning::data::{
    WindowShape, Windows, action_dim, fit_normalizer, global_condition, global_condition_dim,
    observation_dim,
};
use crate::learning::optim::{AdamW, cosine_with_warmup, ema_decay, ema_update};
use crate::learning::random::{self, Stream, gaussian};
use crate::learning::resume::{
    Progress, Schedule, existing_checkpoint, file_sha256, first_and_final_loss, run_steps,
};
use crate::learning::{LearningError, Normalizer, TrainOptions, TrainingReport, device};
use crate::settings::{NullTokenPer, Study, TrainingSettings};

/// Everything that changes from step to step, as a checkpoint stores it.
struct TrainingState {
    model: Network,
    ema: Network,
    progress: Progress,
    validation: Vec<(usize, f64)>,
}

/// One batch of training inputs.
struct Batch {
    observations: Tensor,
    goals: Tensor,
    actions: Tensor,
    steps: Vec<i64>,
    noise: Tensor,
}

/// A run in progress: its state, its windows and what one optimizer step needs.
pub(crate) struct Session<'a> {
    state: TrainingState,
    training: Windows,
    validation: Windows,
    schedule: NoiseSchedule,
    settings: &'a TrainingSettings,
    parameters: Vec<Tensor>,
    ema_parameters: Vec<Tensor>,
}

impl<'a> Session<'a> {
    /// The session of `state` over the windows of `record`'s demos, normalized by
    /// `normalizer`; an error names the dataset when no demo is long enough for a window.
    fn new(
        state: TrainingState,
        record: &DatasetRecord,
        dataset: &Dataset,
        dataset_path: &Path,
        normalizer: &Normalizer,
        settings: &'a TrainingSettings,
        action_steps: usize,
    ) -> Result<Self, LearningError> {
        let shape = WindowShape {
            horizon: settings.horizon,
            observation_steps: settings.observation_steps,
            action_steps,
        };
        let device = state.model.device();
        let windows = |indices: &[usize]| {
            let demos: Vec<&Demonstration> = indices.iter().map(|&i| &dataset.demos[i]).collect();
            Windows::build(&demos, shape, normalizer, Kind::Float, device)
        };
        let training = windows(&record.training_demos);
        let validation = windows(&record.validation_demos);
        if training.is_empty() {
            return Err(LearningError::Dataset {
                path: dataset_path.to_path_buf(),
                message: format!(
                    "no training window: every demo is shorter than τ_p − τ_a + 1 = {} steps",
                    settings.horizon + 1 - action_steps
                ),
            });
        }
        Ok(Self {
            parameters: state.model.tensors(),
            ema_parameters: state.ema.tensors(),
            state,
            training,
            validation,
            schedule: NoiseSchedule::squaredcos_cap_v2(settings.diffusion_steps),
            settings,
        })
    }

    /// A fresh run of `settings` on `dataset` (no checkpoint), as `train` starts one: the
    /// same split, normalizer, weights and draws.
    pub(crate) fn fresh(
        settings: &'a TrainingSettings,
        action_steps: usize,
        dataset: &Dataset,
        dataset_path: &Path,
        device: Device,
    ) -> Result<Self, LearningError> {
        let observation_dim = dataset.demos.first().map_or(0, observation_dim);
        let action_dim = dataset.demos.first().map_or(ACTION_DIM, action_dim);
        let (normalizer, record) = start(dataset, dataset_path, String::new(), settings)?;
        let config = network_config(settings, observation_dim, action_dim);
        let state = fresh(&config, settings, device);
        Self::new(
            state,
            &record,
            dataset,
            dataset_path,
            &normalizer,
            settings,
            action_steps,
        )
    }

    /// One optimizer step (batch, loss, backward, AdamW at the cosine rate, EMA) and the
    /// validation loss when it is due; returns the seconds of [drawing the batch, forward +
    /// backward + AdamW, EMA, validation (0 when not due)].
    pub(crate) fn advance(&mut self) -> [f64; 4] {
        let (settings, state) = (self.settings, &mut self.state);
        let started = Instant::now();
        let batch = draw_batch(&mut state.progress.rng, &self.training, settings);
        let drawn = Instant::now();
        let loss = batch_loss(&state.model, &self.schedule, &batch);
        loss.backward();
        let progress = &mut state.progress;
        let lr = settings.learning_rate
            * cosine_with_warmup(progress.step, settings.warmup_steps, settings.steps);
        progress.optimizer.step(&self.parameters, lr);
        for parameter in &self.parameters {
            parameter.shallow_clone().zero_grad();
        }
        let stepped = Instant::now();
        let decay = ema_decay(progress.step, settings.ema_power, settings.ema_max_decay);
        ema_update(&self.ema_parameters, &self.parameters, decay);
        progress.losses.push(loss.double_value(&[]) as f32);
        progress.step += 1;
        let step = progress.step;
        let averaged = Instant::now();

        // An early stop checkpoints but does not validate, so that a stopped and resumed run
        // records what the uninterrupted one does.
        let end = step == settings.steps;
        if !self.validation.is_empty() && (step % settings.validation_every == 0 || end) {
            let loss = validation_loss(&state.ema, &self.schedule, &self.validation, settings);
            state.validation.push((step, loss));
        }
        [
            (drawn - started).as_secs_f64(),
            (stepped - drawn).as_secs_f64(),
            (averaged - stepped).as_secs_f64(),
            averaged.elapsed().as_secs_f64(),
        ]
    }

    /// Optimizer steps done.
    pub(crate) fn step(&self) -> usize {
        self.state.progress.step
    }

    /// (step, validation loss) after every validation so far.
    pub(crate) fn validation_history(&self) -> &[(usize, f64)] {
        &self.state.validation
    }

    pub(crate) fn parameter_count(&self) -> usize {
        self.state.model.parameter_count()
    }

    /// The network being trained.
    pub(crate) fn network(&self) -> &UnetConfig {
        self.state.model.config()
    }
}

/// Trains on `dataset` (read from `dataset_path`, checked against the study's task by
/// `crate::tasks::Task::read_dataset`) into `out/checkpoint.safetensors`, reporting progress
/// on `progress`.
pub fn train(
    study: &Study,
    dataset: &Dataset,
    dataset_path: &Path,
    out: &Path,
    options: TrainOptions,
    progress: &ProgressBar,
) -> Result<TrainingReport, LearningError> {
    let settings = &study.training;
    let action_steps = study.score.action_steps;
    let device = device(&settings.device)?;
    let sha256 = file_sha256(dataset_path)?;
    let checkpoint_path = out.join(FILE_NAME);
    let observation_dim = dataset.demos.first().map_or(0, observation_dim);
    let action_dim = dataset.demos.first().map_or(ACTION_DIM, action_dim);
    let config = network_config(settings, observation_dim, action_dim);

    let (state, normalizer, record, resumed_from) =
        match existing_checkpoint(&checkpoint_path, options)? {
            Some(file) => {
                let meta = read_meta(&file)?;
                check_same_run(&file, &meta, settings, action_steps, &sha256, dataset_path)?;
                let normalizer = file.normalizer(observation_dim, action_dim)?;
                let state = restore(&file, &meta, &config, device)?;
                (state, normalizer, meta.dataset, Some(meta.step))
            }
            None => {
                let (normalizer, record) = start(dataset, dataset_path, sha256, settings)?;
                (fresh(&config, settings, device), normalizer, record, None)
            }
        };

    let mut session = Session::new(
        state,
        &record,
        dataset,
        dataset_path,
        &normalizer,
        settings,
        action_steps,
    )?;
    let save = |session: &Session| -> Result<(), LearningError> {
        let meta = CheckpointMeta {
            format: FORMAT,
            legible_version: env!("CARGO_PKG_VERSION").into(),
            training: settings.clone(),
            action_steps,
            network: config.clone(),
            observation_dim,
            action_dim,
            step: session.state.progress.step,
            dataset: record.clone(),
        };
        let tensors = state_tensors(&session.state, &meta, &normalizer);
        checkpoint::write(&checkpoint_path, &tensors)
    };
    let schedule = Schedule::of(
        settings.steps,
        settings.checkpoint_every,
        options,
        resumed_from.is_some(),
    );
    let (first_step, seconds) = run_steps(
        &mut session,
        |session| &session.state.progress,
        |session| {
            session.advance();
        },
        save,
        schedule,
        progress,
        |session, rate| {
            let state = &session.state;
            format!(
                "loss {:.4}{} · {rate:.2} steps/s",
                state.progress.last_loss(),
                state
                    .validation
                    .last()
                    .map_or(String::new(), |(_, loss)| format!(
                        " · validation {loss:.4}"
                    )),
            )
        },
    )?;
    let (training, validation) = (session.training.len(), session.validation.len());
    let state = session.state;
    let step = state.progress.step;
    let (first_loss, final_loss) = first_and_final_loss(&state.progress.losses);
    Ok(TrainingReport {
        checkpoint: checkpoint_path,
        step,
        steps: settings.steps,
        resumed_from,
        parameters: state.model.parameter_count(),
        training_demos: record.training_demos.len(),
        validation_demos: record.validation_demos.len(),
        training_windows: training,
        validation_windows: validation,
        first_loss,
        final_loss,
        validation_loss: state.validation.last().map(|&(_, loss)| loss),
        seconds,
        steps_per_second: (step - first_step) as f64 / seconds.max(1e-9),
        device: format!("{device:?}"),
    })
}

/// The U-Net of `settings` for D_a-wide chunks conditioned on τ_s observations of D_o
/// (`observation_dim`) and the goal.
pub fn network_config(
    settings: &TrainingSettings,
    observation_dim: usize,
    action_dim: usize,
) -> UnetConfig {
    UnetConfig {
        input_dim: action_dim as i64,
        global_cond_dim: global_condition_dim(settings.observation_steps, observation_dim) as i64,
        diffusion_step_embed_dim: settings.diffusion_step_embed_dim as i64,
        down_dims: settings.down_dims.iter().map(|&d| d as i64).collect(),
        kernel_size: settings.kernel_size as i64,
        n_groups: settings.n_groups as i64,
    }
}

/// A fresh run's normalizer (fit on every demo) and its record of the dataset: `sha256` and
/// the training / validation split of [`split`].
fn start(
    dataset: &Dataset,
    dataset_path: &Path,
    sha256: String,
    settings: &TrainingSettings,
) -> Result<(Normalizer, DatasetRecord), LearningError> {
    let all: Vec<&Demonstration> = dataset.demos.iter().collect();
    let normalizer = fit_normalizer(&all).ok_or_else(|| LearningError::Dataset {
        path: dataset_path.to_path_buf(),
        message: "holds no demonstrations".into(),
    })?;
    let (training_demos, validation_demos) = split(dataset.demos.len(), settings);
    let record = DatasetRecord {
        path: dataset_path.to_path_buf(),
        sha256,
        training_demos,
        validation_demos,
    };
    Ok((normalizer, record))
}

/// Held-out demos: ⌊fraction · n⌉ of them (at least one when the fraction is positive and
/// two demos or more exist), drawn from the `Split` stream; both lists sorted.
fn split(demos: usize, settings: &TrainingSettings) -> (Vec<usize>, Vec<usize>) {
    let mut held_out = (settings.validation_fraction * demos as f64).round() as usize;
    if settings.validation_fraction > 0.0 && demos >= 2 {
        held_out = held_out.max(1);
    }
    held_out = held_out.min(demos.saturating_sub(1));
    let mut order: Vec<usize> = (0..demos).collect();
    order.shuffle(&mut random::generator(settings.seed, Stream::Split));
    let mut validation = order[..held_out].to_vec();
    let mut training = order[held_out..].to_vec();
    validation.sort_unstable();
    training.sort_unstable();
    (training, validation)
}

fn fresh(config: &UnetConfig, settings: &TrainingSettings, device: Device) -> TrainingState {
    let mut weights = random::generator(settings.seed, Stream::Weights);
    let model = Network::new(config, device, Kind::Float, &mut weights);
    let mut ema = Network::new(config, device, Kind::Float, &mut weights);
    ema.copy_from(&model);
    ema.freeze();
    let optimizer = AdamW::new(&model.tensors(), settings.adam_betas, settings.weight_decay);
    TrainingState {
        model,
        ema,
        progress: Progress::fresh(optimizer, random::generator(settings.seed, Stream::Batches)),
        validation: Vec::new(),
    }
}

/// The training state a checkpoint holds.
fn restore(
    file: &TensorFile,
    meta: &CheckpointMeta,
    config: &UnetConfig,
    device: Device,
) -> Result<TrainingState, LearningError> {
    let mut state = fresh(config, &meta.training, device);
    state.model.load(file, "model.")?;
    state.ema.load(file, "ema.")?;
    let optimizer = state.progress.optimizer;
    state.progress = Progress::restore(file, state.model.parameters(), optimizer, meta.step)?;
    let validation = file.tensor("history.validation")?;
    let rows = validation.size().first().copied().unwrap_or(0);
    state.validation = file
        .values("history.validation", &[rows, 2])?
        .chunks_exact(2)
        .map(|pair| (pair[0] as usize, pair[1]))
        .collect();
    Ok(state)
}

/// Refuses to resume a checkpoint of other settings or another dataset, naming what differs.
fn check_same_run(
    file: &TensorFile,
    meta: &CheckpointMeta,
    settings: &TrainingSettings,
    action_steps: usize,
    sha256: &str,
    dataset_path: &Path,
) -> Result<(), LearningError> {
    // Keys that change neither the weights nor the sequence of draws.
    let comparable = |s: &TrainingSettings| TrainingSettings {
        device: String::new(),
        checkpoint_every: 0,
        validation_every: 0,
        ..s.clone()
    };
    let theirs = serde_json::to_value(comparable(&meta.training)).expect("settings serialize");
    let ours = serde_json::to_value(comparable(settings)).expect("settings serialize");
    let mut differences: Vec<String> = crate::settings::differing_keys(&theirs, &ours, &[])
        .into_iter()
        .map(|(key, theirs, ours)| format!("training.{key}: checkpoint {theirs}, study {ours}"))
        .collect();
    if meta.action_steps != action_steps {
        differences.push(format!(
            "score.action_steps: checkpoint {}, study {action_steps}",
            meta.action_steps
        ));
    }
    checkpoint::check_resumable(file, &differences, &meta.dataset, sha256, dataset_path)
}

fn state_tensors(
    state: &TrainingState,
    meta: &CheckpointMeta,
    normalizer: &Normalizer,
) -> Vec<(String, Tensor)> {
    let mut tensors = vec![("meta.json".to_string(), meta_tensor(meta))];
    tensors.extend(state.ema.named_for_file("ema."));
    tensors.extend(state.model.named_for_file("model."));
    let progress = &state.progress;
    tensors.extend(progress.optimizer_tensors(state.model.parameters()));
    tensors.extend(normalizer_tensors(normalizer));
    tensors.extend(progress.state_tensors());
    let validation: Vec<f64> = state
        .validation
        .iter()
        .flat_map(|&(step, loss)| [step as f64, loss])
        .collect();
    tensors.push((
        "history.validation".into(),
        Tensor::from_slice(&validation).reshape([state.validation.len() as i64, 2]),
    ));
    tensors
}

/// B windows drawn uniformly with replacement, their diffusion steps and noise, and each
/// goal, or the whole batch's (`null_token_per`), replaced by the null token with probability
/// `p_uncond`. Draw order: window indices, steps, masks (B draws, or one per batch), noise.
fn draw_batch(rng: &mut ChaCha8Rng, windows: &Windows, settings: &TrainingSettings) -> Batch {
    let size = settings.batch_size;
    let indices: Vec<i64> = (0..size)
        .map(|_| rng.random_range(0..windows.len()) as i64)
        .collect();
    let steps: Vec<i64> = (0..size)
        .map(|_| rng.random_range(0..settings.diffusion_steps) as i64)
        .collect();
    let device = windows.goals.device();
    let index = Tensor::from_slice(&indices).to_device(device);
    let mut goals = windows.goals.index_select(0, &index);
    let mut kept = || {
        if rng.random::<f64>() < settings.p_uncond {
            0.0
        } else {
            1.0
        }
    };
    let keep: Vec<f32> = match settings.null_token_per {
        NullTokenPer::Sample => (0..size).map(|_| kept()).collect(),
        NullTokenPer::Batch => vec![kept(); size],
    };
    goals *= Tensor::from_slice(&keep).to_device(device).unsqueeze(1);
    let actions = windows.actions.index_select(0, &index);
    let noise = gaussian(rng, &actions.size(), actions.kind(), device);
    Batch {
        observations: windows.observations.index_select(0, &index),
        goals,
        actions,
        steps,
        noise,
    }
}

/// The mean squared error of the predicted noise.
fn batch_loss(network: &Network, schedule: &NoiseSchedule, batch: &Batch) -> Tensor {
    let noisy = schedule.add_noise(&batch.actions, &batch.noise, &batch.steps);
    let steps = Tensor::from_slice(&batch.steps).to_device(noisy.device());
    let condition = global_condition(&batch.observations, Some(&batch.goals));
    network
        .forward(&noisy, &steps, &condition)
        .mse_loss(&batch.noise, Reduction::Mean)
}

/// The loss over every held-out window, conditioned on its goal, with steps and noise from a
/// fresh `Validation` stream (the same draws at every validation).
fn validation_loss(
    network: &Network,
    schedule: &NoiseSchedule,
    windows: &Windows,
    settings: &TrainingSettings,
) -> f64 {
    let mut rng = random::generator(settings.seed, Stream::Validation);
    let device = windows.goals.device();
    let mut total = 0.0;
    tch::no_grad(|| {
        let count = windows.len();
        for start in (0..count).step_by(settings.batch_size) {
            let end = (start + settings.batch_size).min(count);
            let index = Tensor::arange_start(start as i64, end as i64, (Kind::Int64, device));
            let actions = windows.actions.index_select(0, &index);
            let batch = Batch {
                observations: windows.observations.index_select(0, &index),
                goals: windows.goals.index_select(0, &index),
                steps: (start..end)
                    .map(|_| rng.random_range(0..settings.diffusion_steps) as i64)
                    .collect(),
                noise: gaussian(&mut rng, &actions.size(), actions.kind(), device),
                actions,
            };
            total += batch_loss(network, schedule, &batch).double_value(&[]) * (end - start) as f64;
        }
        total / count as f64
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use tch::{Device, Kind};

    #[test]
    fn the_reported_losses_are_the_first_10_and_the_last_100_means() {
        // 0, 1, ..., 149: first ten mean 4.5, last hundred (50..=149) mean 99.5.
        let losses: Vec<f32> = (0..150).map(|v| v as f32).collect();
        assert_eq!(first_and_final_loss(&losses), (4.5, 99.5));
        // Fewer than 10: both means over all of them.
        assert_eq!(first_and_final_loss(&[1.0, 3.0]), (2.0, 2.0));
        assert_eq!(first_and_final_loss(&[]), (0.0, 0.0));
    }

    /// The rows of a batch whose goal was replaced by the null token, over `batches` batches.
    fn dropped_rows(per: NullTokenPer, batches: usize) -> Vec<Vec<bool>> {
        let demo = |end: f64| Demonstration {
            target: "cube".into(),
            mode: None,
            ee_position: (0..6).map(|t| [end * t as f64, 1.0, 0.0]).collect(),
            gripper_opening: vec![0.04; 6],
            objects: vec![vec![0.5, 0.5, 0.5]; 6],
            actions: (0..6).map(|t| vec![t as f64, 0.0, 0.0, -1.0]).collect(),
            goal: None,
        };
        let demos = [demo(1.0), demo(2.0)];
        let demos: Vec<&Demonstration> = demos.iter().collect();
        let normalizer = fit_normalizer(&demos).unwrap();
        let shape = WindowShape {
            horizon: 4,
            observation_steps: 2,
            action_steps: 2,
        };
        let windows = Windows::build(&demos, shape, &normalizer, Kind::Double, Device::Cpu);
        let settings = TrainingSettings {
            batch_size: 32,
            p_uncond: 0.5,
            null_token_per: per,
            ..TrainingSettings::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        (0..batches)
            .map(|_| {
                let goals = draw_batch(&mut rng, &windows, &settings).goals;
                // The demos' goals end at ee x = 5 and 10, normalized to −1 and 1: a dropped
                // row is all zeros, a kept one is not.
                (0..settings.batch_size as i64)
                    .map(|row| goals.get(row).abs().sum(Kind::Double).double_value(&[]) == 0.0)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn the_null_token_drops_a_goal_per_sample_or_a_whole_batch() {
        let per_batch = dropped_rows(NullTokenPer::Batch, 40);
        assert!(
            per_batch
                .iter()
                .all(|rows| rows.iter().all(|&d| d == rows[0]))
        );
        let whole = per_batch.iter().filter(|rows| rows[0]).count();
        // Binomial(40, 0.5): 20 ± 3.2; 8..=32 is 3.8 std.
        assert!((8..=32).contains(&whole), "{whole} of 40 batches dropped");
        let per_sample = dropped_rows(NullTokenPer::Sample, 40);
        let mixed = per_sample
            .iter()
            .filter(|rows| rows.iter().any(|&d| d) && rows.iter().any(|&d| !d))
            .count();
        assert_eq!(mixed, 40, "every batch of 32 mixes kept and dropped goals");
        let dropped = per_sample.iter().flatten().filter(|&&d| d).count();
        // Binomial(1280, 0.5): 640 ± 17.9.
        assert!(
            (570..=710).contains(&dropped),
            "{dropped} of 1280 goals dropped"
        );
    }
}
