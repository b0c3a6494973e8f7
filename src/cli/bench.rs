//! `legible bench ...`.

use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;

use crate::bench::oracle::{bench_oracle, format_table};
use crate::engine::DrakeArm;
use crate::oracle::OracleSettings;
use crate::tasks::Task;

pub fn oracle(
    scene: &Path,
    target: &str,
    repeats: usize,
    waypoints: Option<usize>,
    cap_secs: f64,
    json: bool,
) -> anyhow::Result<ExitCode> {
    // The oracle's benchmark problem is the default task's reach to one target, the others
    // the goals to tell it from.
    let task = Task::of_scene(crate::defaults::TASK, scene)?;
    let target = task
        .target_named(target)
        .map_err(|error| anyhow::anyhow!("--target {error}"))?
        .index();
    let arm = Arc::new(DrakeArm::load(scene, task.objects())?);
    let defaults = OracleSettings::default();
    let settings = OracleSettings {
        waypoints: waypoints.unwrap_or(defaults.waypoints),
        ..defaults
    };
    let pregrasp_height_m = crate::settings::DemoSettings::default().pregrasp_height_m;
    let rows = bench_oracle(arm, &settings, pregrasp_height_m, target, repeats, cap_secs)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", format_table(&rows));
    }
    Ok(ExitCode::SUCCESS)
}
