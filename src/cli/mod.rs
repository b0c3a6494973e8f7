//! The command line: parses arguments and calls the library; nothing here computes.

mod bench;
mod demos;
mod doctor;
mod evaluate;
mod paper;
mod plan;
mod replay;
mod scene;
mod study;
mod sweep;
mod train;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// legible: planning versus learning for legible robot motion.
#[derive(Debug, Parser)]
#[command(version, about)]
pub struct Cli {
    /// Print machine-readable JSON instead of text.
    #[arg(long, global = true)]
    pub json: bool,
    /// No progress (bars on a terminal, plain lines in a log).
    #[arg(long, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// Whether the command may put a network on a device, so that its process needs
    /// libtorch's CUDA backend loaded before it starts (`engine::torch::load_cuda`): the ones
    /// that train or roll out a learned arm (`training.device` `auto` or `cuda` may be a GPU),
    /// and `doctor`, which reports the backend. The others (`scene`, `plan`, `demos`, `report`,
    /// `replay`, `export`, `bench oracle`, `--help`) only ever touch the CPU, and spare the
    /// 370 MB the CUDA libraries map.
    pub fn may_use_a_gpu(&self) -> bool {
        matches!(
            self.command,
            Command::Doctor { .. }
                | Command::Study { .. }
                | Command::Paper { .. }
                | Command::Evaluate { .. }
                | Command::Sweep { .. }
                | Command::Train { .. }
                | Command::Bench(BenchCommand::Diffusion { .. } | BenchCommand::Training { .. })
        )
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Python, libpython, libtorch and libtorch_cuda as loaded, drake / mujoco / torch
    /// versions, whether each engine loads, the CUDA devices and the threading in force; with
    /// STUDY, the device its learned arms would use (exit 1 if it asks for CUDA and has none).
    Doctor { study: Option<PathBuf> },
    /// Run a whole study: demos, oracle plans, rollouts of every arm over the same seeds,
    /// statistics, figures and tables, in one run directory (reused where still valid).
    Study {
        #[arg(default_value = crate::defaults::STUDY)]
        study: PathBuf,
        /// The run directory (default runs/<study>/full, or runs/<study>/quick).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Smoke profile: a few demos, a few seeds.
        #[arg(long)]
        quick: bool,
    },
    /// The whole paper (`make paper`): both tasks' studies (studies/block_reach.toml,
    /// studies/kitchen.toml), both ablation sweeps, then the sweeps' and the combined report,
    /// published into figures/ and paper/; at the end the time of every stage and the pages to
    /// open. Run from the repository's root; a rerun after a kill continues.
    Paper {
        /// The folder of the two study files, block_reach.toml and kitchen.toml.
        #[arg(long, default_value = "studies")]
        studies: PathBuf,
        /// Smoke profile of every step (runs/<study>/quick); publishes nothing.
        #[arg(long)]
        quick: bool,
    },
    /// Redo a run's statistics, figures and tables from its files; --publish copies the figures
    /// to figures/ and regenerates paper/README.md (a kitchen run: figures/kitchen/ and
    /// paper/kitchen.md). Given a block-reach run and a kitchen run, each is redone and the
    /// combined Tables I and II of both tasks are written to --out/tables (default
    /// runs/combined; with --publish, paper/tables). Given sweep shard directories instead, merge
    /// them (they must cover the grid exactly once): sweep.json, Fig. 5-8, Table III; --publish
    /// regenerates paper/ablations.md.
    Report {
        #[arg(required = true, num_args = 1..)]
        runs: Vec<PathBuf>,
        #[arg(long)]
        publish: bool,
        /// Where merged shards go (default: the folder holding the first shard directory).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Evaluate a learned arm from a checkpoint over the study's episodes, each rollout group
    /// (the kitchen: each difficulty, with its own guidance) into DIR/rollouts/[<group>/]<arm>.jsonl,
    /// one episode a line.
    Evaluate {
        study: PathBuf,
        #[arg(long)]
        checkpoint: PathBuf,
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(crate::arms::learned_arms()))]
        arm: String,
        /// w_0 (default: the study's guidance.w; the kitchen: each difficulty's).
        #[arg(long)]
        w: Option<f64>,
        /// α (default: the study's guidance.alpha).
        #[arg(long)]
        alpha: Option<f64>,
        /// γ (default: the study's guidance.gamma).
        #[arg(long)]
        gamma: Option<f64>,
        /// DDIM steps, 0 for DDPM (default: the study's guidance.ddim_steps).
        #[arg(long)]
        ddim_steps: Option<usize>,
        /// DDIM's η in [0, 1] (default: the study's guidance.ddim_eta).
        #[arg(long)]
        ddim_eta: Option<f64>,
        /// DDIM's x̂₀ clipping (default: the study's guidance.ddim_clip).
        #[arg(long, value_parser = kebab_value::<crate::diffusion::DdimClip>)]
        ddim_clip: Option<crate::diffusion::DdimClip>,
        /// The goal of ε(∅) (default: the study's guidance.null).
        #[arg(long, value_parser = kebab_value::<crate::diffusion::NullGoal>)]
        null: Option<crate::diffusion::NullGoal>,
        /// Only this rollout group (the kitchen: a difficulty); repeat for several.
        #[arg(long = "group")]
        groups: Vec<String>,
        /// Episodes (default: the study's evaluation.seeds).
        #[arg(long)]
        seeds: Option<usize>,
        /// The training dataset, for Eq. 8's normalization (default: dataset.hdf5 beside the
        /// checkpoint, as a study's run directory has it).
        #[arg(long)]
        dataset: Option<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Evaluate Legibility Diffuser over the study's [sweep] grid of w, α, γ with the study's
    /// trained checkpoint; --shard i/n runs one slice (merge with `legible report`).
    Sweep {
        #[arg(default_value = crate::defaults::STUDY)]
        study: PathBuf,
        /// The study's run directory (default runs/<study>/full, or .../quick).
        #[arg(long)]
        run: Option<PathBuf>,
        /// The sweep of the study's --quick profile.
        #[arg(long)]
        quick: bool,
        /// The i-th (0-based) of n disjoint slices of the grid.
        #[arg(long, default_value = "0/1")]
        shard: crate::sweep::Shard,
        /// The shard directory (default <run>/sweep/shard-<i>-of-<n>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Plan the most legible reach of STUDY's scene to one block: DIR/plan.json, DIR/plan.png|svg,
    /// and the plan executed once in MuJoCo, DIR/rollouts/oracle.jsonl.
    Plan {
        study: PathBuf,
        /// The target: its body name, or that name without a `block_` prefix.
        #[arg(long)]
        target: String,
        #[arg(long)]
        out: PathBuf,
    },
    /// Train a learned method of STUDY on a robomimic-layout dataset: the goal-conditioned
    /// diffusion policy into DIR/checkpoint.safetensors (weights, EMA, normalizer, settings,
    /// training state), IBC or C-BeT into DIR/checkpoint-<method>.safetensors.
    Train {
        study: PathBuf,
        #[arg(long)]
        dataset: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// The method: the diffusion network of [training] (both diffusion arms), or the
        /// baseline of [ibc] or [c_bet].
        #[arg(long, default_value = "diffusion", value_parser = clap::builder::PossibleValuesParser::new(crate::policy::method_names()))]
        method: String,
        /// Continue the run in DIR from its last checkpoint (after an interruption).
        #[arg(long)]
        resume: bool,
    },
    /// Replay a run's rollouts in 3-D: the scene and the robot in Drake's Meshcat, the chosen
    /// rollouts side by side and animated (target green, other goal red, end-effector trace),
    /// written as one self-contained HTML page (about 2.5 MB; opens offline).
    Replay {
        /// A study's run directory.
        run: PathBuf,
        /// The arm (default: every arm of the run).
        #[arg(long)]
        arm: Option<String>,
        /// Seeds, comma-separated (default: each arm's first).
        #[arg(long, value_delimiter = ',')]
        seeds: Vec<u64>,
        /// The rollout group, where the run's task has several (the kitchen: a difficulty).
        #[arg(long)]
        group: Option<String>,
        /// The page to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write a run's rollout (--arm, --seed) or oracle plan (--plan TARGET) as a time-stamped
    /// joint trajectory: CSV of time_s, joint1_rad..joint7_rad, gripper_opening_m.
    Export {
        /// A study's run directory.
        run: PathBuf,
        /// The arm of the rollout (with --seed).
        #[arg(long, requires = "seed", conflicts_with = "plan")]
        arm: Option<String>,
        /// The seed of the rollout (with --arm).
        #[arg(long, requires = "arm")]
        seed: Option<u64>,
        /// The rollout's group, where the run's task has several (the kitchen: a difficulty).
        #[arg(long, requires = "arm")]
        group: Option<String>,
        /// The oracle's plan to this target: block reach, a block's body name or that name
        /// without `block_`; the kitchen, a difficulty (its reach to o*).
        #[arg(long, required_unless_present = "arm")]
        plan: Option<String>,
        /// The CSV to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run peers side by side on the same problem and print medians and ratios.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Check or draw a scene file.
    #[command(subcommand)]
    Scene(SceneCommand),
    /// Record the scripted demonstrations of STUDY in MuJoCo: DIR/dataset.hdf5 (robomimic
    /// layout) and DIR/figures/dataset.png|svg, with a summary.
    Demos {
        study: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Successful demos to keep (default: the study's `demos.count`).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        demos: Option<u64>,
        /// Seed of the demonstrator (default: the study's `demos.seed`).
        #[arg(long)]
        seed: Option<u64>,
    },
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// A training step of STUDY's network in tch against PyTorch, and a guided chunk (α = 0.5
    /// and the paper's α = 1) in one batched call against three separate calls per step, in
    /// this crate and in PyTorch; the sides take turns.
    Diffusion {
        #[arg(long, default_value = crate::defaults::STUDY)]
        study: PathBuf,
        #[arg(long, default_value_t = 256, value_parser = at_least_one)]
        batch: usize,
        /// Environments of the guided chunk.
        #[arg(long, default_value_t = 50, value_parser = at_least_one)]
        envs: usize,
        /// Timed runs of each; the median is reported.
        #[arg(long, default_value_t = 5, value_parser = at_least_one)]
        repeats: usize,
    },
    /// Training schedules of STUDY's network raced on one dataset, taking turns step by step:
    /// each run's validation loss against its training time, when it reaches the first
    /// schedule's final validation loss, and where a step's time goes.
    Training {
        #[arg(long, default_value = crate::defaults::STUDY)]
        study: PathBuf,
        /// The demonstrations, e.g. a run's dataset.hdf5.
        #[arg(long)]
        dataset: PathBuf,
        /// STEPS:LEARNING_RATE[:BATCH], repeated; the first is the reference (default: the
        /// schedule the default study had before, 20000:1e-4, then STUDY's own).
        #[arg(long = "schedule")]
        schedules: Vec<String>,
        /// Also write DIR/training_race.json and the curves, DIR/training_race.png|svg.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The oracle's problem solved by Drake's NLP solvers (SNOPT and IPOPT), each capped in
    /// wall time, by the oracle with OSQP and by the oracle with Clarabel.
    Oracle {
        #[arg(long, default_value = crate::defaults::SCENE)]
        scene: PathBuf,
        /// The target: its body name, or that name without a `block_` prefix.
        #[arg(long, default_value = "left")]
        target: String,
        /// Runs of each method; the median time is reported.
        #[arg(long, default_value_t = 3, value_parser = at_least_one)]
        repeats: usize,
        /// T, the trajectory's steps (default: the oracle's).
        #[arg(long)]
        waypoints: Option<usize>,
        /// Wall-time cap of each Drake solve (s): a capped one reports "> cap" and the best
        /// feasible legibility it had reached.
        #[arg(long, default_value_t = 300.0, value_parser = positive_seconds)]
        cap_s: f64,
    },
}

#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// Load FILE in Drake and MuJoCo and compare end-effector position and Jacobian at random
    /// configurations, every object geom along its joint, and the arm's signed distances to the
    /// static scene (pairs within 0.1 m); fetch and link the scene's meshes first if it names
    /// their source (Franka Kitchen's); with --study, also check that the study's task can use
    /// the scene (its objects' joint ranges and goals, the arm's reach, overlaps, objects at
    /// rest); exit 1 if the engines differ by more than the tolerance or the task cannot use it.
    Check {
        /// The scene (default: the one --study names).
        #[arg(required_unless_present = "study")]
        file: Option<PathBuf>,
        /// The study whose task the scene must hold (its objects, their handles and goals).
        #[arg(long)]
        study: Option<PathBuf>,
        #[arg(long, default_value_t = 100)]
        configurations: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(long, default_value_t = 1e-9)]
        tolerance: f64,
    },
    /// Draw FILE from above and from the side, arm at its home pose, as PNG and SVG in DIR.
    Show {
        file: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
}

/// A duration flag: a positive number of seconds.
fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(seconds) if seconds > 0.0 && seconds.is_finite() => Ok(seconds),
        Ok(_) => Err("must be a positive number of seconds".into()),
        Err(error) => Err(error.to_string()),
    }
}

/// A count flag: a whole number of at least 1.
fn at_least_one(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(count) => Ok(count),
        Err(error) => Err(error.to_string()),
    }
}

/// A setting flag spelt as in a study file (`raw-zeros`, `rederived-epsilon`).
fn kebab_value<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    use serde::de::IntoDeserializer;
    let text: serde::de::value::StrDeserializer<'_, serde::de::value::Error> =
        text.into_deserializer();
    T::deserialize(text).map_err(|error| error.to_string())
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Doctor { study } => doctor::run(study.as_deref(), cli.json),
        Command::Scene(SceneCommand::Check {
            file,
            study,
            configurations,
            seed,
            tolerance,
        }) => scene::check(
            file.as_deref(),
            study.as_deref(),
            configurations,
            seed,
            tolerance,
            cli.json,
        ),
        Command::Scene(SceneCommand::Show { file, out }) => scene::show(&file, &out, cli.json),
        Command::Study { study, out, quick } => study::run(&study, out, quick, cli.quiet, cli.json),
        Command::Paper { studies, quick } => paper::run(&studies, quick, cli.quiet, cli.json),
        Command::Report { runs, publish, out } => {
            if runs[0].join("manifest.json").exists() {
                sweep::report(&runs, out, publish, cli.json)
            } else if runs.len() > 1 {
                study::report_runs(&runs, out, publish, cli.json)
            } else if out.is_some() {
                anyhow::bail!(
                    "{} is a study run: --out is for several runs' combined tables or merged \
                     sweep shards",
                    runs[0].display()
                )
            } else {
                study::report(&runs[0], publish, cli.json)
            }
        }
        Command::Evaluate {
            study,
            checkpoint,
            arm,
            w,
            alpha,
            gamma,
            ddim_steps,
            ddim_eta,
            ddim_clip,
            null,
            groups,
            seeds,
            dataset,
            out,
        } => evaluate::run(
            &crate::study::evaluate::EvaluateRequest {
                study: &study,
                checkpoint: &checkpoint,
                dataset,
                arm: &arm,
                flags: evaluate::GuidanceFlags {
                    w,
                    alpha,
                    gamma,
                    ddim_steps,
                    ddim_eta,
                    ddim_clip,
                    null,
                },
                groups: &groups,
                seeds,
                out: &out,
            },
            cli.quiet,
            cli.json,
        ),
        Command::Sweep {
            study,
            run,
            quick,
            shard,
            out,
        } => sweep::run(&study, run, quick, shard, out, cli.quiet, cli.json),
        Command::Replay {
            run,
            arm,
            seeds,
            group,
            out,
        } => replay::replay(
            &run,
            arm.as_deref(),
            &seeds,
            group.as_deref(),
            &out,
            cli.json,
        ),
        Command::Export {
            run,
            arm,
            seed,
            group,
            plan,
            out,
        } => {
            let what = match (&arm, seed, &plan) {
                (Some(arm), Some(seed), _) => replay::Exported::Rollout {
                    arm,
                    seed,
                    group: group.as_deref(),
                },
                (_, _, Some(target)) => replay::Exported::Plan { target },
                _ => unreachable!("clap requires --arm with --seed, or --plan"),
            };
            replay::export(&run, what, &out, cli.json)
        }
        Command::Plan { study, target, out } => plan::run(&study, &target, &out, cli.json),
        Command::Bench(BenchCommand::Oracle {
            scene,
            target,
            repeats,
            waypoints,
            cap_s,
        }) => bench::oracle(&scene, &target, repeats, waypoints, cap_s, cli.json),
        Command::Demos {
            study,
            out,
            demos,
            seed,
        } => demos::run(&study, &out, demos, seed, cli.quiet, cli.json),
        Command::Bench(BenchCommand::Diffusion {
            study,
            batch,
            envs,
            repeats,
        }) => train::bench(&study, batch, envs, repeats, cli.json),
        Command::Bench(BenchCommand::Training {
            study,
            dataset,
            schedules,
            out,
        }) => train::race(
            &study,
            &dataset,
            &schedules,
            out.as_deref(),
            cli.quiet,
            cli.json,
        ),
        Command::Train {
            study,
            dataset,
            out,
            method,
            resume,
        } => train::run(&study, &dataset, &out, &method, resume, cli.quiet, cli.json),
    }
}
