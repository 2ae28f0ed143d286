//! Printing that never panics: `println!` panics when stdout is a full disk (or any other write
//! fails). [`outln!`](crate::outln) and [`errln!`](crate::errln) write a line to stdout or
//! stderr and, on failure, keep the first error for `main`, which then ends with exit 1 and a
//! message (on stderr, if stderr still works). A closed pipe ends the process quietly before
//! that (SIGPIPE's default action, restored in `main`).

use std::io::Write;
use std::sync::OnceLock;

static FAILED: OnceLock<String> = OnceLock::new();

/// Writes `args` and a newline to `w`; remembers the first failure.
pub fn line(mut w: impl Write, args: std::fmt::Arguments<'_>, which: &str) {
    if let Err(e) = w.write_fmt(args).and_then(|()| w.write_all(b"\n")) {
        let _ = FAILED.set(format!("writing to {which}: {e}"));
    }
}

/// Flushes stdout; the first write that failed, if any.
pub fn failure() -> Option<&'static str> {
    if let Err(e) = std::io::stdout().flush() {
        let _ = FAILED.set(format!("writing to stdout: {e}"));
    }
    FAILED.get().map(String::as_str)
}

/// `println!` that does not panic (see the module docs).
#[macro_export]
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::output::line(std::io::stdout().lock(), format_args!($($t)*), "stdout")
    };
}

/// `eprintln!` that does not panic (see the module docs).
#[macro_export]
macro_rules! errln {
    ($($t:tt)*) => {
        $crate::output::line(std::io::stderr().lock(), format_args!($($t)*), "stderr")
    };
}
