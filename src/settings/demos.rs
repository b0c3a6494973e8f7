//! `[demos]`: the scripted demonstrator (see `crate::demos`): how many demos, from which mixture
//! of path modes, with what timing and noise.

use super::{Problems, SceneSettings};

/// The scripted demonstrator's settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemoSettings {
    /// Successful demos to keep, split evenly between the two targets.
    pub count: usize,
    /// Seed of every random choice (modes, via-points, durations, noise, block jitter).
    pub seed: u64,
    /// Demos simulated in parallel, one MuJoCo environment each.
    pub environments: usize,
    /// The path modes, each with its weight in the mixture.
    pub modes: DemoModes,
    /// Transit duration, start to pre-grasp, drawn uniformly from `[low, high]` (s).
    pub transit_s: [f64; 2],
    /// Where the via-point lies along the transit, as a fraction of it, uniformly drawn.
    pub via_fraction: [f64; 2],
    /// Pre-grasp: the end effector this far above the target block's centre (m).
    pub pregrasp_height_m: f64,
    /// Grasp: the end effector this far above the block's centre when the gripper closes (m).
    pub grasp_height_m: f64,
    /// Descent from pre-grasp to grasp (s).
    pub descend_s: f64,
    /// Closing the gripper, holding still (s).
    pub close_s: f64,
    /// How high the block is lifted above the grasp (m).
    pub lift_height_m: f64,
    /// The lift (s).
    pub lift_s: f64,
    /// Holding the block up at the end (s).
    pub hold_s: f64,
    /// Standard deviation of the correlated noise on the end-effector target (m).
    pub noise_m: f64,
    /// Correlation time of that noise (s): how slowly the "hand on the joystick" drifts.
    pub noise_time_s: f64,
    /// A demo that moves another block further than this is dropped (m).
    pub other_block_shift_m: f64,
}

/// The four path modes of the mixture.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemoModes {
    /// Straight to the target.
    pub direct: ModeSettings,
    /// Swinging wide, away from the other block: the legible mode.
    pub wide: ModeSettings,
    /// Swinging toward the other block first: the misleading mode.
    pub toward: ModeSettings,
    /// A high arc over the straight line.
    pub high_arc: ModeSettings,
}

/// One path mode: its weight and the range of its via-point's offsets from the straight line.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModeSettings {
    /// Relative weight in the mixture (≥ 0; the weights need not sum to 1).
    pub weight: f64,
    /// Sideways offset of the via-point, across the straight start-to-target line in the table
    /// plane, positive away from the other block (m), uniformly drawn.
    pub lateral_m: [f64; 2],
    /// Upward offset of the via-point (m), uniformly drawn.
    pub raise_m: [f64; 2],
}

impl ModeSettings {
    fn new(lateral_m: [f64; 2], raise_m: [f64; 2]) -> Self {
        Self {
            weight: 1.0,
            lateral_m,
            raise_m,
        }
    }
}

impl Default for ModeSettings {
    fn default() -> Self {
        Self::new([0.0, 0.0], [0.0, 0.0])
    }
}

impl Default for DemoModes {
    fn default() -> Self {
        Self {
            direct: ModeSettings::new([-0.015, 0.015], [0.0, 0.03]),
            wide: ModeSettings::new([0.14, 0.24], [0.0, 0.05]),
            toward: ModeSettings::new([-0.20, -0.12], [0.0, 0.05]),
            high_arc: ModeSettings::new([-0.015, 0.015], [0.15, 0.25]),
        }
    }
}

impl Default for DemoSettings {
    fn default() -> Self {
        Self {
            count: 200,
            seed: 0,
            environments: 20,
            modes: DemoModes::default(),
            transit_s: [1.6, 3.0],
            via_fraction: [0.35, 0.65],
            pregrasp_height_m: 0.10,
            grasp_height_m: 0.0,
            descend_s: 1.0,
            close_s: 0.6,
            lift_height_m: 0.10,
            lift_s: 1.0,
            hold_s: 0.3,
            noise_m: 0.004,
            noise_time_s: 0.3,
            other_block_shift_m: 0.01,
        }
    }
}

/// The largest via-point offset accepted (m): beyond it the arm leaves its workspace.
const MAX_OFFSET_M: f64 = 0.35;

impl DemoSettings {
    /// The longest demo the settings can produce (s).
    pub fn longest_s(&self) -> f64 {
        self.transit_s[1] + self.descend_s + self.close_s + self.lift_s + self.hold_s
    }

    pub fn validate(&self, scene: &SceneSettings, problems: &mut Problems) {
        if self.count == 0 {
            problems.invalid("count", "must be at least 1");
        }
        if self.environments == 0 {
            problems.invalid("environments", "must be at least 1");
        }
        self.modes.validate(&mut problems.section("modes"));
        if self
            .modes
            .entries()
            .iter()
            .map(|(_, mode)| mode.weight)
            .sum::<f64>()
            <= 0.0
        {
            problems.invalid("modes", "at least one mode needs a positive weight");
        }
        problems.interval("transit_s", self.transit_s, [0.1, 60.0]);
        problems.interval("via_fraction", self.via_fraction, [0.1, 0.9]);
        problems.positive("pregrasp_height_m", self.pregrasp_height_m);
        if !(self.grasp_height_m.is_finite() && self.grasp_height_m < self.pregrasp_height_m) {
            problems.invalid("grasp_height_m", "must be below pregrasp_height_m");
        }
        for (key, value) in [
            ("descend_s", self.descend_s),
            ("close_s", self.close_s),
            ("lift_s", self.lift_s),
            ("lift_height_m", self.lift_height_m),
            ("noise_time_s", self.noise_time_s),
            ("other_block_shift_m", self.other_block_shift_m),
        ] {
            problems.positive(key, value);
        }
        problems.non_negative("hold_s", self.hold_s);
        problems.non_negative("noise_m", self.noise_m);
        if self.lift_height_m.is_finite() && self.lift_height_m <= scene.lift_m {
            problems.invalid(
                "lift_height_m",
                format!(
                    "must exceed scene.lift_m = {} m, the height that counts as a lift",
                    scene.lift_m
                ),
            );
        }
        let longest = self.longest_s();
        if longest.is_finite() && longest > scene.t_max_s {
            problems.invalid(
                "transit_s",
                format!(
                    "the longest demo (transit + descend + close + lift + hold = {longest} s) \
                     exceeds scene.t_max_s = {} s",
                    scene.t_max_s
                ),
            );
        }
    }
}

impl DemoModes {
    /// The modes with their keys, in the order of the file.
    pub fn entries(&self) -> [(&'static str, &ModeSettings); 4] {
        [
            ("direct", &self.direct),
            ("wide", &self.wide),
            ("toward", &self.toward),
            ("high_arc", &self.high_arc),
        ]
    }

    fn validate(&self, problems: &mut Problems) {
        for (name, mode) in self.entries() {
            let mut section = problems.section(name);
            section.non_negative("weight", mode.weight);
            section.interval("lateral_m", mode.lateral_m, [-MAX_OFFSET_M, MAX_OFFSET_M]);
            section.interval("raise_m", mode.raise_m, [0.0, MAX_OFFSET_M]);
        }
    }
}
