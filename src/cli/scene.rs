//! `legible scene check|show`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;

use crate::engine::{DrakeArm, MujocoSim};
use crate::plot::{self, geometry::View, scene_view::SceneView};
use crate::scene::{compare_engines, compare_handles};

pub fn check(
    file: &Path,
    configurations: usize,
    seed: u64,
    tolerance: f64,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let objects = crate::engine::mjcf::free_bodies(file)?;
    let drake = DrakeArm::load(file, &objects)?;
    let mujoco = MujocoSim::load(file, &objects, 1, 20.0, 0.0)?;
    let agreement = compare_engines(&drake, &mujoco, configurations, seed)?;
    // Every object's geoms (its handle frames) along its joint's range.
    let handles = compare_handles(file, &drake, &mujoco)?;
    let pass = agreement.worst().max(handles) <= tolerance;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "agreement": agreement,
                "max_handle_error": handles,
                "tolerance": tolerance,
                "pass": pass,
            })
        );
    } else {
        println!(
            "{}: Drake vs MuJoCo at {configurations} random configurations (seed {seed})\n  \
             largest end-effector position deviation {:.3e} m\n  \
             largest Jacobian entry deviation        {:.3e}\n  \
             largest object geom position deviation  {handles:.3e} m (each joint across its range)\n  \
             {} (tolerance {tolerance:.0e})",
            file.display(),
            agreement.max_position_error,
            agreement.max_jacobian_error,
            if pass { "agree" } else { "DISAGREE" },
        );
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

pub fn show(file: &Path, out: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let objects = crate::engine::mjcf::free_bodies(file)?;
    let drake = DrakeArm::load(file, &objects)?;
    let mujoco = MujocoSim::load(file, &objects, 1, 20.0, 0.0)?;
    let geometry = mujoco.scene_geometry(&drake.home()?)?;
    let name = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut written = Vec::new();
    for (view, label) in [(View::Top, "top"), (View::Side, "side")] {
        let figure = SceneView {
            geometry: &geometry,
            objects: &objects,
            view,
            title: format!("{name}: {label} view, home pose"),
        };
        let paths = plot::save(&figure, &out.join(format!("{name}_{label}")))
            .with_context(|| format!("drawing the {label} view of {}", file.display()))?;
        written.extend(paths);
    }
    if json {
        println!("{}", serde_json::json!({ "written": written }));
    } else {
        for path in written {
            println!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
