//! `legible bench ...`.

use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;

use crate::bench::oracle::{bench_oracle, format_table};
use crate::engine::DrakeArm;
use crate::oracle::{BLOCK_NAMES, OracleSettings};

pub fn oracle(
    scene: &Path,
    target: &str,
    repeats: usize,
    waypoints: Option<usize>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let arm = Arc::new(DrakeArm::load(scene)?);
    let target = BLOCK_NAMES
        .iter()
        .position(|name| *name == target)
        .expect("clap checked the name");
    let defaults = OracleSettings::default();
    let settings = OracleSettings {
        waypoints: waypoints.unwrap_or(defaults.waypoints),
        ..defaults
    };
    let pregrasp_height_m = crate::settings::DemoSettings::default().pregrasp_height_m;
    let rows = bench_oracle(arm, &settings, pregrasp_height_m, target, repeats.max(1))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", format_table(&rows));
    }
    Ok(ExitCode::SUCCESS)
}
