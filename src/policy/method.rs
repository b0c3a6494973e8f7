//! A learned method behind one trait: it declares its study section, its training stage, its
//! checkpoint, its arms and its part of the quick profile; it trains from a dataset into its
//! checkpoint in the run directory and loads a checkpoint into the policies of its arms. The
//! methods are in their own modules (`super::diffusion`, `super::baselines` over
//! `crate::baselines`), the registry in `super::methods`.

use std::path::Path;

use indicatif::ProgressBar;
use rand_chacha::ChaCha8Rng;

use super::Policy;
use crate::arms::Arm;
use crate::engine::Dataset;
use crate::learning::{LearningError, TrainOptions, TrainingReport};
use crate::settings::Study;

/// A method that could not train or load.
#[derive(Debug, thiserror::Error)]
pub enum MethodError {
    #[error(transparent)]
    Diffusion(#[from] LearningError),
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
    /// Its name (`legible train --method`).
    fn name(&self) -> &'static str;
    /// The study section of its settings (`training` for the diffusion network).
    fn section(&self) -> &'static str;
    /// The study stage that trains it.
    fn stage(&self) -> &'static str;
    /// The arms (`crate::arms`) its checkpoint samples.
    fn arms(&self) -> &'static [&'static str];
    /// Whether `arm` (one of its arms) samples with the study's `[guidance]` (`Some(true)`),
    /// with w = 0 (`Some(false)`), or takes no guidance at all (`None`).
    fn guided(&self, arm: &str) -> Option<bool>;
    /// Its part of the `--quick` smoke profile (`crate::study::quick_profile`).
    fn quick(&self, study: &mut Study);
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
