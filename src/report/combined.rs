//! The paper's Tables I and II over several tasks, one run of each (`legible report RUN…`):
//! `tables/combined_table1_legibility.{md,tex}` and `tables/combined_table2_success.{md,tex}`,
//! one row per arm of any run, per column the paper's value beside ours, each task's
//! columns in the order its run was given ([`RunReport::combined`]).

use std::path::{Path, PathBuf};

use super::RunReport;
use super::tables::{Cell, Table, write_table_files};
use super::{DATASET, display_order};
use crate::files::WriteError;

/// Which of the two combined tables.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Measure {
    /// Table I.
    Legibility,
    /// Table II.
    Success,
}

/// One column of a combined table: its header and each arm's cell.
pub struct Column<'a> {
    pub header: String,
    pub cell: Box<dyn Fn(&str) -> Cell + 'a>,
}

/// A task's part of a combined table.
pub struct Part<'a> {
    /// The arms its run has.
    pub arms: Vec<String>,
    pub columns: Vec<Column<'a>>,
    /// What its measure is, for the caption (`block reach: the normalized Eq. 8`).
    pub caption: String,
    /// Legibility: which of its arms the paper's oracle row is (`block reach's dataset-best`).
    pub oracle: Option<String>,
}

/// Writes both combined tables of `runs` under `out_dir/tables/`; returns the four paths.
pub fn write_combined_tables(
    out_dir: &Path,
    runs: &[Box<dyn RunReport>],
) -> Result<Vec<PathBuf>, WriteError> {
    write_table_files(
        out_dir,
        [
            (
                "combined_table1_legibility",
                table(runs, Measure::Legibility),
            ),
            ("combined_table2_success", table(runs, Measure::Success)),
        ],
    )
}

fn table(runs: &[Box<dyn RunReport>], measure: Measure) -> Table {
    let parts: Vec<Part<'_>> = runs.iter().map(|run| run.combined(measure)).collect();
    let mut arms: Vec<&str> = parts
        .iter()
        .flat_map(|part| part.arms.iter().map(String::as_str))
        .collect();
    arms.sort_unstable();
    arms.dedup();
    if measure == Measure::Success {
        arms.retain(|arm| *arm != DATASET);
    }
    let rows = display_order(arms)
        .into_iter()
        .map(|arm| {
            std::iter::once(Cell::Text(arm.to_string()))
                .chain(
                    parts
                        .iter()
                        .flat_map(|part| part.columns.iter())
                        .map(|c| (c.cell)(arm)),
                )
                .collect()
        })
        .collect();
    let header = std::iter::once("arm".to_string())
        .chain(
            parts
                .iter()
                .flat_map(|part| part.columns.iter().map(|c| c.header.clone())),
        )
        .collect();
    let scope = match parts.len() {
        1 => "one task".to_string(),
        2 => "both tasks".to_string(),
        n => format!("{n} tasks"),
    };
    let captions: Vec<&str> = parts.iter().map(|part| part.caption.as_str()).collect();
    let (caption, label) = match measure {
        Measure::Legibility => {
            let oracles: Vec<&str> = parts.iter().filter_map(|p| p.oracle.as_deref()).collect();
            (
                format!(
                    "Table I, {scope}: legibility, mean ± sample std over seeds; {}. The paper's \
                     oracle row is {}. Paper: Bronars, Cheng, Xu, Legibility Diffuser, Table I.",
                    captions.join("; "),
                    oracles.join(" and ")
                ),
                "tab:combined-legibility",
            )
        }
        Measure::Success => (
            format!(
                "Table II, {scope}: success; {}. Paper: Bronars, Cheng, Xu, Legibility Diffuser, \
                 Table II.",
                captions.join("; ")
            ),
            "tab:combined-success",
        ),
    };
    Table {
        caption,
        label,
        header,
        rows,
    }
}

/// A cell of a mean and sample std, "—" without.
pub fn mean_std(value: Option<(f64, Option<f64>)>) -> Cell {
    value.map_or(Cell::Missing, |(mean, std)| Cell::MeanStd(mean, std))
}
