//! The sweep's grid (`[sweep]`): every guidance setting it evaluates, in a fixed order, and
//! the disjoint slices `--shard i/n` runs.

use crate::diffusion::Sampler;
use crate::policy::GuidanceSchedule;
use crate::policy::sampler_of;
use crate::settings::{GuidanceSettings, Study};

/// One point of the grid: Eq. 6's w and α, Eq. 7's γ, and the sampler.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridPoint {
    pub w: f64,
    pub alpha: f64,
    pub gamma: f64,
    /// 0: DDPM; otherwise DDIM with this many steps.
    pub ddim_steps: usize,
    /// The ablation families (`"alpha"`, `"gamma"`) this point lies on; empty for the DDPM
    /// reference point.
    pub families: Vec<String>,
}

impl GridPoint {
    /// A name for files: `w7.5-a1-g0.5-ddim10`, `w7.5-a1-g0.5-ddpm`.
    pub fn id(&self) -> String {
        let sampler = match self.ddim_steps {
            0 => "ddpm".to_string(),
            steps => format!("ddim{steps}"),
        };
        format!("w{}-a{}-g{}-{sampler}", self.w, self.alpha, self.gamma)
    }

    /// Its w, α, γ with `guidance`'s ∅.
    pub fn schedule(&self, guidance: &GuidanceSettings) -> GuidanceSchedule {
        GuidanceSchedule {
            w: self.w,
            alpha: self.alpha,
            gamma: self.gamma,
            null: guidance.null,
        }
    }

    /// Its steps with `guidance`'s DDIM η and clipping.
    pub fn sampler(&self, guidance: &GuidanceSettings) -> Sampler {
        sampler_of(self.ddim_steps, guidance.ddim_eta, guidance.ddim_clip)
    }

    fn same_setting(&self, other: &GridPoint) -> bool {
        self.w == other.w
            && self.alpha == other.alpha
            && self.gamma == other.gamma
            && self.ddim_steps == other.ddim_steps
    }
}

/// The grid of `study`: for each family of `sweep.vary` in order, for each of its values, for
/// each w; a setting on both families appears once (where first met) and lists both. With
/// DDIM and `sweep.ddpm_reference`, `[guidance]`'s setting sampled with DDPM comes last.
pub fn grid(study: &Study) -> Vec<GridPoint> {
    let sweep = &study.sweep;
    let tuned = &study.guidance;
    let mut points: Vec<GridPoint> = Vec::new();
    for family in &sweep.vary {
        let values = if family == "alpha" {
            &sweep.alpha
        } else {
            &sweep.gamma
        };
        for &value in values {
            for &w in &sweep.w {
                let (alpha, gamma) = if family == "alpha" {
                    (value, tuned.gamma)
                } else {
                    (tuned.alpha, value)
                };
                let point = GridPoint {
                    w,
                    alpha,
                    gamma,
                    ddim_steps: sweep.ddim_steps,
                    families: vec![family.clone()],
                };
                match points.iter_mut().find(|p| p.same_setting(&point)) {
                    Some(existing) if !existing.families.contains(family) => {
                        existing.families.push(family.clone())
                    }
                    Some(_) => {}
                    None => points.push(point),
                }
            }
        }
    }
    if sweep.ddim_steps > 0 && sweep.ddpm_reference {
        points.push(GridPoint {
            w: tuned.w,
            alpha: tuned.alpha,
            gamma: tuned.gamma,
            ddim_steps: 0,
            families: Vec::new(),
        });
    }
    points
}

/// `--shard i/n`: the i-th (0-based) of n disjoint slices; point k of the grid belongs to
/// slice k mod n, so slices are balanced across the grid's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// The shard's directory under a run's `sweep/`: `shard-<index>-of-<count>`.
    pub fn dir_name(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }

    /// Indices of the grid points of this slice of a grid of `len` points.
    pub fn points(&self, len: usize) -> Vec<usize> {
        (self.index..len).step_by(self.count).collect()
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || format!("--shard must be i/n with 0 ≤ i < n (e.g. 0/4), got {text:?}");
        let (index, count) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = index.trim().parse().map_err(|_| bad())?;
        let count: usize = count.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_grid_holds_each_family_and_the_ddpm_reference_once() {
        let study = Study::default();
        let points = grid(&study);
        // 8 w × (4 α + 5 γ) minus the 8 points (α = 1, γ = 0.5) on both, plus DDPM.
        assert_eq!(points.len(), 8 * 9 - 8 + 1);
        let both: Vec<_> = points.iter().filter(|p| p.families.len() == 2).collect();
        assert_eq!(both.len(), 8);
        assert!(both.iter().all(|p| p.alpha == 1.0 && p.gamma == 0.5));
        let last = points.last().unwrap();
        assert_eq!((last.w, last.ddim_steps), (7.5, 0));
        assert_eq!(last.id(), "w7.5-a1-g0.5-ddpm");
        let mut ids: Vec<_> = points.iter().map(GridPoint::id).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), points.len(), "ids are unique");
    }

    #[test]
    fn shards_cover_the_grid_exactly_once() {
        let mut seen = vec![0; 65];
        for index in 0..4 {
            for k in (Shard { index, count: 4 }).points(65) {
                seen[k] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
        assert_eq!("2/4".parse::<Shard>(), Ok(Shard { index: 2, count: 4 }));
        assert!("4/4".parse::<Shard>().is_err());
        assert!("1".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
    }
}
