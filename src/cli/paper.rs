//! `legible paper [--quick]`: every table and figure of the paper from one command (`make
//! paper`). Both tasks' studies, both ablation sweeps, then the sweeps' and the combined
//! report, published into `figures/` and `paper/`; at the end the time of every stage and the
//! pages to open.
//!
//! It is only the commands a researcher would run in turn, so it resumes as they do: a study
//! reuses every stage that is still valid, a sweep goes on with the settings it has not
//! finished, and a report is made again from the files. A rerun after a kill continues where it
//! stopped, and its table marks what it reused.
//!
//! `--quick` runs the smoke profile of each (`runs/<study>/quick`) and publishes nothing: the
//! combined tables go to `runs/combined`. `--studies DIR` takes the two study files from DIR
//! (a researcher's edited copies) instead of `studies/`.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use crate::study::{StudyOptions, run_study, summary_table};
use crate::sweep::{Shard, SweepOptions};

/// The paper's two tasks and the study file of each, in the studies folder (`studies/` of the
/// repository's root, the working directory of `make paper`, unless `--studies` names another).
const TASKS: [(&str, &str); 2] = [
    ("block reach", "block_reach.toml"),
    ("kitchen", "kitchen.toml"),
];

/// The pages a published paper is read from, relative to the repository's root.
pub const PAGES: [&str; 6] = [
    "paper/README.md",
    "paper/ablations.md",
    "paper/kitchen.md",
    "paper/kitchen_ablations.md",
    "paper/experiments.md",
    "figures/replay.html",
];

/// One line of the closing table: a stage of a task, its seconds, and whether it was reused
/// from an earlier run (its seconds then the time it took when it ran, as the study records).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StageTime {
    pub task: String,
    pub stage: String,
    pub seconds: f64,
    pub reused: bool,
}

pub fn run(studies: &Path, quick: bool, quiet: bool, json: bool) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let files = TASKS.map(|(task, file)| (task, studies.join(file)));
    if let Some((_, missing)) = files.iter().find(|(_, file)| !file.is_file()) {
        anyhow::bail!(
            "{}: no such study file (legible paper runs block_reach.toml and kitchen.toml of \
             its studies folder, {})",
            missing.display(),
            studies.display()
        );
    }
    let mut times = Vec::new();
    let mut runs = Vec::new();
    let mut sweeps = Vec::new();
    let quiet = quiet || json;
    for (task, file) in &files {
        let run = run_study(
            file,
            &StudyOptions {
                out: None,
                quick,
                quiet,
            },
        )?;
        if !json {
            println!("{}", summary_table(&run));
        }
        for (stage, seconds) in &run.seconds_per_stage {
            times.push(StageTime {
                task: task.to_string(),
                stage: stage.clone(),
                seconds: *seconds,
                reused: run.reused.contains(stage),
            });
        }
        let sweep_started = Instant::now();
        let options = SweepOptions {
            run_dir: Some(run.run_dir.clone()),
            quick,
            shard: Shard::ALL,
            out: None,
            quiet,
        };
        let (sweep, merged) = super::sweep::run_and_merge(file, &options)?;
        if let (false, Some((results, _, _))) = (json, &merged) {
            println!("{}", crate::sweep::summary_table(results));
        }
        times.push(StageTime {
            task: task.to_string(),
            stage: format!(
                "sweep ({} of {} settings now)",
                sweep.evaluated.len(),
                sweep.manifest.points.len()
            ),
            seconds: sweep_started.elapsed().as_secs_f64(),
            reused: sweep.evaluated.is_empty(),
        });
        runs.push(run.run_dir);
        sweeps.extend(merged);
    }
    let report_started = Instant::now();
    let mut written = Vec::new();
    if !quick {
        for (results, out_dir, _) in &sweeps {
            written.extend(crate::sweep::publish::publish(
                out_dir,
                Path::new(env!("CARGO_MANIFEST_DIR")),
                results,
            )?);
        }
    }
    let (_, summary, combined) = super::study::combined_report(&runs, None, !quick)?;
    written.extend(combined);
    times.push(StageTime {
        task: "both".into(),
        stage: if quick { "report" } else { "report --publish" }.into(),
        seconds: report_started.elapsed().as_secs_f64(),
        reused: false,
    });
    let total = started.elapsed().as_secs_f64();
    if json {
        println!(
            "{}",
            serde_json::json!({
                "runs": runs, "seconds_per_stage": times, "seconds": total, "written": written,
            })
        );
    } else {
        println!("{summary}");
        println!("{}", time_table(&times, total));
        if quick {
            println!("--quick published nothing; the combined tables are in runs/combined");
        } else {
            println!("pages to open:");
            for page in PAGES {
                println!("  {page}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Markdown: every stage with its seconds and its share of `total`; a stage reused from an
/// earlier run shows the seconds it took then and no share (it took none of `total`).
pub fn time_table(times: &[StageTime], total: f64) -> String {
    let mut text = String::from("| task | stage | seconds | share |\n|---|---|---|---|\n");
    for time in times {
        let (seconds, share) = match time.reused {
            true => (format!("{:.1}, reused", time.seconds), "-".to_string()),
            false => (
                format!("{:.1}", time.seconds),
                format!(
                    "{:.1}%",
                    100.0 * time.seconds / total.max(f64::MIN_POSITIVE)
                ),
            ),
        };
        text += &format!("| {} | {} | {seconds} | {share} |\n", time.task, time.stage);
    }
    text + &format!("| all | | {total:.1} ({:.1} min) | 100% |\n", total / 60.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_table_marks_reused_stages_and_gives_each_share_of_the_total() {
        let stage = |stage: &str, seconds: f64, reused: bool| StageTime {
            task: "kitchen".into(),
            stage: stage.into(),
            seconds,
            reused,
        };
        let table = time_table(
            &[stage("train", 90.0, false), stage("demos", 0.001, true)],
            120.0,
        );
        assert!(
            table.contains("| kitchen | train | 90.0 | 75.0% |"),
            "{table}"
        );
        assert!(
            table.contains("| kitchen | demos | 0.0, reused | - |"),
            "{table}"
        );
        assert!(
            table.ends_with("| all | | 120.0 (2.0 min) | 100% |\n"),
            "{table}"
        );
    }
}
