//! What a merged sweep holds (`sweep.json`): every grid point with its statistics, which
//! point is Diffusion Policy and which the tuned setting, and DDIM's cost against DDPM.
//!
//! Its success and legibility are the task's: block reach's success rate and normalized
//! Eq. 8; the kitchen's count of g*'s objects done (Table II) and Eq. 9, on the difficulty
//! `kitchen.sweep_difficulty` names ([`SuccessMeasure`]).

use super::grid::GridPoint;
use crate::eval::Episode;
use crate::report::results::ArmResult;

/// What a sweep's "success" is, in Table III's rule, Fig. 6 and 8 and DDIM's cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SuccessMeasure {
    /// Block reach: the fraction of successful episodes.
    Rate,
    /// The kitchen: the mean count of g*'s objects done at the end of the episode.
    ObjectsDone,
}

impl SuccessMeasure {
    /// The measure over an arm's episodes.
    pub fn of(self, arm: &ArmResult) -> Option<f64> {
        match self {
            Self::Rate => arm.success_rate,
            Self::ObjectsDone => arm.objects_done_mean,
        }
    }

    /// One episode's value, whose mean over the episodes is [`SuccessMeasure::of`].
    pub fn per_episode(self, episode: &Episode) -> Option<f64> {
        match self {
            Self::Rate => Some(f64::from(u8::from(episode.success))),
            Self::ObjectsDone => episode.success_count(),
        }
    }

    /// A value for reading: `92%`, or `3.54 objects`; `–` where undefined.
    pub fn text(self, value: Option<f64>) -> String {
        match (self, value) {
            (_, None) => "–".into(),
            (Self::Rate, Some(v)) => format!("{:.0}%", 100.0 * v),
            (Self::ObjectsDone, Some(v)) => format!("{v:.2} objects"),
        }
    }

    /// A margin for reading: `5 points`, or `0.25 objects`.
    pub fn margin_text(self, margin: f64) -> String {
        match self {
            Self::Rate => format!("{:.0} points", 100.0 * margin),
            Self::ObjectsDone => format!("{margin} objects"),
        }
    }
}

/// `sweep.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepResults {
    pub study: String,
    pub checkpoint_sha256: String,
    /// Episodes per point.
    pub seeds: usize,
    /// Every grid point with its statistics, in grid order.
    pub points: Vec<PointResult>,
    /// Index of Diffusion Policy (the first w = 0 point of the ablation families).
    pub diffusion_policy: Option<usize>,
    /// Index of the tuned setting (Table III's rule, `tuned::tuned_point`).
    pub tuned: Option<usize>,
    pub success_margin: f64,
    /// DDIM against DDPM at `[guidance]`'s setting, when the sweep ran both.
    pub ddim_cost: Option<DdimCost>,
    /// The kitchen's: the difficulty swept (`kitchen.sweep_difficulty`), whose success is the
    /// count of g*'s objects done and whose legibility is Eq. 9; absent for block reach.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub difficulty: Option<String>,
    /// How the task names and describes the sweep's files (not written: the task's).
    #[serde(skip)]
    pub naming: crate::tasks::SweepNaming,
}

/// One grid point's numbers: an arm's statistics as in `results.json` (the task's legibility,
/// all episodes; `null` where undefined) and an interval of its success measure.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointResult {
    #[serde(flatten)]
    pub point: GridPoint,
    #[serde(flatten)]
    pub arm: ArmResult,
    /// 95% percentile bootstrap interval of the mean of [`SweepResults::success`]'s measure.
    pub success_ci95: Option<[f64; 2]>,
}

/// The same (w, α, γ) sampled with DDIM and with DDPM.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DdimCost {
    pub ddim: usize,
    pub ddpm: usize,
    /// Mean legibility with DDIM minus with DDPM.
    pub legibility_difference: Option<f64>,
    /// The same of the success measure.
    pub success_difference: Option<f64>,
}

impl SweepResults {
    /// What this sweep's success is: the task's count where it has one, else the rate.
    pub fn success(&self) -> SuccessMeasure {
        success_of(self.naming.count)
    }

    /// The prefix of this sweep's figure, table and page names (`SweepNaming::file_prefix`).
    pub fn file_prefix(&self) -> &str {
        &self.naming.file_prefix
    }

    /// The lines of Fig. 5–8 for `family`: each value of the varied parameter (ascending) with
    /// the points of the family at that value (ascending w).
    pub fn lines(&self, family: &str) -> Vec<(f64, Vec<&PointResult>)> {
        let mut lines: Vec<(f64, Vec<&PointResult>)> = Vec::new();
        for point in self
            .points
            .iter()
            .filter(|p| p.point.families.iter().any(|f| f == family))
        {
            let value = if family == "alpha" {
                point.point.alpha
            } else {
                point.point.gamma
            };
            match lines.iter_mut().find(|(v, _)| *v == value) {
                Some((_, members)) => members.push(point),
                None => lines.push((value, vec![point])),
            }
        }
        lines.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, members) in &mut lines {
            members.sort_by(|a, b| a.point.w.total_cmp(&b.point.w));
        }
        lines
    }
}

/// The success measure of a sweep whose task counts its success (`count`) or not.
pub fn success_of(count: bool) -> SuccessMeasure {
    if count {
        SuccessMeasure::ObjectsDone
    } else {
        SuccessMeasure::Rate
    }
}
