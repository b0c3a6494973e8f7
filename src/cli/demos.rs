//! `legible demos`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;

pub fn run(
    file: &Path,
    out: &Path,
    demos: Option<u64>,
    seed: Option<u64>,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let mut study = crate::tasks::registry::load_study(file)?;
    if let Some(count) = demos {
        study.demos.count = usize::try_from(count).context("--demos")?;
    }
    if let Some(seed) = seed {
        study.demos.seed = seed;
    }
    let progress = crate::progress::Output::of(quiet || json)
        .bar("demos {bar:40} {pos}/{len} {elapsed} (eta {eta}) {msg}");
    let task = crate::tasks::Task::of_study(&study)?;
    let _lock = crate::run_dir::DirLock::exclusive(out)?;
    let report = task
        .record_demos(&study, out, &progress)
        .with_context(|| format!("recording the demonstrations of {}", file.display()))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report.json)?);
    } else {
        println!("{}", report.text);
    }
    Ok(ExitCode::SUCCESS)
}
