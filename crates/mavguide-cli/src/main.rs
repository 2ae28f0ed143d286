//! `mavguide`: reactive guidance of small fixed-wing aircraft through cities.
//!
//! Parsing (`args`) is kept apart from the commands (`commands`); every command returns a
//! [`Failure`] that carries its exit code: 2 for bad input, 1 for anything else.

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
    let cli = args::Cli::parse();
    match commands::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Other(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}
