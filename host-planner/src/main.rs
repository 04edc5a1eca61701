//! The `sortie` command. Thin: argument parsing lives in `cli/`, the work in the library.
//!
//! Exit codes: 0 success, 1 the job failed (bad input, infeasible mission, I/O error; the message
//! says which and where), 2 bad command-line usage (from clap).

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
