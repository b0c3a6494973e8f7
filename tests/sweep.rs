//! `legible sweep` on a quick study (slow-ish: about a minute): sharded and whole sweeps merge
//! to the same bytes, bad shard sets are errors that name the shard, a finished shard is
//! reused; and `legible evaluate` reproduces the study's own rollouts of an arm.

mod common;

use std::path::Path;
use std::process::Output;

use common::{episodes, json_of, legible, quick_sweep_run, run};

fn error(output: Output) -> String {
    assert!(!output.status.success(), "expected a failure");
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// `legible sweep --quick --shard SPEC --run RUN --out OUT STUDY` (with `--json`).
fn sweep_shard(study: &Path, run_dir: &Path, spec: &str, out: &Path) -> Output {
    legible()
        .args(["sweep", "--quick", "--json", "--shard", spec, "--run"])
        .arg(run_dir)
        .arg("--out")
        .arg(out)
        .arg(study)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn shards_merge_to_the_whole_sweep_and_bad_shard_sets_are_named() {
    let dir = tempfile::tempdir().unwrap();
    // The quick study and the whole grid in one shard, merged at once into <run>/sweep.
    let (study, run_dir, whole) = quick_sweep_run(dir.path());
    assert_eq!(whole["evaluated"].as_array().unwrap().len(), 4, "{whole}");
    let merged = run_dir.join("sweep");
    let whole_json = std::fs::read(merged.join("sweep.json")).unwrap();
    for file in [
        "figures/fig5_alpha_legibility.png",
        "figures/fig6_alpha_success.svg",
        "figures/fig7_gamma_legibility.png",
        "figures/fig8_gamma_success.svg",
        "tables/table3_tuned.md",
        "tables/table3_tuned.tex",
    ] {
        assert!(merged.join(file).is_file(), "{file} missing");
    }
    let results: serde_json::Value = serde_json::from_slice(&whole_json).unwrap();
    let points = results["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    assert!(points.iter().all(|p| p["n"] == 4));
    assert_eq!(results["diffusion_policy"], 0, "the first w = 0 point");

    // Two shards, each in a directory of its own, merged elsewhere: the same bytes.
    let shards = dir.path().join("shards");
    let shard = |i: usize| shards.join(format!("shard-{i}-of-2"));
    for i in 0..2 {
        let report = json_of(sweep_shard(&study, &run_dir, &format!("{i}/2"), &shard(i)));
        assert_eq!(report["evaluated"].as_array().unwrap().len(), 2, "{report}");
        assert!(
            report["results"].is_null(),
            "a slice is not merged on its own"
        );
    }
    let out = dir.path().join("merged");
    json_of(run(
        &["report", "--json", "--out"],
        &[&out, &shard(1), &shard(0)],
    ));
    assert_eq!(std::fs::read(out.join("sweep.json")).unwrap(), whole_json);

    // A finished shard run again evaluates nothing.
    let again = json_of(sweep_shard(&study, &run_dir, "0/2", &shard(0)));
    assert!(again["evaluated"].as_array().unwrap().is_empty(), "{again}");
    // ... and a shard directory of another slice is refused.
    let other = error(sweep_shard(&study, &run_dir, "1/2", &shard(0)));
    assert!(other.contains("another sweep"), "{other}");

    // `legible replay` of a shard says what it is, not "no rollouts".
    let page = dir.path().join("page.html");
    let replayed = error(run(
        &["replay", "--out", &page.display().to_string()],
        &[&shard(0)],
    ));
    assert!(
        replayed.contains("is not a study's run: its rollouts/ holds w")
            && replayed.contains("no stage of its study writes"),
        "{replayed}"
    );

    // Missing, duplicated and mismatched shards.
    let missing = error(run(&["report"], &[&shard(0)]));
    assert!(missing.contains("shard 1/2 is missing"), "{missing}");
    let twice = error(run(&["report"], &[&shard(0), &shard(0), &shard(1)]));
    assert!(twice.contains("shard 0/2 is given twice"), "{twice}");
    let mixed = error(run(
        &["report"],
        &[&run_dir.join("sweep/shard-0-of-1"), &shard(1)],
    ));
    assert!(
        mixed.contains("shard-1-of-2") && mixed.contains("shard count"),
        "{mixed}"
    );
    let forged = dir.path().join("forged");
    std::fs::create_dir_all(forged.join("rollouts")).unwrap();
    for entry in std::fs::read_dir(shard(1).join("rollouts")).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(
            entry.path(),
            forged.join("rollouts").join(entry.file_name()),
        )
        .unwrap();
    }
    std::fs::copy(shard(1).join("config.toml"), forged.join("config.toml")).unwrap();
    let manifest = std::fs::read_to_string(shard(1).join("manifest.json")).unwrap();
    let mut manifest: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    manifest["checkpoint_sha256"] = "0".repeat(64).into();
    std::fs::write(forged.join("manifest.json"), manifest.to_string()).unwrap();
    let other_checkpoint = error(run(&["report"], &[&shard(0), &forged]));
    assert!(
        other_checkpoint.contains("forged") && other_checkpoint.contains("checkpoint"),
        "{other_checkpoint}"
    );
    let first_file = std::fs::read_dir(forged.join("rollouts"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::fs::remove_file(&first_file).unwrap();
    std::fs::write(forged.join("manifest.json"), {
        let mut m = manifest.clone();
        m["checkpoint_sha256"] = serde_json::from_str::<serde_json::Value>(
            &std::fs::read_to_string(shard(0).join("manifest.json")).unwrap(),
        )
        .unwrap()["checkpoint_sha256"]
            .clone();
        m.to_string()
    })
    .unwrap();
    let incomplete = error(run(&["report"], &[&shard(0), &forged]));
    assert!(
        incomplete.contains(
            &first_file
                .file_name()
                .unwrap()
                .to_string_lossy()
                .to_string()
        ) && incomplete.contains("missing"),
        "{incomplete}"
    );
    let not_a_shard = error(run(&["report"], &[&shard(0), dir.path()]));
    assert!(not_a_shard.contains("not a sweep shard"), "{not_a_shard}");

    // `legible evaluate` of the study's checkpoint reproduces the study's own rollouts of the
    // arm on the same seeds (each episode has its own generator).
    let evaluated = dir.path().join("evaluated");
    let checkpoint = run_dir.join("checkpoint.safetensors");
    let output = legible()
        .args([
            "evaluate",
            "--json",
            "--arm",
            "diffusion-policy",
            "--seeds",
            "4",
        ])
        .args(["--ddim-steps", "10", "--checkpoint"])
        .arg(&checkpoint)
        .arg("--out")
        .arg(&evaluated)
        .arg(&study)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    // The quick profile's network is not the study file's: said, and sampled as trained.
    let notice = String::from_utf8_lossy(&output.stderr).to_string();
    assert!(
        notice.contains("was trained with other settings")
            && notice.contains("training.down_dims: [16,32,64] ≠ [64,128,256]"),
        "{notice}"
    );
    let report = json_of(output);
    assert_eq!(report["n"], 4, "{report}");
    let ours = episodes(&evaluated.join("rollouts/diffusion-policy.jsonl"));
    let study_own = episodes(&run_dir.join("rollouts/diffusion-policy.jsonl"));
    assert_eq!(ours.len(), 4);
    for (a, b) in ours.iter().zip(&study_own) {
        assert_eq!(
            (a.seed, &a.target, a.success),
            (b.seed, &b.target, b.success)
        );
        assert!((a.legibility_raw - b.legibility_raw).abs() < 1e-9);
    }
    // So do the baselines from their own checkpoints, byte for byte, with the run's settings
    // (its config.toml: IBC's inference keys are the study's, not the checkpoint's).
    for arm in ["ibc", "c-bet"] {
        let output = legible()
            .args(["evaluate", "--json", "--arm", arm, "--checkpoint"])
            .arg(run_dir.join(format!("checkpoint-{arm}.safetensors")))
            .arg("--out")
            .arg(&evaluated)
            .arg(run_dir.join("config.toml"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert_eq!(json_of(output)["n"], 4);
        let file = format!("rollouts/{arm}.jsonl");
        assert!(
            std::fs::read(evaluated.join(&file)).unwrap()
                == std::fs::read(run_dir.join(&file)).unwrap(),
            "{arm}: not the study's rollouts, byte for byte"
        );
    }
    let unguided = legible()
        .args(["evaluate", "--arm", "ibc", "--w", "3", "--checkpoint"])
        .arg(run_dir.join("checkpoint-ibc.safetensors"))
        .arg("--out")
        .arg(&evaluated)
        .arg(&study)
        .output()
        .unwrap();
    assert!(error(unguided).contains("not a diffusion arm"));
    let refused = legible()
        .args([
            "evaluate",
            "--arm",
            "diffusion-policy",
            "--w",
            "3",
            "--checkpoint",
        ])
        .arg(&checkpoint)
        .arg("--out")
        .arg(&evaluated)
        .arg(&study)
        .output()
        .unwrap();
    assert!(error(refused).contains("w = 0"));
}
