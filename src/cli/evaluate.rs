//! `legible evaluate`: one learned arm of a study from a checkpoint, over N seeds.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::engine::dataset;
use crate::eval::schedule::episode_specs;
use crate::study::arms::{
    LearnedArm, dataset_episodes, learned_rollouts, load_model, write_episodes,
};
use crate::study::load_study;

/// The guidance of `legible evaluate`: each `None` takes the study's `[guidance]` value.
pub struct GuidanceFlags {
    pub w: Option<f64>,
    pub alpha: Option<f64>,
    pub gamma: Option<f64>,
    pub ddim_steps: Option<usize>,
}

#[allow(clippy::too_many_arguments)]
pub fn run(
    file: &Path,
    checkpoint: &Path,
    dataset_path: Option<PathBuf>,
    arm: &str,
    flags: GuidanceFlags,
    seeds: Option<usize>,
    out: &Path,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let (mut study, _) = load_study(file, false)?;
    if let Some(seeds) = seeds {
        study.evaluation.seeds = seeds;
    }
    if arm == "diffusion-policy" && flags.w.is_some_and(|w| w != 0.0) {
        anyhow::bail!(
            "--arm diffusion-policy samples with w = 0; pass --arm legibility-diffuser for w > 0"
        );
    }
    let guidance = &mut study.guidance;
    guidance.w = flags.w.unwrap_or(guidance.w);
    guidance.alpha = flags.alpha.unwrap_or(guidance.alpha);
    guidance.gamma = flags.gamma.unwrap_or(guidance.gamma);
    guidance.ddim_steps = flags.ddim_steps.unwrap_or(guidance.ddim_steps);
    let mut problems = Vec::new();
    guidance.validate(&mut crate::settings::Problems::new(&mut problems));
    if let Some(problem) = problems.first() {
        anyhow::bail!("--{}: {}", problem.key, problem.message);
    }
    // The flags are in `[guidance]` now; `diffusion-policy` samples it with w = 0.
    let learned = LearnedArm::of_study(&study, arm);
    // Eq. 8's normalization comes from the demos the network was trained on.
    let dataset_path = dataset_path.unwrap_or_else(|| {
        checkpoint
            .parent()
            .unwrap_or(Path::new("."))
            .join("dataset.hdf5")
    });
    let demos = dataset::read(&dataset_path, &study.dataset)
        .map_err(|error| anyhow::anyhow!("{error} (pass the training dataset with --dataset)"))?
        .demos;
    let (_, normalization) = dataset_episodes(&demos, &study)?;
    let model = load_model(&study, checkpoint)?;
    let progress = if quiet || json {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(0).with_style(
            indicatif::ProgressStyle::with_template(
                "evaluate {prefix} {bar:30} {pos}/{len} control steps {elapsed} (eta {eta})",
            )
            .expect("a valid template"),
        )
    };
    progress.set_prefix(arm.to_string());
    let specs = episode_specs(&study.evaluation);
    let episodes = learned_rollouts(
        &study,
        &model,
        &learned,
        &specs,
        &demos,
        &normalization,
        &progress,
    )?;
    progress.finish_and_clear();
    let file = out.join("rollouts").join(format!("{arm}.jsonl"));
    write_episodes(&file, &episodes)?;
    let scores = crate::report::results::normalized_scores(&episodes);
    let successes: Vec<bool> = episodes.iter().map(|e| e.success).collect();
    let success = crate::stats::success_rate(&successes);
    let mean = crate::stats::mean(&scores);
    let std = crate::stats::sample_std(&scores);
    if json {
        println!(
            "{}",
            serde_json::json!({ "file": file, "n": episodes.len(), "success_rate": success,
                "legibility_mean": mean, "legibility_std": std, "schedule": learned.schedule })
        );
    } else {
        println!(
            "{arm} (w {}, α {}, γ {}): {} episodes, success {:.0}%, legibility (Eq. 8) {:.3} ± {:.3}",
            learned.schedule.w,
            learned.schedule.alpha,
            learned.schedule.gamma,
            episodes.len(),
            100.0 * success.unwrap_or(f64::NAN),
            mean.unwrap_or(f64::NAN),
            std.unwrap_or(f64::NAN),
        );
        println!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}
