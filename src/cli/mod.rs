//! The command line: parses arguments and calls the library; nothing here computes.

mod doctor;
mod scene;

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
    /// No progress bars.
    #[arg(long, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Python, libpython, drake / mujoco / torch versions, and whether each engine loads.
    Doctor,
    /// Check or draw a scene file.
    #[command(subcommand)]
    Scene(SceneCommand),
}

#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// Load FILE in Drake and MuJoCo and compare end-effector position and Jacobian at random
    /// configurations; exit 1 if they differ by more than the tolerance.
    Check {
        file: PathBuf,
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

/// Runs the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Doctor => doctor::run(cli.json),
        Command::Scene(SceneCommand::Check {
            file,
            configurations,
            seed,
            tolerance,
        }) => scene::check(&file, configurations, seed, tolerance, cli.json),
        Command::Scene(SceneCommand::Show { file, out }) => scene::show(&file, &out, cli.json),
    }
}
