//! The one resume path of every learned method. A training writes its checkpoint every
//! `checkpoint_every` steps and at its end; with `--resume` (the study always passes it) a run
//! continues the checkpoint it finds bit for bit, because the checkpoint holds everything that
//! changes from step to step: the weights (the method's), AdamW's moments, the batch
//! generator's state and the loss of every step ([`Progress`]). A checkpoint of other settings
//! or another dataset is refused, naming what differs (`checkpoint::check_resumable`).

use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use rand_chacha::ChaCha8Rng;
use tch::{Device, Tensor};

use super::checkpoint::TensorFile;
use super::error::LearningError;
use super::optim::AdamW;
use super::parameters::for_file;
use super::random;

/// How to run a training.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TrainOptions {
    /// Continue from the method's checkpoint in the output folder if it exists (otherwise
    /// start).
    pub resume: bool,
    /// Stop after this optimizer step (with a checkpoint), as an interruption would; a later
    /// `resume` continues the same run.
    pub stop_after: Option<usize>,
}

/// What a training session did.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TrainingReport {
    pub checkpoint: PathBuf,
    /// Optimizer steps done, of `steps`.
    pub step: usize,
    pub steps: usize,
    /// The step this session resumed from, if it did.
    pub resumed_from: Option<usize>,
    pub parameters: usize,
    pub training_demos: usize,
    pub validation_demos: usize,
    pub training_windows: usize,
    pub validation_windows: usize,
    /// Mean loss of the first 10 steps of the run and of its last 100.
    pub first_loss: f64,
    pub final_loss: f64,
    /// The latest validation loss (EMA weights), if any demos are held out.
    pub validation_loss: Option<f64>,
    /// Wall time of this session's steps and their rate.
    pub seconds: f64,
    pub steps_per_second: f64,
    pub device: String,
}

/// The checkpoint at `path` to continue: `None` when there is none (a fresh run), an error
/// when there is one and `options.resume` is not set.
pub fn existing_checkpoint(
    path: &Path,
    options: TrainOptions,
) -> Result<Option<TensorFile>, LearningError> {
    if !path.exists() {
        return Ok(None);
    }
    if !options.resume {
        return Err(LearningError::Input(format!(
            "{} exists: pass --resume to continue that run, or choose another --out",
            path.display()
        )));
    }
    TensorFile::open(path).map(Some)
}

/// What changes from step to step besides the weights, as every checkpoint stores it.
pub struct Progress {
    pub optimizer: AdamW,
    /// The batch generator.
    pub rng: ChaCha8Rng,
    /// Optimizer steps done.
    pub step: usize,
    /// The training loss of every step.
    pub losses: Vec<f32>,
}

impl Progress {
    /// A fresh run's: `optimizer` new, no step done.
    pub fn fresh(optimizer: AdamW, rng: ChaCha8Rng) -> Self {
        Self {
            optimizer,
            rng,
            step: 0,
            losses: Vec::new(),
        }
    }

    /// The progress `file` holds after `step` steps of the model whose named `parameters`
    /// `optimizer` (new) updates: its moments, the generator and the losses.
    pub fn restore(
        file: &TensorFile,
        parameters: &[(String, Tensor)],
        mut optimizer: AdamW,
        step: usize,
    ) -> Result<Self, LearningError> {
        let moments = |kind: &str| -> Result<Vec<Tensor>, LearningError> {
            parameters
                .iter()
                .map(|(name, parameter)| {
                    let key = format!("optimizer.{kind}.{name}");
                    let stored = file.tensor(&key)?;
                    if stored.size() != parameter.size() {
                        return Err(file.error(format!(
                            "tensor `{key}` has shape {:?}, its parameter {:?}",
                            stored.size(),
                            parameter.size()
                        )));
                    }
                    Ok(stored
                        .to_kind(parameter.kind())
                        .to_device(parameter.device())
                        .copy())
                })
                .collect()
        };
        optimizer.exp_avg = moments("exp_avg")?;
        optimizer.exp_avg_sq = moments("exp_avg_sq")?;
        optimizer.steps = step as i64;
        let rng = random::from_state_bytes(&file.bytes("state.rng")?).ok_or_else(|| {
            file.error("tensor `state.rng` is not a ChaCha8 state (56 bytes)".into())
        })?;
        let losses = file
            .values("history.loss", &[step as i64])?
            .into_iter()
            .map(|v| v as f32)
            .collect();
        Ok(Self {
            optimizer,
            rng,
            step,
            losses,
        })
    }

    /// AdamW's moments of the named `parameters`, as the checkpoint names them.
    pub fn optimizer_tensors(&self, parameters: &[(String, Tensor)]) -> Vec<(String, Tensor)> {
        let mut tensors = Vec::new();
        for (kind, moments) in [
            ("exp_avg", &self.optimizer.exp_avg),
            ("exp_avg_sq", &self.optimizer.exp_avg_sq),
        ] {
            for ((name, _), moment) in parameters.iter().zip(moments) {
                tensors.push((format!("optimizer.{kind}.{name}"), for_file(moment)));
            }
        }
        tensors
    }

    /// `state.rng` and `history.loss`.
    pub fn state_tensors(&self) -> Vec<(String, Tensor)> {
        vec![
            (
                "state.rng".into(),
                Tensor::from_slice(&random::state_bytes(&self.rng)),
            ),
            ("history.loss".into(), Tensor::from_slice(&self.losses)),
        ]
    }

    /// The loss of the latest step (NaN before the first).
    pub fn last_loss(&self) -> f32 {
        self.losses.last().copied().unwrap_or(f32::NAN)
    }
}

/// Runs `advance` (one optimizer step, which pushes its loss and counts the step) until
/// `progress.step` reaches `stop`, saving every `checkpoint_every` steps and at `stop`, and
/// once at the start of a fresh run that has no step to take; `message` is the bar's text
/// after each step (given the steps per second of this session). Returns this session's
/// first step and its seconds.
pub fn run_steps<S>(
    session: &mut S,
    progress_of: impl Fn(&S) -> &Progress,
    mut advance: impl FnMut(&mut S),
    save: impl Fn(&S) -> Result<(), LearningError>,
    schedule: Schedule,
    bar: &ProgressBar,
    message: impl Fn(&S, f64) -> String,
) -> Result<(usize, f64), LearningError> {
    let first_step = progress_of(session).step;
    bar.set_length(schedule.steps as u64);
    bar.set_position(first_step as u64);
    let started = std::time::Instant::now();
    while progress_of(session).step < schedule.stop {
        advance(session);
        let step = progress_of(session).step;
        if step.is_multiple_of(schedule.checkpoint_every) || step == schedule.stop {
            save(session)?;
        }
        bar.set_position(step as u64);
        let rate = (step - first_step) as f64 / started.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(message(session, rate));
    }
    if progress_of(session).step == first_step && !schedule.resumed {
        save(session)?;
    }
    Ok((first_step, started.elapsed().as_secs_f64()))
}

/// When [`run_steps`] stops and saves.
#[derive(Debug, Clone, Copy)]
pub struct Schedule {
    /// The training's steps.
    pub steps: usize,
    /// This session's last step: `steps`, or `TrainOptions::stop_after` if sooner.
    pub stop: usize,
    pub checkpoint_every: usize,
    /// Whether the session continues a checkpoint.
    pub resumed: bool,
}

impl Schedule {
    pub fn of(steps: usize, checkpoint_every: usize, options: TrainOptions, resumed: bool) -> Self {
        Self {
            steps,
            stop: options.stop_after.map_or(steps, |stop| stop.min(steps)),
            checkpoint_every,
            resumed,
        }
    }
}

/// [`TrainingReport`]'s `first_loss` and `final_loss` of a run's per-step `losses`: the mean of
/// its first 10 and of its last 100 (0 for none).
pub fn first_and_final_loss(losses: &[f32]) -> (f64, f64) {
    let mean =
        |values: &[f32]| values.iter().map(|&v| v as f64).sum::<f64>() / values.len().max(1) as f64;
    (
        mean(&losses[..losses.len().min(10)]),
        mean(&losses[losses.len().saturating_sub(100)..]),
    )
}

/// `"auto"`, `"cpu"` or `"cuda"` → a device.
pub fn device(name: &str) -> Result<Device, LearningError> {
    match name {
        "cpu" => Ok(Device::Cpu),
        "auto" => Ok(Device::cuda_if_available()),
        "cuda" if tch::Cuda::is_available() => Ok(Device::Cuda(0)),
        "cuda" => Err(LearningError::Input(
            "training.device = \"cuda\", but libtorch sees no CUDA device".into(),
        )),
        other => Err(LearningError::Input(format!(
            "training.device = {other:?}: expected \"auto\", \"cpu\" or \"cuda\""
        ))),
    }
}

/// SHA-256 of a file's bytes, hex; an error names the dataset.
pub fn file_sha256(path: &Path) -> Result<String, LearningError> {
    crate::files::file_sha256(path).map_err(|source| LearningError::Dataset {
        path: path.to_path_buf(),
        message: format!("cannot read: {source}"),
    })
}
