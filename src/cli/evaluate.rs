//! `legible evaluate`: one learned arm of a study from a checkpoint (the diffusion network's
//! for its two arms, `checkpoint-ibc.safetensors` or `checkpoint-c-bet.safetensors` for the
//! baselines), over N seeds.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::eval::schedule::episode_rngs;
use crate::eval::write_episodes;
use crate::policy::{LearnedArm, method_of};
use crate::study::load_study;
use crate::tasks::Task;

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
        // Checked as the study key is.
        study.evaluation.seeds = seeds;
        let mut problems = Vec::new();
        study
            .evaluation
            .validate(&mut crate::settings::Problems::new(&mut problems));
        if let Some(problem) = problems.iter().find(|problem| problem.key == "seeds") {
            anyhow::bail!("--seeds {seeds}: {}", problem.message);
        }
    }
    let task = Task::of_study(&study)?;
    let entry = crate::arms::arm(arm).expect("clap checked the arm");
    let method = method_of(entry).expect("clap offers learned arms only");
    let guided = method.guided(arm);
    let guidable = guided.is_some();
    let flagged = [flags.w, flags.alpha, flags.gamma]
        .iter()
        .any(Option::is_some)
        || flags.ddim_steps.is_some();
    if !guidable && flagged {
        anyhow::bail!(
            "--arm {arm} is not a diffusion arm: --w, --alpha, --gamma and --ddim-steps apply \
             to the diffusion arms only"
        );
    }
    if guided == Some(false) && flags.w.is_some_and(|w| w != 0.0) {
        let guided = method
            .arms()
            .iter()
            .find(|name| method.guided(name) == Some(true))
            .map_or("", |name| name);
        anyhow::bail!("--arm {arm} samples with w = 0; pass --arm {guided} for w > 0");
    }
    let guidance = &mut study.guidance;
    guidance.w = flags.w.unwrap_or(guidance.w);
    guidance.alpha = flags.alpha.unwrap_or(guidance.alpha);
    guidance.gamma = flags.gamma.unwrap_or(guidance.gamma);
    guidance.ddim_steps = flags.ddim_steps.unwrap_or(guidance.ddim_steps);
    let mut problems = Vec::new();
    guidance.validate(
        study.training.diffusion_steps,
        &mut crate::settings::Problems::new(&mut problems),
    );
    if let Some(problem) = problems.first() {
        // The flag as typed: `ddim_steps` is `--ddim-steps`.
        anyhow::bail!("--{}: {}", problem.key.replace('_', "-"), problem.message);
    }
    // The flags are in `[guidance]` now; the unguided arm samples it with w = 0.
    let learned = LearnedArm::of_study(&study, entry);
    // Eq. 8's normalization comes from the demos the network was trained on.
    let dataset_path = dataset_path.unwrap_or_else(|| {
        crate::run_dir::RunDir::new(checkpoint.parent().unwrap_or(Path::new("."))).dataset()
    });
    let demos = task
        .read_dataset(&dataset_path, &study.dataset)
        .map_err(|error| anyhow::anyhow!("{error} (pass the training dataset with --dataset)"))?
        .demos;
    let (_, normalization) = task.score_demos(&demos, &dataset_path, &study)?;
    let trained = method.load(&study, checkpoint, task.observation_dim())?;
    let progress = crate::progress::Output::of(quiet || json)
        .bar("evaluate {prefix} {bar:30} {pos}/{len} control steps {elapsed} (eta {eta})");
    progress.set_prefix(arm.to_string());
    let _lock = crate::run_dir::DirLock::exclusive(out)?;
    let differences = trained.differences(&study);
    if !differences.is_empty() {
        eprintln!(
            "legible: note: {} was trained with other settings than {} (checkpoint ≠ \
             study); its own network samples:\n  {}",
            checkpoint.display(),
            file.display(),
            differences.join("\n  ")
        );
    }
    let specs = task.episode_specs(&study.evaluation);
    let mut policy = trained.policy(entry, &study, episode_rngs(&specs));
    let episodes = task.policy_rollouts(
        &study,
        policy.as_mut(),
        &specs,
        &demos,
        &normalization,
        &progress,
    )?;
    progress.finish_and_clear();
    let file = crate::run_dir::RunDir::new(out).rollouts(arm);
    write_episodes(&file, &episodes)?;
    let scores = crate::report::results::normalized_scores(&episodes);
    let successes: Vec<bool> = episodes.iter().map(|e| e.success).collect();
    let success = crate::stats::success_rate(&successes);
    let mean = crate::stats::mean(&scores);
    let std = crate::stats::sample_std(&scores);
    let schedule = guidable.then_some(learned.schedule);
    if json {
        println!(
            "{}",
            serde_json::json!({ "file": file, "n": episodes.len(), "success_rate": success,
                "legibility_mean": mean, "legibility_std": std, "schedule": schedule })
        );
    } else {
        let guidance = schedule.map_or(String::new(), |s| {
            format!(" (w {}, α {}, γ {})", s.w, s.alpha, s.gamma)
        });
        println!(
            "{arm}{guidance}: {} episodes, success {:.0}%, legibility (Eq. 8) {:.3} ± {:.3}",
            episodes.len(),
            100.0 * success.unwrap_or(f64::NAN),
            mean.unwrap_or(f64::NAN),
            std.unwrap_or(f64::NAN),
        );
        println!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}
