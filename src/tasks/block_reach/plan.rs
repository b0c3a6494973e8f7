//! Block reach's oracle: the legible reach to one block planned by the optimizer (`crate::oracle`)
//! against the other blocks, `plan.json` and its figure written, and for `legible plan` the
//! plan executed once in MuJoCo with that episode beside it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::open_loop::{Reach, episodes, execute_reach};
use super::{Blocks, Target};
use crate::engine::{DrakeArm, EngineError, MujocoSim};
use crate::eval::Episode;
use crate::files::{WriteError, write_atomic};
use crate::oracle::{Plan, plan_reach, pregrasp};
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
    Oracle(#[from] crate::oracle::OracleError),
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
    blocks: &Blocks,
    target: Target,
    plan_path: &Path,
    figure_base: &Path,
) -> Result<(Plan, Vec<PathBuf>), PlanError> {
    let arm = Arc::new(DrakeArm::load(&study.scene.mjcf, blocks.names())?);
    let positions = arm.object_positions()?;
    let goals: Vec<_> = positions
        .iter()
        .map(|&block| pregrasp(block, study.demos.pregrasp_height_m))
        .collect();
    let plan = plan_reach(&arm, &goals, target.index(), &study.oracle)?;
    let names = goal_names(blocks);
    let text =
        serde_json::to_string_pretty(&plan.file(&names)).map_err(|source| PlanError::Json {
            what: "plan.json",
            source,
        })?;
    write_atomic(plan_path, text.as_bytes())?;
    let figure = PlanView {
        optimized: &plan.outcome.ee_path,
        predictable: &plan.predictable_ee_path,
        objects: &positions,
        target: target.index(),
        title: format!(
            "legible reach to the {} block: legibility {:.3} (straight line {:.3}), {:?}",
            blocks.short_name(target),
            plan.outcome.legibility,
            plan.predictable_legibility,
            plan.outcome.status
        ),
    };
    let mut written = vec![plan_path.to_path_buf()];
    written.extend(plot::save(&figure, figure_base)?);
    Ok((plan, written))
}

/// The names of block reach's goals in plan files: the blocks' short names (`left`, `right`).
pub fn goal_names(blocks: &Blocks) -> Vec<String> {
    blocks
        .targets()
        .map(|target| blocks.short_name(target).to_string())
        .collect()
}

/// `legible plan`: [`write_plan`] into `out`, then the plan executed once in MuJoCo.
pub fn plan_study(
    study: &Study,
    blocks: &Blocks,
    target: Target,
    out: &Path,
) -> Result<PlanReport, PlanError> {
    let (plan, mut written) = write_plan(
        study,
        blocks,
        target,
        &out.join("plan.json"),
        &out.join("plan"),
    )?;
    let sim = MujocoSim::load(
        &study.scene.mjcf,
        &crate::engine::SceneObject::bodies(blocks.names()),
        1,
        study.scene.control_hz,
        0.0,
    )?;
    let recordings = execute_reach(
        &sim,
        Reach::Joints(&plan.outcome.joint_path),
        blocks,
        target,
        &[0],
        study,
    )?;
    let settings = serde_json::to_value(&study.oracle).unwrap_or_default();
    let episode = episodes(
        crate::arms::ORACLE,
        recordings,
        blocks,
        target,
        &[0],
        study,
        None,
        &settings,
    )
    .remove(0);
    let rollout_path = crate::run_dir::RunDir::new(out).rollouts(crate::arms::ORACLE);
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

impl PlanReport {
    /// What `legible plan` prints: the plan (its goals named `names`) and its episode as
    /// JSON, or a few lines on the plan to `target` and the files written.
    pub fn summary(&self, names: &[String], target: &str) -> crate::tasks::Summary {
        let (plan, episode) = (&self.plan, &self.episode);
        let outcome = &plan.outcome;
        let mut text = format!(
            "plan to {target}: {:?} after {} iterations in {:.2} s\n  legibility {:.4} (straight line {:.4})\n  \
             predictability cost {:.5} of budget {:.5} m²/s; worst violation {:.1e}\n  \
             executed in MuJoCo: {}, Eq. 8 raw {:.3}",
            outcome.status,
            outcome.iterations.len(),
            outcome.seconds,
            outcome.legibility,
            plan.predictable_legibility,
            outcome.predictability_cost,
            outcome.budget,
            outcome.violations.worst(),
            match episode.success_step {
                Some(step) => format!("lifted at control step {step}"),
                None => "not lifted".to_string(),
            },
            episode.legibility_raw,
        );
        for path in &self.written {
            text += &format!("\nwrote {}", path.display());
        }
        crate::tasks::Summary {
            text,
            json: serde_json::json!({ "plan": plan.file(names), "episode": episode, "written": self.written }),
        }
    }
}
