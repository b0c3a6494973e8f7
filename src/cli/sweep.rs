//! `legible sweep`, and `legible report` of sweep shards.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::sweep::{Shard, SweepOptions, merge, run_shard, summary_table, write_report};

#[allow(clippy::too_many_arguments)]
pub fn run(
    file: &Path,
    run_dir: Option<PathBuf>,
    quick: bool,
    shard: Shard,
    out: Option<PathBuf>,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let options = SweepOptions {
        run_dir,
        quick,
        shard,
        out,
        quiet: quiet || json,
    };
    let (run, merged) = run_and_merge(file, &options)?;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "shard_dir": run.shard_dir,
                "evaluated": run.evaluated,
                "results": merged.as_ref().map(|(results, _, _)| results),
            })
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "shard {shard}: {} of {} settings evaluated now, {} in all, in {}",
        run.evaluated.len(),
        run.manifest.grid.len(),
        run.manifest.points.len(),
        run.shard_dir.display()
    );
    match merged {
        Some((results, out_dir, _)) => {
            println!("{}", summary_table(&results));
            println!("merged into {}", out_dir.display());
        }
        None => println!(
            "merge the shards with `legible report {}/shard-*-of-{}`",
            merged_dir(&run.shard_dir).display(),
            shard.count
        ),
    }
    Ok(ExitCode::SUCCESS)
}

/// Merged sweep results, the folder they were written to, and the files written.
pub type Merged = (crate::sweep::SweepResults, PathBuf, Vec<PathBuf>);

/// Runs the shard of `options`, and merges it at once where it is the whole grid.
pub fn run_and_merge(
    file: &Path,
    options: &SweepOptions,
) -> anyhow::Result<(crate::sweep::run::ShardRun, Option<Merged>)> {
    let run = run_shard(file, options)?;
    let mut merged = None;
    if options.shard.count == 1 {
        let out_dir = merged_dir(&run.shard_dir);
        let (results, _) = merge(std::slice::from_ref(&run.shard_dir))?;
        let written = write_report(&out_dir, &results)?;
        merged = Some((results, out_dir, written));
    }
    Ok((run, merged))
}

/// Where a merge writes by default: the folder holding the (first) shard directory.
pub fn merged_dir(shard_dir: &Path) -> PathBuf {
    shard_dir
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// `legible report SHARD...`: merges shard directories.
pub fn report(
    shard_dirs: &[PathBuf],
    out: Option<PathBuf>,
    publish_it: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let (results, written) = merge_and_publish(shard_dirs, out, publish_it)?;
    super::study::print_report(&results, &summary_table(&results), &written, json);
    Ok(ExitCode::SUCCESS)
}

/// Merges shard directories into `out` (default: beside the first), publishing with
/// `publish_it`; the results and every file written.
pub fn merge_and_publish(
    shard_dirs: &[PathBuf],
    out: Option<PathBuf>,
    publish_it: bool,
) -> anyhow::Result<(crate::sweep::SweepResults, Vec<PathBuf>)> {
    let (results, _) = merge(shard_dirs)?;
    let out_dir = out.unwrap_or_else(|| merged_dir(&shard_dirs[0]));
    let mut written = write_report(&out_dir, &results)?;
    if publish_it {
        written.extend(crate::sweep::publish::publish(
            &out_dir,
            Path::new(env!("CARGO_MANIFEST_DIR")),
            &results,
        )?);
    }
    Ok((results, written))
}
