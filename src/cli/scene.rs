//! `legible scene check|show`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;

use crate::engine::{DrakeArm, MujocoSim, SceneObject};
use crate::plot::{self, geometry::View, scene_view::SceneView};
use crate::scene::{NEAR_PAIRS, compare_distances, compare_engines, compare_handles};

/// `file`: the scene (default: `study`'s); `study`: the study whose task it must hold.
pub fn check(
    file: Option<&Path>,
    study: Option<&Path>,
    configurations: usize,
    seed: u64,
    tolerance: f64,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let study = study
        .map(|path| {
            let (mut study, _) = crate::study::load_study(path)?;
            if let Some(file) = file {
                study.scene.mjcf = file.to_path_buf();
            }
            anyhow::Ok(study)
        })
        .transpose()?;
    let file = match (&study, file) {
        (Some(study), _) => study.scene.mjcf.as_path(),
        (None, Some(file)) => file,
        (None, None) => unreachable!("clap requires FILE or --study"),
    };
    // The task's problems with the scene, when a study is given (none: it can use it).
    let problems: Option<Vec<String>> = match &study {
        None => None,
        Some(study) => {
            let task = crate::tasks::Task::of_study(study)?;
            match crate::scene::fitness::check(study, task.name(), &task.scene_objects()) {
                Ok(()) => Some(Vec::new()),
                Err(crate::scene::fitness::FitnessError::Unfit(unfit)) => Some(unfit.problems),
                Err(error) => return Err(error.into()),
            }
        }
    };
    let objects = crate::engine::mjcf::free_bodies(file)?;
    let drake = DrakeArm::load(file, &objects)?;
    let mujoco = MujocoSim::load(file, &SceneObject::bodies(&objects), 1, 20.0, 0.0)?;
    let agreement = compare_engines(&drake, &mujoco, configurations, seed)?;
    // Every object's geoms (its handle frames) along its joint's range.
    let handles = compare_handles(file, &drake, &mujoco)?;
    // The arm against the static scene (no objects: they sit at Drake's defaults, not at the
    // keyframe MuJoCo starts from; their geoms are compared by `compare_handles`).
    let distances = compare_distances(&DrakeArm::load(file, &[])?, &mujoco, configurations, seed)?;
    let worst = agreement
        .worst()
        .max(handles)
        .max(distances.max_distance_error);
    let fit = problems.as_ref().is_none_or(Vec::is_empty);
    let pass = worst <= tolerance && fit;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "agreement": agreement,
                "max_handle_error": handles,
                "distances": distances,
                "tolerance": tolerance,
                "task_problems": problems,
                "pass": pass,
            })
        );
    } else {
        println!(
            "{}: Drake vs MuJoCo at {configurations} random configurations (seed {seed})\n  \
             largest end-effector position deviation {:.3e} m\n  \
             largest Jacobian entry deviation        {:.3e}\n  \
             largest object geom position deviation  {handles:.3e} m (each joint across its range)\n  \
             largest signed-distance deviation       {:.3e} m ({} arm–scene pairs apart by \
             less than {NEAR_PAIRS} m)\n  \
             {} (tolerance {tolerance:.0e})",
            file.display(),
            agreement.max_position_error,
            agreement.max_jacobian_error,
            distances.max_distance_error,
            distances.compared,
            if worst <= tolerance {
                "agree"
            } else {
                "DISAGREE"
            },
        );
        match (&problems, &study) {
            (Some(problems), Some(study)) if problems.is_empty() => println!(
                "  the {} task can use it (joint ranges and goals, reach, overlaps, objects at rest)",
                study.scene.task
            ),
            (Some(problems), Some(study)) => {
                println!("  the {} task cannot use it:", study.scene.task);
                for problem in problems {
                    println!("    {problem}");
                }
            }
            _ => {}
        }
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
    let mujoco = MujocoSim::load(file, &SceneObject::bodies(&objects), 1, 20.0, 0.0)?;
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
