//! `legible study`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::report::publish::{publish, publish_kitchen};
use crate::settings::Study;
use crate::study::{RunResults, StudyOptions, report_run, run_study};

pub fn run(
    file: &Path,
    out: Option<PathBuf>,
    quick: bool,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let options = StudyOptions {
        out,
        quick,
        quiet: quiet || json,
    };
    let run = run_study(file, &options)?;
    let summary = crate::study::summary_table(&run);
    if json {
        println!(
            "{}",
            serde_json::json!({ "run_dir": run.run_dir, "seconds_per_stage": run.seconds_per_stage, "reused": run.reused })
        );
    } else {
        println!("{summary}");
        println!("run directory: {}", run.run_dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn report(run_dir: &Path, publish_it: bool, json: bool) -> anyhow::Result<ExitCode> {
    let results = report_run(run_dir)?;
    let run = crate::run_dir::RunDir::new(run_dir);
    let mut written = vec![run.results()];
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    let summary = match &results {
        RunResults::BlockReach(results) => {
            if publish_it {
                let study = Study::load(&run.config())?;
                written.extend(publish(run_dir, repository, &study, results)?);
            }
            serde_json::to_string_pretty(&results.arms)?
        }
        RunResults::Kitchen(results) => {
            if publish_it {
                let study = Study::load(&run.config())?;
                written.extend(publish_kitchen(run_dir, repository, &study, results)?);
            }
            let arms: std::collections::BTreeMap<&String, _> = results
                .difficulties
                .iter()
                .map(|(difficulty, results)| (difficulty, &results.arms))
                .collect();
            serde_json::to_string_pretty(&arms)?
        }
    };
    print_report(&results, &summary, &written, json);
    Ok(ExitCode::SUCCESS)
}

/// What `legible report` prints: `{results, written}` as JSON, or `summary` and the files.
pub fn print_report(
    results: &impl serde::Serialize,
    summary: &str,
    written: &[PathBuf],
    json: bool,
) {
    if json {
        println!(
            "{}",
            serde_json::json!({ "results": results, "written": written })
        );
    } else {
        println!("{summary}");
        for path in written {
            println!("wrote {}", path.display());
        }
    }
}
