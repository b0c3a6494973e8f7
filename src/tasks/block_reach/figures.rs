//! Block reach's figures of a run, each as PNG and SVG under `figures/` (DESIGN.md, "Files a run writes"):
//!
//! - `rollouts`: every episode's end-effector path from above, one panel per arm and one for
//!   the dataset (the paper's Fig. 4), coloured by target, the oracle's plans dashed on each.
//! - `legibility_success`: per arm, mean normalized Eq. 8 legibility with its 95% bootstrap
//!   interval, and success rate; the dataset's mean as a reference line.
//! - `observer`: the observer's belief in the true goal, P(g* | ξ_{0→t}) (Dragan & Srinivasa
//!   2013, `legibility::goal_probability_series`), per arm: mean and 25–75% range over the
//!   episodes, against the fraction t / T of each path up to the lift.
//! - `learned_vs_optimized`: per learned arm ([`crate::report::is_learned`]), a histogram of each
//!   rollout's discrete Fréchet distance to the oracle's plan for the same target, titled
//!   with the arm's mean Dragan legibility beside the oracle's.
//!
//! "Up to the lift" is `ee_path[0..=success_step]`, or the whole path of a failed episode. The
//! observer's goals are the pre-grasp poses above the g* and g⁻ blocks where the episode found
//! them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::chart::SeriesLabelPosition;
use plotters::style::RGBColor;
use statrs::statistics::{Data, OrderStatistics};

use crate::engine::{Demonstration, Vec3};
use crate::eval::Episode;
use crate::legibility::{ObserverModel, goal_probability_series};
use crate::oracle::pregrasp;
use crate::plot::band_view::{BandSeries, BandView};
use crate::plot::bars_view::{Bar, BarPanel, BarsView};
use crate::plot::histogram_view::{HistogramPanel, HistogramView};
use crate::plot::rollouts_view::{PathPanel, RolloutsView, target_colour};
use crate::plot::{self, PlotError};
use crate::report::distance::{densify, discrete_frechet};
use crate::report::results::Results;
use crate::report::{DATASET, display_order, is_learned};

/// Points on the normalized time axis t / T ∈ [0, 1) of the observer figure.
const OBSERVER_SAMPLES: usize = 100;
/// Spacing (m) the paths are densified to before the Fréchet distance, so that it is within
/// this of the continuous distance whatever the arms' speeds.
const FRECHET_SPACING_M: f64 = 0.005;
const HISTOGRAM_BINS: usize = 25;

/// What the figures are drawn from.
pub struct FigureInputs<'a> {
    /// Arm name → its episodes (`rollouts/<arm>.jsonl`). An arm named [`DATASET`] gets no
    /// rollout panel of its own: the dataset panel is drawn from `demos`.
    pub episodes: &'a BTreeMap<String, Vec<Episode>>,
    /// The statistics of the same episodes ([`crate::report::compute_results`]).
    pub results: &'a Results,
    /// The training demonstrations, with their target names.
    pub demos: &'a [Demonstration],
    /// Target name (a scene object, as in `Episode::target`) → the oracle's planned
    /// end-effector path, (T + 1) × 3, ending at the target's pre-grasp pose.
    pub oracle_paths: &'a BTreeMap<String, Vec<Vec3>>,
    /// The task's objects (the targets), in its order: their colours.
    pub objects: &'a [String],
    /// Their nominal centres (m), in the same order.
    pub blocks: &'a [Vec3],
    /// The control step (s): dt of the observer model.
    pub control_dt: f64,
    /// The observer (λ, one prior per goal: g* and g⁻).
    pub observer: &'a ObserverModel,
    /// Height of the pre-grasp pose above a block centre (m): the observer's goals.
    pub pregrasp_height_m: f64,
}

/// Writes every figure that has something to show under `out_dir/figures/`, PNG and SVG;
/// returns the paths written. Figures without data (no learned arm or no oracle plan for
/// `learned_vs_optimized`, no arms for the others) are skipped.
pub fn write_figures(out_dir: &Path, inputs: &FigureInputs<'_>) -> Result<Vec<PathBuf>, PlotError> {
    let folder = crate::run_dir::RunDir::new(out_dir).figures();
    let mut written = Vec::new();
    let rollouts = rollouts_view(inputs);
    if !rollouts.panels.is_empty() {
        written.extend(plot::save(&rollouts, &folder.join("rollouts"))?);
    }
    let scores = scores_view(inputs.results);
    if scores.panels.iter().any(|panel| !panel.bars.is_empty()) {
        written.extend(plot::save(&scores, &folder.join("legibility_success"))?);
    }
    let observer = observer_view(inputs, &folder)?;
    if !observer.series.is_empty() {
        written.extend(plot::save(&observer, &folder.join("observer"))?);
    }
    let distances = distance_view(inputs);
    if !distances.panels.is_empty() {
        written.extend(plot::save(
            &distances,
            &folder.join("learned_vs_optimized"),
        )?);
    }
    Ok(written)
}

/// The colour of an arm in every figure but `rollouts` (where colour means the target): the
/// registry's (`crate::arms`).
pub fn arm_colour(arm: &str) -> RGBColor {
    let (r, g, b) = crate::arms::arm(arm).map_or(crate::arms::UNKNOWN_COLOUR, |arm| arm.colour);
    RGBColor(r, g, b)
}

/// `ee_path[0..=success_step]`, or the whole path without a lift.
pub fn path_until_lift(episode: &Episode) -> &[Vec3] {
    let end = episode.success_step.map_or(episode.ee_path.len(), |step| {
        (step + 1).min(episode.ee_path.len())
    });
    &episode.ee_path[..end]
}

/// The reach of an episode: its path up to the lift, cut at the point closest to the target's
/// pre-grasp pose (`pregrasp_height_m` above `goal`), so that it ends where the oracle's plan
/// ends rather than after the descent and the lift, which the plan does not contain.
pub fn reach_segment(episode: &Episode, pregrasp_height_m: f64) -> &[Vec3] {
    let path = path_until_lift(episode);
    let goal = pregrasp(episode.goal, pregrasp_height_m);
    let gap = |p: &Vec3| {
        (0..3)
            .map(|axis| (p[axis] - goal[axis]).powi(2))
            .sum::<f64>()
    };
    let closest = path
        .iter()
        .enumerate()
        .min_by(|(_, a), (_, b)| gap(a).total_cmp(&gap(b)))
        .map_or(0, |(index, _)| index);
    &path[..path.len().min(closest + 1)]
}

/// d_F between the episode's reach and the oracle's plan for its target, both densified to
/// [`FRECHET_SPACING_M`] (m); `None` without a plan for that target or without a path.
pub fn distance_to_plan(
    episode: &Episode,
    oracle_paths: &BTreeMap<String, Vec<Vec3>>,
    pregrasp_height_m: f64,
) -> Option<f64> {
    let plan = oracle_paths.get(&episode.target)?;
    let reach = reach_segment(episode, pregrasp_height_m);
    discrete_frechet(
        &densify(reach, FRECHET_SPACING_M),
        &densify(plan, FRECHET_SPACING_M),
    )
}

/// P(g* | ξ_{0→t}) of `episode` for t = 0..T−1 over its path up to the lift (T + 1 points),
/// the two goals the pre-grasp poses over the g* and g⁻ blocks at the start, in the order of
/// `objects` when g* is its first object, else g⁻ first; `None` for a target not in `objects`
/// or a path of fewer than 2 points.
pub fn target_belief(
    episode: &Episode,
    objects: &[String],
    observer: &ObserverModel,
    control_dt: f64,
    pregrasp_height_m: f64,
) -> Option<Vec<f64>> {
    let index = objects.iter().position(|name| *name == episode.target)?;
    let path = path_until_lift(episode);
    if path.len() < 2 {
        return None;
    }
    let slot = index.min(1);
    let mut goals = vec![pregrasp(episode.opposing_goal, pregrasp_height_m)];
    goals.insert(slot, pregrasp(episode.goal, pregrasp_height_m));
    let series = goal_probability_series(observer, &goals, path, control_dt);
    Some(series.iter().map(|row| row[slot]).collect())
}

/// `series` (values at t = 0..T−1 of a path of T steps) at the fractions `k / samples`,
/// k = 0..samples−1, by linear interpolation in t = fraction · T (the last value held).
fn resample(series: &[f64], samples: usize) -> Vec<f64> {
    let steps = series.len() as f64;
    (0..samples)
        .map(|k| {
            let t = k as f64 / samples as f64 * steps;
            let below = (t.floor() as usize).min(series.len() - 1);
            let above = (below + 1).min(series.len() - 1);
            let u = t - below as f64;
            series[below] + u.min(1.0) * (series[above] - series[below])
        })
        .collect()
}

fn rollouts_view<'a>(inputs: &FigureInputs<'a>) -> RolloutsView<'a> {
    let arms = display_order(inputs.episodes.keys().map(String::as_str));
    let mut panels: Vec<PathPanel<'a>> = arms
        .into_iter()
        .filter(|arm| *arm != DATASET)
        .map(|arm| {
            let episodes = &inputs.episodes[arm];
            let successes = episodes.iter().filter(|episode| episode.success).count();
            PathPanel {
                title: format!("{arm} ({successes}/{} lifted)", episodes.len()),
                paths: episodes
                    .iter()
                    .map(|episode| {
                        (
                            episode.ee_path.as_slice(),
                            target_colour(inputs.objects, &episode.target),
                        )
                    })
                    .collect(),
            }
        })
        .collect();
    if !inputs.demos.is_empty() {
        panels.push(PathPanel {
            title: format!("dataset ({} demos)", inputs.demos.len()),
            paths: inputs
                .demos
                .iter()
                .map(|demo| {
                    (
                        demo.ee_position.as_slice(),
                        target_colour(inputs.objects, &demo.target),
                    )
                })
                .collect(),
        });
    }
    RolloutsView {
        panels,
        objects: inputs.blocks,
        overlays: inputs
            .oracle_paths
            .iter()
            .map(|(target, path)| (path.as_slice(), target_colour(inputs.objects, target)))
            .collect(),
        title: "Block reach rollouts from above (dashed: the oracle's plan)".into(),
    }
}

fn scores_view(results: &Results) -> BarsView {
    let arms: Vec<&str> = display_order(results.arms.keys().map(String::as_str))
        .into_iter()
        .filter(|arm| *arm != DATASET)
        .collect();
    let legibility = arms
        .iter()
        .filter_map(|arm| {
            let result = &results.arms[*arm];
            Some(Bar {
                label: arm.to_string(),
                value: result.legibility_mean?,
                interval: result.legibility_ci95,
                colour: arm_colour(arm),
            })
        })
        .collect();
    let success = arms
        .iter()
        .filter_map(|arm| {
            Some(Bar {
                label: arm.to_string(),
                value: 100.0 * results.arms[*arm].success_rate?,
                interval: None,
                colour: arm_colour(arm),
            })
        })
        .collect();
    let dataset_mean = results.arms.get(DATASET).and_then(|d| d.legibility_mean);
    BarsView {
        panels: vec![
            BarPanel {
                title: "legibility (normalized Eq. 8): mean, 95% bootstrap interval".into(),
                y_desc: "legibility".into(),
                bars: legibility,
                reference: dataset_mean.map(|mean| (mean, format!("dataset mean {mean:.2}"))),
            },
            BarPanel {
                title: "success rate".into(),
                y_desc: "success (%)".into(),
                bars: success,
                reference: None,
            },
        ],
        title: "Block reach: legibility and success per arm".into(),
    }
}

fn observer_view(inputs: &FigureInputs<'_>, folder: &Path) -> Result<BandView, PlotError> {
    inputs
        .observer
        .validate(2)
        .map_err(|error| PlotError::Draw {
            figure: folder.join("observer").display().to_string(),
            message: error.to_string(),
        })?;
    let x: Vec<f64> = (0..OBSERVER_SAMPLES)
        .map(|k| k as f64 / OBSERVER_SAMPLES as f64)
        .collect();
    let series = display_order(inputs.episodes.keys().map(String::as_str))
        .into_iter()
        .filter_map(|arm| {
            let beliefs: Vec<Vec<f64>> = inputs.episodes[arm]
                .iter()
                .filter_map(|episode| {
                    target_belief(
                        episode,
                        inputs.objects,
                        inputs.observer,
                        inputs.control_dt,
                        inputs.pregrasp_height_m,
                    )
                })
                .map(|series| resample(&series, OBSERVER_SAMPLES))
                .collect();
            if beliefs.is_empty() {
                return None;
            }
            let at = |k: usize| beliefs.iter().map(|belief| belief[k]).collect::<Vec<f64>>();
            let centre = (0..OBSERVER_SAMPLES)
                .map(|k| at(k).iter().sum::<f64>() / beliefs.len() as f64)
                .collect();
            let band = (0..OBSERVER_SAMPLES)
                .map(|k| {
                    let mut values = Data::new(at(k));
                    [values.quantile(0.25), values.quantile(0.75)]
                })
                .collect();
            Some(BandSeries {
                label: format!("{arm} ({})", beliefs.len()),
                colour: arm_colour(arm),
                x: x.clone(),
                centre,
                band,
            })
        })
        .collect();
    Ok(BandView {
        series,
        title: "Observer's belief in the true goal: mean, 25–75% range".into(),
        x_desc: "fraction of the path up to the lift, t / T".into(),
        y_desc: "P(g* | ξ 0→t)".into(),
        x_range: (0.0, 1.0),
        y_range: (0.0, 1.0),
        legend: SeriesLabelPosition::LowerRight,
        x_ticks: crate::plot::tick_label,
        y_ticks: crate::plot::tick_label,
    })
}

fn distance_view(inputs: &FigureInputs<'_>) -> HistogramView {
    let panels = display_order(inputs.episodes.keys().map(String::as_str))
        .into_iter()
        .filter(|arm| is_learned(arm))
        .filter_map(|arm| {
            let values: Vec<f64> = inputs.episodes[arm]
                .iter()
                .filter_map(|episode| {
                    distance_to_plan(episode, inputs.oracle_paths, inputs.pregrasp_height_m)
                })
                .map(|metres| 100.0 * metres)
                .collect();
            if values.is_empty() {
                return None;
            }
            let median = Data::new(values.clone()).median();
            let dragan = |arm: &str| {
                inputs
                    .results
                    .arms
                    .get(arm)
                    .and_then(|result| result.dragan_legibility_mean)
            };
            let legibility = match (dragan(arm), dragan(crate::report::ORACLE)) {
                (Some(ours), Some(oracle)) => {
                    format!("; Dragan legibility {ours:.2} (oracle {oracle:.2})")
                }
                (Some(ours), None) => format!("; Dragan legibility {ours:.2}"),
                _ => String::new(),
            };
            Some(HistogramPanel {
                title: format!(
                    "{arm}: {} rollouts, median {median:.1} cm{legibility}",
                    values.len()
                ),
                colour: arm_colour(arm),
                values,
            })
        })
        .collect();
    HistogramView {
        panels,
        bins: HISTOGRAM_BINS,
        x_desc: "discrete Fréchet distance to the oracle's plan, reach only (cm)".into(),
        title: "Learned versus optimized: distance of each rollout to the oracle's plan".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_interpolates_in_normalized_time() {
        // T = 4 steps, values at t = 0..3; fractions 0, 0.25, …, 0.875 → t = 0, 0.5, …, 3.5.
        let series = [0.0, 1.0, 3.0, 7.0];
        let expected = [0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 7.0, 7.0];
        assert_eq!(resample(&series, 8), expected);
    }
}
