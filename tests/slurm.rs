//! The shipped `studies/slurm/sweep.sbatch` on a real one-node SLURM (slow: about 90 s on
//! 2 cores, 70 s of it the quick study and the unsharded sweep before any job; the cluster
//! starts in about 2 s, during the training):
//! `studies/slurm/local_cluster.sh` starts munged, slurmctld and slurmd of their own, the
//! script is submitted unchanged as a job array, one task is cancelled mid-way and resumes
//! when submitted again, and the shards merge to the bytes of the unsharded sweep.
//!
//! As root, `local_cluster.sh` installs SLURM and munge with apt-get when they are missing
//! (as on a fresh CI machine); without root and without SLURM it exits 77 and this test says
//! that it skipped, and why, and passes.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::{assert_success, json_of, quick_sweep_run, run};

/// `local_cluster.sh`'s exit status when SLURM cannot be had.
const UNAVAILABLE: i32 = 77;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `local_cluster.sh run -- sh -c 'echo "$SLURM_CONF"; exec cat'`: the cluster is up while
/// the `cat` reads the pipe this test holds; dropping it (at the end, on a panic, or when this
/// process dies) ends the `cat`, and the script's EXIT trap tears the cluster down.
struct Cluster {
    child: Child,
    log: PathBuf,
}

impl Cluster {
    fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        drop(self.child.stdin.take());
        let _ = self.child.wait();
    }
}

/// Starts the cluster; the receiver gets `SLURM_CONF` once the node is idle, or `None` when
/// the script ended first.
fn start_cluster(dir: &Path) -> (Cluster, mpsc::Receiver<Option<String>>) {
    let log = dir.join("local_cluster.log");
    let mut child = Command::new(repo().join("studies/slurm/local_cluster.sh"))
        .args([
            "run",
            "--",
            "sh",
            "-c",
            "echo \"$SLURM_CONF\"; exec cat >/dev/null",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .expect("studies/slurm/local_cluster.sh runs");
    let stdout = child.stdout.take().unwrap();
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let mut reader = BufReader::new(stdout);
        let conf = match reader.read_line(&mut line) {
            Ok(n) if n > 0 => Some(line.trim_end().to_owned()),
            _ => None,
        };
        let _ = send.send(conf);
        // Holds the pipe open (the script writes nothing more to it).
        let _ = std::io::copy(&mut reader, &mut std::io::sink());
    });
    (Cluster { child, log }, receive)
}

/// A SLURM client command against the cluster of `conf`.
fn slurm(conf: &str, program: &str) -> Command {
    let mut command = Command::new(program);
    command.env("SLURM_CONF", conf).current_dir(repo());
    command
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Waits (at most `limit`) until `done` holds.
fn wait_until(limit: Duration, what: &str, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < limit, "{what}: not within {limit:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The finished point files (`rollouts/<id>.jsonl`) of a shard directory, by name.
fn point_files(shard: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(shard.join("rollouts"))
        .map(|entries| {
            entries
                .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
                // Not a `.<id>.partial.jsonl` being written.
                .filter(|name| name.ends_with(".jsonl") && !name.starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

fn manifest(shard: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(shard.join("manifest.json")).unwrap()).unwrap()
}

/// The `evaluated` point ids a task's `legible sweep --json` printed into its log.
fn evaluated(log: &Path) -> Vec<String> {
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(log).unwrap()).unwrap();
    report["evaluated"]
        .as_array()
        .unwrap()
        .iter()
        .map(|id| id.as_str().unwrap().to_owned())
        .collect()
}

#[test]
fn the_shipped_sbatch_array_resumes_a_cancelled_task_and_merges_to_the_whole_sweep() {
    let start = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let (cluster, ready) = start_cluster(dir.path());
    // The script exits at once when SLURM cannot be had; otherwise the cluster comes up (in
    // about 2 s, longer with an apt-get install) while the study trains.
    let early = ready.recv_timeout(Duration::from_millis(500));
    if matches!(early, Ok(None)) {
        let mut cluster = cluster;
        let status = cluster.child.wait().unwrap();
        let log = cluster.log();
        if status.code() == Some(UNAVAILABLE) {
            eprintln!("SKIPPED: no SLURM to test studies/slurm/sweep.sbatch on: {log}");
            return;
        }
        panic!("studies/slurm/local_cluster.sh failed ({status}):\n{log}");
    }

    let (study, run_dir, _) = quick_sweep_run(dir.path());
    let whole_json = std::fs::read(run_dir.join("sweep/sweep.json")).unwrap();
    eprintln!(
        "{:>5.1} s  quick study and unsharded sweep done",
        start.elapsed().as_secs_f64()
    );

    let conf = match early {
        Ok(conf) => conf,
        Err(_) => ready
            .recv_timeout(Duration::from_secs(600))
            .expect("local_cluster.sh starts within 10 minutes"),
    };
    let Some(conf) = conf else {
        panic!(
            "studies/slurm/local_cluster.sh ended before the cluster was up:\n{}",
            cluster.log()
        );
    };
    eprintln!(
        "{:>5.1} s  cluster up: SLURM_CONF={conf}",
        start.elapsed().as_secs_f64()
    );

    let script = repo().join("studies/slurm/sweep.sbatch");
    let logs = dir.path().join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    let export = format!(
        "--export=ALL,LEGIBLE_REPO={},LEGIBLE_RUN={},LEGIBLE_STUDY={},LEGIBLE_SWEEP_ARGS=--quick --json",
        repo().display(),
        run_dir.display(),
        study.display()
    );
    assert_eq!(
        export.matches(',').count(),
        4,
        "no commas in the paths: {export}"
    );
    let shard = |i: usize| run_dir.join(format!("sweep/shard-{i}-of-2"));

    // Task 0 of 2 alone, cancelled once it has finished a grid point.
    let submitted = slurm(&conf, "sbatch")
        .args(["--parsable", "--array=0"])
        .arg(format!("--output={}/cancelled-%a.out", logs.display()))
        .arg(format!("--error={}/cancelled-%a.err", logs.display()))
        .arg(format!("{export},LEGIBLE_SHARDS=2"))
        .arg(&script)
        .output()
        .unwrap();
    assert_success(&submitted);
    let job = text(&submitted.stdout).trim().to_owned();
    eprintln!(
        "{:>5.1} s  submitted job {job}: task 0 of 2, to be cancelled",
        start.elapsed().as_secs_f64()
    );
    wait_until(Duration::from_secs(180), "a point of shard 0/2", || {
        !point_files(&shard(0)).is_empty()
    });
    assert_success(&slurm(&conf, "scancel").arg(&job).output().unwrap());
    wait_until(Duration::from_secs(60), "the cancelled job ending", || {
        let queue = slurm(&conf, "squeue")
            .args(["-h", "-o", "%i", "-j", &job])
            .output()
            .unwrap();
        text(&queue.stdout).trim().is_empty()
    });
    let kept = point_files(&shard(0));
    let points = manifest(&shard(0))["points"].as_array().unwrap().len();
    assert_eq!(points, 2, "shard 0/2 of 4 points");
    assert!(
        kept.len() < points,
        "the task finished before scancel took effect: {kept:?}"
    );
    let cancelled_log = std::fs::read_to_string(logs.join("cancelled-0.err")).unwrap();
    assert!(cancelled_log.contains("CANCELLED"), "{cancelled_log}");
    let kept_bytes: Vec<(Vec<u8>, std::time::SystemTime)> = kept
        .iter()
        .map(|name| {
            let path = shard(0).join("rollouts").join(name);
            (
                std::fs::read(&path).unwrap(),
                std::fs::metadata(&path).unwrap().modified().unwrap(),
            )
        })
        .collect();
    eprintln!(
        "{:>5.1} s  cancelled job {job} with {} of {points} points of shard 0/2 done: {kept:?}",
        start.elapsed().as_secs_f64(),
        kept.len()
    );

    // The whole array, one task at a time: task 0 resumes, task 1 runs.
    let waited = slurm(&conf, "timeout")
        .args(["300", "sbatch", "--wait", "--parsable", "--array=0-1%1"])
        .arg(format!("--output={}/%a.out", logs.display()))
        .arg(format!("--error={}/%a.err", logs.display()))
        .arg(&export)
        .arg(&script)
        .output()
        .unwrap();
    let array = text(&waited.stdout).trim().to_owned();
    let task_logs: String = (0..2)
        .map(|i| {
            let err = std::fs::read_to_string(logs.join(format!("{i}.err"))).unwrap_or_default();
            format!("task {i}: {err}")
        })
        .collect();
    assert!(
        waited.status.success(),
        "sbatch --wait: {}\n{}\n{task_logs}",
        waited.status,
        text(&waited.stderr)
    );
    for i in 0..2 {
        let err = std::fs::read_to_string(logs.join(format!("{i}.err"))).unwrap();
        assert!(err.contains(&format!("shard {i}/2")), "{err}");
        let manifest = manifest(&shard(i));
        assert_eq!(manifest["shard"]["index"], i);
        assert_eq!(manifest["shard"]["count"], 2);
        assert_eq!(point_files(&shard(i)).len(), 2, "shard {i}/2 complete");
    }
    let resumed = evaluated(&logs.join("0.out"));
    assert_eq!(
        resumed.len(),
        points - kept.len(),
        "{resumed:?} after {kept:?}"
    );
    for (name, (bytes, modified)) in kept.iter().zip(&kept_bytes) {
        assert!(!resumed.contains(&name.trim_end_matches(".jsonl").to_owned()));
        let path = shard(0).join("rollouts").join(name);
        assert_eq!(&std::fs::read(&path).unwrap(), bytes, "{name} rewritten");
        assert_eq!(
            &std::fs::metadata(&path).unwrap().modified().unwrap(),
            modified
        );
    }
    assert_eq!(evaluated(&logs.join("1.out")).len(), 2);
    eprintln!(
        "{:>5.1} s  sbatch --wait --array=0-1%1: job {array} exit 0, both tasks done; task 0 \
         resumed with {resumed:?}",
        start.elapsed().as_secs_f64()
    );
    drop(cluster);
    eprintln!("{:>5.1} s  cluster stopped", start.elapsed().as_secs_f64());

    let merged = dir.path().join("merged");
    json_of(run(
        &["report", "--json", "--out"],
        &[&merged, &shard(0), &shard(1)],
    ));
    assert!(
        std::fs::read(merged.join("sweep.json")).unwrap() == whole_json,
        "the merged shards' sweep.json differs from the unsharded sweep's"
    );
    eprintln!(
        "{:>5.1} s  merged shards: sweep.json byte-identical to the unsharded sweep's \
         ({} bytes)",
        start.elapsed().as_secs_f64(),
        whole_json.len()
    );
}
