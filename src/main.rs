//! The `downwash` binary: parses the command line, runs it, and turns errors into one line on
//! standard error and an exit code (2 for bad input, clap's usage errors included; 1 otherwise).
//! No panic reaches the user as a backtrace: the hook below turns one into an "internal error"
//! line.

use clap::Parser;
use clap::error::ErrorKind;
use downwash::cli::{Cli, is_input_error, run, usage_message};
use std::process::ExitCode;

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!(
            "downwash: internal error: {info}; please report this with the command that caused it"
        );
    }));
    // Mesa's Vulkan loader prints "XDG_RUNTIME_DIR is invalid" twice when a backend probe
    // runs without one; it draws nothing there, so any existing folder will do.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: no other thread exists yet, so nothing reads the environment concurrently.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
    // Results must not depend on the thread count (see `aero::FAER_TASKS`).
    faer::set_global_parallelism(downwash::aero::faer_par());
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return usage_error(&error),
    };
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

/// Help and version go out as clap writes them; a usage error becomes one line.
fn usage_error(error: &clap::Error) -> ExitCode {
    if matches!(
        error.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = error.print();
        return ExitCode::from(if error.use_stderr() { 2 } else { 0 });
    }
    eprintln!("downwash: error: {}", usage_message(error));
    ExitCode::from(2)
}

/// Output piped into `head` and closed early is not an error.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .filter_map(|cause| cause.downcast_ref::<std::io::Error>())
        .any(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
}
