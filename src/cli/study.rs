//! `legible study`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    let mut written = vec![crate::run_dir::RunDir::new(run_dir).results()];
    if publish_it {
        written.extend(publish_run(run_dir, &results)?);
    }
    print_report(&results.json(), &results.summary(), &written, json);
    Ok(ExitCode::SUCCESS)
}

/// `--publish`: the run's figures, tables and page into the repository, as its task
/// publishes them.
fn publish_run(run_dir: &Path, results: &RunResults) -> anyhow::Result<Vec<PathBuf>> {
    let study = crate::run_dir::RunDir::new(run_dir).study()?;
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut written = results.publish(run_dir, repository, &study)?;
    if let Some(folder) = results.replay_folder() {
        written.extend(crate::replay::page::publish(
            run_dir,
            None,
            &repository.join(folder),
        )?);
    }
    Ok(written)
}

/// `legible report RUN RUN…`: each run's report redone (and published with `publish`), then
/// the combined tables of their tasks, one run of each, under `out`/tables (default
/// `runs/combined`; with `publish`, the repository's `paper/tables`).
pub fn report_runs(
    runs: &[PathBuf],
    out: Option<PathBuf>,
    publish_it: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let (results, summary, written) = combined_report(runs, out, publish_it)?;
    print_report(&results, &summary, &written, json);
    Ok(ExitCode::SUCCESS)
}

/// Each run's report redone (and published with `publish_it`) and the combined tables
/// written: the results by task, the combined tables' text, and every file written.
pub fn combined_report(
    runs: &[PathBuf],
    out: Option<PathBuf>,
    publish_it: bool,
) -> anyhow::Result<(
    serde_json::Map<String, serde_json::Value>,
    String,
    Vec<PathBuf>,
)> {
    let mut reports: Vec<RunResults> = Vec::new();
    let mut written = Vec::new();
    for run in runs {
        let results = report_run(run)?;
        written.push(crate::run_dir::RunDir::new(run).results());
        if publish_it {
            written.extend(publish_run(run, &results)?);
        }
        if reports.iter().any(|other| other.task() == results.task()) {
            anyhow::bail!(
                "two {} runs given: the combined tables take one run of each task",
                results.task()
            );
        }
        reports.push(results);
    }
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = out.unwrap_or_else(|| match publish_it {
        true => repository.join("paper"),
        false => PathBuf::from("runs/combined"),
    });
    let tables = crate::report::combined::write_combined_tables(&out, &reports)?;
    let results: serde_json::Map<String, serde_json::Value> = reports
        .iter()
        .map(|report| (report.task().to_string(), report.json()))
        .collect();
    let summary = tables
        .iter()
        .filter(|path| path.extension().is_some_and(|e| e == "md"))
        .map(|path| std::fs::read_to_string(path).unwrap_or_default())
        .collect::<Vec<_>>()
        .join("\n");
    written.extend(tables);
    Ok((results, summary, written))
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
