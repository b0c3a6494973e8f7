//! `legible train`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;

use crate::diffusion::{TrainOptions, TrainingReport};
use crate::settings::Study;

pub fn run(
    file: &Path,
    dataset: &Path,
    out: &Path,
    resume: bool,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let study = Study::load(file)?;
    let task = crate::tasks::Task::of_study(&study)?;
    let demos = task.read_dataset(dataset, &study.dataset)?;
    let _lock = crate::run_dir::DirLock::exclusive(out)?;
    let progress = crate::progress::Output::of(quiet || json)
        .bar("train {bar:40} {pos}/{len} {elapsed} (eta {eta}) {msg}");
    let options = TrainOptions {
        resume,
        stop_after: None,
    };
    let report = crate::diffusion::train(&study, &demos, dataset, out, options, &progress)
        .with_context(|| format!("training on {}", dataset.display()))?;
    progress.finish_and_clear();
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print(&report);
    }
    Ok(ExitCode::SUCCESS)
}

fn print(report: &TrainingReport) {
    let resumed = report
        .resumed_from
        .map_or(String::new(), |step| format!(", resumed from step {step}"));
    println!(
        "{}: step {}/{}{resumed}; {} parameters on {}",
        report.checkpoint.display(),
        report.step,
        report.steps,
        report.parameters,
        report.device
    );
    println!(
        "{} training demos ({} windows), {} held out ({} windows)",
        report.training_demos,
        report.training_windows,
        report.validation_demos,
        report.validation_windows
    );
    let validation = report
        .validation_loss
        .map_or(String::new(), |loss| format!(", validation {loss:.4}"));
    println!(
        "loss {:.4} (first 10 steps) → {:.4} (last 100){validation}; {:.1} s, {:.2} steps/s",
        report.first_loss, report.final_loss, report.seconds, report.steps_per_second
    );
}

/// `legible bench diffusion`.
pub fn bench(
    file: &Path,
    batch: usize,
    environments: usize,
    repeats: usize,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let study = Study::load(file)?;
    let task = crate::tasks::Task::of_study(&study)?;
    let bench = crate::bench::diffusion::bench_diffusion(
        &study.training,
        task.observation_dim(),
        batch,
        environments,
        repeats,
    )?;
    if json {
        println!("{}", serde_json::to_string_pretty(&bench)?);
    } else {
        print!("{}", crate::bench::diffusion::format_table(&bench));
    }
    Ok(ExitCode::SUCCESS)
}
