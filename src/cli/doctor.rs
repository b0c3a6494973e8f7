//! `legible doctor [STUDY]`.

use std::path::Path;
use std::process::ExitCode;

use crate::engine::doctor::diagnose;

pub fn run(study: Option<&Path>, json: bool) -> anyhow::Result<ExitCode> {
    let report = diagnose();
    // Where the study's learned arms would train and sample, or why they cannot.
    let device = match study {
        None => None,
        Some(path) => {
            let asked = crate::tasks::registry::load_study(path)?.training.device;
            let resolved = crate::learning::device(&asked).map(|device| match device {
                tch::Device::Cuda(index) => format!("cuda:{index}"),
                _ => "cpu".to_string(),
            });
            Some((path.display().to_string(), asked, resolved))
        }
    };
    if json {
        let mut value = serde_json::to_value(&report)?;
        if let Some((path, asked, resolved)) = &device {
            value["study_device"] = serde_json::json!({
                "study": path, "asked": asked,
                "device": resolved.as_ref().ok(),
                "error": resolved.as_ref().err().map(|error| error.to_string()),
            });
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        let or_none = |value: &Option<String>| value.clone().unwrap_or_else(|| "-".into());
        println!("python          {}", or_none(&report.python));
        println!("python version  {}", or_none(&report.python_version));
        println!("libpython       {}", or_none(&report.libpython_loaded));
        println!("libtorch        {}", or_none(&report.libtorch_loaded));
        println!(
            "libtorch_cuda   {}",
            report
                .libtorch_cuda_loaded
                .clone()
                .unwrap_or_else(|| format!(
                    "not loaded, so no CUDA backend: {}",
                    report.libtorch_cuda_error.as_deref().unwrap_or("-")
                ))
        );
        for engine in &report.engines {
            match (&engine.version, &engine.error) {
                (_, Some(error)) => println!("{:<15} FAILED: {error}", engine.name),
                (version, None) => println!("{:<15} ok {}", engine.name, or_none(version)),
            }
        }
        if let Some(torch) = &report.torch {
            println!("cuda devices    {}", torch.cuda_devices);
            println!("cuda tensor     {}", torch.cuda_tensor);
            let openmp: Vec<String> = report
                .openmp
                .iter()
                .map(|(name, value)| format!("{name}={}", value.as_deref().unwrap_or("unset")))
                .collect();
            println!(
                "threads         intra-op {}, inter-op {}; {}",
                torch.cpu_threads,
                torch.interop_threads,
                openmp.join(", ")
            );
        }
        if let Some((path, asked, resolved)) = &device {
            match resolved {
                Ok(device) => {
                    println!("study device    {device} ({path}: training.device = {asked:?})")
                }
                Err(error) => println!("study device    FAILED: {path}: {error}"),
            }
        }
    }
    let device_ok = device
        .as_ref()
        .is_none_or(|(_, _, resolved)| resolved.is_ok());
    Ok(if report.healthy() && device_ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
