//! What a merged sweep holds (`sweep.json`): every grid point with its statistics, which
//! point is Diffusion Policy and which the tuned setting, and DDIM's cost against DDPM.

use super::grid::GridPoint;
use crate::report::results::ArmResult;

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
}

/// One grid point's numbers: an arm's statistics as in `results.json` (normalized Eq. 8, all
/// episodes; `null` where undefined) and an interval of the success rate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointResult {
    #[serde(flatten)]
    pub point: GridPoint,
    #[serde(flatten)]
    pub arm: ArmResult,
    /// 95% percentile bootstrap interval of the success rate.
    pub success_ci95: Option<[f64; 2]>,
}

/// The same (w, α, γ) sampled with DDIM and with DDPM.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DdimCost {
    pub ddim: usize,
    pub ddpm: usize,
    /// Mean legibility with DDIM minus with DDPM.
    pub legibility_difference: Option<f64>,
    pub success_difference: Option<f64>,
}

impl SweepResults {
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
