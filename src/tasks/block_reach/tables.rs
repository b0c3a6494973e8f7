//! The paper's Tables I and II, block-reach column, beside ours, as Markdown and LaTeX:
//! `tables/table1_legibility.{md,tex}` (normalized Eq. 8 legibility, mean ± sample std, in the
//! study's norm and beside it in the other) and
//! `tables/table2_success.{md,tex}` (success rate). One row per arm present in the results,
//! in [`crate::report::display_order`]; the paper's value comes from [`super::paper`], "—" where the
//! paper has no such row.

use std::path::{Path, PathBuf};

use super::paper::{PaperRow, paper_row};
use crate::files::WriteError;
use crate::legibility::Eq8Norm;
use crate::report::results::{ArmResult, Results};
use crate::report::tables::{Cell, Table, write_table_files};

/// Writes both tables, Markdown and LaTeX, under `out_dir/tables/`; returns the four paths.
/// `norm` is Eq. 8's (`score.eq8_norm`).
pub fn write_tables(
    out_dir: &Path,
    results: &Results,
    norm: Eq8Norm,
) -> Result<Vec<PathBuf>, WriteError> {
    write_table_files(
        out_dir,
        [
            ("table1_legibility", legibility_table(results, norm)),
            ("table2_success", success_table(results)),
        ],
    )
}

/// The words for an Eq. 8 norm in a caption or header.
fn norm_words(norm: Eq8Norm) -> &'static str {
    match norm {
        Eq8Norm::ThreeD => "in 3-D",
        Eq8Norm::Xy => "in xy",
    }
}

/// Table I: legibility per arm, the paper's beside ours (in the study's norm, then in the
/// other), with our interval, n and Welch's p against the reference arm.
fn legibility_table(results: &Results, norm: Eq8Norm) -> Table {
    let reference = results.ttests.first().map(|test| test.a.as_str());
    let test_of = |arm: &str, measure: &str| {
        results
            .ttests
            .iter()
            .find(|test| test.b == arm && test.measure == measure)
    };
    let p_header = reference.map_or("Welch p".to_string(), |arm| format!("Welch p vs {arm}"));
    let rows = rows(results)
        .map(|(arm, ours, paper)| {
            let p = |measure: &str| match test_of(arm, measure) {
                Some(test) => Cell::PValue(test.p),
                None if Some(arm) == reference => Cell::Text("(reference)".into()),
                None => Cell::Missing,
            };
            vec![
                Cell::Text(arm.to_string()),
                paper.map_or(Cell::Missing, |row| Cell::Text(row.method.into())),
                match paper.and_then(|row| row.legibility) {
                    Some((mean, std)) => Cell::MeanStd(mean, Some(std)),
                    None => Cell::Missing,
                },
                ours.legibility_mean.map_or(Cell::Missing, |mean| {
                    Cell::MeanStd(mean, ours.legibility_std)
                }),
                ours.legibility_variant_mean.map_or(Cell::Missing, |mean| {
                    Cell::MeanStd(mean, ours.legibility_variant_std)
                }),
                ours.legibility_ci95.map_or(Cell::Missing, Cell::Interval),
                ours.legibility_success_mean
                    .map_or(Cell::Missing, |mean| Cell::MeanStd(mean, None)),
                Cell::Text(ours.n.to_string()),
                p(crate::report::results::EQ8),
                ours.dragan_legibility_mean.map_or(Cell::Missing, |mean| {
                    Cell::MeanStd(mean, ours.dragan_legibility_std)
                }),
                p(crate::report::results::DRAGAN),
            ]
        })
        .collect();
    Table {
        caption: format!(
            "Table I, block reach (sim): legibility, the normalized Eq. 8 score {} (\"ours\"; \
             {}), mean ± sample std over seeds, and beside it the same score {} (each \
             normalized by the demos scored in its own norm); a failed rollout is scored up \
             to its closest approach to a block, in the same norm, as the authors' evaluation \
             scores it, and the successful rollouts' mean stands beside. Welch's p is on the \
             first. Dragan: the oracle's functional (Dragan & Srinivasa 2013, with the \
             oracle's observer) of each executed reach, up to its arrival above the target. \
             Paper: Bronars, Cheng, Xu, Legibility Diffuser, Table I.",
            norm_words(norm),
            match norm {
                Eq8Norm::ThreeD =>
                    "‖g⁻ − s_t‖₂ over x, y, z, as the paper's Eq. 8 and the \
                                    authors' code",
                Eq8Norm::Xy => "across the table, score.eq8_norm = \"xy\"",
            },
            norm_words(norm.other()),
        ),
        label: "tab:legibility",
        header: [
            "arm",
            "paper row",
            "paper",
            "ours",
            &format!("ours, Eq. 8 {}", norm_words(norm.other())),
            "ours, 95% bootstrap CI",
            "ours, successes only",
            "n",
            &p_header,
            "Dragan legibility, ours",
            &format!("{p_header} (Dragan)"),
        ]
        .map(String::from)
        .to_vec(),
        rows,
    }
}

/// Table II: success rate per arm, the paper's beside ours.
fn success_table(results: &Results) -> Table {
    let rows = rows(results)
        .map(|(arm, ours, paper)| {
            vec![
                Cell::Text(arm.to_string()),
                paper.map_or(Cell::Missing, |row| Cell::Text(row.method.into())),
                paper
                    .and_then(|row| row.success_rate)
                    .map_or(Cell::Missing, Cell::Percent),
                ours.success_rate.map_or(Cell::Missing, Cell::Percent),
                Cell::Text(ours.n.to_string()),
            ]
        })
        .collect();
    Table {
        caption: "Table II, block reach (sim): success rate over seeds (target lifted in \
                  time). Paper: Bronars, Cheng, Xu, Legibility Diffuser, Table II."
            .into(),
        label: "tab:success",
        header: ["arm", "paper row", "paper", "ours", "n"]
            .map(String::from)
            .to_vec(),
        rows,
    }
}

/// Every arm of `results` in display order, with its paper row if any.
fn rows(results: &Results) -> impl Iterator<Item = (&str, &ArmResult, Option<PaperRow>)> {
    crate::report::display_order(results.arms.keys().map(String::as_str))
        .into_iter()
        .map(|arm| (arm, &results.arms[arm], paper_row(arm)))
}
