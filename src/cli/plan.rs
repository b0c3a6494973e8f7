//! `legible plan`.

use std::path::Path;
use std::process::ExitCode;

use crate::demos::task::Target;
use crate::oracle::run::plan_study;
use crate::settings::Study;

pub fn run(study_path: &Path, target: &str, out: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let study = Study::load(study_path)?;
    let target = Target::ALL
        .into_iter()
        .find(|t| t.name().ends_with(target))
        .expect("clap checked the name");
    let report = plan_study(&study, target, out)?;
    let (plan, episode) = (&report.plan, &report.episode);
    if json {
        println!(
            "{}",
            serde_json::json!({ "plan": plan.file(), "episode": episode, "written": report.written })
        );
    } else {
        let outcome = &plan.outcome;
        println!(
            "plan to {}: {:?} after {} iterations in {:.2} s\n  legibility {:.4} (straight line {:.4})\n  \
             predictability cost {:.5} of budget {:.5} m²/s; worst violation {:.1e}\n  \
             executed in MuJoCo: {}, Eq. 8 raw {:.3}",
            target.name(),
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
