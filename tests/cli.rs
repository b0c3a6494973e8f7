//! The binary's commands, run as a user would.

mod common;

use std::path::Path;

use common::{assert_success, block_reach_scene, legible};

#[test]
fn doctor_loads_every_engine_with_the_environments_libpython() {
    // RPATH (not RUNPATH): even a LD_LIBRARY_PATH naming Debian's libpython cannot swap it in.
    let output = legible()
        .args(["doctor", "--json"])
        .env("LD_LIBRARY_PATH", "/usr/lib/x86_64-linux-gnu")
        .output()
        .unwrap();
    let report = common::json_of(output);
    let loaded = report["libpython_loaded"].as_str().unwrap();
    assert!(
        !loaded.starts_with("/usr/lib"),
        "Debian's libpython loaded: {loaded}"
    );
    let engines = report["engines"].as_array().unwrap();
    let version = |name: &str| {
        engines
            .iter()
            .find(|engine| engine["name"] == name)
            .and_then(|engine| engine["version"].as_str())
            .unwrap_or_else(|| panic!("{name} missing: {report}"))
            .to_string()
    };
    assert_eq!(version("drake"), "1.51.1");
    assert_eq!(version("mujoco"), "4.0.1");
    assert_eq!(version("torch (Python)"), "2.15.0");
    assert!(version("libtorch (tch)").starts_with("cuda: "));

    // The CUDA wheel's libtorch_cuda is loaded before the command runs
    // (engine::torch::load_cuda), so a GPU would be seen; the threads in force are reported.
    let cpu = Path::new(report["libtorch_loaded"].as_str().unwrap());
    if cpu.with_file_name("libtorch_cuda.so").exists() {
        let cuda = report["libtorch_cuda_loaded"].as_str().unwrap_or_default();
        assert!(cuda.ends_with("/libtorch_cuda.so"), "{report}");
        assert!(report["libtorch_cuda_error"].is_null(), "{report}");
        // Registered, not only mapped: a CUDA tensor is made (a GPU) or refused for want of a
        // driver or device; without the backend libtorch refuses it for the backend's absence
        // (torch 2.15, both measured: loaded late, it says "without ATen_cuda library").
        let tensor = report["torch"]["cuda_tensor"].as_str().unwrap();
        for absent in ["from the 'CUDA' backend", "without ATen_cuda"] {
            assert!(!tensor.contains(absent), "{report}");
        }
    }
    assert!(
        report["torch"]["cpu_threads"].as_i64().unwrap() >= 1,
        "{report}"
    );
    assert!(
        report["torch"]["cuda_devices"].as_i64().is_some(),
        "{report}"
    );
}

#[test]
fn a_command_without_a_device_loads_no_cuda_library() {
    // build.rs links no libtorch_cuda: `--help` (like `report` or `scene check`) maps neither
    // it nor the CUDA libraries it needs, about 370 MB (libtorch_cpu's own libcudart and
    // libcupti are small and stay). The loader's own log (LD_DEBUG=files) lists every library
    // it opens, dlopen included, so it would show one.
    let output = legible()
        .arg("--help")
        .env("LD_DEBUG", "files")
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{log}");
    assert!(log.contains("libtorch_cpu.so"), "no loader log: {log}");
    for library in ["libtorch_cuda.so", "libcublas", "libcudnn", "libnccl"] {
        assert!(!log.contains(library), "--help loaded {library}");
    }
}

#[test]
fn doctor_of_a_study_asking_for_cuda_says_whether_it_can_have_it() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("cuda.toml");
    let text = common::study_text().replace("device = \"auto\"", "device = \"cuda\"");
    assert!(text.contains("device = \"cuda\""));
    std::fs::write(&study, text).unwrap();
    let output = legible().arg("doctor").arg(&study).output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let report = common::json_of(legible().args(["doctor", "--json"]).output().unwrap());
    if report["torch"]["cuda_devices"].as_i64() == Some(0) {
        assert_eq!(output.status.code(), Some(1), "{stdout}");
        assert!(
            stdout.contains("training.device = \"cuda\", but libtorch sees no CUDA device"),
            "{stdout}"
        );
    } else {
        assert!(output.status.success(), "{stdout}");
        assert!(stdout.contains("study device    cuda:0"), "{stdout}");
    }
}

#[test]
fn doctor_fails_with_the_reason_when_python_is_missing() {
    let output = legible()
        .args(["doctor"])
        .env("LEGIBLE_PYTHON", "/no/such/python")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("FAILED") && stdout.contains("/no/such/python"),
        "{stdout}"
    );
}

#[test]
fn scene_check_reports_the_largest_deviation_and_passes() {
    let output = legible()
        .args([
            "scene",
            "check",
            &block_reach_scene().display().to_string(),
            "--json",
        ])
        .output()
        .unwrap();
    let result = common::json_of(output);
    assert_eq!(result["agreement"]["configurations"], 100);
    assert!(result["agreement"]["max_position_error"].as_f64().unwrap() <= 1e-9);
    assert_eq!(result["pass"], true);
}

/// Franka Kitchen's scene copied into a folder with no assets beside it: `scene check` links
/// them (fetched and converted into the cache on a machine's first use, python/franka_kitchen.py)
/// and the engines agree, the arm's distances to the counters and the oven included.
#[test]
fn scene_check_of_franka_kitchen_makes_its_assets_ready_and_the_engines_agree() {
    let scene =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/franka_kitchen.xml");
    let clone = tempfile::tempdir().unwrap();
    let copy = clone.path().join("franka_kitchen.xml");
    std::fs::copy(&scene, &copy).unwrap();
    let output = legible()
        .args(["scene", "check", &copy.display().to_string(), "--json"])
        .output()
        .unwrap();
    let result = common::json_of(output);
    assert!(
        clone
            .path()
            .join("franka_kitchen_assets/meshes/microdoor.obj")
            .exists()
    );
    assert!(
        result["distances"]["compared"].as_u64().unwrap() > 10,
        "{result}"
    );
    assert!(result["distances"]["max_distance_error"].as_f64().unwrap() <= 1e-9);
    assert!(result["max_handle_error"].as_f64().unwrap() <= 1e-9);
    assert_eq!(result["pass"], true, "{result}");
}

/// Franka Kitchen's scene holds its study's task: its keyframe's knobs 1e-5 to 8e-5 rad past
/// their ranges are within the check's slack, its kettle rests (raised out of the stove by
/// `compose`), and its handles are within the study's `scene.reach_tolerance_m`; with the
/// default 1 cm four of their points are not (the microwave's at home and at its goal, the
/// kettle's and the slide cabinet's at their goals).
#[test]
fn franka_kitchens_scene_holds_its_study_and_names_the_handles_beyond_one_centimetre() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = root.join("studies/franka_kitchen.toml");
    let output = legible()
        .args(["scene", "check", "--study", &study.display().to_string()])
        .output()
        .unwrap();
    assert_success(&output);
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(text.contains("the kitchen task can use it"), "{text}");
    let strict = common::study_text_of("franka_kitchen").replace("reach_tolerance_m = 0.04", "");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("strict.toml");
    std::fs::write(&path, strict).unwrap();
    let output = legible()
        .args(["scene", "check", "--study", &path.display().to_string()])
        .output()
        .unwrap();
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(!output.status.success(), "{text}");
    assert_eq!(text.matches("out of the arm's reach").count(), 4, "{text}");
    assert!(
        !text.contains("outside its") && !text.contains("overlaps"),
        "{text}"
    );
}

/// Franka Kitchen's study records its demos: seven (one of each of the first seven subsets), every
/// one done by D4RL's threshold, their actions five numbers wide (the wrist), with the
/// completions figure. Slow-ish: one batch of seven environments, about 15 s.
#[test]
fn franka_kitchens_demos_do_their_four_objects_with_the_wrist_in_the_action() {
    let text =
        common::study_text_of("franka_kitchen").replace("environments = 21", "environments = 7");
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("franka_kitchen.toml");
    std::fs::write(&study, text).unwrap();
    let out = dir.path().join("demos");
    let output = legible()
        .args([
            "demos",
            &study.display().to_string(),
            "--demos",
            "7",
            "--quiet",
            "--json",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let report = common::json_of(output);
    assert_eq!(report["demos"], 7, "{report}");
    assert_eq!(report["attempts"], 7, "no demo dropped: {report}");
    assert!(out.join("figures/demo_completions.png").exists());
    let dataset = legible::engine::dataset::read(
        &out.join("dataset.hdf5"),
        &legible::settings::DatasetKeys::default(),
    )
    .unwrap();
    for demo in &dataset.demos {
        assert_eq!(demo.actions[0].len(), 5, "position, gripper, wrist");
        assert_eq!(demo.objects[0].len(), 17, "D4RL's elements");
        assert_eq!(demo.target.split('+').count(), 4);
    }
    // The kettle's demos turn the wrist to -pi/2 for it.
    let kettle = dataset
        .demos
        .iter()
        .find(|demo| demo.target.contains("kettle"))
        .unwrap();
    assert!(
        kettle
            .actions
            .iter()
            .any(|a| (a[4] + std::f64::consts::FRAC_PI_2).abs() < 1e-4)
    );
}

#[test]
fn scene_check_of_a_missing_file_names_it() {
    let output = legible()
        .args(["scene", "check", "/no/such/scene.xml"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("/no/such/scene.xml"), "{stderr}");
}

/// A scene whose keyframe does not match its bodies (two numbers too many in `qpos`; MuJoCo
/// pads a short one) is one line from `scene check` naming the file and MuJoCo's reason, not
/// a Python traceback.
#[test]
fn scene_check_of_a_keyframe_that_does_not_match_the_bodies_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(block_reach_scene()).unwrap();
    let broken = text.replacen(
        "0.55 -0.10 0.025 1 0 0 0\"",
        "0.55 -0.10 0.025 1 0 0 0 5 5\"",
        1,
    );
    assert_ne!(broken, text);
    let scene = dir.path().join("long_key.xml");
    std::fs::write(&scene, broken).unwrap();
    let output = legible()
        .args(["scene", "check"])
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains(&format!("{}: MuJoCo cannot load it: ", scene.display()))
            && stderr.contains("invalid qpos size, expected 23, got 25"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("Traceback") && stderr.lines().count() <= 2,
        "{stderr}"
    );
}

#[test]
fn scene_show_writes_both_views_as_png_and_svg() {
    let out = tempfile::tempdir().unwrap();
    let output = legible()
        .args([
            "scene",
            "show",
            &block_reach_scene().display().to_string(),
            "--out",
        ])
        .arg(out.path())
        .output()
        .unwrap();
    assert_success(&output);
    for view in ["top", "side"] {
        let png = std::fs::read(out.path().join(format!("block_reach_{view}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg =
            std::fs::read_to_string(out.path().join(format!("block_reach_{view}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("<polygon"),
            "{view}.svg has no shapes"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(out.path())
        .unwrap()
        .filter_map(|entry| entry.ok())
        .filter(|entry| entry.file_name().to_string_lossy().contains(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// `legible bench diffusion` on a tiny network: every side runs (tch, PyTorch, PyTorch with a
/// bf16 forward), in turn, and the batched call
/// has a block of E rows per conditioning that weighs (three at α = 0.5, two at the paper's
/// α = 1, where ε(∅) has weight zero).
#[test]
fn bench_diffusion_times_every_side_and_leaves_out_the_weightless_term() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::study_text();
    let tiny = text
        .replace("down_dims = [64, 128, 256]", "down_dims = [8, 16]")
        .replace("diffusion_steps = 100", "diffusion_steps = 4")
        // The sweep's DDIM cannot take more steps than the network has.
        .replace("ddim_steps = 10 ", "ddim_steps = 2 ");
    assert_ne!(tiny, text);
    let study = dir.path().join("tiny.toml");
    std::fs::write(&study, tiny).unwrap();
    let output = legible()
        .args([
            "--json",
            "bench",
            "diffusion",
            "--batch",
            "4",
            "--envs",
            "3",
        ])
        .args(["--repeats", "1", "--study"])
        .arg(&study)
        .output()
        .unwrap();
    let bench = common::json_of(output);
    assert_eq!(bench["network"]["down_dims"], serde_json::json!([8, 16]));
    assert_eq!(bench["diffusion_steps"], 4);
    assert!(bench["bf16_instructions"].is_array(), "{bench}");
    assert!(bench["bf16_speedup"].as_f64().unwrap() > 0.0, "{bench}");
    for side in ["tch_step", "pytorch_step", "pytorch_bf16_step"] {
        let step = &bench[side];
        let total = step["total_secs"].as_f64().unwrap();
        for phase in ["forward_secs", "backward_secs", "optimizer_secs"] {
            let secs = step[phase].as_f64().unwrap();
            assert!(secs > 0.0 && secs <= total, "{side}.{phase}: {step}");
        }
    }
    for (row, rows) in [("three_terms", 9), ("paper_alpha", 6)] {
        let chunk = &bench[row];
        assert_eq!(chunk["batched_rows"], rows, "{chunk}");
        for secs in [
            "batched_chunk_secs",
            "separate_chunk_secs",
            "pytorch_chunk_secs",
        ] {
            assert!(chunk[secs].as_f64().unwrap() > 0.0, "{row}.{secs}: {chunk}");
        }
    }
}

/// `legible evaluate`'s flags are range-checked like their study keys, before anything is
/// loaded, and the message names the flag as typed.
#[test]
fn evaluate_refuses_out_of_range_flags_naming_them() {
    let out = tempfile::tempdir().unwrap();
    let evaluate_exit = |flags: &[&str], code: i32| {
        let output = legible()
            .args([
                "evaluate",
                "studies/block_reach.toml",
                "--arm",
                "legibility-diffuser",
            ])
            .args(["--checkpoint", "/no/such/checkpoint.safetensors"])
            .args(flags)
            .arg("--out")
            .arg(out.path())
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(code), "{output:?}");
        String::from_utf8(output.stderr).unwrap()
    };
    let evaluate = |flags: &[&str]| evaluate_exit(flags, 1);
    let error = evaluate(&["--ddim-steps", "1000"]);
    assert!(
        error.contains(
            "--ddim-steps: must be 0 (DDPM) or 1 ..= training.diffusion_steps (100), got 1000"
        ),
        "{error}"
    );
    let error = evaluate(&["--seeds", "0"]);
    assert!(
        error.contains("--seeds 0: must be at least 1 episode"),
        "{error}"
    );
    let error = evaluate(&["--ddim-eta", "1.5"]);
    assert!(
        error.contains("--ddim-eta: must lie in [0, 1], got 1.5"),
        "{error}"
    );
    let error = evaluate(&["--group", "medium"]);
    assert!(
        error.contains("--group medium: this study's task has one unnamed rollout group"),
        "{error}"
    );
    // A setting's name that is not one: clap's usage error (exit 2) lists the names.
    let error = evaluate_exit(&["--null", "empty"], 2);
    assert!(
        error.contains("unknown variant `empty`, expected `training` or `raw-zeros`"),
        "{error}"
    );
    // In range, the data are next: the missing dataset beside the checkpoint is named.
    let error = evaluate(&["--ddim-steps", "100", "--seeds", "2"]);
    assert!(error.contains("/no/such/dataset.hdf5"), "{error}");
    // The tuned row on a study that tunes nothing (block reach) runs nowhere: refused first.
    let output = legible()
        .args(["evaluate", "studies/block_reach.toml"])
        .args(["--arm", "legibility-diffuser-tuned"])
        .args(["--checkpoint", "/no/such/checkpoint.safetensors", "--out"])
        .arg(out.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    let error = String::from_utf8_lossy(&output.stderr);
    assert!(
        error.contains(
            "--arm legibility-diffuser-tuned: the study sets no tuned guidance, so this arm \
             runs nowhere"
        ),
        "{error}"
    );
}

/// A dataset passed with `--dataset` is named as the user named it when it cannot be used (one
/// demo: a single Eq. 8 score, no spread to normalize by).
#[test]
fn evaluate_names_the_dataset_it_was_given() {
    let out = tempfile::tempdir().unwrap();
    let output = legible()
        .args([
            "demos",
            "studies/block_reach.toml",
            "--demos",
            "1",
            "--quiet",
            "--out",
        ])
        .arg(out.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_success(&output);
    let mine = out.path().join("mine.hdf5");
    std::fs::rename(out.path().join("dataset.hdf5"), &mine).unwrap();
    let output = legible()
        .args([
            "evaluate",
            "studies/block_reach.toml",
            "--arm",
            "diffusion-policy",
        ])
        .args([
            "--checkpoint",
            "/no/such/checkpoint.safetensors",
            "--dataset",
        ])
        .arg(&mine)
        .arg("--out")
        .arg(out.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let error = String::from_utf8(output.stderr).unwrap();
    assert!(
        error.contains(&format!(
            "{}: no spread of Eq. 8 scores among the successful demos of block_left",
            mine.display()
        )),
        "{error}"
    );
}

/// An output folder that is a file is named as such, not as the system's "File exists".
#[test]
fn an_output_folder_that_is_a_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run");
    std::fs::write(&file, "not a folder").unwrap();
    for command in [&["study", "--quick"][..], &["demos", "--demos", "1"][..]] {
        let output = legible()
            .args(command)
            .arg("studies/block_reach.toml")
            .arg("--out")
            .arg(file.join("inner"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(1), "{command:?}");
        let error = String::from_utf8(output.stderr).unwrap();
        assert!(
            error.contains(&format!("{} is a file, not a folder", file.display())),
            "{command:?}: {error}"
        );
        assert!(!error.contains("os error"), "{command:?}: {error}");
    }
}

/// A control rate that does not divide the scene's physics rate is refused before the engines
/// see it, naming the study key and the scene.
#[test]
fn a_control_rate_that_does_not_divide_the_physics_rate_names_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("study.toml");
    let text = common::study_text().replace("control_hz = 20.0", "control_hz = 7.0");
    std::fs::write(&study, text).unwrap();
    let output = legible()
        .args(["study", "--quick", "--out"])
        .arg(dir.path().join("run"))
        .arg(&study)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let error = String::from_utf8(output.stderr).unwrap();
    assert!(
        error.contains("scene.control_hz = 7 does not divide the physics rate of")
            && error.contains("block_reach.xml (500 Hz, its <option timestep>)"),
        "{error}"
    );
    assert!(!error.contains("Traceback"), "{error}");
    // A study refused before any stage finished leaves no run directory behind.
    assert!(!dir.path().join("run").exists());
}

/// Mounts a 300 kB tmpfs at `mount_point`; `false`, saying the check is skipped, where that
/// needs root and the tests do not run as root (CI does).
fn mount_small_tmpfs(mount_point: &Path) -> bool {
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=300k", "tmpfs"])
        .arg(mount_point)
        .output()
        .is_ok_and(|output| output.status.success());
    if !mounted {
        eprintln!(
            "skipped: mounting a small tmpfs needs root (CI runs as root); the full-disk \
             check did not run"
        );
    }
    mounted
}

/// Runs `command`, which writes `out/<file>` on the small tmpfs at `mount_point`, unmounts it,
/// and asserts one clear error: exit 1, `cannot write <out>/<file>: No space left on device`
/// in at most two lines (no traceback, no `Debug` dump), and no partial file left behind.
fn assert_refused_for_a_full_disk(
    command: &mut std::process::Command,
    mount_point: &Path,
    out: &Path,
    file: &str,
) {
    let output = command
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let left: Vec<_> = std::fs::read_dir(out)
        .map(|entries| entries.flatten().map(|entry| entry.file_name()).collect())
        .unwrap_or_default();
    let _ = std::process::Command::new("umount")
        .arg(mount_point)
        .status();
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    let error = String::from_utf8(output.stderr).unwrap();
    assert!(
        error.contains(&format!(
            "cannot write {}: No space left on device",
            out.join(file).display()
        )),
        "{error}"
    );
    assert!(
        error.lines().count() <= 2
            && !error.contains("Traceback")
            && !error.contains("IoError")
            && !error.contains("Os {"),
        "{error}"
    );
    assert!(
        left.iter()
            .all(|name| !name.to_string_lossy().contains("partial")),
        "{left:?}"
    );
}

/// A full disk while the demos are written is one clear error naming the dataset, and no
/// partial file left behind.
#[test]
fn a_full_disk_is_one_clear_error_and_leaves_no_partial_file() {
    let mount_point = tempfile::tempdir().unwrap();
    if !mount_small_tmpfs(mount_point.path()) {
        return;
    }
    let out = mount_point.path().join("run");
    assert_refused_for_a_full_disk(
        legible()
            .args([
                "demos",
                "studies/block_reach.toml",
                "--demos",
                "20",
                "--quiet",
                "--out",
            ])
            .arg(&out),
        mount_point.path(),
        &out,
        "dataset.hdf5",
    );
}

/// A full disk while a training writes its checkpoint is the same one line, naming the
/// checkpoint: the default network (megabytes) trained 2 steps on the shared quick run's
/// demos.
#[test]
fn a_full_disk_while_writing_a_checkpoint_is_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let mount_point = dir.path().join("disk");
    std::fs::create_dir(&mount_point).unwrap();
    if !mount_small_tmpfs(&mount_point) {
        return;
    }
    let (_, run_dir, _) = common::quick_sweep_run(&dir.path().join("shared"));
    let study = dir.path().join("two_steps.toml");
    let text = common::study_text()
        .replace("steps = 10000 ", "steps = 2 ")
        .replace("warmup_steps = 500", "warmup_steps = 1")
        .replace("validation_every = 500", "validation_every = 1")
        .replace("checkpoint_every = 1000", "checkpoint_every = 1");
    assert!(text.contains("steps = 2 ") && text.contains("checkpoint_every = 1\n"));
    std::fs::write(&study, text).unwrap();
    let out = mount_point.join("train");
    assert_refused_for_a_full_disk(
        legible()
            .args(["train", "--quiet", "--dataset"])
            .arg(run_dir.join("dataset.hdf5"))
            .arg("--out")
            .arg(&out)
            .arg(&study),
        &mount_point,
        &out,
        "checkpoint.safetensors",
    );
}

/// Count flags are at least 1, said by the flag, not clamped silently.
#[test]
fn bench_counts_of_zero_are_refused_naming_the_flag() {
    for (command, flag) in [
        (&["bench", "oracle"][..], "--repeats"),
        (&["bench", "diffusion"][..], "--batch"),
        (&["bench", "diffusion"][..], "--envs"),
    ] {
        let output = legible()
            .args(command)
            .args([flag, "0"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2), "{command:?} {flag}");
        let error = String::from_utf8(output.stderr).unwrap();
        assert!(
            error.contains(&format!("invalid value '0' for '{flag}"))
                && error.contains("must be at least 1"),
            "{error}"
        );
    }
}

/// A scene the task cannot use (#34, class 2) is refused before any stage runs, by `legible
/// study` and by `legible scene check --study`, each problem naming the object and what of it:
/// a joint MuJoCo does not limit (`range="0 0"` is its "none"), a goal outside the joint's
/// range, an object out of the arm's reach, two objects overlapping, an object that does not
/// rest on a support. The shipped kitchen passes.
#[test]
fn a_scene_the_task_cannot_use_is_refused_naming_the_object() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = std::fs::read_to_string(root.join("studies/scenes/kitchen.xml")).unwrap();
    let study = std::fs::read_to_string(root.join("studies/kitchen.toml")).unwrap();
    let hinge = r#"name="microwave_hinge" type="hinge" axis="0 0 -1" range="0 0.9""#;
    let kettle_home = "0  0.42 0.14 0.025 1 0 0 0";
    let cases: [(&str, &str, &str, &str); 6] = [
        ("shipped", "", "", "the kitchen task can use it"),
        (
            "unlimited",
            hinge,
            r#"name="microwave_hinge" type="hinge" axis="0 0 -1" range="0 0""#,
            "object microwave: its hinge joint has no range MuJoCo enforces (range 0 0",
        ),
        (
            "goal outside",
            hinge,
            r#"name="microwave_hinge" type="hinge" axis="0 0 -1" range="0 0.5""#,
            "object microwave: its goal 0.7 lies outside its hinge joint's range [0, 0.5]",
        ),
        (
            "out of reach",
            r#"<body name="bottom_burner" pos="0.36 0.0 0""#,
            r#"<body name="bottom_burner" pos="1.6 0.0 0""#,
            "object bottom_burner: geom bottom_burner_knob at (1.600, 0.000, 0.090) is out of \
             the arm's reach",
        ),
        (
            "overlapping",
            kettle_home,
            "0  0.50 -0.04 0.025 1 0 0 0",
            "object top_burner: overlaps object kettle by 30.0 mm at home",
        ),
        (
            "floating",
            kettle_home,
            "0  0.42 0.14 0.3 1 0 0 0",
            "object kettle: moves 0.2",
        ),
    ];
    for (name, from, to, expected) in cases {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("scenes")).unwrap();
        assert!(scene.contains(from), "{name}");
        let changed = if from.is_empty() {
            scene.clone()
        } else {
            scene.replacen(from, to, 1)
        };
        std::fs::write(dir.path().join("scenes/kitchen.xml"), changed).unwrap();
        let study_path = dir.path().join("kitchen.toml");
        std::fs::write(&study_path, &study).unwrap();
        let check = legible()
            .args(["scene", "check", "--configurations", "2", "--study"])
            .arg(&study_path)
            .output()
            .unwrap();
        let printed = String::from_utf8_lossy(&check.stdout);
        assert!(printed.contains(expected), "{name}: {printed}");
        assert_eq!(
            check.status.success(),
            name == "shipped",
            "{name}: {printed}"
        );
        if name == "unlimited" {
            // The study refuses it before its first stage and leaves no run directory.
            let out = dir.path().join("run");
            let run = legible()
                .args(["study", "--quick", "--quiet", "--out"])
                .arg(&out)
                .arg(&study_path)
                .output()
                .unwrap();
            let error = String::from_utf8_lossy(&run.stderr);
            assert_eq!(run.status.code(), Some(1), "{error}");
            assert!(
                error.contains("scenes/kitchen.xml: the kitchen task cannot use this scene:")
                    && error.contains(expected),
                "{error}"
            );
            assert!(!out.exists());
        }
    }
}

/// `legible report` of a path that is no run (#34, class 3) names it and the cause, and makes
/// nothing: before, it created the directory for its lock and then could not read config.toml.
#[test]
fn report_of_a_path_that_is_no_run_says_so_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none");
    let file = dir.path().join("afile");
    std::fs::write(&file, "").unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    for (path, why) in [
        (&missing, "no such directory"),
        (&file, "it is a file"),
        (
            &empty,
            "it has no config.toml (`legible study` writes one when a run starts)",
        ),
    ] {
        let output = legible().arg("report").arg(path).output().unwrap();
        let error = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{error}");
        assert!(
            error.contains(&format!("{} is not a run directory: {why}", path.display())),
            "{error}"
        );
    }
    assert!(!missing.exists());
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0);
}

/// `legible paper --quick` (slow: two quick studies and two sweeps of two settings, about two
/// minutes): both tasks, both sweeps and the combined tables, with the time of every stage;
/// run again, it reuses the trainings and evaluates no setting again.
#[test]
fn paper_runs_both_tasks_and_sweeps_and_a_rerun_reuses_them() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let studies = dir.path().join("studies");
    std::fs::create_dir(&studies).unwrap();
    std::os::unix::fs::symlink(root.join("studies/scenes"), studies.join("scenes")).unwrap();
    for file in ["block_reach.toml", "kitchen.toml"] {
        let text = std::fs::read_to_string(root.join("studies").join(file)).unwrap();
        let mut study: toml::Table = toml::from_str(&text).unwrap();
        let sweep = study["sweep"].as_table_mut().unwrap();
        for (key, value) in [
            ("w", toml::Value::from(vec![0.0, 1.0])),
            ("gamma", vec![1.0].into()),
            ("vary", vec!["gamma"].into()),
            ("seeds", 2.into()),
            ("ddpm_reference", false.into()),
        ] {
            sweep.insert(key.into(), value);
        }
        std::fs::write(studies.join(file), toml::to_string(&study).unwrap()).unwrap();
    }
    let paper = || {
        let output = legible()
            .args(["paper", "--quick", "--json", "--studies"])
            .arg(&studies)
            .current_dir(dir.path())
            .output()
            .unwrap();
        common::json_of(output)
    };
    let stages = |report: &serde_json::Value, task: &str| -> Vec<(String, bool)> {
        report["seconds_per_stage"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|stage| stage["task"] == task)
            .map(|stage| {
                let name = stage["stage"].as_str().unwrap().to_string();
                (name, stage["reused"].as_bool().unwrap())
            })
            .collect()
    };
    let first = paper();
    for (task, run) in [("block reach", "block_reach"), ("kitchen", "kitchen")] {
        let run = dir.path().join("runs").join(run).join("quick");
        assert!(run.join("results.json").is_file(), "{first}");
        assert!(run.join("sweep/sweep.json").is_file(), "{first}");
        let stages = stages(&first, task);
        assert!(
            stages.contains(&("train".into(), false)),
            "{task}: {stages:?}"
        );
        assert!(
            stages.contains(&("sweep (2 of 2 settings now)".into(), false)),
            "{task}: {stages:?}"
        );
    }
    let combined = dir.path().join("runs/combined/tables");
    assert!(
        std::fs::read_dir(&combined).unwrap().count() > 0,
        "no combined tables in {}",
        combined.display()
    );
    assert_eq!(stages(&first, "both"), [("report".to_string(), false)]);

    let again = paper();
    for task in ["block reach", "kitchen"] {
        let stages = stages(&again, task);
        assert!(
            stages.contains(&("train".into(), true)),
            "{task}: {stages:?}"
        );
        assert!(
            stages.contains(&("sweep (0 of 2 settings now)".into(), true)),
            "{task}: {stages:?}"
        );
    }
}
