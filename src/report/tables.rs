//! The paper's Tables I and II, block-reach column, beside ours, as Markdown and LaTeX:
//! `tables/table1_legibility.{md,tex}` (normalized Eq. 8 legibility, mean ± sample std) and
//! `tables/table2_success.{md,tex}` (success rate). One row per arm present in the results,
//! in [`super::display_order`]; the paper's value comes from [`super::paper`], "—" where the
//! paper has no such row.

use std::path::{Path, PathBuf};

use super::paper::{PaperRow, paper_row};
use super::results::{ArmResult, Results};
use crate::files::{self, WriteError};

/// Writes both tables, Markdown and LaTeX, under `out_dir/tables/`; returns the four paths.
pub fn write_tables(out_dir: &Path, results: &Results) -> Result<Vec<PathBuf>, WriteError> {
    write_table_files(
        out_dir,
        [
            ("table1_legibility", legibility_table(results)),
            ("table2_success", success_table(results)),
        ],
    )
}

/// Writes each named table as `out_dir/tables/<name>.md` and `.tex`; returns the paths.
pub fn write_table_files<const N: usize>(
    out_dir: &Path,
    tables: [(&str, Table); N],
) -> Result<Vec<PathBuf>, WriteError> {
    let folder = crate::run_dir::RunDir::new(out_dir).tables();
    let mut written = Vec::new();
    for (name, table) in tables {
        for (extension, text) in [("md", table.markdown()), ("tex", table.latex())] {
            let path = folder.join(format!("{name}.{extension}"));
            files::write_atomic(&path, text.as_bytes())?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Table I: legibility per arm, the paper's beside ours, with our interval, n and Welch's p
/// against the reference arm.
fn legibility_table(results: &Results) -> Table {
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
                ours.legibility_ci95.map_or(Cell::Missing, Cell::Interval),
                ours.legibility_success_mean
                    .map_or(Cell::Missing, |mean| Cell::MeanStd(mean, None)),
                Cell::Text(ours.n.to_string()),
                p(super::results::EQ8),
                ours.dragan_legibility_mean.map_or(Cell::Missing, |mean| {
                    Cell::MeanStd(mean, ours.dragan_legibility_std)
                }),
                p(super::results::DRAGAN),
            ]
        })
        .collect();
    Table {
        caption: "Table I, block reach (sim): legibility, the normalized Eq. 8 score, mean ± \
                  sample std over seeds; a failed rollout is scored up to its closest approach \
                  to a block, as the authors' evaluation scores it, and the successful \
                  rollouts' mean stands beside. Dragan: the oracle's functional (Dragan & \
                  Srinivasa 2013, with the oracle's observer) of each executed reach, up to \
                  its arrival above the target. Paper: Bronars, Cheng, Xu, Legibility \
                  Diffuser, Table I."
            .into(),
        label: "tab:legibility",
        header: [
            "arm",
            "paper row",
            "paper",
            "ours",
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
    super::display_order(results.arms.keys().map(String::as_str))
        .into_iter()
        .map(|arm| (arm, &results.arms[arm], paper_row(arm)))
}

/// One table cell, rendered per format.
pub enum Cell {
    Text(String),
    /// mean ± std (just the mean without a std), two decimals.
    MeanStd(f64, Option<f64>),
    /// [lo, hi], two decimals.
    Interval([f64; 2]),
    /// A fraction shown as a percentage.
    Percent(f64),
    /// A p-value: three decimals, or scientific below 0.001.
    PValue(f64),
    Missing,
}

impl Cell {
    fn markdown(&self) -> String {
        match self {
            Cell::Text(text) => text.replace('|', "\\|"),
            Cell::MeanStd(mean, Some(std)) => format!("{mean:.2} ± {std:.2}"),
            Cell::MeanStd(mean, None) => format!("{mean:.2}"),
            Cell::Interval([lo, hi]) => format!("[{lo:.2}, {hi:.2}]"),
            Cell::Percent(fraction) => format!("{:.0}%", 100.0 * fraction),
            Cell::PValue(p) => p_value(*p),
            Cell::Missing => "—".into(),
        }
    }

    fn latex(&self) -> String {
        match self {
            Cell::Text(text) => escape_latex(text),
            Cell::MeanStd(mean, Some(std)) => format!("${mean:.2} \\pm {std:.2}$"),
            Cell::MeanStd(mean, None) => format!("${mean:.2}$"),
            Cell::Interval([lo, hi]) => format!("$[{lo:.2}, {hi:.2}]$"),
            Cell::Percent(fraction) => format!("{:.0}\\%", 100.0 * fraction),
            Cell::PValue(p) => p_value(*p),
            Cell::Missing => "---".into(),
        }
    }
}

fn p_value(p: f64) -> String {
    if p >= 0.001 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

/// Escapes LaTeX's special characters in plain text.
fn escape_latex(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\\' => "\\textbackslash{}".to_string(),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => format!("\\{c}"),
            '~' => "\\textasciitilde{}".to_string(),
            '^' => "\\textasciicircum{}".to_string(),
            '±' => "$\\pm$".to_string(),
            '—' => "---".to_string(),
            _ => c.to_string(),
        })
        .collect()
}

/// A captioned table: a header and rows of cells.
pub struct Table {
    pub caption: String,
    pub label: &'static str,
    pub header: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// A GitHub-flavoured Markdown table, the caption above it.
    pub(super) fn markdown(&self) -> String {
        let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
        let mut text = format!("{}\n\n", self.caption);
        text += &line(self.header.iter().map(|h| h.replace('|', "\\|")).collect());
        text += &line(self.header.iter().map(|_| "---".to_string()).collect());
        for row in &self.rows {
            text += &line(row.iter().map(Cell::markdown).collect());
        }
        text
    }

    /// A booktabs `table` environment: first two columns left-aligned, the rest right.
    pub(super) fn latex(&self) -> String {
        let columns = format!("ll{}", "r".repeat(self.header.len().saturating_sub(2)));
        let line = |cells: Vec<String>| format!("    {} \\\\\n", cells.join(" & "));
        let mut text = format!(
            "\\begin{{table}}[t]\n  \\centering\n  \\caption{{{}}}\n  \\label{{{}}}\n  \
             \\begin{{tabular}}{{{columns}}}\n    \\toprule\n",
            escape_latex(&self.caption),
            self.label
        );
        text += &line(self.header.iter().map(|h| escape_latex(h)).collect());
        text += "    \\midrule\n";
        for row in &self.rows {
            text += &line(row.iter().map(Cell::latex).collect());
        }
        text += "    \\bottomrule\n  \\end{tabular}\n\\end{table}\n";
        text
    }
}
