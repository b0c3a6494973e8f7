//! What a dataset holds: demos per target and per mode, their lengths, the spread of their
//! raw Eq. 8 legibility, and the sideways deviation of their paths at mid-way (the mark of
//! the modes). Computed from the dataset's arrays alone, so it describes imported files too.

use std::collections::BTreeMap;

use super::{Blocks, Criteria, Target, judge, opposing, positions};
use crate::demos::DemosError;
use crate::engine::{Dataset, Demonstration};
use crate::legibility::eq8_score;

/// Smallest, median and largest of some values.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

impl Spread {
    /// `None` for no values; the median of an even count is the mean of the middle two.
    pub fn of(values: &[f64]) -> Option<Self> {
        let median = crate::stats::median(values)?;
        Some(Self {
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            median,
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// The demos reaching for one target.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TargetSummary {
    pub demos: usize,
    /// Length T in control steps.
    pub steps: Spread,
    /// Eq. 8 before normalization, g⁻ the nearest other block's start.
    pub legibility_raw: Spread,
}

/// The demos of one path mode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModeSummary {
    pub demos: usize,
    /// Demos per target.
    pub targets: BTreeMap<String, usize>,
    /// See [`midway_lateral_deviation`] (m); `None` if no path got half-way.
    pub midway_lateral_m: Option<Spread>,
}

/// A dataset at a glance; maps are sorted by name.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DatasetSummary {
    pub demos: usize,
    pub targets: BTreeMap<String, TargetSummary>,
    /// By the demos' `mode` attribute; `unknown` for demos without one.
    pub modes: BTreeMap<String, ModeSummary>,
}

/// Summarizes `dataset`, scoring every path by Eq. 8 in `norm` with τ_a = `action_steps` until
/// its lift (by `criteria`; to the end of the demo when there is none).
pub fn summarize(
    dataset: &Dataset,
    blocks: &Blocks,
    criteria: &Criteria,
    action_steps: usize,
    norm: crate::legibility::Eq8Norm,
) -> Result<DatasetSummary, DemosError> {
    let mut per_target: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    let mut per_mode: BTreeMap<String, (BTreeMap<String, usize>, Vec<f64>)> = BTreeMap::new();
    for demo in &dataset.demos {
        let target = target_of(demo, blocks)?;
        let lift_step = judge(demo, target, criteria).ok();
        let start = positions(&demo.objects[0]);
        let opposing_goal = start[opposing(target, &start).index()];
        let score = eq8_score(
            &demo.ee_position,
            opposing_goal,
            lift_step,
            action_steps,
            norm,
        );
        let (steps, scores) = per_target.entry(demo.target.clone()).or_default();
        steps.push(demo.steps() as f64);
        scores.push(score);
        let mode = demo.mode.clone().unwrap_or_else(|| "unknown".into());
        let (targets, deviations) = per_mode.entry(mode).or_default();
        *targets.entry(demo.target.clone()).or_default() += 1;
        deviations.extend(midway_lateral_deviation(demo, target));
    }
    Ok(DatasetSummary {
        demos: dataset.demos.len(),
        targets: per_target
            .into_iter()
            .map(|(name, (steps, scores))| {
                let summary = TargetSummary {
                    demos: steps.len(),
                    steps: Spread::of(&steps).expect("a target listed has a demo"),
                    legibility_raw: Spread::of(&scores).expect("one score per demo"),
                };
                (name, summary)
            })
            .collect(),
        modes: per_mode
            .into_iter()
            .map(|(name, (targets, deviations))| {
                let summary = ModeSummary {
                    demos: targets.values().sum(),
                    targets,
                    midway_lateral_m: Spread::of(&deviations),
                };
                (name, summary)
            })
            .collect(),
    })
}

/// The demo's target, if it is one of the scene's blocks (by its body name).
pub fn target_of(demo: &Demonstration, blocks: &Blocks) -> Result<Target, DemosError> {
    blocks
        .targets()
        .find(|&target| blocks.name(target) == demo.target)
        .ok_or_else(|| DemosError::UnknownTarget {
            target: demo.target.clone(),
            known: blocks.names().to_vec(),
        })
}

/// How far the end-effector path swings sideways, at mid-way: in the table plane, with the
/// straight line from the start x₀ to the target block b* (both at step 0), the signed
/// distance across that line, positive away from the other block, where the path first
/// reaches half the line's length along it (linearly interpolated between control steps).
/// `None` if it never does. Direct and high-arc paths give ≈ 0, wide ones > 0, paths toward
/// the other block < 0.
pub fn midway_lateral_deviation(demo: &Demonstration, target: Target) -> Option<f64> {
    let start = demo.ee_position[0];
    let blocks = positions(&demo.objects[0]);
    let goal = blocks[target.index()];
    let other = blocks[opposing(target, &blocks).index()];
    let across = super::script::away_from(start, goal, other);
    let (dx, dy) = (goal[0] - start[0], goal[1] - start[1]);
    let length = dx.hypot(dy);
    let along = |p: &[f64; 3]| ((p[0] - start[0]) * dx + (p[1] - start[1]) * dy) / length;
    let sideways = |p: &[f64; 3]| (p[0] - start[0]) * across[0] + (p[1] - start[1]) * across[1];
    let half = length / 2.0;
    demo.ee_position.windows(2).find_map(|pair| {
        let (a, b) = (along(&pair[0]), along(&pair[1]));
        (a < half && b >= half).then(|| {
            let w = (half - a) / (b - a);
            (1.0 - w) * sideways(&pair[0]) + w * sideways(&pair[1])
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreads_take_the_middle_value() {
        let odd = Spread::of(&[3.0, 1.0, 2.0]).unwrap();
        assert_eq!((odd.min, odd.median, odd.max), (1.0, 2.0, 3.0));
        assert_eq!(Spread::of(&[4.0, 1.0, 2.0, 3.0]).unwrap().median, 2.5);
        assert_eq!(Spread::of(&[]), None);
    }

    #[test]
    fn the_midway_deviation_is_measured_across_the_straight_line() {
        // Start at the origin, target at (0.4, 0), other block at (0.4, −0.2): "away" is +y.
        // The path goes (0, 0) → (0.1, 0.05) → (0.3, 0.15) → (0.4, 0): half-way, x = 0.2, is
        // crossed between the 2nd and 3rd points, at y = 0.05 + ½ · 0.10 = 0.10.
        let path = [
            [0.0, 0.0, 0.5],
            [0.1, 0.05, 0.4],
            [0.3, 0.15, 0.3],
            [0.4, 0.0, 0.1],
        ];
        let demo = Demonstration {
            target: "block_left".into(),
            mode: None,
            ee_position: path.to_vec(),
            gripper_opening: vec![0.08; 4],
            objects: vec![vec![0.4, 0.0, 0.025, 0.4, -0.2, 0.025]; 4],
            actions: vec![vec![0.0; 4]; 4],
            goal: None,
        };
        let deviation = midway_lateral_deviation(&demo, Target(0)).unwrap();
        assert!((deviation - 0.10).abs() < 1e-12, "{deviation}");
        // Seen as reaching for the right block, "away" flips.
        let mut mirrored = demo.clone();
        mirrored.objects = vec![vec![0.4, 0.2, 0.025, 0.4, 0.0, 0.025]; 4];
        let deviation = midway_lateral_deviation(&mirrored, Target(1)).unwrap();
        assert!((deviation + 0.10).abs() < 1e-12, "{deviation}");
        // A path that stops short never gets half-way.
        let mut short = demo;
        short.ee_position = vec![[0.0, 0.0, 0.5], [0.1, 0.0, 0.5]];
        assert_eq!(midway_lateral_deviation(&short, Target(0)), None);
    }
}
