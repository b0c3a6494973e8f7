//! `results.json`: what a run found, per arm (DESIGN.md, "Files a run writes"; the field names
//! are the interface).
//!
//! Legibility statistics are over each arm's normalized Eq. 8 scores (`Episode::legibility`),
//! one per episode; episodes without one (no dataset to normalize by) are left out of them.
//! **Failed rollouts count**: as in the paper, which scores all 50 seeds, a rollout that never
//! lifted its target keeps an Eq. 8 score, computed as the authors' evaluation computes it: up
//! to its closest approach to a block in the second half of its recording, as a reach for that
//! block (`legibility::failure_cut`); it also counts as a failure in the success rate. Beside
//! the mean over all episodes, `legibility_success_mean` is the mean over the successful ones
//! alone, so that no arm looks legible by failing.
//!
//! Dragan's legibility of every block-reach rollout (`Episode::dragan_legibility`, the
//! oracle's functional with its observer) is summarized beside it, `dragan_legibility_mean`
//! and `_std`, over every episode that has one, failures included (it needs no lift).
//!
//! Welch's two-sided t-tests, on each measure (`measure`: `eq8`, `dragan`), compare the
//! reference arm, Legibility Diffuser
//! ([`super::LEGIBILITY_DIFFUSER`]), with every other arm; without it the oracle
//! ([`super::ORACLE`]) is the reference; without either there are no tests. Where the tuned
//! row ran ([`crate::arms::LEGIBILITY_DIFFUSER_TUNED`]), it is also tested against Diffusion
//! Policy (`a` the tuned row, `b` Diffusion Policy). A pair whose test is undefined (fewer
//! than 2 scores on a side, or both constant) is left out.

use std::collections::BTreeMap;
use std::path::Path;

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::{DIFFUSION_POLICY, LEGIBILITY_DIFFUSER, ORACLE};
use crate::arms::LEGIBILITY_DIFFUSER_TUNED;
use crate::eval::Episode;
use crate::files::{self, WriteError};
use crate::legibility::ScoreNormalization;
use crate::stats::{bootstrap_mean_ci95, mean, sample_std, success_rate, welch_t_test};

/// The whole `results.json`; maps are sorted by key, so the same numbers give the same bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// Arm name → its statistics.
    pub arms: BTreeMap<String, ArmResult>,
    /// Target name → min and max of the raw Eq. 8 over the successful demos with that target.
    pub normalization: BTreeMap<String, ScoreNormalization>,
    /// The reference arm against every other (see the module doc).
    pub ttests: Vec<TTestRow>,
    /// Stage name → wall-clock seconds (not written when empty: a kitchen difficulty's
    /// results, whose run records its stages once for all).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub seconds_per_stage: BTreeMap<String, f64>,
}

/// One arm's numbers. `null` in JSON where a statistic is undefined.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmResult {
    /// Episodes (seeds).
    pub n: usize,
    /// Mean of the normalized Eq. 8 scores; `None` without scores.
    pub legibility_mean: Option<f64>,
    /// Their sample standard deviation; `None` for fewer than 2 scores.
    pub legibility_std: Option<f64>,
    /// 95% percentile bootstrap interval [lo, hi] of the mean; `None` without scores or
    /// resamples.
    pub legibility_ci95: Option<[f64; 2]>,
    /// Fraction of successful episodes; `None` for no episodes.
    pub success_rate: Option<f64>,
    /// Mean of the normalized Eq. 8 scores of the successful episodes alone; `None` without.
    pub legibility_success_mean: Option<f64>,
    /// Mean and sample standard deviation of the score under the task's comparison setting
    /// (`Episode::legibility_variant`: block reach's Eq. 8 in the other norm, the kitchen's
    /// Eq. 9 with the other t_max); `None` where the episodes have none.
    #[serde(default)]
    pub legibility_variant_mean: Option<f64>,
    #[serde(default)]
    pub legibility_variant_std: Option<f64>,
    /// Mean and sample standard deviation of Dragan's legibility of the executed reaches.
    pub dragan_legibility_mean: Option<f64>,
    pub dragan_legibility_std: Option<f64>,
    /// Success as a count, where the task has one (the kitchen's Table II: g*'s objects done
    /// at the end, `Episode::success_count`): mean and sample std; absent, and not written,
    /// otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objects_done_mean: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objects_done_std: Option<f64>,
}

impl ArmResult {
    /// The statistics of `episodes`, whose normalized scores are `scores`
    /// ([`normalized_scores`]); the interval's resamples are drawn from `rng`.
    pub fn of(
        episodes: &[Episode],
        scores: &[f64],
        bootstrap_resamples: usize,
        rng: &mut impl Rng,
    ) -> Self {
        let outcomes: Vec<bool> = episodes.iter().map(|episode| episode.success).collect();
        let success_scores = normalized_scores(episodes.iter().filter(|episode| episode.success));
        let dragan = dragan_scores(episodes);
        let done = objects_done(episodes);
        let variant: Vec<f64> = episodes
            .iter()
            .filter_map(|episode| episode.legibility_variant)
            .collect();
        ArmResult {
            n: episodes.len(),
            legibility_mean: mean(scores),
            legibility_std: sample_std(scores),
            legibility_ci95: bootstrap_mean_ci95(scores, bootstrap_resamples, rng),
            success_rate: success_rate(&outcomes),
            legibility_success_mean: mean(&success_scores),
            legibility_variant_mean: mean(&variant),
            legibility_variant_std: sample_std(&variant),
            dragan_legibility_mean: mean(&dragan),
            dragan_legibility_std: sample_std(&dragan),
            objects_done_mean: mean(&done),
            objects_done_std: sample_std(&done),
        }
    }
}

/// Welch's two-sided test of mean legibility(a) = mean legibility(b) on one measure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TTestRow {
    /// [`EQ8`], [`EQ9`], [`DRAGAN`] or [`OBJECTS_DONE`].
    pub measure: String,
    pub a: String,
    pub b: String,
    pub t: f64,
    pub df: f64,
    pub p: f64,
}

/// Statistics of every arm in `arms` (arm name → its episodes), Welch's tests of the reference
/// arm against the others (module doc; the episodes' `legibility` labelled `measure`: [`EQ8`]
/// for block reach, [`EQ9`] for the kitchen, whose object counts are tested too), with
/// `normalization` and `seconds_per_stage` copied.
/// Bootstrap intervals use `bootstrap_resamples` resamples drawn from `rng`, arm after arm in
/// name order, so the same generator state gives the same results.
pub fn compute_results(
    arms: &BTreeMap<String, Vec<Episode>>,
    normalization: &BTreeMap<String, ScoreNormalization>,
    seconds_per_stage: BTreeMap<String, f64>,
    bootstrap_resamples: usize,
    measure: &str,
    rng: &mut impl Rng,
) -> Results {
    let scores: BTreeMap<&str, Vec<f64>> = arms
        .iter()
        .map(|(arm, episodes)| (arm.as_str(), normalized_scores(episodes)))
        .collect();
    let dragan: BTreeMap<&str, Vec<f64>> = arms
        .iter()
        .map(|(arm, episodes)| (arm.as_str(), dragan_scores(episodes)))
        .collect();
    let done: BTreeMap<&str, Vec<f64>> = arms
        .iter()
        .map(|(arm, episodes)| (arm.as_str(), objects_done(episodes)))
        .collect();
    let mut ttests = reference_ttests(measure, &scores);
    ttests.extend(reference_ttests(DRAGAN, &dragan));
    ttests.extend(reference_ttests(OBJECTS_DONE, &done));
    for (label, values) in [(measure, &scores), (DRAGAN, &dragan), (OBJECTS_DONE, &done)] {
        ttests.extend(pair_ttest(
            label,
            values,
            LEGIBILITY_DIFFUSER_TUNED,
            DIFFUSION_POLICY,
        ));
    }
    let arm_results = arms
        .iter()
        .map(|(arm, episodes)| {
            let result = ArmResult::of(episodes, &scores[arm.as_str()], bootstrap_resamples, rng);
            (arm.clone(), result)
        })
        .collect();
    Results {
        arms: arm_results,
        normalization: normalization.clone(),
        ttests,
        seconds_per_stage,
    }
}

/// The arm the t-tests compare the others with: Legibility Diffuser, else the oracle.
pub fn reference_arm<'a>(arms: impl IntoIterator<Item = &'a str>) -> Option<&'static str> {
    let arms: Vec<&str> = arms.into_iter().collect();
    [LEGIBILITY_DIFFUSER, ORACLE]
        .into_iter()
        .find(|reference| arms.contains(reference))
}

/// Writes `results` as pretty-printed JSON (and a final newline) to `path`, atomically.
pub fn write_results(path: &Path, results: &Results) -> Result<(), WriteError> {
    let mut text = serde_json::to_string_pretty(results)
        .expect("results have string keys and numbers: they always serialize");
    text.push('\n');
    files::write_atomic(path, text.as_bytes())
}

/// The normalized Eq. 8 scores of the episodes that have one, in episode order.
pub fn normalized_scores<'a>(episodes: impl IntoIterator<Item = &'a Episode>) -> Vec<f64> {
    episodes
        .into_iter()
        .filter_map(|episode| episode.legibility)
        .collect()
}

/// Dragan's legibility of the episodes that have one, in episode order.
pub fn dragan_scores(episodes: &[Episode]) -> Vec<f64> {
    episodes
        .iter()
        .filter_map(|episode| episode.dragan_legibility)
        .collect()
}

/// The episodes' success counts (`Episode::success_count`: the kitchen's g*'s objects done),
/// in episode order; none for a task without one.
pub fn objects_done(episodes: &[Episode]) -> Vec<f64> {
    episodes.iter().filter_map(Episode::success_count).collect()
}

/// The `measure` of a t-test on the normalized Eq. 8 scores.
pub const EQ8: &str = "eq8";
/// The `measure` of a t-test on the kitchen's Eq. 9 scores.
pub const EQ9: &str = "eq9";
/// The `measure` of a t-test on the kitchen's counts of g*'s objects done.
pub const OBJECTS_DONE: &str = "objects_done";
/// The `measure` of a t-test on Dragan's legibility.
pub const DRAGAN: &str = "dragan";

/// Welch's test on `measure` of the reference arm against every other arm, in name order;
/// arms without scores are left out.
fn reference_ttests(measure: &str, scores: &BTreeMap<&str, Vec<f64>>) -> Vec<TTestRow> {
    let Some(reference) = reference_arm(scores.keys().copied()) else {
        return Vec::new();
    };
    scores
        .keys()
        .filter(|arm| **arm != reference)
        .filter_map(|arm| pair_ttest(measure, scores, reference, arm))
        .collect()
}

/// Welch's test of arm `a` against arm `b` on `measure`, if both have scores that define one.
fn pair_ttest(
    measure: &str,
    scores: &BTreeMap<&str, Vec<f64>>,
    a: &str,
    b: &str,
) -> Option<TTestRow> {
    let test = welch_t_test(scores.get(a)?, scores.get(b)?)?;
    Some(TTestRow {
        measure: measure.to_string(),
        a: a.to_string(),
        b: b.to_string(),
        t: test.t,
        df: test.df,
        p: test.p,
    })
}
