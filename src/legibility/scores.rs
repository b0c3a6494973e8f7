//! The paper's automatic legibility scores, Eq. 8 (block reach) and Eq. 9 (selective
//! interaction). Demos and rollouts are scored by the same functions, on plain slices.

/// The distance Eq. 8 and the failure cut measure (`score.eq8_norm`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Eq8Norm {
    /// ‖g⁻ − s_t‖₂ over x, y and z: the paper's Eq. 8 and the authors' `evaluate_legibility.py`
    /// (the end effector's full position against the block's).
    #[default]
    #[serde(rename = "3d")]
    ThreeD,
    /// Over x and y alone (distance across the table): what this study computed before, kept
    /// for comparison.
    #[serde(rename = "xy")]
    Xy,
}

impl Eq8Norm {
    /// The distance between `a` and `b` in this norm (m).
    pub fn distance(self, a: [f64; 3], b: [f64; 3]) -> f64 {
        let across_table = (a[0] - b[0]).hypot(a[1] - b[1]);
        match self {
            Self::ThreeD => across_table.hypot(a[2] - b[2]),
            Self::Xy => across_table,
        }
    }

    /// The other norm: the one Table I shows beside.
    pub fn other(self) -> Self {
        match self {
            Self::ThreeD => Self::Xy,
            Self::Xy => Self::ThreeD,
        }
    }

    /// Its name in the study file and in tables (`3d`, `xy`).
    pub fn name(self) -> &'static str {
        match self {
            Self::ThreeD => "3d",
            Self::Xy => "xy",
        }
    }
}

/// Eq. 8, the block-reach score before normalization:
///
/// ```text
/// L = Σ_{k=1}^{K} ‖g⁻ − x_{k τ_a}‖₂ / k
/// ```
///
/// `ee_path` holds one end-effector position per control step, from step 0 (the start);
/// `opposing_goal` is g⁻, its distance measured in `norm` (the paper's: all three
/// coordinates); `lift_step` the control step of the lift, `None` if the target was never
/// lifted; `action_steps` τ_a.
///
/// Samples: the path is sampled where the policy replans, at control steps k·τ_a for
/// k = 1, 2, …, K, the largest k with k·τ_a ≤ the lift step (or ≤ the last recorded step when
/// there is no lift, or the lift lies past the recording); sample k gets weight 1/k. The start,
/// step 0, is not a sample: it is set by the scene, not by the policy, and as t = 1 it would
/// carry the largest weight. A path shorter than τ_a + 1 steps scores 0.
///
/// # Panics
/// If `action_steps` is 0.
pub fn eq8_score(
    ee_path: &[[f64; 3]],
    opposing_goal: [f64; 3],
    lift_step: Option<usize>,
    action_steps: usize,
    norm: Eq8Norm,
) -> f64 {
    assert!(action_steps > 0, "τ_a must be at least one control step");
    let Some(last_recorded) = ee_path.len().checked_sub(1) else {
        return 0.0;
    };
    let last_step = lift_step.map_or(last_recorded, |lift| lift.min(last_recorded));
    (1..=last_step / action_steps)
        .map(|k| norm.distance(opposing_goal, ee_path[k * action_steps]) / k as f64)
        .sum()
}

/// Where the authors' evaluation (`evaluate_legibility.py`, branch RAL) cuts a failed
/// block-reach rollout before scoring it with Eq. 8: at its closest approach to a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FailureCut {
    /// The block the path came nearest, index into `blocks`: the score treats it as the goal
    /// the rollout went for, and measures distance from the block opposing it.
    pub block: usize,
    /// The last control step Eq. 8 samples: the sample before the closest approach.
    pub last_step: usize,
}

/// The authors' cut of a failed rollout. With Eq. 8's samples at control steps k·τ_a,
/// k = 1 … K (as [`eq8_score`] takes them, to the last recorded step), the distance in
/// `norm` (Eq. 8's, as the authors measure both with the same one) from each sample of the second half (k > ⌊K/2⌋) to each block of `blocks`; the block with
/// the smallest such distance (ties: the first) is the one approached, and the path is cut
/// before that sample, as the authors' `trajectory[:index]` leaves the closest point out:
/// `last_step` = (k_closest − 1)·τ_a. `None` for a path without a sample.
///
/// # Panics
/// If `action_steps` is 0.
pub fn failure_cut(
    ee_path: &[[f64; 3]],
    blocks: &[[f64; 3]],
    action_steps: usize,
    norm: Eq8Norm,
) -> Option<FailureCut> {
    assert!(action_steps > 0, "τ_a must be at least one control step");
    let samples = ee_path.len().checked_sub(1)? / action_steps;
    let mut closest: Option<(f64, usize, usize)> = None;
    for (block, centre) in blocks.iter().enumerate() {
        for k in samples / 2 + 1..=samples {
            let distance = norm.distance(*centre, ee_path[k * action_steps]);
            if closest.is_none_or(|(nearest, _, _)| distance < nearest) {
                closest = Some((distance, block, k));
            }
        }
    }
    closest.map(|(_, block, k)| FailureCut {
        block,
        last_step: (k - 1) * action_steps,
    })
}

/// Normalization of Eq. 8 scores, fitted on the raw scores of the successful demos with one
/// target (the paper: "normalized based on the minimum and maximum values in the training
/// dataset").
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScoreNormalization {
    pub min: f64,
    pub max: f64,
}

impl ScoreNormalization {
    /// The min and max of `raw_scores`; `None` if there are none, any is not finite, or they
    /// are all equal (a zero range cannot normalize).
    pub fn fit(raw_scores: &[f64]) -> Option<Self> {
        if raw_scores.iter().any(|score| !score.is_finite()) {
            return None;
        }
        let min = raw_scores.iter().copied().reduce(f64::min)?;
        let max = raw_scores.iter().copied().reduce(f64::max)?;
        (max > min).then_some(Self { min, max })
    }

    /// (raw − min) / (max − min). Not clamped: a rollout more legible than every demo scores
    /// above 1, as in the paper's Table I (1.14 ± .15).
    pub fn normalize(&self, raw_score: f64) -> f64 {
        (raw_score - self.min) / (self.max - self.min)
    }
}

/// Which t_max Eq. 9 divides by (`score.eq9_t_max`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Eq9TMax {
    /// The episode's step limit: the authors' scripts score (280 − t) / 280, 280 Franka
    /// Kitchen's step limit (`kitchen_lowdim_dataset_counts.py`, the runner's `max_steps`).
    #[default]
    EpisodeLimit,
    /// The longest demo of the training data: the paper's text ("the maximum time-step in
    /// the training dataset").
    LongestDemo,
}

impl Eq9TMax {
    /// The other choice: the one Table I shows beside.
    pub fn other(self) -> Self {
        match self {
            Self::EpisodeLimit => Self::LongestDemo,
            Self::LongestDemo => Self::EpisodeLimit,
        }
    }

    /// Its name in the study file (`episode-limit`, `longest-demo`).
    pub fn name(self) -> &'static str {
        match self {
            Self::EpisodeLimit => "episode-limit",
            Self::LongestDemo => "longest-demo",
        }
    }
}

/// Eq. 9, the selective-interaction score:
///
/// ```text
/// L = (t_max − t_o*) / t_max · 1[o* before o⁻],   t_o* = t_max if o* is never touched
/// ```
///
/// `target_step` and `opposing_step` are the control steps of the first interaction with o*
/// and o⁻ (`None`: never); `max_step` is t_max (the episode's step limit or the longest
/// training demo: [`Eq9TMax`]).
/// "Before" is strict: touching both at the same step scores 0. A first interaction with o*
/// at or after t_max scores 0 (t_o* is capped at t_max), so L ∈ [0, 1].
///
/// # Panics
/// If `max_step` is 0.
pub fn selective_interaction_score(
    target_step: Option<usize>,
    opposing_step: Option<usize>,
    max_step: usize,
) -> f64 {
    assert!(max_step > 0, "t_max must be at least one step");
    let Some(target_step) = target_step else {
        return 0.0;
    };
    if opposing_step.is_some_and(|opposing| opposing <= target_step) {
        return 0.0;
    }
    (max_step - target_step.min(max_step)) as f64 / max_step as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    const XY: Eq8Norm = Eq8Norm::Xy;

    /// Control steps 0..=7; steps 2, 4, 6 lie on 3-4-5 triangles from g⁻ = (0, 0) in xy,
    /// the others far away so that sampling them would show. z is ignored.
    fn reach_path() -> Vec<[f64; 3]> {
        vec![
            [9.0, 9.0, 0.0],
            [9.0, 9.0, 0.0],
            [0.3, 0.4, 0.7],
            [9.0, 9.0, 0.0],
            [0.6, 0.8, -2.0],
            [9.0, 9.0, 0.0],
            [0.9, 1.2, 5.0],
            [9.0, 9.0, 0.0],
        ]
    }

    #[test]
    fn block_reach_samples_every_action_chunk_until_the_lift() {
        let opposing = [0.0, 0.0, 3.0];
        // τ_a = 2, lift at step 5: samples at steps 2, 4 (6 > 5).
        // L = ‖(0.3, 0.4)‖/1 + ‖(0.6, 0.8)‖/2 = 0.5 + 1.0/2 = 1.0
        assert!((eq8_score(&reach_path(), opposing, Some(5), 2, XY) - 1.0).abs() < 1e-12);
        // Lift exactly at step 6 includes it: + ‖(0.9, 1.2)‖/3 = 1.5/3 → 1.5.
        assert!((eq8_score(&reach_path(), opposing, Some(6), 2, XY) - 1.5).abs() < 1e-12);
        // No lift: up to the last recorded step, 7: samples 2, 4, 6 → 1.5.
        assert!((eq8_score(&reach_path(), opposing, None, 2, XY) - 1.5).abs() < 1e-12);
        // τ_a = 3, no lift: samples at steps 3, 6: ‖(9, 9)‖/1 + ‖(0.9, 1.2)‖/2 = 9√2 + 0.75.
        let expected = 9.0 * 2f64.sqrt() + 0.75;
        assert!((eq8_score(&reach_path(), opposing, None, 3, XY) - expected).abs() < 1e-12);
        // Lift before the first sample, or an empty path: nothing to score.
        assert_eq!(eq8_score(&reach_path(), opposing, Some(1), 2, XY), 0.0);
        assert_eq!(eq8_score(&[], opposing, None, 2, XY), 0.0);
    }

    #[test]
    fn a_failure_is_cut_before_its_closest_approach_in_the_second_half() {
        // τ_a = 1: samples at steps 1 … 7, the second half k = 4 … 7 (K = 7, ⌊K/2⌋ = 3).
        // Step 2 passes over block 1 exactly, but lies in the first half and does not count.
        let path: Vec<[f64; 3]> = vec![
            [0.0, 0.0, 0.3],
            [0.5, 0.0, 0.3],
            [1.0, 1.0, 0.3],
            [0.5, 0.0, 0.3],
            [0.9, 0.0, 0.3],
            [1.0, 0.1, 0.3],
            [1.0, 0.05, 0.9],
            [1.0, 0.2, 0.3],
        ];
        let blocks = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
        // Nearest in the second half: block 0 at step 6 (0.05 in xy; z ignored): cut after 5.
        assert_eq!(
            failure_cut(&path, &blocks, 1, XY),
            Some(FailureCut {
                block: 0,
                last_step: 5
            })
        );
        // With block 0 gone, block 1's closest second-half sample is step 7 (0.8 away).
        assert_eq!(
            failure_cut(&path, &blocks[1..], 1, XY),
            Some(FailureCut {
                block: 0,
                last_step: 6
            })
        );
        // τ_a = 2: samples at 2, 4, 6 (K = 3), second half k = 2, 3 (steps 4, 6); nearest
        // block 0 at step 6 (k = 3): the score samples k = 1, 2, up to step 4.
        assert_eq!(
            failure_cut(&path, &blocks, 2, XY),
            Some(FailureCut {
                block: 0,
                last_step: 4
            })
        );
        // One sample (K = 1): it is the second half, and the cut leaves nothing to score.
        assert_eq!(
            failure_cut(&path[..3], &blocks, 2, XY),
            Some(FailureCut {
                block: 1,
                last_step: 0
            })
        );
        assert_eq!(eq8_score(&path[..3], blocks[0], Some(0), 2, XY), 0.0);
        assert_eq!(failure_cut(&path[..2], &blocks, 2, XY), None);
        assert_eq!(failure_cut(&[], &blocks, 2, XY), None);
    }

    #[test]
    fn in_three_dimensions_the_height_counts_in_the_score_and_in_the_cut() {
        let opposing = [0.0, 0.0, 3.0];
        // Steps 2, 4, 6 at heights 0.7, −2, 5 against g⁻'s 3: ‖(0.3, 0.4, −2.3)‖,
        // ‖(0.6, 0.8, −5)‖, ‖(0.9, 1.2, 2)‖, weights 1, 1/2, 1/3 (no lift: to step 7).
        let expected = (0.25f64 + 2.3 * 2.3).sqrt()
            + (1.0f64 + 25.0).sqrt() / 2.0
            + (2.25f64 + 4.0).sqrt() / 3.0;
        let three_d = eq8_score(&reach_path(), opposing, None, 2, Eq8Norm::ThreeD);
        assert!((three_d - expected).abs() < 1e-12, "{three_d} {expected}");
        assert!((eq8_score(&reach_path(), opposing, None, 2, XY) - 1.5).abs() < 1e-12);
        // The cut: step 6 lies 0.05 from block 0 across the table but 0.9 above it; in 3-D
        // the nearest second-half sample is step 5 (0.1 across, 0.3 up: √0.1; step 4 √0.13).
        let path: Vec<[f64; 3]> = vec![
            [0.0, 0.0, 0.3],
            [0.5, 0.0, 0.3],
            [1.0, 1.0, 0.3],
            [0.5, 0.0, 0.3],
            [0.8, 0.0, 0.3],
            [1.0, 0.1, 0.3],
            [1.0, 0.05, 0.9],
            [1.0, 0.2, 0.3],
        ];
        let blocks = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
        let cut = |norm| failure_cut(&path, &blocks, 1, norm).unwrap().last_step;
        assert_eq!((cut(XY), cut(Eq8Norm::ThreeD)), (5, 4));
        assert_eq!(Eq8Norm::ThreeD.other(), XY);
        assert_eq!(XY.distance([0.0, 0.0, 0.0], [3.0, 4.0, 12.0]), 5.0);
        assert_eq!(
            Eq8Norm::ThreeD.distance([0.0, 0.0, 0.0], [3.0, 4.0, 12.0]),
            13.0
        );
    }

    #[test]
    fn normalization_maps_the_demo_range_to_the_unit_interval() {
        let fitted = ScoreNormalization::fit(&[2.0, 5.0, 3.0]).unwrap();
        assert_eq!(fitted, ScoreNormalization { min: 2.0, max: 5.0 });
        // (3.5 − 2) / (5 − 2) = 0.5; (5.6 − 2) / 3 = 1.2, not clamped.
        assert!((fitted.normalize(3.5) - 0.5).abs() < 1e-12);
        assert!((fitted.normalize(5.6) - 1.2).abs() < 1e-12);
        assert_eq!(ScoreNormalization::fit(&[]), None);
        assert_eq!(ScoreNormalization::fit(&[4.0, 4.0]), None);
        assert_eq!(ScoreNormalization::fit(&[1.0, f64::NAN]), None);
    }

    #[test]
    fn selective_interaction_hand_cases() {
        // t_max = 200, o* at 50, o⁻ at 120 or never: (200 − 50) / 200 = 0.75.
        assert_eq!(selective_interaction_score(Some(50), Some(120), 200), 0.75);
        assert_eq!(selective_interaction_score(Some(50), None, 200), 0.75);
        // o⁻ first (30 < 50), or at the same step: 0.
        assert_eq!(selective_interaction_score(Some(50), Some(30), 200), 0.0);
        assert_eq!(selective_interaction_score(Some(50), Some(50), 200), 0.0);
        // o* never: t_o* = t_max, (200 − 200) / 200 = 0; after t_max: capped, 0.
        assert_eq!(selective_interaction_score(None, None, 200), 0.0);
        assert_eq!(selective_interaction_score(Some(250), None, 200), 0.0);
        // o* at step 0: 1.
        assert_eq!(selective_interaction_score(Some(0), Some(10), 200), 1.0);
    }
}
