//! `legible sweep`: Legibility Diffuser over a grid of guidance settings (w × α × γ, the
//! paper's Sec. V-E) with a study's trained checkpoint, sliced into shards for a cluster
//! ([`run`]), merged by `legible report` ([`merge`]) into `sweep.json`, Fig. 5–8
//! ([`figures`]) and Table III ([`tuned`]).
//!
//! Merged output directory (default: the parent of the first shard directory):
//!
//! ```text
//! sweep.json                  SweepResults: every point's statistics, the tuned point, DDIM's cost
//! figures/fig5_alpha_legibility.png|svg, fig6_alpha_success, fig7_gamma_legibility, fig8_gamma_success
//! tables/table3_tuned.md|tex
//! ```
//!
//! A kitchen study sweeps `kitchen.sweep_difficulty` (the paper's Kitchen Medium) with its
//! success read from the count of g*'s objects done ([`results::SuccessMeasure`]); its files
//! are prefixed `kitchen_` (`figures/kitchen_fig5_alpha_legibility`,
//! `tables/kitchen_table3_tuned`) so that they never collide with block reach's.

pub mod figures;
pub mod grid;
pub mod merge;
pub mod publish;
pub mod results;
pub mod run;
pub mod tuned;

use std::path::{Path, PathBuf};

pub use grid::{GridPoint, Shard, grid};
pub use merge::merge;
pub use results::SweepResults;
pub use run::{SweepOptions, run_shard};

use crate::files::{WriteError, write_atomic};
use crate::study::StudyError;

/// A sweep that could not run or merge.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Study(#[from] StudyError),
    #[error(transparent)]
    Settings(#[from] crate::settings::SettingsError),
    #[error(transparent)]
    Engine(#[from] crate::engine::EngineError),
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Boxed: the task's errors carry the names and values they report.
    #[error(transparent)]
    Task(Box<crate::tasks::TaskError>),
    #[error(transparent)]
    Episodes(#[from] crate::eval::EpisodeFileError),
    #[error(transparent)]
    Lock(#[from] crate::run_dir::LockError),
    #[error("{path}: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{checkpoint} does not exist: run `legible study` (its train stage) first")]
    NoCheckpoint { checkpoint: PathBuf },
    #[error("{dir}: {message}")]
    Mismatch { dir: PathBuf, message: String },
    #[error("{dir} is not a sweep shard: {message}")]
    NotAShard { dir: PathBuf, message: String },
    #[error("no shard directories to merge")]
    NoShards,
    #[error("shard {shard} is given twice: {} and {}", .dirs[0].display(), .dirs[1].display())]
    DuplicateShard { shard: String, dirs: [PathBuf; 2] },
    #[error("shard {shard} is missing (given: {})", .given.join(", "))]
    MissingShard { shard: String, given: Vec<String> },
    #[error("{dir}: {message}")]
    Incomplete { dir: PathBuf, message: String },
}

impl From<crate::tasks::TaskError> for SweepError {
    fn from(error: crate::tasks::TaskError) -> Self {
        Self::Task(Box::new(error))
    }
}

/// `sweep.json`, Fig. 5–8 and Table III of `results` in `out_dir`; the paths written.
pub fn write_report(out_dir: &Path, results: &SweepResults) -> Result<Vec<PathBuf>, SweepError> {
    let _lock = crate::run_dir::DirLock::exclusive(out_dir)?;
    let json = out_dir.join("sweep.json");
    let mut text = serde_json::to_string_pretty(results).expect("results serialize");
    text.push('\n');
    write_atomic(&json, text.as_bytes())?;
    let mut written = vec![json];
    written.extend(figures::write_sweep_figures(out_dir, results)?);
    written.extend(tuned::write_table3(out_dir, results)?);
    Ok(written)
}

/// A statistic to three decimals, `–` where undefined.
fn number(value: Option<f64>) -> String {
    value.map_or("–".into(), |v| format!("{v:.3}"))
}

/// The summary printed after a merge: one line per point, the tuned one and DDIM's cost.
pub fn summary_table(results: &SweepResults) -> String {
    let success = results.success();
    let legibility = match success {
        results::SuccessMeasure::Rate => "legibility (Eq. 8)",
        results::SuccessMeasure::ObjectsDone => "legibility (Eq. 9)",
    };
    let mut text = format!(
        "{:<26} {:>9} {:>8} {:>20}\n",
        "setting", "families", "success", legibility
    );
    for (index, result) in results.points.iter().enumerate() {
        let mark = if Some(index) == results.tuned {
            "  ← tuned"
        } else {
            ""
        };
        text += &format!(
            "{:<26} {:>9} {:>8} {:>11} ± {:<6}{mark}\n",
            result.point.id(),
            result.point.families.join("+"),
            success.text(success.of(&result.arm)),
            number(result.arm.legibility_mean),
            number(result.arm.legibility_std),
        );
    }
    if let Some(cost) = &results.ddim_cost {
        text += &format!(
            "DDIM ({}) − DDPM ({}): legibility {}, success {}\n",
            results.points[cost.ddim].point.id(),
            results.points[cost.ddpm].point.id(),
            number(cost.legibility_difference),
            number(cost.success_difference),
        );
    }
    text
}
