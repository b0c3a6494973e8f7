//! Training of the baselines (`legible train --method ibc|c-bet`, the study's `train-ibc` and
//! `train-c-bet` stages), one loop for both behind [`Baseline`]:
//!
//! ```text
//! B windows ~ uniform with replacement;  the method's draws (negatives), dropout masks
//! loss = the method's (InfoNCE, or focal + offset);  backward;  clip the gradients' norm
//! AdamW at the method's learning rate (IBC: cosine after a warm-up; C-BeT: constant)
//! ```
//!
//! Every demo is trained on (no validation split: neither peer validates these policies).
//! Every draw comes from ChaCha8 streams of the section's `seed` (weights and the method's own
//! start, such as C-BeT's k-means, from `Weights`; batches, negatives and the dropout seeds from
//! `Batches`; never libtorch's generator), so the same seed gives the same weights on the CPU, and a run resumed from its
//! checkpoint — after `kill -9` too — continues bit for bit.
//!
//! The checkpoint (`checkpoint-<method>.safetensors`, written atomically with checksums as the
//! diffusion network's) holds `meta.json` ([`BaselineMeta`]), `model.<name>`,
//! `optimizer.exp_avg.<name>`, `optimizer.exp_avg_sq.<name>`, the normalizer, `state.rng`,
//! `history.loss` and the method's own tensors (C-BeT: `bins.centres`).

use std::fmt::Debug;
use std::path::Path;

use indicatif::ProgressBar;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use serde::de::DeserializeOwned;
use tch::{Device, Kind, Tensor, nn};

use crate::engine::{ACTION_DIM, Dataset, Demonstration};
use crate::learning::checkpoint::{self, DatasetRecord, TensorFile, normalizer_tensors};
use crate::learning::data::{WindowShape, Windows, action_dim, fit_normalizer, observation_dim};
use crate::learning::optim::{AdamW, clip_grad_norm, cosine_with_warmup};
use crate::learning::parameters::Parameters;
use crate::learning::random::{self, Stream};
use crate::learning::resume::{
    Progress, Schedule, existing_checkpoint, file_sha256, first_and_final_loss, run_steps,
};
use crate::learning::{LearningError, Normalizer, TrainOptions, TrainingReport};
use crate::settings::Study;

/// Version of the checkpoint layout above.
pub const FORMAT: u32 = 1;

/// How a baseline is optimized.
#[derive(Debug, Clone, Copy)]
pub struct Optimization {
    pub batch_size: usize,
    pub steps: usize,
    pub learning_rate: f64,
    /// Linear warm-up steps before a cosine decay; `None`: a constant rate.
    pub cosine_warmup: Option<usize>,
    pub weight_decay: f64,
    pub adam_betas: [f64; 2],
    /// The gradients' total norm is clipped to this, if set.
    pub grad_clip: Option<f64>,
    pub checkpoint_every: usize,
    pub seed: u64,
}

/// A baseline method: its model, loss and sampler over normalized windows.
pub trait Baseline: Sized {
    /// Its name: its arm's.
    const NAME: &'static str;
    /// Its checkpoint's file name in a run directory, `checkpoint-<NAME>.safetensors`.
    const CHECKPOINT: &'static str;
    /// Its study section's name (`ibc`, `c_bet`).
    const SECTION: &'static str;
    /// The study stage that trains it (`train-<NAME>`).
    const STAGE: &'static str;
    /// The keys of its section that change how it acts, not what it learns: a rollout takes
    /// them from the study, a resumed training does not compare them.
    const ACTING_KEYS: &'static [&'static str];
    type Settings: Clone + PartialEq + Debug + Serialize + DeserializeOwned;
    fn settings(study: &Study) -> &Self::Settings;
    fn settings_mut(study: &mut Study) -> &mut Self::Settings;
    /// Its part of the `--quick` smoke profile (`crate::study::quick_profile`): a tiny model
    /// trained for a few steps.
    fn quick(settings: &mut Self::Settings);
    fn optimization(settings: &Self::Settings) -> Optimization;
    /// The training windows: τ_s (or W) observations and the actions at the same steps.
    fn window_shape(settings: &Self::Settings) -> WindowShape;
    /// A fresh model on `path` for observations and actions of `dims`, drawing its
    /// weights, and whatever it fits to the data first, from `rng`.
    fn fresh(
        settings: &Self::Settings,
        dims: Dims,
        windows: &Windows,
        path: &nn::Path,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self, LearningError>;
    /// The model `file` holds, built on `path` (its weights are loaded afterwards).
    fn restored(
        settings: &Self::Settings,
        dims: Dims,
        file: &TensorFile,
        path: &nn::Path,
    ) -> Result<Self, LearningError>;
    /// Its tensors that are not parameters, as the checkpoint names them.
    fn extra_tensors(&self) -> Vec<(String, Tensor)>;
    /// Whether AdamW decays the parameter `name`.
    fn decayed(name: &str) -> bool;
    /// The training loss of the windows at `index`, drawing what else it needs (negatives,
    /// dropout masks) from `rng`.
    fn loss(
        &self,
        settings: &Self::Settings,
        windows: &Windows,
        index: &Tensor,
        rng: &mut ChaCha8Rng,
    ) -> Tensor;
    /// One normalized chunk of actions (K·D_a, K = `window_shape`'s `action_steps`) per
    /// environment from normalized observation windows (B, τ_s, D_o) and goals (B, D_o),
    /// environment b drawing only from `rngs[b]`; `previous` holds the normalized actions this
    /// returned at the previous control step (empty at the first).
    fn act(
        &self,
        settings: &Self::Settings,
        observations: &Tensor,
        goals: &Tensor,
        previous: &[Vec<f64>],
        rngs: &mut [ChaCha8Rng],
    ) -> Vec<Vec<f64>>;
}

/// What a baseline's checkpoint says about itself (`meta.json`).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct BaselineMeta {
    pub format: u32,
    pub legible_version: String,
    /// `ibc` or `c-bet`.
    pub method: String,
    /// The study section that trained it.
    pub settings: serde_json::Value,
    pub observation_dim: usize,
    pub action_dim: usize,
    /// Optimizer steps done.
    pub step: usize,
    pub dataset: DatasetRecord,
}

impl BaselineMeta {
    /// The model's D_o and D_a.
    pub fn dims(&self) -> Dims {
        Dims {
            observation: self.observation_dim,
            action: self.action_dim,
        }
    }
}

/// D_o and D_a of a model's observations and actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    pub observation: usize,
    pub action: usize,
}

/// A model and its parameters.
pub struct Model<M> {
    pub model: M,
    pub parameters: Parameters,
}

impl<M: Baseline> Model<M> {
    fn fresh(
        settings: &M::Settings,
        dims: Dims,
        windows: &Windows,
        device: Device,
    ) -> Result<Self, LearningError> {
        let store = Parameters::store(device, Kind::Float);
        let mut rng = random::generator(M::optimization(settings).seed, Stream::Weights);
        let model = M::fresh(settings, dims, windows, &store.root(), &mut rng)?;
        Ok(Self {
            model,
            parameters: Parameters::of(store),
        })
    }

    fn restored(
        settings: &M::Settings,
        dims: Dims,
        file: &TensorFile,
        device: Device,
    ) -> Result<Self, LearningError> {
        let store = Parameters::store(device, Kind::Float);
        let model = M::restored(settings, dims, file, &store.root())?;
        let parameters = Parameters::of(store);
        parameters.load(file, "model.")?;
        Ok(Self { model, parameters })
    }
}

/// A loaded checkpoint, for rollouts.
pub struct Trained<M: Baseline> {
    pub model: M,
    pub parameters: Parameters,
    pub normalizer: Normalizer,
    pub settings: M::Settings,
    pub meta: BaselineMeta,
}

impl<M: Baseline> Trained<M> {
    /// The model, normalizer and settings of `path`, on `device`, frozen.
    pub fn load(path: &Path, device: Device) -> Result<Self, LearningError> {
        let file = TensorFile::open(path)?;
        let meta = read_meta(&file, M::NAME)?;
        let settings: M::Settings = serde_json::from_value(meta.settings.clone())
            .map_err(|error| file.error(format!("`meta.json` settings: {error}")))?;
        let normalizer = file.normalizer(meta.observation_dim, meta.action_dim)?;
        let Model {
            model,
            mut parameters,
        } = Model::<M>::restored(&settings, meta.dims(), &file, device)?;
        parameters.freeze();
        Ok(Self {
            model,
            parameters,
            normalizer,
            settings,
            meta,
        })
    }
}

fn read_meta(file: &TensorFile, method: &str) -> Result<BaselineMeta, LearningError> {
    let bytes = file.bytes("meta.json")?;
    if let Some(other) = crate::learning::checkpoint::meta_method(&bytes)
        && other != method
    {
        let (other, arms) = match other.as_str() {
            "diffusion" => (
                "the diffusion network".to_string(),
                "diffusion-policy or legibility-diffuser".to_string(),
            ),
            other => (other.to_string(), other.to_string()),
        };
        return Err(file.error(format!(
            "a checkpoint of {other}, not of {method}: evaluate it with --arm {arms}"
        )));
    }
    let meta: BaselineMeta = serde_json::from_slice(&bytes).map_err(|error| {
        file.error(format!(
            "`meta.json` is not a {method} checkpoint's: {error}"
        ))
    })?;
    if meta.format != FORMAT {
        return Err(file.error(format!(
            "checkpoint format {}, this build reads format {FORMAT}",
            meta.format
        )));
    }
    Ok(meta)
}

/// Everything that changes from step to step.
struct State<M> {
    model: Model<M>,
    progress: Progress,
}

/// Trains baseline `M` of `study` on `dataset` (read from `dataset_path`) into
/// `out/checkpoint-<M::NAME>.safetensors`; with `options.resume`, continues the checkpoint
/// there bit for bit.
pub fn train<M: Baseline>(
    study: &Study,
    dataset: &Dataset,
    dataset_path: &Path,
    out: &Path,
    options: TrainOptions,
    progress: &ProgressBar,
) -> Result<TrainingReport, LearningError> {
    let settings = M::settings(study);
    let optimization = M::optimization(settings);
    let device = crate::learning::device(&study.training.device)?;
    let sha256 = file_sha256(dataset_path)?;
    let path = out.join(M::CHECKPOINT);
    let dims = Dims {
        observation: dataset.demos.first().map_or(0, observation_dim),
        action: dataset.demos.first().map_or(ACTION_DIM, action_dim),
    };
    let demos: Vec<&Demonstration> = dataset.demos.iter().collect();
    let no_demos = || LearningError::Dataset {
        path: dataset_path.to_path_buf(),
        message: "holds no demonstrations".into(),
    };
    let windows_of = |normalizer: &Normalizer| {
        Windows::build(
            &demos,
            M::window_shape(settings),
            normalizer,
            Kind::Float,
            device,
        )
    };
    let (state, normalizer, windows, record, resumed_from) =
        match existing_checkpoint(&path, options)? {
            Some(file) => {
                let meta = read_meta(&file, M::NAME)?;
                check_same_run::<M>(&file, &meta, settings, &sha256, dataset_path)?;
                let normalizer = file.normalizer(dims.observation, dims.action)?;
                let windows = windows_of(&normalizer);
                let model = Model::<M>::restored(settings, dims, &file, device)?;
                let optimizer = optimizer_of(&model.parameters, &optimization);
                let named = model.parameters.named();
                let progress = Progress::restore(&file, named, optimizer, meta.step)?;
                let state = State { model, progress };
                (state, normalizer, windows, meta.dataset, Some(meta.step))
            }
            None => {
                let normalizer = fit_normalizer(&demos).ok_or_else(no_demos)?;
                let windows = windows_of(&normalizer);
                if windows.is_empty() {
                    return Err(LearningError::Dataset {
                        path: dataset_path.to_path_buf(),
                        message: "no training window: every demo is too short".into(),
                    });
                }
                let model = Model::<M>::fresh(settings, dims, &windows, device)?;
                let optimizer = optimizer_of(&model.parameters, &optimization);
                let rng = random::generator(optimization.seed, Stream::Batches);
                let state = State {
                    model,
                    progress: Progress::fresh(optimizer, rng),
                };
                let record = DatasetRecord {
                    path: dataset_path.to_path_buf(),
                    sha256,
                    training_demos: (0..dataset.demos.len()).collect(),
                    validation_demos: Vec::new(),
                };
                (state, normalizer, windows, record, None)
            }
        };
    let mut state = state;
    let decayed: Vec<bool> = state
        .model
        .parameters
        .named()
        .iter()
        .map(|(name, _)| M::decayed(name))
        .collect();
    let tensors = state.model.parameters.tensors();
    let save = |state: &State<M>| -> Result<(), LearningError> {
        let meta = BaselineMeta {
            format: FORMAT,
            legible_version: env!("CARGO_PKG_VERSION").into(),
            method: M::NAME.into(),
            settings: serde_json::to_value(settings).expect("settings serialize"),
            observation_dim: dims.observation,
            action_dim: dims.action,
            step: state.progress.step,
            dataset: record.clone(),
        };
        checkpoint::write(&path, &state_tensors(state, &meta, &normalizer))
    };
    let schedule = Schedule::of(
        optimization.steps,
        optimization.checkpoint_every,
        options,
        resumed_from.is_some(),
    );
    let advance = |state: &mut State<M>| {
        let progress = &mut state.progress;
        let indices: Vec<i64> = (0..optimization.batch_size)
            .map(|_| progress.rng.random_range(0..windows.len()) as i64)
            .collect();
        let index = Tensor::from_slice(&indices).to_device(device);
        let loss = state
            .model
            .model
            .loss(settings, &windows, &index, &mut progress.rng);
        loss.backward();
        if let Some(max) = optimization.grad_clip {
            clip_grad_norm(&tensors, max);
        }
        let lr = optimization.learning_rate
            * optimization.cosine_warmup.map_or(1.0, |warmup| {
                cosine_with_warmup(progress.step, warmup, optimization.steps)
            });
        progress
            .optimizer
            .step_decaying(&tensors, lr, Some(&decayed));
        state.model.parameters.zero_grad();
        progress.losses.push(loss.double_value(&[]) as f32);
        progress.step += 1;
    };
    let (first_step, seconds) = run_steps(
        &mut state,
        |state| &state.progress,
        advance,
        save,
        schedule,
        progress,
        |state, rate| format!("loss {:.4} · {rate:.2} steps/s", state.progress.last_loss()),
    )?;
    let step = state.progress.step;
    let (first_loss, final_loss) = first_and_final_loss(&state.progress.losses);
    Ok(TrainingReport {
        checkpoint: path,
        step,
        steps: optimization.steps,
        resumed_from,
        parameters: state.model.parameters.count(),
        training_demos: record.training_demos.len(),
        validation_demos: 0,
        training_windows: windows.len(),
        validation_windows: 0,
        first_loss,
        final_loss,
        validation_loss: None,
        seconds,
        steps_per_second: (step - first_step) as f64 / seconds.max(1e-9),
        device: format!("{device:?}"),
    })
}

fn optimizer_of(parameters: &Parameters, optimization: &Optimization) -> AdamW {
    AdamW::new(
        &parameters.tensors(),
        optimization.adam_betas,
        optimization.weight_decay,
    )
}

/// The keys a resumed training does not compare: the acting ones and `checkpoint_every`.
fn skipped<M: Baseline>() -> Vec<&'static str> {
    let mut keys = M::ACTING_KEYS.to_vec();
    keys.push("checkpoint_every");
    keys
}

/// The settings a trained model acts with: `trained`'s, its acting keys taken from `asked`
/// (the study's; a key it leaves out at its default, as `ibc.warm_start`, is that default).
pub fn acting_settings<M: Baseline>(trained: &M::Settings, asked: &M::Settings) -> M::Settings {
    let mut merged = serde_json::to_value(trained).expect("settings serialize");
    let asked = serde_json::to_value(asked).expect("settings serialize");
    let map = merged.as_object_mut().expect("a section is a table");
    for key in M::ACTING_KEYS {
        match asked.get(*key) {
            Some(value) => map.insert(key.to_string(), value.clone()),
            None => map.remove(*key),
        };
    }
    serde_json::from_value(merged).expect("the same section's keys")
}

/// Refuses to resume a checkpoint of other settings or another dataset, naming what differs.
fn check_same_run<M: Baseline>(
    file: &TensorFile,
    meta: &BaselineMeta,
    settings: &M::Settings,
    sha256: &str,
    dataset_path: &Path,
) -> Result<(), LearningError> {
    let ours = serde_json::to_value(settings).expect("settings serialize");
    let differences: Vec<String> =
        crate::settings::differing_keys(&meta.settings, &ours, &skipped::<M>())
            .into_iter()
            .map(|(key, theirs, ours)| {
                format!("{}.{key}: checkpoint {theirs}, study {ours}", M::SECTION)
            })
            .collect();
    checkpoint::check_resumable(file, &differences, &meta.dataset, sha256, dataset_path)
}

fn state_tensors<M: Baseline>(
    state: &State<M>,
    meta: &BaselineMeta,
    normalizer: &Normalizer,
) -> Vec<(String, Tensor)> {
    let meta_json = serde_json::to_vec_pretty(meta).expect("the meta serializes");
    let mut tensors = vec![("meta.json".to_string(), Tensor::from_slice(&meta_json))];
    let parameters = &state.model.parameters;
    tensors.extend(parameters.named_for_file("model."));
    tensors.extend(state.progress.optimizer_tensors(parameters.named()));
    tensors.extend(normalizer_tensors(normalizer));
    tensors.extend(state.model.model.extra_tensors());
    tensors.extend(state.progress.state_tensors());
    tensors
}
