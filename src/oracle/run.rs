//! `legible plan`: plan the legible reach of a study's scene, write `plan.json` and the
//! figure, execute the plan once in MuJoCo and write that episode beside it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::plan::{Plan, plan_reach, pregrasp};
use crate::demos::task::Target;
use crate::engine::{DrakeArm, EngineError, MujocoSim};
use crate::eval::Episode;
use crate::eval::open_loop::{Reach, episodes, execute_reach};
use crate::files::{WriteError, write_atomic};
use crate::plot::{self, PlotError, plan_view::PlanView};
use crate::settings::Study;

/// What `legible plan` produced.
pub struct PlanReport {
    pub plan: Plan,
    pub episode: Episode,
    pub written: Vec<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("serializing {what}: {source}")]
    Json {
        what: &'static str,
        source: serde_json::Error,
    },
}

/// Plans the reach to `target` with the study's `[oracle]` settings and writes the plan to
/// `plan_path` and its figure to `figure_base`.png|svg; returns the plan and the paths written.
pub fn write_plan(
    study: &Study,
    target: Target,
    plan_path: &Path,
    figure_base: &Path,
) -> Result<(Plan, Vec<PathBuf>), PlanError> {
    let arm = Arc::new(DrakeArm::load(&study.scene.mjcf)?);
    let blocks = arm.block_positions()?;
    let goals = blocks.map(|block| pregrasp(block, study.demos.pregrasp_height_m));
    let plan = plan_reach(&arm, goals, target.index(), &study.oracle)?;
    let text = serde_json::to_string_pretty(&plan.file()).map_err(|source| PlanError::Json {
        what: "plan.json",
        source,
    })?;
    write_atomic(plan_path, text.as_bytes())?;
    let figure = PlanView {
        optimized: &plan.outcome.ee_path,
        predictable: &plan.predictable_ee_path,
        blocks,
        target: target.index(),
        title: format!(
            "legible reach to the {} block: legibility {:.3} (straight line {:.3}), {:?}",
            super::BLOCK_NAMES[target.index()],
            plan.outcome.legibility,
            plan.predictable_legibility,
            plan.outcome.status
        ),
    };
    let mut written = vec![plan_path.to_path_buf()];
    written.extend(plot::save(&figure, figure_base)?);
    Ok((plan, written))
}

/// `legible plan`: [`write_plan`] into `out`, then the plan executed once in MuJoCo.
pub fn plan_study(study: &Study, target: Target, out: &Path) -> Result<PlanReport, PlanError> {
    let (plan, mut written) = write_plan(study, target, &out.join("plan.json"), &out.join("plan"))?;
    let sim = MujocoSim::load(&study.scene.mjcf, 1, study.scene.control_hz, 0.0)?;
    let recordings = execute_reach(
        &sim,
        Reach::Joints(&plan.outcome.joint_path[1..]),
        target,
        &[0],
        study,
    )?;
    let settings = serde_json::to_value(&study.oracle).unwrap_or_default();
    let episode = episodes("oracle", &recordings, target, &[0], study, None, &settings).remove(0);
    let rollout_path = out.join("rollouts").join("oracle.jsonl");
    let line = serde_json::to_string(&episode).map_err(|source| PlanError::Json {
        what: "the oracle episode",
        source,
    })?;
    write_atomic(&rollout_path, format!("{line}\n").as_bytes())?;
    written.push(rollout_path);
    Ok(PlanReport {
        plan,
        episode,
        written,
    })
}
