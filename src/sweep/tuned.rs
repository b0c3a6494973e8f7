//! Table III: the tuned (w, α, γ). **Rule:** among the points of the ablation families, the one
//! with the highest mean legibility (normalized Eq. 8; the kitchen's Eq. 9) whose success is at
//! least Diffusion Policy's (the w = 0 point) minus `sweep.success_margin`; ties go to the
//! smaller w, then to the earlier point of the grid. Success is block reach's success rate (the
//! margin in its units: 0.05 is 5 points) and the kitchen's mean count of g*'s objects done
//! (the margin in objects). Diffusion Policy itself always qualifies, so a sweep where
//! guidance only costs success picks w = 0.

use std::path::{Path, PathBuf};

use super::results::{PointResult, SuccessMeasure, SweepResults};
use crate::files::{WriteError, write_atomic};

/// Diffusion Policy: the first w = 0 point of the ablation families.
pub fn diffusion_policy_point(points: &[PointResult]) -> Option<usize> {
    points
        .iter()
        .position(|p| p.point.w == 0.0 && !p.point.families.is_empty())
}

/// The tuned point by the module's rule; `None` without a w = 0 point or any scores.
pub fn tuned_point(
    points: &[PointResult],
    success_margin: f64,
    measure: SuccessMeasure,
) -> Option<usize> {
    let baseline = measure.of(&points[diffusion_policy_point(points)?].arm)?;
    // A hair of tolerance so that "at least baseline − margin" is not lost to rounding.
    let threshold = baseline - success_margin - 1e-12;
    let mut best: Option<(usize, f64)> = None;
    for (index, result) in points.iter().enumerate() {
        if result.point.families.is_empty() {
            continue;
        }
        let (Some(legibility), Some(success)) =
            (result.arm.legibility_mean, measure.of(&result.arm))
        else {
            continue;
        };
        if success < threshold {
            continue;
        }
        let better = match best {
            None => true,
            Some((held, held_legibility)) => {
                legibility > held_legibility
                    || (legibility == held_legibility && result.point.w < points[held].point.w)
            }
        };
        if better {
            best = Some((index, legibility));
        }
    }
    best.map(|(index, _)| index)
}

/// One column of Table III: its Markdown and LaTeX headers and its (w, α, γ) as text.
struct Column {
    md: String,
    tex: String,
    values: [String; 3],
}

impl Column {
    fn paper(md: String, tex: String, (w, alpha, gamma): (f64, f64, f64)) -> Self {
        Self {
            md,
            tex,
            values: [w, alpha, gamma].map(|v| v.to_string()),
        }
    }
}

/// The name of Table III's files: `table3_tuned`, the kitchen's `kitchen_table3_tuned`.
pub fn table3_name(results: &SweepResults) -> String {
    format!("{}table3_tuned", results.file_prefix())
}

/// Table III's columns as the task names them (`SweepNaming::table3`): ours, with `ours` as
/// its values, then the paper's.
fn columns(results: &SweepResults, ours: [String; 3]) -> Vec<Column> {
    results
        .naming
        .table3
        .iter()
        .map(|column| match column.paper {
            None => Column {
                md: column.md.clone(),
                tex: column.tex.clone(),
                values: ours.clone(),
            },
            Some(paper) => Column::paper(column.md.clone(), column.tex.clone(), paper),
        })
        .collect()
}

/// `tables/table3_tuned.md` and `.tex` (the kitchen's: `kitchen_table3_tuned`).
pub fn write_table3(out_dir: &Path, results: &SweepResults) -> Result<Vec<PathBuf>, WriteError> {
    let tables = crate::run_dir::RunDir::new(out_dir).tables();
    let measure = results.success();
    let sampler = results
        .diffusion_policy
        .map(|index| match results.points[index].point.ddim_steps {
            0 => "DDPM".to_string(),
            steps => format!("DDIM with {steps} steps"),
        })
        .unwrap_or_default();
    let success = match measure {
        SuccessMeasure::Rate => "success rate",
        SuccessMeasure::ObjectsDone => "mean count of g*'s objects done",
    };
    let caption = format!(
        "Tuned hyperparameters (Eq. 6, 7) for Legibility Diffuser. Ours: the most legible \
         setting of the sweep ({} seeds per setting, sampled with {sampler}) whose {success} \
         is at least Diffusion Policy's (w = 0, the same sampler) minus {}; ties to \
         the smaller w.",
        results.seeds,
        measure.margin_text(results.success_margin)
    );
    let ours = results.tuned.map(|index| &results.points[index]);
    let dp = results.diffusion_policy.map(|index| &results.points[index]);
    let value =
        |f: fn(&PointResult) -> f64| ours.map_or("–".to_string(), |p| format!("{}", f(p)));
    let score = |p: Option<&PointResult>| {
        p.and_then(|p| Some((p.arm.legibility_mean?, measure.of(&p.arm)?)))
            .map_or("–".to_string(), |(l, s)| match measure {
                SuccessMeasure::Rate => format!("legibility {l:.3}, success {:.0}%", 100.0 * s),
                SuccessMeasure::ObjectsDone => {
                    format!("legibility (Eq. 9) {l:.3}, {s:.2} of g*'s objects done")
                }
            })
    };
    let stem = table3_name(results);
    let columns = columns(
        results,
        [
            value(|p| p.point.w),
            value(|p| p.point.alpha),
            value(|p| p.point.gamma),
        ],
    );
    let mut md = format!("{caption}\n\n|");
    let mut tex = format!(
        "\\begin{{table}}[t]\n\\centering\n\\begin{{tabular}}{{l{}}}\n\\toprule\n",
        "c".repeat(columns.len())
    );
    for column in &columns {
        md += &format!(" | {}", column.md);
        tex += &format!(" & {}", column.tex);
    }
    md += &format!(" |\n|---{}|\n", "|---".repeat(columns.len()));
    tex += " \\\\\n\\midrule\n";
    for (row, (name, symbol)) in [("w", "$w$"), ("α", "$\\alpha$"), ("γ", "$\\gamma$")]
        .into_iter()
        .enumerate()
    {
        md += &format!("| {name} |");
        tex += symbol;
        for column in &columns {
            md += &format!(" {} |", column.values[row]);
            tex += &format!(" & {}", column.values[row]);
        }
        md += "\n";
        tex += " \\\\\n";
    }
    md += &format!(
        "\nOurs at the tuned setting: {}; Diffusion Policy: {}.\n",
        score(ours),
        score(dp)
    );
    tex += &format!(
        "\\bottomrule\n\\end{{tabular}}\n\\caption{{{}}}\n\\end{{table}}\n",
        caption.replace('%', "\\%")
    );
    let md_path = tables.join(format!("{stem}.md"));
    let tex_path = tables.join(format!("{stem}.tex"));
    write_atomic(&md_path, md.as_bytes())?;
    write_atomic(&tex_path, tex.as_bytes())?;
    Ok(vec![md_path, tex_path])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::results::ArmResult;
    use crate::sweep::grid::GridPoint;

    fn point(w: f64, alpha: f64, legibility: f64, success: f64) -> PointResult {
        PointResult {
            point: GridPoint {
                w,
                alpha,
                gamma: 0.5,
                ddim_steps: 10,
                families: vec!["alpha".into()],
            },
            arm: ArmResult {
                n: 50,
                legibility_mean: Some(legibility),
                legibility_std: Some(0.1),
                legibility_ci95: Some([legibility - 0.05, legibility + 0.05]),
                success_rate: Some(success),
                legibility_success_mean: Some(legibility),
                legibility_variant_mean: None,
                legibility_variant_std: None,
                dragan_legibility_mean: None,
                dragan_legibility_std: None,
                objects_done_mean: None,
                objects_done_std: None,
            },
            success_ci95: Some([success - 0.1, success.min(1.0)]),
        }
    }

    #[test]
    fn the_most_legible_setting_within_the_margin_of_diffusion_policy() {
        let points = vec![
            point(0.0, 1.0, 0.40, 0.96),
            point(5.0, 1.0, 0.60, 0.92),  // within 5 points: qualifies
            point(10.0, 1.0, 0.80, 0.90), // 6 points below: out, though more legible
            point(7.5, 0.5, 0.60, 0.94),  // ties 0.60 at a larger w: loses the tie
            point(2.0, 0.0, 0.55, 1.00),
        ];
        assert_eq!(diffusion_policy_point(&points), Some(0));
        assert_eq!(tuned_point(&points, 0.05, SuccessMeasure::Rate), Some(1));
        // A margin of 6 points lets the w = 10 point in (0.96 − 0.06 = 0.90, exactly).
        assert_eq!(tuned_point(&points, 0.06, SuccessMeasure::Rate), Some(2));
        // No margin: only settings at least as successful as Diffusion Policy.
        assert_eq!(tuned_point(&points, 0.0, SuccessMeasure::Rate), Some(4));
    }

    #[test]
    fn guidance_that_only_costs_success_picks_diffusion_policy_and_the_reference_is_ignored() {
        let mut points = vec![point(0.0, 1.0, 0.40, 1.0), point(5.0, 1.0, 0.9, 0.5)];
        let mut reference = point(7.5, 1.0, 0.99, 1.0);
        reference.point.families.clear();
        reference.point.ddim_steps = 0;
        points.push(reference);
        assert_eq!(tuned_point(&points, 0.05, SuccessMeasure::Rate), Some(0));
        assert_eq!(
            tuned_point(&points[1..], 0.05, SuccessMeasure::Rate),
            None,
            "no w = 0 point"
        );
    }
}
