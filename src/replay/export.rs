//! A joint trajectory as CSV, for a real arm or another simulator: one header row naming the
//! time, the joints and their units, then one row per control step,
//!
//! ```text
//! time_s,joint1_rad,joint2_rad,…,joint7_rad,gripper_opening_m
//! 0,0,-0.785,0,-2.356,0,1.571,0.785,0.08
//! ```
//!
//! the same columns for a rollout (its recorded `joint_path`, time = step × `control_dt`) and
//! an oracle plan (its `joint_path` over `duration`, the gripper open throughout: the oracle
//! plans the reach, the grasp after it is scripted, so the opening is the scene's at home).

use std::fmt::Write;
use std::path::Path;

use crate::engine::{Joints, MujocoSim};
use crate::eval::{Episode, JointState};
use crate::settings::Study;
use crate::tasks::{Task, TaskError};

/// The header row: the time, `joint1`…`joint7` (the scene's arm joints, `engine::mjcf::
/// ROBOT_PARTS`) and the gripper, each with its unit.
pub fn header() -> String {
    let joints = crate::engine::mjcf::ROBOT_PARTS[..crate::engine::ARM_JOINTS]
        .iter()
        .map(|(_, name)| format!("{name}_rad"));
    std::iter::once("time_s".to_string())
        .chain(joints)
        .chain(std::iter::once("gripper_opening_m".to_string()))
        .collect::<Vec<_>>()
        .join(",")
}

/// `rows` at times `k · dt` (rounded to the nanosecond, so 3 × 0.05 reads 0.15), under
/// [`header`]; the joints in Rust's shortest round-trip form.
pub fn csv(rows: &[JointState], dt: f64) -> String {
    let mut text = header();
    text.push('\n');
    for (k, row) in rows.iter().enumerate() {
        let time = (k as f64 * dt * 1e9).round() / 1e9;
        write!(text, "{time}").expect("writing to a String");
        for value in row {
            write!(text, ",{value}").expect("writing to a String");
        }
        text.push('\n');
    }
    text
}

/// A rollout's recorded joint path as CSV.
pub fn rollout_csv(episode: &Episode) -> String {
    csv(&episode.joint_path, episode.control_dt)
}

/// The oracle's plan of `target` in `run_dir` (`oracle/plan_<target>.json`) as CSV: its
/// waypoints evenly over its duration, the gripper at the scene's home opening.
pub fn plan_csv(
    study: &Study,
    task: &Task,
    run_dir: &Path,
    target: &str,
) -> Result<String, TaskError> {
    let target = task.target_named(target)?;
    let path = &task.plan_paths(run_dir)[target.index()];
    if !path.exists() {
        return Err(TaskError::Corrupt {
            path: path.clone(),
            message: "no such plan: run `legible study` for the run first".to_string(),
        });
    }
    let joint_path: Vec<Joints> = crate::tasks::read_plan_field(path, "joint_path")?;
    let duration: f64 = crate::tasks::read_plan_field(path, "duration")?;
    if joint_path.len() < 2 {
        return Err(TaskError::Corrupt {
            path: path.clone(),
            message: "the plan has no trajectory (its status says why)".to_string(),
        });
    }
    let opening = home_opening(study, task)?;
    let rows: Vec<JointState> = joint_path
        .iter()
        .map(|&[a, b, c, d, e, f, g]| [a, b, c, d, e, f, g, opening])
        .collect();
    Ok(csv(&rows, duration / (joint_path.len() - 1) as f64))
}

/// The gripper's opening (m) in the scene's home keyframe, as MuJoCo resets it.
fn home_opening(study: &Study, task: &Task) -> Result<f64, TaskError> {
    let sim = MujocoSim::load(
        &study.scene.mjcf,
        &task.observed_objects(),
        1,
        study.scene.control_hz,
        0.0,
    )?;
    Ok(sim.reset(&[0])?.gripper_opening[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_names_its_columns_and_stamps_each_row() {
        let rows = [
            [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.08],
            [0.5; 8],
            [0.5; 8],
            [0.5; 8],
        ];
        let text = csv(&rows, 0.05);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "time_s,joint1_rad,joint2_rad,joint3_rad,joint4_rad,joint5_rad,joint6_rad,joint7_rad,\
             gripper_opening_m"
        );
        assert_eq!(lines[1], "0,0,1,2,3,4,5,6,0.08");
        assert_eq!(lines[2], "0.05,0.5,0.5,0.5,0.5,0.5,0.5,0.5,0.5");
        assert_eq!(
            lines[4], "0.15,0.5,0.5,0.5,0.5,0.5,0.5,0.5,0.5",
            "not 0.15000000000000002"
        );
        assert_eq!(lines.len(), 5);
    }
}
