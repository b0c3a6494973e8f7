//! `legible doctor`.

use std::process::ExitCode;

use crate::engine::doctor::diagnose;

pub fn run(json: bool) -> anyhow::Result<ExitCode> {
    let report = diagnose();
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        let or_none = |value: &Option<String>| value.clone().unwrap_or_else(|| "-".into());
        println!("python          {}", or_none(&report.python));
        println!("python version  {}", or_none(&report.python_version));
        println!("libpython       {}", or_none(&report.libpython_loaded));
        println!("libtorch        {}", or_none(&report.libtorch_loaded));
        for engine in &report.engines {
            match (&engine.version, &engine.error) {
                (_, Some(error)) => println!("{:<15} FAILED: {error}", engine.name),
                (version, None) => println!("{:<15} ok {}", engine.name, or_none(version)),
            }
        }
    }
    Ok(if report.healthy() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
