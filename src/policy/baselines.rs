//! IBC and C-BeT as learned methods ([`BaselineMethod`]: trained by `crate::baselines::train`,
//! loaded into [`Trained`]) and as arms ([`BaselinePolicy`]): raw observations and goals in,
//! normalized as in training, one action per environment out (one control step per call). Each
//! method's name, section, stage, checkpoint and quick settings are its `Baseline` impl's
//! (`crate::baselines::ibc`, `crate::baselines::cbet`); its one arm is its name.

use std::marker::PhantomData;
use std::path::Path;

use indicatif::ProgressBar;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::method::{LearnedMethod, MethodError, TrainedMethod};
use super::{Goals, Policy, PolicyError};
use crate::arms::Arm;
use crate::baselines::train::acting_settings;
use crate::baselines::{Baseline, BehaviorTransformer, EnergyMlp, Trained};
use crate::engine::{Action, Dataset};
use crate::learning::{TrainOptions, TrainingReport};
use crate::settings::Study;

/// Baseline `M` as a learned method.
pub struct BaselineMethod<M>(PhantomData<fn() -> M>);

/// Implicit BC.
pub static IBC: BaselineMethod<EnergyMlp> = BaselineMethod(PhantomData);
/// C-BeT.
pub static C_BET: BaselineMethod<BehaviorTransformer> = BaselineMethod(PhantomData);

impl<M: Baseline + 'static> LearnedMethod for BaselineMethod<M> {
    fn name(&self) -> &'static str {
        M::NAME
    }

    fn section(&self) -> &'static str {
        M::SECTION
    }

    fn stage(&self) -> &'static str {
        M::STAGE
    }

    fn arms(&self) -> &'static [&'static str] {
        const { &[M::NAME] }
    }

    fn guided(&self, _arm: &str) -> Option<bool> {
        None
    }

    fn quick(&self, study: &mut Study) {
        M::quick(M::settings_mut(study));
    }

    fn checkpoint_file(&self) -> &'static str {
        M::CHECKPOINT
    }

    fn training_settings(&self, study: &Study) -> serde_json::Value {
        serde_json::to_value(M::settings(study)).expect("settings serialize")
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
        Ok(crate::baselines::train::train::<M>(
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
        let device = crate::learning::device(&study.training.device)?;
        let trained = Trained::<M>::load(checkpoint, device)?;
        super::method::check_observation_dim(
            checkpoint,
            trained.meta.observation_dim,
            observation_dim,
        )?;
        Ok(Box::new(trained))
    }
}

impl<M: Baseline + 'static> TrainedMethod for Trained<M> {
    fn observation_dim(&self) -> usize {
        self.meta.observation_dim
    }

    fn differences(&self, study: &Study) -> Vec<String> {
        let asked = serde_json::to_value(M::settings(study)).expect("settings serialize");
        // The acting keys are the study's in every rollout (`BaselinePolicy`).
        super::method::differences(M::SECTION, &self.meta.settings, &asked, M::ACTING_KEYS)
    }

    fn policy<'a>(
        &'a self,
        arm: &Arm,
        study: &Study,
        rngs: Vec<ChaCha8Rng>,
    ) -> Box<dyn Policy + 'a> {
        Box::new(BaselinePolicy {
            name: arm.name,
            trained: self,
            settings: acting_settings::<M>(&self.settings, M::settings(study)),
            rngs,
            previous: Vec::new(),
        })
    }
}

/// A trained baseline acting for a batch of environments, one generator each, with the
/// checkpoint's settings but the study's acting keys (`Baseline::ACTING_KEYS`).
pub struct BaselinePolicy<'a, M: Baseline> {
    name: &'static str,
    trained: &'a Trained<M>,
    settings: M::Settings,
    rngs: Vec<ChaCha8Rng>,
    /// The normalized actions of the previous call, one per environment (none before the first).
    previous: Vec<Vec<f64>>,
}

impl<M: Baseline> Policy for BaselinePolicy<'_, M> {
    fn name(&self) -> &str {
        self.name
    }

    fn observation_steps(&self) -> usize {
        M::window_shape(&self.settings).observation_steps
    }

    fn act(
        &mut self,
        observations: &[Vec<Vec<f64>>],
        goals: &Goals<'_>,
    ) -> Result<Vec<Vec<Action>>, PolicyError> {
        let trained = self.trained;
        let dim = trained.meta.observation_dim as i64;
        let batch = observations.len() as i64;
        let device = trained.parameters.device();
        let tensor = |values: Vec<f64>, shape: &[i64]| Tensor::from_slice(&values).reshape(shape);
        let flat: Vec<f64> = observations.iter().flatten().flatten().copied().collect();
        let steps = flat.len() as i64 / (batch * dim).max(1);
        let normalized = |values: Tensor, range: &crate::learning::MinMax| {
            range
                .normalize(&values)
                .to_kind(Kind::Float)
                .to_device(device)
        };
        let observations = normalized(
            tensor(flat, &[batch, steps, dim]),
            &trained.normalizer.observation,
        );
        let target: Vec<f64> = goals.target.iter().flatten().copied().collect();
        let goals = normalized(tensor(target, &[batch, dim]), &trained.normalizer.goal);
        self.previous = trained.model.act(
            &self.settings,
            &observations,
            &goals,
            &self.previous,
            &mut self.rngs,
        );
        let action_dim = trained.meta.action_dim;
        let actions = trained.normalizer.action.unnormalize(
            &tensor(self.previous.concat(), &[-1, action_dim as i64]).to_kind(Kind::Double),
        );
        let rows: Vec<f64> = Vec::try_from(actions.flatten(0, -1)).expect("doubles");
        let chunk = rows.len() / batch as usize;
        Ok(rows
            .chunks(chunk)
            .map(|environment| {
                environment
                    .chunks(action_dim)
                    .map(<[f64]>::to_vec)
                    .collect()
            })
            .collect())
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::json!({ M::SECTION: self.settings })
    }
}
