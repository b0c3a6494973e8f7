//! Drake's Meshcat as a page (`python/replay.py`): the scene and the robot from the scene file,
//! rollouts animated from their joint paths and object states, written as one self-contained
//! HTML file (three.js inline, opens offline); and a frame of it, drawn by headless Chromium.

use std::path::Path;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::interpreter::{import, with_python};
use super::{EngineError, Vec3};

/// One rollout to animate; rows aligned, one per control step.
pub struct Animated<'a> {
    /// How the page names it (`legibility-diffuser · seed 3`).
    pub label: String,
    pub arm: &'a str,
    pub seed: u64,
    pub control_dt: f64,
    /// `(T, 8)`: the seven arm joints (rad), the gripper opening (m).
    pub joint_path: &'a [[f64; 8]],
    /// `(T, objects, 7 or 1)`: a free body's position and quaternion (w, x, y, z), a joint's
    /// position.
    pub object_states: &'a [Vec<Vec<f64>>],
    /// `(T, 3)`: the end effector (m), drawn as its trace.
    pub ee_path: &'a [Vec3],
    /// The target object and the other goal, marked on the page.
    pub target: &'a str,
    pub other: &'a str,
}

/// What the page holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Page {
    pub bytes: u64,
    pub frames: u64,
}

/// Writes the replay of `rollouts` in `scene` (objects `objects`, the order of each
/// `object_states` row) to `out`.
pub fn write_page(
    scene: &Path,
    objects: &[String],
    rollouts: &[Animated<'_>],
    out: &Path,
) -> Result<Page, EngineError> {
    with_python("replay.write_html", |py| {
        let list = rollouts
            .iter()
            .map(|rollout| {
                let dict = PyDict::new(py);
                dict.set_item("label", &rollout.label)?;
                dict.set_item("arm", rollout.arm)?;
                dict.set_item("seed", rollout.seed)?;
                dict.set_item("control_dt", rollout.control_dt)?;
                dict.set_item("joint_path", rollout.joint_path.to_vec())?;
                dict.set_item("object_states", rollout.object_states.to_vec())?;
                dict.set_item("ee_path", rollout.ee_path.to_vec())?;
                dict.set_item("target", rollout.target)?;
                dict.set_item("other", rollout.other)?;
                Ok(dict)
            })
            .collect::<PyResult<Vec<_>>>()?;
        let summary = import(py, "replay")?.call_method1(
            "write_html",
            (
                scene.to_string_lossy().into_owned(),
                objects.to_vec(),
                list,
                out.to_string_lossy().into_owned(),
            ),
        )?;
        Ok(Page {
            bytes: summary.get_item("bytes")?.extract()?,
            frames: summary.get_item("frames")?.extract()?,
        })
    })
}

/// Writes a PNG of `page` after `at_ms` of its animation, drawn by headless Chromium
/// (software WebGL); `false`, and nothing written, where there is no `chromium`.
pub fn screenshot(page: &Path, png: &Path, at_ms: u64) -> Result<bool, EngineError> {
    with_python("replay.screenshot", |py| {
        import(py, "replay")?
            .call_method1(
                "screenshot",
                (
                    page.to_string_lossy().into_owned(),
                    png.to_string_lossy().into_owned(),
                    at_ms,
                ),
            )?
            .extract()
    })
}
