//! `legible plan`.

use std::path::Path;
use std::process::ExitCode;

use crate::tasks::Task;

pub fn run(study_path: &Path, target: &str, out: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let study = crate::tasks::registry::load_study(study_path)?;
    let task = Task::of_study(&study)?;
    let target = task
        .target_named(target)
        .map_err(|error| anyhow::anyhow!("--target {error}"))?;
    let _lock = crate::run_dir::DirLock::exclusive(out)?;
    let summary = task.plan(&study, target, out)?;
    match json {
        true => println!("{}", summary.json),
        false => println!("{}", summary.text),
    }
    Ok(ExitCode::SUCCESS)
}
