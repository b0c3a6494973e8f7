//! Block reach's report: `results.json` ([`Results`]), the figures and Tables I and II of a run
//! (`crate::report`), and `legible report RUN --publish`: the run's figures copied to the
//! repository's `figures/`, its tables to `paper/tables/`, the 3-D replay of each arm's first
//! seed written beside the figures (`figures/replay.html`, about 3.5 MB, so only here and not
//! in every report), and `paper/README.md` regenerated: the setup, our tables beside the
//! paper's, the figures, and every difference from the paper said plainly, followed by
//! `paper/experiments.md`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::Blocks;
use super::figures::{FigureInputs, write_figures};
use super::paper::paper_row;
use super::tables::write_tables;
use crate::engine::Demonstration;
use crate::eval::Episode;
use crate::files::write_atomic;
use crate::legibility::ObserverModel;
use crate::report::combined::{Column, Measure, Part, mean_std};
use crate::report::publish::{PublishError, copy_folder, read_table, stage_rows};
use crate::report::tables::Cell;
use crate::report::{
    DIFFUSION_POLICY, LEGIBILITY_DIFFUSER, Results, RunReport, compute_results, write_results,
};
use crate::run_dir::RunDir;
use crate::settings::Study;
use crate::tasks::{Normalization, TaskError, TaskKind};

/// `paper/experiments.md`: hand-written experiments, copied into `paper/README.md` after the
/// differences from the paper.
const EXPERIMENTS: &str = "experiments.md";

/// Block reach's [`RunReport`]: its `results.json`, and the norm its Eq. 8 was computed in.
#[derive(Debug, Clone)]
pub struct Report(pub Results, pub crate::legibility::Eq8Norm);

/// The report stage of a block-reach run: `results.json` (normalized Eq. 8), its figures and
/// tables. The bootstrap draws from `rng`.
#[allow(clippy::too_many_arguments)]
pub fn write(
    run_dir: &Path,
    study: &Study,
    blocks: &Blocks,
    episodes: &BTreeMap<String, Vec<Episode>>,
    normalization: &Normalization,
    demos: &[Demonstration],
    seconds_per_stage: BTreeMap<String, f64>,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<Report, TaskError> {
    let results = compute_results(
        episodes,
        normalization,
        seconds_per_stage,
        study.evaluation.bootstrap_resamples,
        crate::report::results::EQ8,
        rng,
    );
    write_results(&RunDir::new(run_dir).results(), &results)?;
    let (oracle_paths, positions) = super::arms::figure_scene(study, blocks, run_dir)?;
    // The figures' observer weighs two goals, g* and g⁻.
    let observer = ObserverModel {
        rationality: study.oracle.observer_rationality,
        priors: vec![1.0; 2],
    };
    let inputs = FigureInputs {
        episodes,
        results: &results,
        demos,
        oracle_paths: &oracle_paths,
        objects: blocks.objects(),
        blocks: &positions,
        control_dt: study.scene.control_dt(),
        observer: &observer,
        pregrasp_height_m: study.demos.pregrasp_height_m,
    };
    write_figures(run_dir, &inputs)?;
    write_tables(run_dir, &results, study.score.eq8_norm)?;
    Ok(Report(results, study.score.eq8_norm))
}

impl RunReport for Report {
    fn task(&self) -> &'static str {
        super::task::NAME
    }

    fn json(&self) -> serde_json::Value {
        serde_json::to_value(&self.0).unwrap_or_default()
    }

    fn summary(&self) -> String {
        serde_json::to_string_pretty(&self.0.arms).unwrap_or_default()
    }

    fn publish(
        &self,
        run_dir: &Path,
        repository: &Path,
        study: &Study,
    ) -> Result<Vec<PathBuf>, PublishError> {
        publish(run_dir, repository, study, &self.0)
    }

    fn replay_folder(&self) -> Option<&'static str> {
        Some("figures")
    }

    fn combined(&self, measure: Measure) -> Part<'_> {
        let ours = |arm: &str| self.0.arms.get(arm);
        let columns = match measure {
            Measure::Legibility => vec![
                Column {
                    header: "block reach, paper".into(),
                    cell: Box::new(|arm: &str| {
                        mean_std(
                            paper_row(arm)
                                .and_then(|row| row.legibility)
                                .map(|(m, s)| (m, Some(s))),
                        )
                    }),
                },
                Column {
                    header: "block reach, ours".into(),
                    cell: Box::new(move |arm: &str| {
                        mean_std(
                            ours(arm).and_then(|o| Some((o.legibility_mean?, o.legibility_std))),
                        )
                    }),
                },
            ],
            Measure::Success => vec![
                Column {
                    header: "block reach, paper".into(),
                    cell: Box::new(|arm: &str| {
                        paper_row(arm)
                            .and_then(|row| row.success_rate)
                            .map_or(Cell::Missing, Cell::Percent)
                    }),
                },
                Column {
                    header: "block reach, ours".into(),
                    cell: Box::new(move |arm: &str| {
                        ours(arm)
                            .and_then(|o| o.success_rate)
                            .map_or(Cell::Missing, Cell::Percent)
                    }),
                },
            ],
        };
        Part {
            arms: self.0.arms.keys().cloned().collect(),
            columns,
            caption: match measure {
                Measure::Legibility => format!(
                    "block reach: the normalized Eq. 8 in {}",
                    match self.1 {
                        crate::legibility::Eq8Norm::ThreeD => "3-D",
                        crate::legibility::Eq8Norm::Xy => "xy",
                    }
                ),
                Measure::Success => "block reach: the rate of seeds whose target was lifted".into(),
            },
            oracle: Some("block reach's dataset-best".into()),
        }
    }
}

/// Copies figures and tables of `run_dir` into `repository` and writes `paper/README.md` (the
/// replay page beside the figures is the caller's: [`RunReport::replay_folder`]).
fn publish(
    run_dir: &Path,
    repository: &Path,
    study: &Study,
    results: &Results,
) -> Result<Vec<PathBuf>, PublishError> {
    let mut written = Vec::new();
    written.extend(copy_folder(
        &run_dir.join("figures"),
        &repository.join("figures"),
    )?);
    written.extend(copy_folder(
        &run_dir.join("tables"),
        &repository.join("paper").join("tables"),
    )?);
    let read = |name: &str| read_table(run_dir, name);
    let readme = repository.join("paper").join("README.md");
    // The experiments behind the differences, written by hand with the runs that made them.
    let experiments = std::fs::read_to_string(repository.join("paper").join(EXPERIMENTS))
        .map(|text| format!("{}\n\n", text.trim_end()))
        .unwrap_or_default();
    write_atomic(
        &readme,
        paper_readme(
            study,
            results,
            &read("table1_legibility.md"),
            &read("table2_success.md"),
            &experiments,
        )
        .as_bytes(),
    )?;
    written.push(readme);
    Ok(written)
}

/// The differences of the learned arms from the paper's, or that they are absent.
fn learned_differences(study: &Study, results: &Results) -> String {
    if !results.arms.contains_key(LEGIBILITY_DIFFUSER) {
        return "- **No learned arms.** Legibility Diffuser and Diffusion Policy are not part of \
                this run: their rows are absent, not estimated."
            .into();
    }
    let training = &study.training;
    let sampler = match study.guidance.ddim_steps {
        0 => format!("DDPM over all {} steps", training.diffusion_steps),
        steps => format!("DDIM with {steps} steps"),
    };
    let trained = match results.seconds_per_stage.get("train") {
        Some(seconds) => format!("trained here in {:.0} minutes", seconds / 60.0),
        None => "its training time is not in this run".into(),
    };
    let success = |arm: &str| results.arms.get(arm).and_then(|a| a.success_rate);
    let drop = match (success(DIFFUSION_POLICY), success(LEGIBILITY_DIFFUSER)) {
        (Some(dp), Some(ld)) if dp - ld > 0.05 => format!(
            "\n- **Guidance costs success here.** At the paper's setting Legibility Diffuser \
             succeeds in {:.0}% of the seeds against Diffusion Policy's {:.0}%. The experiments \
             below found the same loss with the narrow network `[32, 64, 128]` and none with \
             `[64, 128, 256]`; `ablations.md` has the setting that keeps success within the \
             margin.",
            100.0 * ld,
            100.0 * dp
        ),
        _ => String::new(),
    };
    format!(
        "- **A smaller network, trained shorter.** The paper's ConditionalUnet1D has widths \
         [256, 512, 1024]; ours has {:?} ({trained}), \
         batch {}, {} steps at a peak learning rate of {:e}. Sampling: {sampler}; guidance \
         w = {}, α = {}, γ = {} (the paper's sim setting, Table III).",
        training.down_dims,
        training.batch_size,
        training.steps,
        training.learning_rate,
        study.guidance.w,
        study.guidance.alpha,
        study.guidance.gamma,
    ) + &drop
}

fn paper_readme(
    study: &Study,
    results: &Results,
    table1: &str,
    table2: &str,
    experiments: &str,
) -> String {
    let (stages, total) = stage_rows(&results.seconds_per_stage);
    format!(
        r#"# Reproducing *Legibility Diffuser*: block reach

Generated by `legible report runs/block_reach/full --publish` from the reference run of
`legible study studies/block_reach.toml` (`make study`). Every number below is read from that
run's `results.json`; the figures are in `../figures/`.

## Setup

- Scene: `studies/scenes/block_reach.xml`, a Franka Panda kinematic chain (Franka's modified
  DH parameters and limits) with a parallel gripper, a table and two 5 cm blocks 20 cm apart;
  block positions jittered by ±{jitter} m per episode; MuJoCo at 500 Hz, control at
  {control_hz} Hz.
- Demonstrations: {demos} scripted, multi-modal demos (direct, wide away from the other block,
  toward it, high arc; random via-points, minimum-jerk timing, correlated noise), half per
  target, recorded through the same controller as every rollout.
- Episodes: {seeds} seeds, the target drawn per seed, the same seeds, targets and jitter for
  every arm.
- Score: the paper's Eq. 8 ({norm_words}, weight 1/k, sampled every τ_a =
  {tau_a} control steps until the lift; a failure cut before its closest approach to a block
  in the second half of its samples, as the authors' `evaluate_legibility.py`), normalized by
  the min and max over the successful demos of the same target; Table I shows it beside in
  {other_norm} (`score.eq8_norm`); success: the target lifted ≥ {lift} m within {t_max} s, the other
  block moved < 1 cm.

## Table I: legibility

{table1}

## Table II: success

{table2}

## Figures

![rollouts](../figures/rollouts.png)

[**The rollouts in 3-D**](../figures/replay.html): each arm's first seed side by side in Drake's
Meshcat, animated from the recorded joint paths (target marked green, the other block red, the
end-effector trace drawn); one self-contained page that opens offline (`legible replay RUN`
makes one for any arm and seeds). A frame of it:

![a frame of the replay](../figures/replay.png)

![legibility and success](../figures/legibility_success.png)

![the observer's belief](../figures/observer.png)

{learned_figure}![the dataset](../figures/dataset.png)

![the oracle's plan to the left block](../figures/plan_left.png)

## Time per stage (s, this 2-core machine)

| stage | seconds |
|---|---|
{stages}| total | {total:.1} |

## Differences from the paper, plainly

- **Our own demonstrations.** The paper's teleoperated demos are not public; ours are scripted
  and multi-modal by construction. Their Eq. 8 spread happens to match the paper's dataset
  row, but they are not human motion.
- **Two oracles.** The paper's "Classical Legibility (Oracle)" is the most legible demo; ours
  is that (`dataset-best`) *and* a real optimizer of Dragan's legibility functional under a
  predictability budget (`oracle`). The two disagree: the optimizer raises the observer's
  belief in the goal earliest (see the observer figure), while Eq. 8, which rewards distance
  from the other block, prefers the demos' wider swings. Eq. 8 is a proxy, not Dragan's
  functional.
{learned}
- **CPU only.** Everything ran on a 2-core machine without a GPU.

{experiments}## Selective interaction (kitchen)

The paper's second task, its Easy, Medium and Hard columns of Tables I and II, is in
[kitchen.md](kitchen.md) (`make kitchen`, published by `legible report runs/kitchen/full
--publish`).

## Ablations

The sweep over w × α × γ (the paper's Fig. 5–8 and Table III) is in
[ablations.md](ablations.md) (`legible sweep`, merged by `legible report`); the kitchen's, on
Medium, in [kitchen_ablations.md](kitchen_ablations.md).
"#,
        learned = learned_differences(study, results),
        learned_figure = if results.arms.contains_key(LEGIBILITY_DIFFUSER) {
            "![learned versus optimized: each learned rollout's discrete Fréchet distance to the \
             oracle's path](../figures/learned_vs_optimized.png)\n\n"
        } else {
            ""
        },
        jitter = study.scene.jitter_m,
        control_hz = study.scene.control_hz,
        demos = study.demos.count,
        seeds = study.evaluation.seeds,
        tau_a = study.score.action_steps,
        norm_words = match study.score.eq8_norm {
            crate::legibility::Eq8Norm::ThreeD => {
                "‖g⁻ − s_t‖₂, the end effector's distance from g⁻ in 3-D, as the paper and the \
                 authors' code"
            }
            crate::legibility::Eq8Norm::Xy => "distance from g⁻ across the table, in xy",
        },
        other_norm = study.score.eq8_norm.other().name(),
        lift = study.scene.lift_m,
        t_max = study.scene.t_max_s,
    )
}
