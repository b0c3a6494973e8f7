//! The kitchen's report (DESIGN.md, "Files a run writes"): `results.json` keyed by difficulty,
//! Tables I and II with the paper's three selective-interaction columns beside ours, and a
//! timeline figure per difficulty.
//!
//! - `results.json`: `{"difficulties": {"easy": <results>, ...}, "seconds_per_stage": ...}`,
//!   each difficulty's results as block reach's ([`Results`]) over that difficulty's episodes:
//!   `legibility_*` is Eq. 9, `objects_done_mean` / `_std` the count of g*'s objects done
//!   (Table II), `success_rate` the fraction with all of them, `legibility_variant_*` Eq. 9
//!   with the other t_max, `dragan_legibility_*` Dragan's legibility of the first reach;
//!   Welch's tests of Legibility Diffuser against every other arm on Eq. 9 (`eq9`), on
//!   Dragan's legibility (`dragan`) and on the count (`objects_done`).
//! - `tables/kitchen_table1_legibility.{md,tex}` (Eq. 9 under both t_max),
//!   `tables/kitchen_table2_objects.{md,tex}`, `tables/kitchen_dragan_legibility.{md,tex}`.
//! - `figures/kitchen_timeline_<difficulty>.{png,svg}` ([`crate::plot::timeline_view`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::episode::KitchenOutcome;
use super::paper::{KITCHEN_DIFFICULTIES, kitchen_paper_row};
use crate::arms::LEGIBILITY_DIFFUSER_TUNED;
use crate::eval::Episode;
use crate::files::write_atomic;
use crate::files::{self, WriteError};
use crate::legibility::Eq9TMax;
use crate::plot::timeline_view::{TimelinePanel, TimelineRow, TimelineView};
use crate::plot::{self, PlotError};
use crate::report::publish::{PublishError, copy_folder, read_table, stage_rows};
use crate::report::results::{
    ArmResult, DRAGAN, EQ9, OBJECTS_DONE, Results, compute_results, reference_arm,
};
use crate::report::tables::{Cell, Table, write_table_files};
use crate::report::{DATASET, DIFFUSION_POLICY, LEGIBILITY_DIFFUSER, display_order};
use crate::report::{RunReport, combined};
use crate::settings::Study;

/// The kitchen's `results.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KitchenResults {
    /// Difficulty → the results over its episodes.
    pub difficulties: BTreeMap<String, Results>,
    /// Stage name → wall-clock seconds.
    pub seconds_per_stage: BTreeMap<String, f64>,
}

/// `episodes` (arm → its episodes of every difficulty) split by difficulty, arm by arm.
pub fn by_difficulty(
    episodes: &BTreeMap<String, Vec<Episode>>,
) -> BTreeMap<String, BTreeMap<String, Vec<Episode>>> {
    let mut split: BTreeMap<String, BTreeMap<String, Vec<Episode>>> = BTreeMap::new();
    for (arm, list) in episodes {
        for episode in list {
            let Some(kitchen) = KitchenOutcome::of(episode) else {
                continue;
            };
            split
                .entry(kitchen.difficulty.clone())
                .or_default()
                .entry(arm.clone())
                .or_default()
                .push(episode.clone());
        }
    }
    split
}

/// The statistics of every difficulty, difficulty after difficulty in name order, each arm's
/// bootstrap drawn from `rng` in turn.
pub fn compute_kitchen_results(
    episodes: &BTreeMap<String, Vec<Episode>>,
    seconds_per_stage: BTreeMap<String, f64>,
    bootstrap_resamples: usize,
    rng: &mut impl Rng,
) -> KitchenResults {
    let difficulties = by_difficulty(episodes)
        .into_iter()
        .map(|(difficulty, arms)| {
            let results = compute_results(
                &arms,
                &BTreeMap::new(),
                BTreeMap::new(),
                bootstrap_resamples,
                EQ9,
                rng,
            );
            (difficulty, results)
        })
        .collect();
    KitchenResults {
        difficulties,
        seconds_per_stage,
    }
}

/// Writes `results` as pretty-printed JSON to `path`, atomically.
pub fn write_kitchen_results(path: &Path, results: &KitchenResults) -> Result<(), WriteError> {
    let mut text = serde_json::to_string_pretty(results).expect("results always serialize");
    text.push('\n');
    files::write_atomic(path, text.as_bytes())
}

/// The difficulties of `results` in the paper's order (easy, medium, hard), any others after.
pub fn difficulty_order(results: &KitchenResults) -> Vec<&str> {
    let rank = |name: &str| {
        KITCHEN_DIFFICULTIES
            .iter()
            .position(|known| *known == name)
            .unwrap_or(KITCHEN_DIFFICULTIES.len())
    };
    let mut names: Vec<&str> = results.difficulties.keys().map(String::as_str).collect();
    names.sort_by_key(|name| (rank(name), *name));
    names
}

/// The kitchen's tables, Markdown and LaTeX, under `out_dir/tables/`: Table I (Eq. 9 with the
/// study's t_max, `choice`, and beside it with the other), Table II (objects done) and
/// Dragan's legibility of the first reaches (the paper has none); where the tuned row ran,
/// both Legibility Diffuser rows against Diffusion Policy (`kitchen_guided_against_dp`, the
/// guidance of each row per difficulty from `difficulties`); returns the paths.
pub fn write_kitchen_tables(
    out_dir: &Path,
    results: &KitchenResults,
    choice: Eq9TMax,
    difficulties: &[super::Difficulty],
) -> Result<Vec<PathBuf>, WriteError> {
    let mut written = Vec::new();
    if let Some(table) = guided_against_dp(results, difficulties) {
        written = write_table_files(out_dir, [(GUIDED_AGAINST_DP, table)])?;
    }
    let mut tables = write_table_files(
        out_dir,
        [
            (
                "kitchen_table1_legibility",
                table(results, Measure::Legibility(choice)),
            ),
            (
                "kitchen_table2_objects",
                table(results, Measure::ObjectsDone),
            ),
            ("kitchen_dragan_legibility", table(results, Measure::Dragan)),
        ],
    )?;
    tables.extend(written);
    Ok(tables)
}

/// The table of the two Legibility Diffuser rows against Diffusion Policy.
const GUIDED_AGAINST_DP: &str = "kitchen_guided_against_dp";

/// Legibility Diffuser at the paper's guidance and at ours (the tuned row) against Diffusion
/// Policy: per difficulty each row's w, α, γ, its Eq. 9 and objects done (mean ± std) and
/// Welch's p of each against Diffusion Policy's; `None` where the tuned row did not run.
fn guided_against_dp(
    results: &KitchenResults,
    difficulties: &[super::Difficulty],
) -> Option<Table> {
    let ran = |arm: &str| {
        results
            .difficulties
            .values()
            .any(|r| r.arms.contains_key(arm))
    };
    if !ran(LEGIBILITY_DIFFUSER_TUNED) {
        return None;
    }
    let order = difficulty_order(results);
    let rows = [
        DIFFUSION_POLICY,
        LEGIBILITY_DIFFUSER,
        LEGIBILITY_DIFFUSER_TUNED,
    ]
    .into_iter()
    .filter(|arm| ran(arm))
    .map(|arm| {
        let mut cells = vec![Cell::Text(arm.to_string())];
        for name in &order {
            let result = &results.difficulties[*name];
            let difficulty = difficulties.iter().find(|d| d.name == *name);
            let guidance = match arm {
                DIFFUSION_POLICY => Some("w = 0".to_string()),
                LEGIBILITY_DIFFUSER => difficulty.map(|d| guidance_words(&d.guidance)),
                _ => difficulty
                    .and_then(|d| d.tuned.as_ref())
                    .map(guidance_words),
            };
            cells.push(guidance.map_or(Cell::Missing, Cell::Text));
            let ours = result.arms.get(arm);
            for (label, mean, std) in [
                (
                    EQ9,
                    ours.and_then(|o| o.legibility_mean),
                    ours.and_then(|o| o.legibility_std),
                ),
                (
                    OBJECTS_DONE,
                    ours.and_then(|o| o.objects_done_mean),
                    ours.and_then(|o| o.objects_done_std),
                ),
            ] {
                cells.push(mean.map_or(Cell::Missing, |mean| Cell::MeanStd(mean, std)));
                let test = result
                    .ttests
                    .iter()
                    .find(|t| t.a == arm && t.b == DIFFUSION_POLICY && t.measure == label);
                cells.push(match (arm, test) {
                    (DIFFUSION_POLICY, _) => Cell::Text("(reference)".into()),
                    (_, Some(test)) => Cell::PValue(test.p),
                    (_, None) => Cell::Missing,
                });
            }
        }
        cells
    })
    .collect();
    let mut header = vec!["arm".to_string()];
    for name in &order {
        for column in [
            "w, α, γ",
            "Eq. 9",
            "Welch p, Eq. 9",
            "objects done",
            "Welch p, objects",
        ] {
            header.push(format!("{name}, {column}"));
        }
    }
    Some(Table {
        caption: "Selective interaction (kitchen): Legibility Diffuser at the paper's guidance \
             (Table III, legibility-diffuser) and at ours (legibility-diffuser-tuned, \
             kitchen.difficulties.<name>.tuned) against Diffusion Policy: per difficulty the \
             guidance, Eq. 9 and the count of g*'s objects done (mean ± sample std over seeds), \
             and Welch's two-sided p of each against Diffusion Policy's."
            .into(),
        label: "tab:kitchen-guided-against-dp",
        header,
        rows,
    })
}

/// "w = 5, α = 0.9, γ = 0.75".
fn guidance_words(guidance: &crate::settings::GuidanceSettings) -> String {
    format!(
        "w = {}, α = {}, γ = {}",
        guidance.w, guidance.alpha, guidance.gamma
    )
}

#[derive(Clone, Copy, PartialEq)]
enum Measure {
    /// Eq. 9 with this t_max, the other beside.
    Legibility(Eq9TMax),
    ObjectsDone,
    Dragan,
}

/// The words for a t_max choice in a caption or header.
fn t_max_words(choice: Eq9TMax) -> &'static str {
    match choice {
        Eq9TMax::EpisodeLimit => "t_max the episode's step limit",
        Eq9TMax::LongestDemo => "t_max the longest demo",
    }
}

/// One table: per arm, per difficulty the paper's value, ours (mean ± std; for Eq. 9 also
/// with the other t_max) and Welch's p against Legibility Diffuser.
fn table(results: &KitchenResults, measure: Measure) -> Table {
    let difficulties = difficulty_order(results);
    let mut arms: Vec<&str> = results
        .difficulties
        .values()
        .flat_map(|r| r.arms.keys().map(String::as_str))
        .collect();
    arms.sort_unstable();
    arms.dedup();
    // The demos complete four objects, never a goal of five: Table II has no dataset row.
    if measure == Measure::ObjectsDone {
        arms.retain(|arm| *arm != DATASET);
    }
    let label = match measure {
        Measure::Legibility(_) => EQ9,
        Measure::ObjectsDone => OBJECTS_DONE,
        Measure::Dragan => DRAGAN,
    };
    let rows = display_order(arms)
        .into_iter()
        .map(|arm| {
            let paper = kitchen_paper_row(arm);
            let mut cells = vec![
                Cell::Text(arm.to_string()),
                paper.map_or(Cell::Missing, |row| Cell::Text(row.method.into())),
            ];
            for difficulty in &difficulties {
                let column = KITCHEN_DIFFICULTIES.iter().position(|d| d == difficulty);
                let theirs = paper.zip(column).and_then(|(row, column)| match measure {
                    Measure::Legibility(_) => Some(row.legibility[column]),
                    Measure::ObjectsDone => row.objects_done.map(|done| done[column]),
                    Measure::Dragan => None,
                });
                if measure != Measure::Dragan {
                    cells.push(
                        theirs.map_or(Cell::Missing, |(mean, std)| Cell::MeanStd(mean, Some(std))),
                    );
                }
                let result = &results.difficulties[*difficulty];
                let ours: Option<&ArmResult> = result.arms.get(arm);
                let (mean, std) = match measure {
                    Measure::Legibility(_) => (
                        ours.and_then(|o| o.legibility_mean),
                        ours.and_then(|o| o.legibility_std),
                    ),
                    Measure::ObjectsDone => (
                        ours.and_then(|o| o.objects_done_mean),
                        ours.and_then(|o| o.objects_done_std),
                    ),
                    Measure::Dragan => (
                        ours.and_then(|o| o.dragan_legibility_mean),
                        ours.and_then(|o| o.dragan_legibility_std),
                    ),
                };
                cells.push(mean.map_or(Cell::Missing, |mean| Cell::MeanStd(mean, std)));
                if let Measure::Legibility(_) = measure {
                    let variant = ours.and_then(|o| o.legibility_variant_mean);
                    let std = ours.and_then(|o| o.legibility_variant_std);
                    cells.push(variant.map_or(Cell::Missing, |mean| Cell::MeanStd(mean, std)));
                }
                let reference = reference_arm(result.arms.keys().map(String::as_str));
                let test = result
                    .ttests
                    .iter()
                    .find(|t| Some(t.a.as_str()) == reference && t.b == arm && t.measure == label);
                cells.push(match test {
                    Some(test) => Cell::PValue(test.p),
                    None if reference == Some(arm) => Cell::Text("(reference)".into()),
                    None => Cell::Missing,
                });
            }
            let n = difficulties
                .first()
                .and_then(|d| results.difficulties[*d].arms.get(arm))
                .map_or(0, |r| r.n);
            cells.push(Cell::Text(n.to_string()));
            cells
        })
        .collect();
    let mut header = vec!["arm".to_string(), "paper row".to_string()];
    for difficulty in &difficulties {
        if measure != Measure::Dragan {
            header.push(format!("{difficulty}, paper"));
        }
        header.push(format!("{difficulty}, ours"));
        if let Measure::Legibility(choice) = measure {
            header.push(format!(
                "{difficulty}, ours, {}",
                t_max_words(choice.other())
            ));
        }
        header.push(format!("{difficulty}, Welch p"));
    }
    header.push("n".into());
    let caption = match measure {
        Measure::Legibility(choice) => format!(
            "Table I, selective interaction (kitchen): legibility, Eq. 9 ((t_max − t_o*) / \
             t_max if o* is done before o⁻, else 0; \"ours\": {}, score.eq9_t_max = \
             \"{}\"), mean ± sample std over seeds, and beside it the same with {}; Welch p \
             (on the first) against legibility-diffuser. Paper: Bronars, Cheng, Xu, \
             Legibility Diffuser, Table I.",
            t_max_words(choice),
            choice.name(),
            t_max_words(choice.other())
        ),
        Measure::ObjectsDone => "Table II, selective interaction (kitchen): success, the number \
             of g*'s five objects at their goal at the end of the episode, mean ± sample std \
             over seeds; Welch p against legibility-diffuser. Paper: Bronars, Cheng, Xu, \
             Legibility Diffuser, Table II."
            .into(),
        Measure::Dragan => "Selective interaction (kitchen): Dragan's legibility (the oracle's \
             functional, Dragan & Srinivasa 2013) of each rollout's first reach, from the start \
             to the first step its gripper closes, with the kitchen oracle's observer (goals \
             above o*'s and o⁻'s grasp points at the transit height, priors uniform): mean ± \
             sample std over seeds; Welch p against legibility-diffuser. The oracle's reach to \
             o* is optimized for this functional: its row is the reference. The paper reports \
             no such measure."
            .into(),
    };
    Table {
        caption,
        label: match measure {
            Measure::Legibility(_) => "tab:kitchen-legibility",
            Measure::ObjectsDone => "tab:kitchen-success",
            Measure::Dragan => "tab:kitchen-dragan",
        },
        header,
        rows,
    }
}

/// One timeline figure per difficulty of `episodes` (arm → episodes) under
/// `out_dir/figures/`, arms in display order (the dataset's demos among them); `objects` the
/// kitchen's, in sequence order.
pub fn write_timelines(
    out_dir: &Path,
    episodes: &BTreeMap<String, Vec<Episode>>,
    objects: &[String],
) -> Result<Vec<PathBuf>, PlotError> {
    let folder = crate::run_dir::RunDir::new(out_dir).figures();
    let colours: Vec<(String, plotters::style::RGBColor)> = objects
        .iter()
        .map(|name| {
            (
                name.clone(),
                crate::plot::rollouts_view::target_colour(objects, name),
            )
        })
        .collect();
    let mut written = Vec::new();
    for (difficulty, arms) in by_difficulty(episodes) {
        let Some(first) = arms.values().flatten().find_map(KitchenOutcome::of) else {
            continue;
        };
        let index = |name: &str| objects.iter().position(|o| o == name).unwrap_or(0);
        let (o_star, o_minus) = (index(&first.o_star), index(&first.o_minus));
        let mut steps = 0;
        // The dataset's panel shows as many demos as an arm has rollouts.
        let rollouts = arms
            .iter()
            .filter(|(arm, _)| arm.as_str() != DATASET)
            .map(|(_, list)| list.len())
            .max()
            .unwrap_or(usize::MAX);
        let panels = display_order(arms.keys().map(String::as_str))
            .into_iter()
            .map(|arm| {
                let list = &arms[arm][..arms[arm].len().min(rollouts)];
                let shown = if list.len() < arms[arm].len() {
                    format!("the first {} of {} demos", list.len(), arms[arm].len())
                } else {
                    format!("{} rollouts", list.len())
                };
                steps = steps.max(list.iter().map(|e| e.ee_path.len()).max().unwrap_or(0));
                let rows = list
                    .iter()
                    .filter_map(KitchenOutcome::of)
                    .map(|k| TimelineRow {
                        completions: objects
                            .iter()
                            .map(|name| k.completions.get(name).copied().flatten())
                            .collect(),
                    })
                    .collect::<Vec<_>>();
                let legible = list.iter().filter(|e| e.legibility_raw > 0.0).count();
                TimelinePanel {
                    title: format!(
                        "{arm}: {shown}; o* before o⁻ and before t_max (Eq. 9 > 0) in {legible}"
                    ),
                    rows,
                }
            })
            .collect();
        let view = TimelineView {
            title: format!(
                "kitchen {difficulty}: first completions; o* = {}, o⁻ = {}; dashed: t_max",
                first.o_star, first.o_minus
            ),
            panels,
            objects: colours.clone(),
            o_star: Some(o_star),
            o_minus: Some(o_minus),
            steps: steps.max(first.t_max),
            row_name: "rollout",
            t_max: first.t_max,
        };
        written.extend(plot::save(
            &view,
            &folder.join(format!("kitchen_timeline_{difficulty}")),
        )?);
    }
    Ok(written)
}

/// `legible report KITCHEN_RUN --publish`: the kitchen run's figures copied to
/// `figures/kitchen/` (its `dataset` figure would otherwise replace block reach's), its tables
/// to `paper/tables/` (named `kitchen_*`), and `paper/kitchen.md` regenerated.
fn publish(
    run_dir: &Path,
    repository: &Path,
    study: &Study,
    results: &KitchenResults,
) -> Result<Vec<PathBuf>, WriteError> {
    let mut written = copy_folder(
        &run_dir.join("figures"),
        &repository.join("figures").join("kitchen"),
    )?;
    written.extend(copy_folder(
        &run_dir.join("tables"),
        &repository.join("paper").join("tables"),
    )?);
    let read = |name: &str| read_table(run_dir, name);
    let (stages, total) = stage_rows(&results.seconds_per_stage);
    let timelines: String = difficulty_order(results)
        .iter()
        .map(|d| format!("![the {d} timeline](../figures/kitchen/kitchen_timeline_{d}.png)\n\n"))
        .collect();
    let settings = super::settings::SECTION.of(study).and_then(Result::ok);
    let guidance: String = settings
        .iter()
        .flat_map(|k| &k.difficulties)
        .map(|(name, d)| format!("{name}: w = {}, α = {}, γ = {}; ", d.w, d.alpha, d.gamma))
        .collect();
    let tuned: String = settings
        .iter()
        .flat_map(|k| &k.difficulties)
        .filter_map(|(name, d)| d.tuned.map(|t| (name, t)))
        .map(|(name, t)| format!("{name}: w = {}, α = {}, γ = {}; ", t.w, t.alpha, t.gamma))
        .collect();
    let (tuned_line, against_dp) = match tuned.is_empty() {
        true => (String::new(), String::new()),
        false => (
            format!(
                "\n- Ours (the `legibility-diffuser-tuned` row, picked per difficulty by Table \
                 III's rule; `paper/experiments.md`, issue #31's experiment 4): {tuned}"
            ),
            format!(
                "## Legibility Diffuser against Diffusion Policy\n\n{}\n",
                read("kitchen_guided_against_dp.md")
            ),
        ),
    };
    let text = format!(
        r#"# Reproducing *Legibility Diffuser*: selective interaction (kitchen)

Generated by `legible report runs/kitchen/full --publish` from the reference run of
`legible study studies/kitchen.toml` (`make kitchen`). Every number is read from that run's
`results.json`; the figures are in `../figures/kitchen/`. Block reach is in
[README.md](README.md).

## Setup

- Scene: `studies/scenes/kitchen.xml`, the block-reach Panda and gripper with seven
  articulated objects built from primitives in Franka Kitchen's order (microwave, kettle,
  bottom burner, top burner, light switch, slide cabinet, hinge cabinet); each departure from
  Franka Kitchen is listed in `studies/README.md`. Control at {control_hz} Hz, episodes of
  {t_max} s.
- Demonstrations: {demos} scripted demos, each completing four objects in the fixed order,
  every four-object subset equally often.
- Goals of five objects (g* and g⁻ share four); Easy o* = microwave, o⁻ = kettle; Medium o* =
  bottom burner, o⁻ = top burner; Hard o* = slide cabinet, o⁻ = light switch.
- Score: Eq. 9, (t_max − t_o*) / t_max if o* is done before o⁻, else 0, {t_max_words}
  (`score.eq9_t_max = "{t_max_choice}"`; Table I shows the other beside: {t_max_other}; which
  one the paper used is argued in the README); success: g*'s objects at their goal at the end
  (0–5). {seeds} seeds per difficulty.
- Legibility Diffuser's guidance per difficulty (Table III): {guidance}{tuned_line}

{against_dp}## Table I: legibility

{table1}

## Table II: success

{table2}

## Dragan's legibility of the first reach

Not in the paper: the oracle's functional, as block reach scores every reach, of each
rollout's reach from the start until its gripper first closes, the observer choosing between
o* and o⁻.

{dragan}

## Which object each rollout did when

Each row is one rollout; a mark is an object's first completion; o* is the ringed disc, o⁻
the cross.

{timelines}![the dataset](../figures/kitchen/dataset.png)

## Ablation on Medium

The sweep over w × α × γ on Kitchen Medium (the paper's Fig. 5–8 and its Table III row) is in
[kitchen_ablations.md](kitchen_ablations.md) (`legible sweep studies/kitchen.toml`, merged by
`legible report`).

## Time per stage (s, this 2-core machine)

| stage | seconds |
|---|---|
{stages}| total | {total:.1} |
"#,
        control_hz = study.scene.control_hz,
        t_max = study.scene.t_max_s,
        demos = study.demos.count,
        seeds = study.evaluation.seeds,
        table1 = read("kitchen_table1_legibility.md"),
        table2 = read("kitchen_table2_objects.md"),
        dragan = read("kitchen_dragan_legibility.md"),
        t_max_words = t_max_words(study.score.eq9_t_max),
        t_max_choice = study.score.eq9_t_max.name(),
        t_max_other = t_max_words(study.score.eq9_t_max.other()),
    );
    let page = repository.join("paper").join("kitchen.md");
    write_atomic(&page, text.as_bytes())?;
    written.push(page);
    Ok(written)
}

/// The kitchen's [`RunReport`]: its `results.json`, by difficulty, and the t_max its Eq. 9
/// divides by.
#[derive(Debug, Clone)]
pub struct Report(pub KitchenResults, pub Eq9TMax);

/// The report stage of a kitchen run: `results.json` by difficulty (Eq. 9, objects done), its
/// tables and a timeline per difficulty. The bootstrap draws from `rng`.
pub fn write(
    run_dir: &Path,
    study: &Study,
    kitchen: &super::Kitchen,
    episodes: &BTreeMap<String, Vec<Episode>>,
    seconds_per_stage: BTreeMap<String, f64>,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<Report, crate::tasks::TaskError> {
    let results = compute_kitchen_results(
        episodes,
        seconds_per_stage,
        study.evaluation.bootstrap_resamples,
        rng,
    );
    write_kitchen_results(&crate::run_dir::RunDir::new(run_dir).results(), &results)?;
    write_timelines(run_dir, episodes, kitchen.names())?;
    write_kitchen_tables(
        run_dir,
        &results,
        study.score.eq9_t_max,
        kitchen.difficulties(),
    )?;
    Ok(Report(results, study.score.eq9_t_max))
}

impl RunReport for Report {
    fn task(&self) -> &'static str {
        super::task::NAME
    }

    fn json(&self) -> serde_json::Value {
        serde_json::to_value(&self.0).unwrap_or_default()
    }

    fn summary(&self) -> String {
        let arms: BTreeMap<&String, _> = self
            .0
            .difficulties
            .iter()
            .map(|(difficulty, results)| (difficulty, &results.arms))
            .collect();
        serde_json::to_string_pretty(&arms).unwrap_or_default()
    }

    fn publish(
        &self,
        run_dir: &Path,
        repository: &Path,
        study: &Study,
    ) -> Result<Vec<PathBuf>, PublishError> {
        Ok(publish(run_dir, repository, study, &self.0)?)
    }

    fn combined(&self, measure: combined::Measure) -> combined::Part<'_> {
        let results = &self.0;
        let mut columns = Vec::new();
        for difficulty in difficulty_order(results) {
            let column = KITCHEN_DIFFICULTIES.iter().position(|d| *d == difficulty);
            columns.push(combined::Column {
                header: format!("kitchen {difficulty}, paper"),
                cell: Box::new(move |arm: &str| {
                    let paper = kitchen_paper_row(arm)
                        .zip(column)
                        .and_then(|(row, column)| match measure {
                            combined::Measure::Legibility => Some(row.legibility[column]),
                            combined::Measure::Success => row.objects_done.map(|done| done[column]),
                        });
                    combined::mean_std(paper.map(|(mean, std)| (mean, Some(std))))
                }),
            });
            let ours = &results.difficulties[difficulty].arms;
            columns.push(combined::Column {
                header: format!("kitchen {difficulty}, ours"),
                cell: Box::new(move |arm: &str| {
                    let ours = ours.get(arm);
                    let (mean, std) = match measure {
                        combined::Measure::Legibility => (
                            ours.and_then(|o| o.legibility_mean),
                            ours.and_then(|o| o.legibility_std),
                        ),
                        combined::Measure::Success => (
                            ours.and_then(|o| o.objects_done_mean),
                            ours.and_then(|o| o.objects_done_std),
                        ),
                    };
                    combined::mean_std(mean.map(|mean| (mean, std)))
                }),
            });
        }
        combined::Part {
            arms: results
                .difficulties
                .values()
                .flat_map(|r| r.arms.keys().cloned())
                .collect(),
            columns,
            caption: match measure {
                combined::Measure::Legibility => format!(
                    "the kitchen (selective interaction): Eq. 9, {}",
                    t_max_words(self.1)
                ),
                combined::Measure::Success => {
                    "the kitchen: the number of g*'s five objects done, mean ± sample std".into()
                }
            },
            oracle: Some("the kitchen's oracle".into()),
        }
    }
}
