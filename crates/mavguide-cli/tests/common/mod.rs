//! Helpers shared by the command-line tests: run the `mavguide` binary as a user would.
#![allow(dead_code)] // each test file uses a different subset

use assert_cmd::Command;
use serde_json::Value;
use std::path::PathBuf;

/// The repository's `examples/` folder.
pub fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// Runs `mavguide args...`.
pub fn mavguide(args: &[&str]) -> std::process::Output {
    Command::cargo_bin("mavguide")
        .unwrap()
        .args(args)
        .output()
        .unwrap()
}

/// Runs `mavguide args...`, expecting success.
pub fn ok(args: &[&str]) -> std::process::Output {
    let out = mavguide(args);
    assert!(
        out.status.success(),
        "mavguide {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `mavguide args...`, expecting success and one JSON object on stdout.
pub fn json(args: &[&str]) -> Value {
    serde_json::from_slice(&ok(args).stdout).expect("one JSON object on stdout")
}

/// The states entered, in order, from a `run --json` report.
pub fn states(v: &Value) -> Vec<String> {
    v["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["to"].as_str().unwrap().to_owned())
        .collect()
}
