//! Learned methods behind one trait: a method trains from a dataset into its checkpoint in the
//! run directory and loads a checkpoint into the policies of its arms. The methods: the
//! diffusion network (`[training]`, `checkpoint.safetensors`, [`DIFFUSION`]), IBC (`[ibc]`,
//! `checkpoint-ibc.safetensors`) and C-BeT (`[c_bet]`, `checkpoint-c-bet.safetensors`), the
//! last two in `super::baselines`; the registry (`crate::arms`) says which method each learned
//! arm samples.

use std::path::Path;

use indicatif::ProgressBar;
use rand_chacha::ChaCha8Rng;

use super::{LearnedArm, Policy};
use crate::arms::Arm;
use crate::diffusion::{DiffusionError, TrainOptions, TrainedModel, TrainingReport};
use crate::engine::Dataset;
use crate::settings::Study;

/// A method that could not train or load.
#[derive(Debug, thiserror::Error)]
pub enum MethodError {
    #[error(transparent)]
    Diffusion(#[from] DiffusionError),
    /// A checkpoint trained on another scene: its observations are not the task's.
    #[error(
        "checkpoint {}: trained on observations of {trained} values, where the study's task \
         observes {task} (another scene or task?)", path.display()
    )]
    ObservationDim {
        path: std::path::PathBuf,
        trained: usize,
        task: usize,
    },
}

/// A learned method.
pub trait LearnedMethod: Sync {
    /// Its name: the study section of its settings (`training` for the diffusion network).
    fn name(&self) -> &'static str;
    /// The study stage that trains it.
    fn stage(&self) -> &'static str;
    /// Its checkpoint's file name in the run directory.
    fn checkpoint_file(&self) -> &'static str;
    /// The study settings its training depends on (a part of the train stage's key).
    fn training_settings(&self, study: &Study) -> serde_json::Value;
    /// Trains on `dataset` (read from `dataset_path`) into `out/<checkpoint_file>`; with
    /// `options.resume`, continues the checkpoint there bit for bit.
    fn train(
        &self,
        study: &Study,
        dataset: &Dataset,
        dataset_path: &Path,
        out: &Path,
        options: TrainOptions,
        progress: &ProgressBar,
    ) -> Result<TrainingReport, MethodError>;
    /// The trained method of `checkpoint`, on the study's device,
    /// for observations of `observation_dim` (the task's D_o).
    fn load(
        &self,
        study: &Study,
        checkpoint: &Path,
        observation_dim: usize,
    ) -> Result<Box<dyn TrainedMethod>, MethodError>;
}

/// A loaded checkpoint.
pub trait TrainedMethod {
    /// D_o of the observations it was trained on.
    fn observation_dim(&self) -> usize;
    /// The study keys its checkpoint was trained with that `study` sets otherwise (the device
    /// aside), as `section.key: checkpoint ≠ study` lines: the checkpoint's network is what
    /// samples.
    fn differences(&self, study: &Study) -> Vec<String>;
    /// The policy of `arm` (one of this method's arms) as `study` sets it, for a batch of
    /// episodes with one generator each.
    fn policy<'a>(
        &'a self,
        arm: &Arm,
        study: &Study,
        rngs: Vec<ChaCha8Rng>,
    ) -> Box<dyn Policy + 'a>;
}

/// The method a registry arm of `source` samples, if it is a learned one.
pub fn method_of(source: crate::arms::Source) -> Option<&'static dyn LearnedMethod> {
    match source {
        crate::arms::Source::Diffusion { .. } => Some(&DIFFUSION),
        crate::arms::Source::Ibc => Some(&super::baselines::IBC),
        crate::arms::Source::CBet => Some(&super::baselines::C_BET),
        _ => None,
    }
}

/// The goal-conditioned diffusion network of Legibility Diffuser and Diffusion Policy.
pub struct Diffusion;

/// The diffusion method.
pub static DIFFUSION: Diffusion = Diffusion;

impl LearnedMethod for Diffusion {
    fn name(&self) -> &'static str {
        "training"
    }

    fn stage(&self) -> &'static str {
        "train"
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
        let device = crate::diffusion::train::device(&study.training.device)?;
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
        Box::new(super::GuidedDiffusion::new(
            learned.name,
            self,
            learned.schedule,
            learned.sampler,
            rngs,
        ))
    }
}

/// A checkpoint trained on observations of `trained` values refused for a task observing
/// `task`.
pub fn check_observation_dim(
    checkpoint: &Path,
    trained: usize,
    task: usize,
) -> Result<(), MethodError> {
    if trained == task {
        return Ok(());
    }
    Err(MethodError::ObservationDim {
        path: checkpoint.to_path_buf(),
        trained,
        task,
    })
}

/// The keys of study section `section` a checkpoint was trained with (`trained`) that the
/// study sets otherwise (`asked`), but `skip`, as `section.key: checkpoint ≠ study` lines.
pub fn differences(
    section: &str,
    trained: &serde_json::Value,
    asked: &serde_json::Value,
    skip: &[&str],
) -> Vec<String> {
    crate::settings::differing_keys(trained, asked, skip)
        .into_iter()
        .map(|(key, trained, asked)| format!("{section}.{key}: {trained} ≠ {asked}"))
        .collect()
}
