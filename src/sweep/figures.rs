//! The paper's Fig. 5–8 from a merged sweep: legibility and success rate against w, one line
//! per α (γ at its tuned value; Fig. 5, 6) and one line per γ (α at its tuned value; Fig. 7,
//! 8), each with its 95% bootstrap interval as a band. The kitchen's success is its count of
//! g*'s objects done and its legibility Eq. 9.

use std::path::{Path, PathBuf};

use plotters::chart::SeriesLabelPosition;
use plotters::style::RGBColor;

use super::results::{PointResult, SuccessMeasure, SweepResults};
use crate::plot::band_view::{BandSeries, BandView};
use crate::plot::{self, PlotError};

/// Line colours, one per value of the varied parameter.
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Which statistic a figure plots.
#[derive(Clone, Copy)]
enum Measure {
    Legibility,
    Success,
}

impl Measure {
    fn of(self, result: &PointResult, success: SuccessMeasure) -> Option<(f64, [f64; 2])> {
        match self {
            Measure::Legibility => Some((result.arm.legibility_mean?, result.arm.legibility_ci95?)),
            Measure::Success => Some((success.of(&result.arm)?, result.success_ci95?)),
        }
    }
}

/// The figures' names, `fig5_alpha_legibility` …, after the task's prefix
/// (`SweepNaming::file_prefix`), so that tasks' figures can lie side by side.
pub fn figure_names(results: &SweepResults) -> Vec<String> {
    let prefix = results.file_prefix();
    FIGURES
        .iter()
        .map(|(number, family, measure)| {
            let name = match measure {
                Measure::Legibility => "legibility",
                Measure::Success => "success",
            };
            format!("{prefix}fig{number}_{family}_{name}")
        })
        .collect()
}

/// Fig. 5–8: the number, the family and the statistic of each.
const FIGURES: [(u32, &str, Measure); 4] = [
    (5, "alpha", Measure::Legibility),
    (6, "alpha", Measure::Success),
    (7, "gamma", Measure::Legibility),
    (8, "gamma", Measure::Success),
];

/// `figures/fig5_alpha_legibility`, `fig6_alpha_success`, `fig7_gamma_legibility`,
/// `fig8_gamma_success` (PNG and SVG; [`figure_names`]) for the families the sweep ran.
pub fn write_sweep_figures(
    out_dir: &Path,
    results: &SweepResults,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for ((_, family, measure), name) in FIGURES.iter().zip(figure_names(results)) {
        let Some(view) = view(results, family, *measure) else {
            continue;
        };
        let base = crate::run_dir::RunDir::new(out_dir).figure(&name);
        written.extend(plot::save(&view, &base)?);
    }
    Ok(written)
}

/// One figure: a line per value of `family`'s parameter over w; `None` if no point lies on
/// the family.
fn view(results: &SweepResults, family: &str, measure: Measure) -> Option<BandView> {
    let success = results.success();
    let lines = results.lines(family);
    let first = *lines.first()?.1.first()?;
    let (symbol, held, held_value) = if family == "alpha" {
        ("α", "γ", first.point.gamma)
    } else {
        ("γ", "α", first.point.alpha)
    };
    let mut series = Vec::new();
    for (i, (v, members)) in lines.iter().enumerate() {
        let line: Vec<(f64, (f64, [f64; 2]))> = members
            .iter()
            .filter_map(|p| Some((p.point.w, measure.of(p, success)?)))
            .collect();
        series.push(BandSeries {
            label: format!("{symbol} = {v}"),
            colour: COLOURS[i % COLOURS.len()],
            x: line.iter().map(|(w, _)| *w).collect(),
            centre: line.iter().map(|(_, (m, _))| *m).collect(),
            band: line.iter().map(|(_, (_, ci))| *ci).collect(),
        });
    }
    let ws = lines
        .iter()
        .flat_map(|(_, members)| members.iter().map(|p| p.point.w));
    let x_range = (
        ws.clone().fold(f64::INFINITY, f64::min),
        ws.fold(f64::NEG_INFINITY, f64::max),
    );
    let x_range = if x_range.0 < x_range.1 {
        x_range
    } else {
        (x_range.0 - 1.0, x_range.0 + 1.0)
    };
    // Success in objects spans at least 0 to the paper's goal of five; the rest 0 to 1.
    let top = match (measure, success) {
        (Measure::Success, SuccessMeasure::ObjectsDone) => 5.0f64,
        _ => 1.0,
    };
    let (lowest, highest) = series
        .iter()
        .flat_map(|s| s.band.iter())
        .fold((0.0f64, top), |(lo, hi), [a, b]| (lo.min(*a), hi.max(*b)));
    let sampler = match first.point.ddim_steps {
        0 => "DDPM".to_string(),
        steps => format!("DDIM {steps} steps"),
    };
    let (what, y_desc, legend) = match (measure, success) {
        (Measure::Legibility, SuccessMeasure::Rate) => (
            "Legibility",
            "legibility (Eq. 8, normalized)",
            SeriesLabelPosition::LowerRight,
        ),
        (Measure::Legibility, SuccessMeasure::ObjectsDone) => (
            "Legibility",
            "legibility (Eq. 9)",
            SeriesLabelPosition::UpperRight,
        ),
        (Measure::Success, SuccessMeasure::Rate) => {
            ("Success", "success rate", SeriesLabelPosition::UpperRight)
        }
        (Measure::Success, SuccessMeasure::ObjectsDone) => (
            "Success",
            "g*'s objects done",
            SeriesLabelPosition::LowerLeft,
        ),
    };
    let task = &results.naming.title;
    Some(BandView {
        series,
        title: format!(
            "{what} against w, per {symbol} ({task}{held} = {held_value}; {} seeds, {sampler})",
            results.seeds
        ),
        x_desc: "guidance weight w".into(),
        y_desc: y_desc.into(),
        x_range,
        y_range: (lowest, highest.max(1.0) + 0.02),
        legend,
        x_ticks: crate::plot::tick_label,
        y_ticks: crate::plot::tick_label,
    })
}
