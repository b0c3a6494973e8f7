//! Block reach's `legible demos` stage: record the demos, write `dataset.hdf5`, draw
//! `figures/dataset.png|svg`, and summarize.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::ProgressBar;

use super::record::{failure_counts, record};
use super::summary::{DatasetSummary, Spread, summarize};
use super::{Blocks, Criteria, Mode};
use crate::demos::DemosError;
use crate::engine::{Dataset, dataset};
use crate::settings::Study;

/// What the stage wrote and found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DemosReport {
    pub dataset: PathBuf,
    pub figures: [PathBuf; 2],
    /// Attempts judged, and the failures among them by kind.
    pub attempts: usize,
    pub failures: BTreeMap<&'static str, usize>,
    /// Failures by the mode of the failed attempt.
    pub failures_by_mode: BTreeMap<&'static str, usize>,
    /// Wall time of the recording (s).
    pub recording_seconds: f64,
    pub summary: DatasetSummary,
}

impl DemosReport {
    pub fn failed(&self) -> usize {
        self.failures.values().sum()
    }

    pub fn demos_per_second(&self) -> f64 {
        self.summary.demos as f64 / self.recording_seconds
    }
}

/// Records `study.demos.count` demos into `out/dataset.hdf5` and draws them into
/// `out/figures/dataset.png|svg`.
pub fn run(
    study: &Study,
    blocks: &Blocks,
    out: &Path,
    progress: &ProgressBar,
) -> Result<DemosReport, DemosError> {
    let started = Instant::now();
    let recorded = record(study, blocks, progress)?;
    let recording_seconds = started.elapsed().as_secs_f64();
    progress.finish_and_clear();

    let dataset = Dataset {
        demos: recorded.demos,
        env_args: crate::demos::env_args(
            study,
            "modes",
            serde_json::json!(Mode::ALL.map(Mode::name)),
        )?,
    };
    let run = crate::run_dir::RunDir::new(out);
    let dataset_path = run.dataset();
    dataset::write(&dataset_path, &dataset)?;

    let figures = crate::demos::draw_dataset(
        study,
        blocks.names(),
        &dataset.demos,
        format!("demonstrations from above: {} demos", dataset.demos.len()),
        out,
    )?;

    let criteria = Criteria::of(study);
    let mut failures_by_mode = BTreeMap::new();
    for failed in &recorded.failures {
        *failures_by_mode.entry(failed.mode.name()).or_default() += 1;
    }
    Ok(DemosReport {
        dataset: dataset_path,
        figures,
        attempts: recorded.attempts,
        failures: failure_counts(&recorded.failures),
        failures_by_mode,
        recording_seconds,
        summary: summarize(
            &dataset,
            blocks,
            &criteria,
            study.score.action_steps,
            study.score.eq8_norm,
        )?,
    })
}

impl std::fmt::Display for DemosReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let summary = &self.summary;
        let counts = |map: &BTreeMap<&str, usize>| {
            map.iter()
                .map(|(kind, count)| format!("{count} {kind}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            f,
            "{} demos in {:.1} s ({:.2} demos/s); {} attempts, {} failed{}",
            summary.demos,
            self.recording_seconds,
            self.demos_per_second(),
            self.attempts,
            self.failed(),
            if self.failed() > 0 {
                format!(
                    " ({}; by mode: {})",
                    counts(&self.failures),
                    counts(&self.failures_by_mode)
                )
            } else {
                String::new()
            }
        )?;
        let spread = |s: &Spread, digits: usize| {
            format!(
                "{:.digits$} / {:.digits$} / {:.digits$}",
                s.min, s.median, s.max
            )
        };
        writeln!(
            f,
            "\n{:<12} {:>5}   {:<26} raw Eq. 8 legibility min / median / max",
            "target", "demos", "steps min / median / max"
        )?;
        for (name, target) in &summary.targets {
            writeln!(
                f,
                "{name:<12} {:>5}   {:<26} {}",
                target.demos,
                spread(&target.steps, 0),
                spread(&target.legibility_raw, 3)
            )?;
        }
        let names: Vec<&String> = summary.targets.keys().collect();
        write!(f, "\n{:<9} {:>5}", "mode", "demos")?;
        for name in &names {
            write!(f, " {name:>12}")?;
        }
        writeln!(f, "   mid-way sideways swing (m) min / median / max")?;
        for (mode, entry) in &summary.modes {
            write!(f, "{mode:<9} {:>5}", entry.demos)?;
            for name in &names {
                write!(f, " {:>12}", entry.targets.get(*name).copied().unwrap_or(0))?;
            }
            let swing = entry
                .midway_lateral_m
                .as_ref()
                .map_or("-".to_string(), |s| spread(s, 3));
            writeln!(f, "   {swing}")?;
        }
        writeln!(f, "\nwrote {}", self.dataset.display())?;
        write!(
            f,
            "wrote {}, {}",
            self.figures[0].display(),
            self.figures[1].display()
        )
    }
}
