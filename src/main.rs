//! The `downwash` binary: parses the command line, runs it, and turns errors into one line on
//! standard error and an exit code (2 for bad input, 1 otherwise). No panic reaches the user as a
//! backtrace: the hook below turns one into an "internal error" line.

use clap::Parser;
use downwash::cli::{Cli, is_input_error, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!(
            "downwash: internal error: {info}; please report this with the command that caused it"
        );
    }));
    let cli = Cli::parse();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(cli, &mut out))) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(error)) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Ok(Err(error)) => {
            eprintln!("downwash: error: {error:#}");
            ExitCode::from(if is_input_error(&error) { 2 } else { 1 })
        }
        Err(_) => ExitCode::from(1),
    }
}

/// Output piped into `head` and closed early is not an error.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .filter_map(|cause| cause.downcast_ref::<std::io::Error>())
        .any(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
}
