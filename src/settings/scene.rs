//! `[scene]`: the MJCF file both engines load, and the simulation around it.

use std::path::PathBuf;

use super::Problems;

/// The task of a study that names none, and its scene `scenes/<task>.xml`.
const DEFAULT_TASK: &str = crate::defaults::TASK;

/// The scene and its episode settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneSettings {
    /// The task (a name of `crate::tasks::registry`, checked by `Study::validate_with`):
    /// [`crate::defaults::TASK`] when left out.
    pub task: String,
    /// The MJCF file, relative to the study file (resolved to a full path on load).
    pub mjcf: PathBuf,
    /// Control rate (Hz): one end-effector target per control step; the rate demos are
    /// recorded at and policies act at.
    pub control_hz: f64,
    /// The free objects are jittered by up to ± this in x and y at each
    /// reset (m).
    pub jitter_m: f64,
    /// Episode time limit (s): a lift after it is a failure.
    pub t_max_s: f64,
    /// Success: the target block lifted at least this far above its start (m).
    pub lift_m: f64,
    /// The study's fitness check (`crate::scene::fitness`): how far the controller's IK may
    /// stay from an object's point (m). Franka Kitchen's handles lie at the edge of the arm's
    /// reach, where the demonstrator grasps deeper or the goal's tolerance takes the rest.
    #[serde(skip_serializing_if = "is_default_reach")]
    pub reach_tolerance_m: f64,
}

/// How far the controller's IK may stay from an object's point by default (m).
pub const REACH_TOLERANCE_M: f64 = 0.01;

fn is_default_reach(value: &f64) -> bool {
    *value == REACH_TOLERANCE_M
}

impl Default for SceneSettings {
    fn default() -> Self {
        Self {
            task: DEFAULT_TASK.into(),
            mjcf: PathBuf::from(format!("scenes/{DEFAULT_TASK}.xml")),
            control_hz: 20.0,
            jitter_m: 0.02,
            t_max_s: 10.0,
            lift_m: 0.04,
            reach_tolerance_m: REACH_TOLERANCE_M,
        }
    }
}

/// Half the gap between the two blocks' nearest faces at their nominal poses (m): a larger
/// jitter could make the blocks overlap.
const MAX_JITTER_M: f64 = 0.075;

impl SceneSettings {
    /// Control step (s).
    pub fn control_dt(&self) -> f64 {
        1.0 / self.control_hz
    }

    /// The episode time limit in control steps.
    pub fn max_steps(&self) -> usize {
        (self.t_max_s * self.control_hz).floor() as usize
    }

    pub fn validate(&self, problems: &mut Problems) {
        problems.positive("control_hz", self.control_hz);
        problems.positive("t_max_s", self.t_max_s);
        problems.positive("lift_m", self.lift_m);
        problems.positive("reach_tolerance_m", self.reach_tolerance_m);
        problems.non_negative("jitter_m", self.jitter_m);
        if self.jitter_m >= MAX_JITTER_M {
            problems.invalid(
                "jitter_m",
                format!("must be below {MAX_JITTER_M} m, or the blocks can overlap"),
            );
        }
        if self.mjcf.as_os_str().is_empty() {
            problems.invalid("mjcf", "must name an MJCF file");
        }
    }
}
