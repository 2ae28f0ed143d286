//! `mavguide`: reactive guidance of small fixed-wing aircraft through cities.
//!
//! Parsing (`args`) is kept apart from the commands (`commands`); every command returns a
//! [`Failure`] that carries its exit code: 2 for bad input, 1 for anything else.

#[macro_use]
mod output;
mod args;
mod commands;

use clap::Parser;
use std::process::ExitCode;

/// Why a command failed, and with which exit code.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: usage, an unreadable or invalid map or scenario (exit 2).
    Input(String),
    /// Anything else (exit 1).
    Other(String),
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`mavguide batch ... | head`) would
    // be an error on every later line; take the default action instead: end quietly.
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout, usage errors to stderr (exit 2); a failed write
            // is exit 1, as for every other output.
            let code = e.exit_code();
            return match e.print() {
                Ok(()) => ExitCode::from(u8::try_from(code).unwrap_or(1)),
                Err(_) => ExitCode::from(1),
            };
        }
    };
    let code = match commands::dispatch(cli) {
        Ok(()) if output::failure().is_none() => ExitCode::SUCCESS,
        Ok(()) => {
            // Stderr may be the one that failed: then the exit code says it alone.
            let msg = output::failure().unwrap_or_default();
            let _ = std::io::Write::write_all(
                &mut std::io::stderr(),
                format!("error: {msg}\n").as_bytes(),
            );
            ExitCode::from(1)
        }
        Err(Failure::Input(msg)) => {
            errln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Other(msg)) => {
            errln!("error: {msg}");
            ExitCode::from(1)
        }
    };
    code
}
