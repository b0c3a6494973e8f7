//! `[sweep]`: the ablation grid of `legible sweep` (the paper's Sec. V-E, Fig. 5–8, Table III).

use super::Problems;
use super::guidance::{check_ddim_steps, check_gamma, check_unit_interval, check_weight};

/// The grid: every w of `w` crossed with each family of `vary`. The `alpha` family varies α
/// over `alpha` with γ held at `[guidance] gamma` (the tuned value); the `gamma` family varies
/// γ over `gamma` with α held at `[guidance] alpha`, as the paper ablates.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepSettings {
    /// Guidance weights w_0 (the x axis of Fig. 5–8).
    pub w: Vec<f64>,
    /// α of the `alpha` family.
    pub alpha: Vec<f64>,
    /// γ of the `gamma` family.
    pub gamma: Vec<f64>,
    /// Which families to run: `"alpha"`, `"gamma"` or both.
    pub vary: Vec<String>,
    /// Episodes per setting (`[evaluation] first_seed` onwards, the study's episodes).
    pub seeds: usize,
    /// 0: DDPM; otherwise DDIM with this many steps for every setting of the grid.
    pub ddim_steps: usize,
    /// With DDIM: also run `[guidance]`'s setting with DDPM, to report what DDIM costs.
    pub ddpm_reference: bool,
    /// Table III's rule: the most legible setting whose success rate is at least Diffusion
    /// Policy's (w = 0) minus this margin.
    pub success_margin: f64,
}

impl Default for SweepSettings {
    fn default() -> Self {
        Self {
            w: vec![0.0, 1.0, 2.0, 5.0, 7.5, 10.0, 15.0, 20.0],
            alpha: vec![0.0, 0.5, 0.9, 1.0],
            gamma: vec![0.25, 0.5, 0.75, 0.95, 1.0],
            vary: vec!["alpha".into(), "gamma".into()],
            seeds: 50,
            ddim_steps: 10,
            ddpm_reference: true,
            success_margin: 0.05,
        }
    }
}

/// The families a sweep may vary.
pub const FAMILIES: [&str; 2] = ["alpha", "gamma"];

impl SweepSettings {
    /// `diffusion_steps`: the network's, which `ddim_steps` cannot exceed.
    pub fn validate(&self, diffusion_steps: usize, problems: &mut Problems) {
        check_ddim_steps(problems, "ddim_steps", self.ddim_steps, diffusion_steps);
        for (key, values) in [
            ("w", &self.w),
            ("alpha", &self.alpha),
            ("gamma", &self.gamma),
        ] {
            if values.is_empty() {
                problems.invalid(key, "must list at least one value");
            }
        }
        for (i, &w) in self.w.iter().enumerate() {
            check_weight(problems, &format!("w[{i}]"), w);
        }
        for (i, &alpha) in self.alpha.iter().enumerate() {
            check_unit_interval(problems, &format!("alpha[{i}]"), alpha);
        }
        for (i, &gamma) in self.gamma.iter().enumerate() {
            check_gamma(problems, &format!("gamma[{i}]"), gamma);
        }
        if self.vary.is_empty() {
            problems.invalid("vary", "must name at least one of \"alpha\", \"gamma\"");
        }
        for family in &self.vary {
            if !FAMILIES.contains(&family.as_str()) {
                problems.invalid(
                    "vary",
                    format!("{family:?} is not a family; use \"alpha\" or \"gamma\""),
                );
            }
        }
        if self.seeds == 0 {
            problems.invalid("seeds", "must be at least 1 episode");
        }
        if !(0.0..=1.0).contains(&self.success_margin) {
            problems.invalid(
                "success_margin",
                format!("must lie in [0, 1], got {}", self.success_margin),
            );
        }
    }
}
