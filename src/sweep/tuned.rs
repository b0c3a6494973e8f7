//! Table III: the tuned (w, α, γ). **Rule:** among the points of the ablation families, the one
//! with the highest mean legibility (normalized Eq. 8) whose success rate is at least Diffusion
//! Policy's (the w = 0 point) minus `sweep.success_margin`; ties go to the smaller w, then to
//! the earlier point of the grid. Diffusion Policy itself always qualifies, so a sweep where
//! guidance only costs success picks w = 0.

use std::path::{Path, PathBuf};

use super::results::{PointResult, SweepResults};
use crate::files::{WriteError, write_atomic};

/// Diffusion Policy: the first w = 0 point of the ablation families.
pub fn diffusion_policy_point(points: &[PointResult]) -> Option<usize> {
    points
        .iter()
        .position(|p| p.point.w == 0.0 && !p.point.families.is_empty())
}

/// The tuned point by the module's rule; `None` without a w = 0 point or any scores.
pub fn tuned_point(points: &[PointResult], success_margin: f64) -> Option<usize> {
    let baseline = points[diffusion_policy_point(points)?].arm.success_rate?;
    // A hair of tolerance so that "at least baseline − margin" is not lost to rounding.
    let threshold = baseline - success_margin - 1e-12;
    let mut best: Option<(usize, f64)> = None;
    for (index, result) in points.iter().enumerate() {
        if result.point.families.is_empty() {
            continue;
        }
        let (Some(legibility), Some(success)) =
            (result.arm.legibility_mean, result.arm.success_rate)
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

/// The paper's Table III, block reach: (w, α, γ) for the real robot and for simulation.
const PAPER_REAL: (f64, f64, f64) = (5.0, 0.9, 0.5);
const PAPER_SIM: (f64, f64, f64) = (7.5, 1.0, 0.5);

/// `tables/table3_tuned.md` and `.tex`.
pub fn write_table3(out_dir: &Path, results: &SweepResults) -> Result<Vec<PathBuf>, WriteError> {
    let tables = crate::run_dir::RunDir::new(out_dir).tables();
    let sampler = results
        .diffusion_policy
        .map(|index| match results.points[index].point.ddim_steps {
            0 => "DDPM".to_string(),
            steps => format!("DDIM with {steps} steps"),
        })
        .unwrap_or_default();
    let caption = format!(
        "Tuned hyperparameters (Eq. 6, 7) for Legibility Diffuser. Ours: the most legible \
         setting of the sweep ({} seeds per setting, sampled with {sampler}) whose success rate \
         is at least Diffusion Policy's (w = 0, the same sampler) minus {:.0} points; ties to \
         the smaller w.",
        results.seeds,
        100.0 * results.success_margin
    );
    let ours = results.tuned.map(|index| &results.points[index]);
    let dp = results.diffusion_policy.map(|index| &results.points[index]);
    let value =
        |f: fn(&PointResult) -> f64| ours.map_or("–".to_string(), |p| format!("{}", f(p)));
    let score = |p: Option<&PointResult>| {
        p.and_then(|p| Some((p.arm.legibility_mean?, p.arm.success_rate?)))
            .map_or("–".to_string(), |(l, s)| {
                format!("legibility {l:.3}, success {:.0}%", 100.0 * s)
            })
    };
    let rows = [
        ("w", value(|p| p.point.w), PAPER_REAL.0, PAPER_SIM.0),
        ("α", value(|p| p.point.alpha), PAPER_REAL.1, PAPER_SIM.1),
        ("γ", value(|p| p.point.gamma), PAPER_REAL.2, PAPER_SIM.2),
    ];
    let mut md = format!(
        "{caption}\n\n| | block reach, sim (ours) | block reach, real (paper) | block reach, sim (paper) |\n|---|---|---|---|\n"
    );
    for (name, ours, real, sim) in &rows {
        md += &format!("| {name} | {ours} | {real} | {sim} |\n");
    }
    md += &format!(
        "\nOurs at the tuned setting: {}; Diffusion Policy: {}.\n",
        score(ours),
        score(dp)
    );
    let mut tex = String::from(
        "\\begin{table}[t]\n\\centering\n\\begin{tabular}{lccc}\n\\toprule\n & Block Reach Sim (ours) & Block Reach Real (paper) & Block Reach Sim (paper) \\\\\n\\midrule\n",
    );
    for (name, ours, real, sim) in &rows {
        let symbol = match *name {
            "α" => "$\\alpha$",
            "γ" => "$\\gamma$",
            _ => "$w$",
        };
        tex += &format!("{symbol} & {ours} & {real} & {sim} \\\\\n");
    }
    tex += &format!(
        "\\bottomrule\n\\end{{tabular}}\n\\caption{{{}}}\n\\end{{table}}\n",
        caption.replace('%', "\\%")
    );
    let md_path = tables.join("table3_tuned.md");
    let tex_path = tables.join("table3_tuned.tex");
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
        assert_eq!(tuned_point(&points, 0.05), Some(1));
        // A margin of 6 points lets the w = 10 point in (0.96 − 0.06 = 0.90, exactly).
        assert_eq!(tuned_point(&points, 0.06), Some(2));
        // No margin: only settings at least as successful as Diffusion Policy.
        assert_eq!(tuned_point(&points, 0.0), Some(4));
    }

    #[test]
    fn guidance_that_only_costs_success_picks_diffusion_policy_and_the_reference_is_ignored() {
        let mut points = vec![point(0.0, 1.0, 0.40, 1.0), point(5.0, 1.0, 0.9, 0.5)];
        let mut reference = point(7.5, 1.0, 0.99, 1.0);
        reference.point.families.clear();
        reference.point.ddim_steps = 0;
        points.push(reference);
        assert_eq!(tuned_point(&points, 0.05), Some(0));
        assert_eq!(tuned_point(&points[1..], 0.05), None, "no w = 0 point");
    }
}
