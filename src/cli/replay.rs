//! `legible replay` and `legible export`.

use std::path::Path;
use std::process::ExitCode;

use crate::replay::{RunMotion, export, page};

pub fn replay(
    run_dir: &Path,
    arm: Option<&str>,
    seeds: &[u64],
    group: Option<&str>,
    out: &Path,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let motion = RunMotion::read(run_dir, group)?;
    let episodes = motion.select(arm, seeds)?;
    let written = page::write(&motion, &episodes, out)?;
    let labels: Vec<String> = episodes
        .iter()
        .map(|episode| match &motion.group {
            None => format!("{} seed {}", episode.arm, episode.seed),
            Some(group) => format!("{group} {} seed {}", episode.arm, episode.seed),
        })
        .collect();
    if json {
        println!(
            "{}",
            serde_json::json!({
                "written": out, "bytes": written.bytes, "frames": written.frames,
                "rollouts": labels,
            })
        );
    } else {
        println!(
            "wrote {} ({:.1} MB, {} frames): {}",
            out.display(),
            written.bytes as f64 / 1e6,
            written.frames,
            labels.join(", ")
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// What `legible export` writes.
pub enum Exported<'a> {
    Rollout {
        arm: &'a str,
        seed: u64,
        group: Option<&'a str>,
    },
    Plan {
        target: &'a str,
    },
}

pub fn export(
    run_dir: &Path,
    what: Exported<'_>,
    out: &Path,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let (text, source) = match what {
        Exported::Rollout { arm, seed, group } => {
            let motion = RunMotion::read(run_dir, group)?;
            let episode = motion.select(Some(arm), &[seed])?[0];
            (
                export::rollout_csv(episode),
                motion.file(arm).display().to_string(),
            )
        }
        Exported::Plan { target } => {
            let study = crate::replay::run_study(run_dir)?;
            let task = crate::tasks::Task::of_study(&study)?;
            let text = export::plan_csv(&study, &task, run_dir, target)
                .map_err(|error| anyhow::anyhow!("--plan {error}"))?;
            (text, format!("the oracle's plan to {target}"))
        }
    };
    crate::files::write_atomic(out, text.as_bytes())?;
    let rows = text.lines().count() - 1;
    if json {
        println!(
            "{}",
            serde_json::json!({ "written": out, "rows": rows, "source": source })
        );
    } else {
        println!("wrote {} ({rows} rows) from {source}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}
