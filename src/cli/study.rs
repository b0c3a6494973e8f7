//! `legible study`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::study::{StudyOptions, run_study};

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
