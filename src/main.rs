//! The `legible` binary: parse the command line, run it, report any error once.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = legible::cli::Cli::parse();
    if cli.may_use_a_gpu() {
        // Before anything asks libtorch about CUDA; where it does not load (a CPU-only wheel),
        // every device is the CPU and `legible doctor` says why.
        let _ = legible::engine::torch::load_cuda();
    }
    match legible::cli::run(cli) {
        Ok(code) => code,
        Err(error) => {
            // The chain of causes, each said once: a cause its parent's message already
            // quotes (`cannot read X: {source}`) is not repeated.
            let mut message = error.to_string();
            for cause in error.chain().skip(1) {
                let cause = cause.to_string();
                if !message.contains(&cause) {
                    message = format!("{message}: {cause}");
                }
            }
            eprintln!("legible: {message}");
            ExitCode::FAILURE
        }
    }
}
