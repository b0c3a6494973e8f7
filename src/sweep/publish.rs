//! `legible report SHARD... --publish`: Fig. 5–8 copied to the task's figures folder, Table
//! III to `paper/tables/`, and `paper/<prefix>ablations.md` regenerated with the two findings
//! the paper draws from its ablations, measured on ours; each named as the task names its
//! sweep (`tasks::SweepNaming`: block reach's `figures/`, `table3_tuned`, `ablations.md`).

use std::path::{Path, PathBuf};

use super::SweepError;
use super::number;
use super::results::{PointResult, SuccessMeasure, SweepResults};
use crate::files::write_atomic;
use crate::stats::mean;

/// Copies the merged sweep in `out_dir` into `repository`; the paths written.
pub fn publish(
    out_dir: &Path,
    repository: &Path,
    results: &SweepResults,
) -> Result<Vec<PathBuf>, SweepError> {
    let mut written = Vec::new();
    let figures: Vec<String> = super::figures::figure_names(results)
        .iter()
        .flat_map(|name| [format!("figures/{name}.png"), format!("figures/{name}.svg")])
        .collect();
    let table = super::tuned::table3_name(results);
    let tables = [format!("tables/{table}.md"), format!("tables/{table}.tex")];
    for relative in figures.iter().chain(&tables) {
        let source = out_dir.join(relative);
        if !source.exists() {
            continue; // a family the sweep did not run
        }
        let bytes = std::fs::read(&source).map_err(|error| SweepError::Read {
            path: source.clone(),
            message: error.to_string(),
        })?;
        let target = if relative.starts_with("tables/") {
            repository.join("paper").join(relative)
        } else {
            // Beside the task's other figures.
            repository
                .join(&results.naming.figures)
                .join(relative.trim_start_matches("figures/"))
        };
        write_atomic(&target, &bytes)?;
        written.push(target);
    }
    let table3 =
        std::fs::read_to_string(out_dir.join(format!("tables/{table}.md"))).unwrap_or_default();
    let page = repository
        .join("paper")
        .join(format!("{}ablations.md", results.file_prefix()));
    write_atomic(&page, ablations_page(results, &table3).as_bytes())?;
    written.push(page);
    Ok(written)
}

/// Pearson's r of (w, legibility) over one line of a family; `None` below 3 points or
/// without spread.
pub fn trend(points: &[&PointResult]) -> Option<f64> {
    let pairs: Vec<(f64, f64)> = points
        .iter()
        .filter_map(|p| Some((p.point.w, p.arm.legibility_mean?)))
        .collect();
    if pairs.len() < 3 {
        return None;
    }
    let n = pairs.len() as f64;
    let (mx, my) = pairs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in &pairs {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
        syy += (y - my) * (y - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

fn ablations_page(results: &SweepResults, table3: &str) -> String {
    let mut trends = String::new();
    for family in ["alpha", "gamma"] {
        for (value, members) in results.lines(family) {
            let by_w = |a: &&&PointResult, b: &&&PointResult| a.point.w.total_cmp(&b.point.w);
            let lowest = members
                .iter()
                .min_by(by_w)
                .and_then(|p| p.arm.legibility_mean);
            let highest = members
                .iter()
                .max_by(by_w)
                .and_then(|p| p.arm.legibility_mean);
            trends += &format!(
                "| {family} = {value} | {} | {} | {} |\n",
                number(lowest),
                number(highest),
                number(trend(&members)),
            );
        }
    }
    let success = results.success();
    let mut decay = String::new();
    for (gamma, members) in results.lines("gamma") {
        let guided: Vec<f64> = members
            .iter()
            .filter(|p| p.point.w > 0.0)
            .filter_map(|p| success.of(&p.arm))
            .collect();
        let lowest = guided.iter().copied().reduce(f64::min);
        let mean_text = match success {
            SuccessMeasure::Rate => {
                mean(&guided).map_or("–".into(), |v| format!("{:.1}%", 100.0 * v))
            }
            SuccessMeasure::ObjectsDone => success.text(mean(&guided)),
        };
        decay += &format!("| {gamma} | {mean_text} | {} |\n", success.text(lowest));
    }
    let ddim = results.ddim_cost.as_ref().map_or(
        "The sweep sampled with DDPM only; no DDIM comparison.".to_string(),
        |cost| {
            let (ddim, ddpm) = (&results.points[cost.ddim], &results.points[cost.ddpm]);
            format!(
                "At `{}`, DDIM ({} steps) against DDPM ({}): legibility {} vs {} (difference {}), \
                 success {} vs {}.",
                ddim.point.id(),
                ddim.point.ddim_steps,
                ddpm.point.id(),
                number(ddim.arm.legibility_mean),
                number(ddpm.arm.legibility_mean),
                number(cost.legibility_difference),
                success.text(success.of(&ddim.arm)),
                success.text(success.of(&ddpm.arm)),
            )
        },
    );
    let naming = &results.naming;
    let (task, study, notes) = (&naming.label, &naming.study, &naming.notes);
    let figures = format!("../{}", naming.figures);
    let prefix = results.file_prefix();
    format!(
        r#"# Ablations: {task}

Generated by `legible report <shard dirs> --publish` from the merged `legible sweep
studies/{study}.toml` ({seeds} seeds per setting; every number is read from its
`sweep.json`). The figures are in `{figures}/`.{notes}

## Table III

{table3}
## Does legibility rise with w? (Fig. 5, 7)

Mean legibility at the smallest and the largest w of each line, and Pearson's r of legibility
against w over the line.

| line | at min w | at max w | r |
|---|---|---|---|
{trends}
![Fig. 5]({figures}/{prefix}fig5_alpha_legibility.png)

![Fig. 7]({figures}/{prefix}fig7_gamma_legibility.png)

## Does γ < 1 keep success up? (Fig. 6, 8)

Success over the guided settings (w > 0) of each γ line.

| γ | mean success | lowest success |
|---|---|---|
{decay}
![Fig. 6]({figures}/{prefix}fig6_alpha_success.png)

![Fig. 8]({figures}/{prefix}fig8_gamma_success.png)

## What DDIM costs

{ddim}
"#,
        seeds = results.seeds,
    )
}
