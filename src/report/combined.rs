//! The paper's Tables I and II over both tasks, from a block-reach run and a kitchen run
//! (`legible report BLOCK_RUN KITCHEN_RUN`): `tables/combined_table1_legibility.{md,tex}` and
//! `tables/combined_table2_success.{md,tex}`, one row per arm, per column the paper's value
//! beside ours: block reach (sim) and the kitchen's Easy, Medium, Hard.
//!
//! The paper's row of an arm is per task: its "Classical Legibility (Oracle)" is block reach's
//! `dataset-best` and the kitchen's `oracle` ([`super::paper`]). Block reach's legibility is
//! the normalized Eq. 8, the kitchen's Eq. 9; block reach's success is a rate, the kitchen's
//! the number of g*'s five objects done.

use std::path::{Path, PathBuf};

use super::kitchen::{KitchenResults, difficulty_order};
use super::paper::{KITCHEN_DIFFICULTIES, kitchen_paper_row, paper_row};
use super::results::Results;
use super::tables::{Cell, Table, write_table_files};
use super::{DATASET, display_order};
use crate::files::WriteError;

/// Writes both combined tables under `out_dir/tables/`; returns the four paths.
pub fn write_combined_tables(
    out_dir: &Path,
    block_reach: &Results,
    kitchen: &KitchenResults,
) -> Result<Vec<PathBuf>, WriteError> {
    write_table_files(
        out_dir,
        [
            (
                "combined_table1_legibility",
                table(block_reach, kitchen, Measure::Legibility),
            ),
            (
                "combined_table2_success",
                table(block_reach, kitchen, Measure::Success),
            ),
        ],
    )
}

#[derive(Clone, Copy, PartialEq)]
enum Measure {
    Legibility,
    Success,
}

fn table(block_reach: &Results, kitchen: &KitchenResults, measure: Measure) -> Table {
    let difficulties = difficulty_order(kitchen);
    let mut arms: Vec<&str> = block_reach
        .arms
        .keys()
        .chain(kitchen.difficulties.values().flat_map(|r| r.arms.keys()))
        .map(String::as_str)
        .collect();
    arms.sort_unstable();
    arms.dedup();
    if measure == Measure::Success {
        arms.retain(|arm| *arm != DATASET);
    }
    let mean_std = |value: Option<(f64, f64)>| {
        value.map_or(Cell::Missing, |(mean, std)| Cell::MeanStd(mean, Some(std)))
    };
    let rows = display_order(arms)
        .into_iter()
        .map(|arm| {
            let ours = block_reach.arms.get(arm);
            let theirs = paper_row(arm);
            let mut cells = vec![Cell::Text(arm.to_string())];
            match measure {
                Measure::Legibility => {
                    cells.push(mean_std(theirs.and_then(|row| row.legibility)));
                    cells.push(
                        ours.and_then(|o| {
                            Some(Cell::MeanStd(o.legibility_mean?, o.legibility_std))
                        })
                        .unwrap_or(Cell::Missing),
                    );
                }
                Measure::Success => {
                    cells.push(
                        theirs
                            .and_then(|row| row.success_rate)
                            .map_or(Cell::Missing, Cell::Percent),
                    );
                    cells.push(
                        ours.and_then(|o| o.success_rate)
                            .map_or(Cell::Missing, Cell::Percent),
                    );
                }
            }
            let theirs = kitchen_paper_row(arm);
            for difficulty in &difficulties {
                let column = KITCHEN_DIFFICULTIES.iter().position(|d| d == difficulty);
                let paper = theirs.zip(column).and_then(|(row, column)| match measure {
                    Measure::Legibility => Some(row.legibility[column]),
                    Measure::Success => row.objects_done.map(|done| done[column]),
                });
                cells.push(mean_std(paper));
                let ours = kitchen.difficulties[*difficulty].arms.get(arm);
                let (mean, std) = match measure {
                    Measure::Legibility => (
                        ours.and_then(|o| o.legibility_mean),
                        ours.and_then(|o| o.legibility_std),
                    ),
                    Measure::Success => (
                        ours.and_then(|o| o.objects_done_mean),
                        ours.and_then(|o| o.objects_done_std),
                    ),
                };
                cells.push(mean.map_or(Cell::Missing, |mean| Cell::MeanStd(mean, std)));
            }
            cells
        })
        .collect();
    let mut header = vec![
        "arm".to_string(),
        "block reach, paper".to_string(),
        "block reach, ours".to_string(),
    ];
    for difficulty in &difficulties {
        header.push(format!("kitchen {difficulty}, paper"));
        header.push(format!("kitchen {difficulty}, ours"));
    }
    let (caption, label) = match measure {
        Measure::Legibility => (
            "Table I, both tasks: legibility, mean ± sample std over seeds; block reach: the \
             normalized Eq. 8; the kitchen (selective interaction): Eq. 9. The paper's oracle \
             row is block reach's dataset-best and the kitchen's oracle. Paper: Bronars, \
             Cheng, Xu, Legibility Diffuser, Table I.",
            "tab:combined-legibility",
        ),
        Measure::Success => (
            "Table II, both tasks: success; block reach: the rate of seeds whose target was \
             lifted; the kitchen: the number of g*'s five objects done, mean ± sample std. \
             Paper: Bronars, Cheng, Xu, Legibility Diffuser, Table II.",
            "tab:combined-success",
        ),
    };
    Table {
        caption: caption.into(),
        label,
        header,
        rows,
    }
}
