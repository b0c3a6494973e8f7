//! The `legible` binary: parse the command line, run it, report any error once.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = legible::cli::Cli::parse();
    match legible::cli::run(cli) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("legible: {error:#}");
            ExitCode::FAILURE
        }
    }
}
