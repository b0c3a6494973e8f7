//! `legible report RUN --publish`: the run's figures copied to the repository's `figures/`, its
//! tables to `paper/tables/`, the 3-D replay of each arm's first seed written beside the
//! figures (`figures/replay.html`, about 3.5 MB, so only here and not in every report), and
//! `paper/README.md` regenerated: the setup, our tables beside the paper's, the figures, and
//! every difference from the paper said plainly, followed by `paper/experiments.md`.

use std::path::{Path, PathBuf};

use super::Results;
use crate::files::{WriteError, write_atomic};
use crate::settings::Study;

/// A run that cannot be published.
#[derive(Debug, thiserror::Error)]
pub enum PublishError {
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("the replay page: {0}")]
    Replay(#[from] crate::replay::page::PageError),
}

/// The replay page beside the figures, and a frame of it.
pub const REPLAY_PAGE: &str = "replay.html";
pub const REPLAY_FRAME: &str = "replay.png";
/// `paper/experiments.md`: hand-written experiments, copied into `paper/README.md` after the
/// differences from the paper.
pub const EXPERIMENTS: &str = "experiments.md";

/// Copies figures and tables of `run_dir` into `repository`, writes the replay page and
/// `paper/README.md`.
pub fn publish(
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
    let motion = crate::replay::RunMotion::read(run_dir, None)
        .map_err(crate::replay::page::PageError::from)?;
    let first_seeds = motion
        .select(None, &[])
        .map_err(crate::replay::page::PageError::from)?;
    let page = repository.join("figures").join(REPLAY_PAGE);
    crate::replay::page::write(&motion, &first_seeds, &page)?;
    let frame = repository.join("figures").join(REPLAY_FRAME);
    if crate::replay::page::screenshot(&page, &frame)? {
        written.push(frame);
    } else {
        eprintln!(
            "no chromium: {} is not redrawn (Debian: apt-get install chromium)",
            frame.display()
        );
    }
    written.push(page);
    let read = |name: &str| {
        std::fs::read_to_string(crate::run_dir::RunDir::new(run_dir).tables().join(name))
            .unwrap_or_default()
    };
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

/// The rows of a time-per-stage table (`| stage | seconds |`), and the total.
fn stage_rows(seconds_per_stage: &std::collections::BTreeMap<String, f64>) -> (String, f64) {
    let rows = seconds_per_stage
        .iter()
        .map(|(stage, seconds)| format!("| {stage} | {seconds:.1} |\n"))
        .collect();
    (rows, seconds_per_stage.values().sum())
}

/// Copies every file of `source` into `target`, atomically each, in name order.
fn copy_folder(source: &Path, target: &Path) -> Result<Vec<PathBuf>, WriteError> {
    let read_error = |error| WriteError {
        path: source.to_path_buf(),
        source: error,
    };
    let mut names: Vec<PathBuf> = std::fs::read_dir(source)
        .map_err(read_error)?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.is_file())
        .collect();
    names.sort();
    let mut written = Vec::new();
    for path in names {
        let bytes = std::fs::read(&path).map_err(|error| WriteError {
            path: path.clone(),
            source: error,
        })?;
        let copy = target.join(path.file_name().expect("a file has a name"));
        write_atomic(&copy, &bytes)?;
        written.push(copy);
    }
    Ok(written)
}

/// `legible report KITCHEN_RUN --publish`: the kitchen run's figures copied to
/// `figures/kitchen/` (its `dataset` figure would otherwise replace block reach's), its tables
/// to `paper/tables/` (named `kitchen_*`), and `paper/kitchen.md` regenerated.
pub fn publish_kitchen(
    run_dir: &Path,
    repository: &Path,
    study: &Study,
    results: &super::kitchen::KitchenResults,
) -> Result<Vec<PathBuf>, WriteError> {
    let mut written = copy_folder(
        &run_dir.join("figures"),
        &repository.join("figures").join("kitchen"),
    )?;
    written.extend(copy_folder(
        &run_dir.join("tables"),
        &repository.join("paper").join("tables"),
    )?);
    let read = |name: &str| {
        std::fs::read_to_string(crate::run_dir::RunDir::new(run_dir).tables().join(name))
            .unwrap_or_default()
    };
    let (stages, total) = stage_rows(&results.seconds_per_stage);
    let timelines: String = super::kitchen::difficulty_order(results)
        .iter()
        .map(|d| format!("![the {d} timeline](../figures/kitchen/kitchen_timeline_{d}.png)\n\n"))
        .collect();
    let guidance: String = study
        .kitchen
        .iter()
        .flat_map(|k| &k.difficulties)
        .map(|(name, d)| format!("{name}: w = {}, α = {}, γ = {}; ", d.w, d.alpha, d.gamma))
        .collect();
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
- Score: Eq. 9, (t_max − t_o*) / t_max if o* is done before o⁻, else 0, t_max the longest
  demo; success: g*'s objects at their goal at the end (0–5). {seeds} seeds per difficulty.
- Legibility Diffuser's guidance per difficulty (Table III): {guidance}

## Table I: legibility

{table1}

## Table II: success

{table2}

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
    );
    let page = repository.join("paper").join("kitchen.md");
    write_atomic(&page, text.as_bytes())?;
    written.push(page);
    Ok(written)
}

/// The differences of the learned arms from the paper's, or that they are absent.
fn learned_differences(study: &Study, results: &Results) -> String {
    if !results.arms.contains_key(super::LEGIBILITY_DIFFUSER) {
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
    let drop = match (
        success(super::DIFFUSION_POLICY),
        success(super::LEGIBILITY_DIFFUSER),
    ) {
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
- Score: the paper's Eq. 8 (distance from g⁻ across the table, weight 1/k, sampled every τ_a =
  {tau_a} control steps until the lift), normalized by the min and max over the successful
  demos of the same target; success: the target lifted ≥ {lift} m within {t_max} s, the other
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
        learned_figure = if results.arms.contains_key(super::LEGIBILITY_DIFFUSER) {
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
        lift = study.scene.lift_m,
        t_max = study.scene.t_max_s,
    )
}
