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
    let mut written = vec![crate::run_dir::RunDir::new(run_dir).results()];
    if publish_it {
        written.extend(publish_run(run_dir, &results)?);
    }
    let summary = match &results {
        RunResults::BlockReach(results) => serde_json::to_string_pretty(&results.arms)?,
        RunResults::Kitchen(results) => {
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

/// `--publish`: a block-reach run into `figures/` and `paper/README.md`, a kitchen run into
/// `figures/kitchen/` and `paper/kitchen.md`, both tables into `paper/tables/`.
fn publish_run(run_dir: &Path, results: &RunResults) -> anyhow::Result<Vec<PathBuf>> {
    let study = Study::load(&crate::run_dir::RunDir::new(run_dir).config())?;
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    Ok(match results {
        RunResults::BlockReach(results) => publish(run_dir, repository, &study, results)?,
        RunResults::Kitchen(results) => publish_kitchen(run_dir, repository, &study, results)?,
    })
}

/// `legible report BLOCK_RUN KITCHEN_RUN`: each run's report redone (and published with
/// `publish`), then the combined tables of both tasks under `out`/tables (default
/// `runs/combined`; with `publish`, the repository's `paper/tables`).
pub fn report_runs(
    runs: &[PathBuf],
    out: Option<PathBuf>,
    publish_it: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let (mut block_reach, mut kitchen) = (None, None);
    let mut written = Vec::new();
    for run in runs {
        let results = report_run(run)?;
        written.push(crate::run_dir::RunDir::new(run).results());
        if publish_it {
            written.extend(publish_run(run, &results)?);
        }
        let slot = match results {
            RunResults::BlockReach(results) => block_reach.replace(results).map(|_| "block-reach"),
            RunResults::Kitchen(results) => kitchen.replace(results).map(|_| "kitchen"),
        };
        if let Some(task) = slot {
            anyhow::bail!("two {task} runs given: the combined tables take one run of each task");
        }
    }
    let (Some(block_reach), Some(kitchen)) = (block_reach, kitchen) else {
        anyhow::bail!(
            "the combined tables need one block-reach run and one kitchen run; given: {}",
            runs.iter()
                .map(|r| r.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    };
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = out.unwrap_or_else(|| match publish_it {
        true => repository.join("paper"),
        false => PathBuf::from("runs/combined"),
    });
    let tables = crate::report::combined::write_combined_tables(&out, &block_reach, &kitchen)?;
    let results = serde_json::json!({ "block_reach": block_reach, "kitchen": kitchen });
    let summary = tables
        .iter()
        .filter(|path| path.extension().is_some_and(|e| e == "md"))
        .map(|path| std::fs::read_to_string(path).unwrap_or_default())
        .collect::<Vec<_>>()
        .join("\n");
    written.extend(tables);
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
