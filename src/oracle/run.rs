//! `legible plan`: plan the legible reach of a study's scene, write `plan.json` and the
//! figure, execute the plan once in MuJoCo and write that episode beside it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::plan::{Plan, plan_reach, pregrasp};
use crate::demos::task::Target;
use crate::engine::{DrakeArm, EngineError, MujocoSim};
use crate::eval::Episode;
use crate::eval::oracle::oracle_episodes;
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

/// Plans the reach to `target` with the study's `[oracle]` settings, in `out`.
pub fn plan_study(study: &Study, target: Target, out: &Path) -> Result<PlanReport, PlanError> {
    let arm = Arc::new(DrakeArm::load(&study.scene.mjcf)?);
    let blocks = arm.block_positions()?;
    let goals = blocks.map(|block| pregrasp(block, study.demos.pregrasp_height_m));
    let plan = plan_reach(&arm, goals, target.index(), &study.oracle)?;
    let json = |what, result: Result<String, serde_json::Error>| {
        result.map_err(|source| PlanError::Json { what, source })
    };
    let plan_path = out.join("plan.json");
    write_atomic(
        &plan_path,
        json("plan.json", serde_json::to_string_pretty(&plan.file()))?.as_bytes(),
    )?;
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
    let mut written = vec![plan_path];
    written.extend(plot::save(&figure, &out.join("plan"))?);
    let sim = MujocoSim::load(&study.scene.mjcf, 1, study.scene.control_hz, 0.0)?;
    let episode =
        oracle_episodes(&sim, &plan.outcome.joint_path, target, &[0], study, None)?.remove(0);
    let rollout_path = out.join("rollouts").join("oracle.jsonl");
    write_atomic(
        &rollout_path,
        format!(
            "{}\n",
            json("the oracle episode", serde_json::to_string(&episode))?
        )
        .as_bytes(),
    )?;
    written.push(rollout_path);
    Ok(PlanReport {
        plan,
        episode,
        written,
    })
}
