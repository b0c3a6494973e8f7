//! Captioned tables of cells, written as Markdown and LaTeX under a run's `tables/`
//! ([`write_table_files`]); each task builds its own (block reach's Tables I and II in
//! `tasks::block_reach::tables`).

use std::path::{Path, PathBuf};

use crate::files::{self, WriteError};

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
