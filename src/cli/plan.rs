//! `legible plan`.

use std::path::Path;
use std::process::ExitCode;

use crate::settings::Study;
use crate::tasks::Task;

pub fn run(study_path: &Path, target: &str, out: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let study = Study::load(study_path)?;
    let task = Task::of_study(&study)?;
    let target = task
        .target_named(target)
        .map_err(|error| anyhow::anyhow!("--target {error}"))?;
    let _lock = crate::run_dir::DirLock::exclusive(out)?;
    let (report, names) = task.plan(&study, target, out)?;
    let (plan, episode) = (&report.plan, &report.episode);
    if json {
        println!(
            "{}",
            serde_json::json!({ "plan": plan.file(&names), "episode": episode, "written": report.written })
        );
    } else {
        let outcome = &plan.outcome;
        println!(
            "plan to {}: {:?} after {} iterations in {:.2} s\n  legibility {:.4} (straight line {:.4})\n  \
             predictability cost {:.5} of budget {:.5} m²/s; worst violation {:.1e}\n  \
             executed in MuJoCo: {}, Eq. 8 raw {:.3}",
            task.target_name(target),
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
        for path in &report.written {
            println!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
