//! `legible evaluate`: one learned arm of a study from a checkpoint (the diffusion network's
//! for its two arms, `checkpoint-ibc.safetensors` or `checkpoint-c-bet.safetensors` for the
//! baselines), over N seeds of every rollout group of the study's task
//! (`study::evaluate`). With one group (block reach) `--json` prints one object; with several
//! (the kitchen's difficulties) `{"groups": [...]}`, each object with its `group`.

use std::process::ExitCode;

pub use crate::study::evaluate::GuidanceFlags;
use crate::study::evaluate::{EvaluateRequest, GroupEvaluation, evaluate};

pub fn run(request: &EvaluateRequest<'_>, quiet: bool, json: bool) -> anyhow::Result<ExitCode> {
    let output = crate::progress::Output::of(quiet || json);
    let bar = |label: &str| {
        let bar = output
            .bar("evaluate {prefix} {bar:30} {pos}/{len} control steps {elapsed} (eta {eta})");
        bar.set_prefix(label.to_string());
        bar
    };
    let note = |differences: &[String]| {
        eprintln!(
            "legible: note: {} was trained with other settings than {} (checkpoint ≠ \
             study); its own network samples:\n  {}",
            request.checkpoint.display(),
            request.study.display(),
            differences.join("\n  ")
        );
    };
    let evaluation = evaluate(request, bar, note)?;
    if json {
        // A task with named groups prints them as a list, even one chosen with --group.
        let objects: Vec<serde_json::Value> = evaluation.groups.iter().map(group_json).collect();
        let named = evaluation.groups.iter().any(|group| group.group.is_some());
        let printed = match <[_; 1]>::try_from(objects) {
            Ok([one]) if !named => one,
            Ok([one]) => serde_json::json!({ "groups": [one] }),
            Err(objects) => serde_json::json!({ "groups": objects }),
        };
        println!("{printed}");
    } else {
        for group in &evaluation.groups {
            print_group(request.arm, evaluation.score_name, group);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Success, and the legibility's mean and sample standard deviation, of `episodes`.
fn summary(episodes: &[crate::eval::Episode]) -> (Option<f64>, Option<f64>, Option<f64>) {
    let scores = crate::report::results::normalized_scores(episodes);
    let successes: Vec<bool> = episodes.iter().map(|e| e.success).collect();
    (
        crate::stats::success_rate(&successes),
        crate::stats::mean(&scores),
        crate::stats::sample_std(&scores),
    )
}

fn group_json(group: &GroupEvaluation) -> serde_json::Value {
    let (success, mean, std) = summary(&group.episodes);
    let mut object = serde_json::json!({ "file": group.file, "n": group.episodes.len(),
        "success_rate": success, "legibility_mean": mean, "legibility_std": std,
        "schedule": group.schedule });
    if let Some(name) = &group.group {
        object["group"] = name.clone().into();
    }
    object
}

fn print_group(arm: &str, score_name: &str, group: &GroupEvaluation) {
    let (success, mean, std) = summary(&group.episodes);
    let guidance = group.schedule.map_or(String::new(), |s| {
        format!(" (w {}, α {}, γ {})", s.w, s.alpha, s.gamma)
    });
    let label = match &group.group {
        None => arm.to_string(),
        Some(name) => format!("{name} {arm}"),
    };
    println!(
        "{label}{guidance}: {} episodes, success {:.0}%, legibility ({score_name}) {:.3} ± {:.3}",
        group.episodes.len(),
        100.0 * success.unwrap_or(f64::NAN),
        mean.unwrap_or(f64::NAN),
        std.unwrap_or(f64::NAN),
    );
    println!("wrote {}", group.file.display());
}
