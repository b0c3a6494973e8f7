//! `legible train`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;

use crate::learning::{TrainOptions, TrainingReport};

pub fn run(
    file: &Path,
    dataset: &Path,
    out: &Path,
    method: &str,
    resume: bool,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let method = crate::policy::method_named(method)
        .map_err(|error| anyhow::anyhow!("--method: {error}"))?;
    let study = crate::tasks::registry::load_study(file)?;
    let task = crate::tasks::Task::of_study(&study)?;
    let demos = task.read_dataset(dataset, &study.dataset)?;
    let _lock = crate::run_dir::DirLock::exclusive(out)?;
    let checkpoint = out.join(method.checkpoint_file());
    if resume && !checkpoint.exists() {
        // Said, so that a mistyped --out does not start a long training without a word.
        eprintln!(
            "--resume: there is no {} to continue; starting a new training",
            checkpoint.display()
        );
    }
    let progress = crate::progress::Output::of(quiet || json)
        .bar("train {bar:40} {pos}/{len} {elapsed} (eta {eta}) {msg}");
    let options = TrainOptions {
        resume,
        stop_after: None,
    };
    let report = method
        .train(&study, &demos, dataset, out, options, &progress)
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
    let study = crate::tasks::registry::load_study(file)?;
    let task = crate::tasks::Task::of_study(&study)?;
    let bench = crate::bench::diffusion::bench_diffusion(
        &study.training,
        task.observation_dim(),
        task.action_dim(),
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

/// The schedule of the default study before training was shortened (issue 16): the race's
/// reference when no `--schedule` is given.
const PREVIOUS_SCHEDULE: &str = "20000:1e-4";

/// `legible bench training`.
pub fn race(
    file: &Path,
    dataset: &Path,
    schedules: &[String],
    out: Option<&Path>,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use crate::bench::training::{Schedule, bench_training, format_table, write_figure};
    let study = crate::tasks::registry::load_study(file)?;
    let task = crate::tasks::Task::of_study(&study)?;
    let batch = study.training.batch_size;
    let own = format!("{}:{}", study.training.steps, study.training.learning_rate);
    let texts: Vec<&str> = if schedules.is_empty() {
        vec![PREVIOUS_SCHEDULE, &own]
    } else {
        schedules.iter().map(String::as_str).collect()
    };
    let schedules = texts
        .iter()
        .map(|text| {
            Schedule::parse(text, batch).map_err(|error| anyhow::anyhow!("--schedule {error}"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let demos = task.read_dataset(dataset, &study.dataset)?;
    let output = crate::progress::Output::of(quiet || json);
    let bars = indicatif::MultiProgress::with_draw_target(output.target());
    let bench = bench_training(&study, &demos, dataset, &schedules, &|schedule| {
        bars.add(
            indicatif::ProgressBar::new(0).with_style(crate::progress::style(&format!(
                "{} {{bar:30}} {{pos}}/{{len}} {{elapsed}} (eta {{eta}}) {{msg}}",
                schedule.label()
            ))),
        )
    })
    .with_context(|| format!("racing schedules on {}", dataset.display()))?;
    if let Some(dir) = out {
        crate::files::write_atomic(
            &dir.join("training_race.json"),
            serde_json::to_string_pretty(&bench)?.as_bytes(),
        )?;
        write_figure(&bench, &dir.join("training_race"))?;
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&bench)?);
    } else {
        print!("{}", format_table(&bench));
    }
    Ok(ExitCode::SUCCESS)
}
