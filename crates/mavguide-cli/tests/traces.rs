//! Transition traces of the example flights, as snapshots: a refactor that changes how the
//! automaton flies shows up here as a diff. Re-bless with `MAVGUIDE_BLESS=1 cargo test -p
//! mavguide-cli --test traces` after checking the change is intended.

use assert_cmd::Command;
use serde_json::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(scenario: &str) -> (String, Value) {
    let path = root().join("../../examples").join(scenario);
    let out = Command::cargo_bin("mavguide")
        .unwrap()
        .args(["run", path.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    (text, v)
}

fn trace(v: &Value) -> String {
    let mut s = format!("outcome {}\n", v["outcome"].as_str().unwrap());
    for t in v["transitions"].as_array().unwrap() {
        s += &format!(
            "{:8.2} s ({:8.2}, {:8.2}) {} -> {}\n",
            t["t_s"].as_f64().unwrap(),
            t["east"].as_f64().unwrap(),
            t["north"].as_f64().unwrap(),
            t["from"].as_str().unwrap_or("start"),
            t["to"].as_str().unwrap()
        );
    }
    s
}

fn check_snapshot(name: &str, actual: &str) {
    let path = root().join("tests/snapshots").join(name);
    if std::env::var_os("MAVGUIDE_BLESS").is_some() {
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("no snapshot {}; run with MAVGUIDE_BLESS=1", path.display()));
    assert_eq!(actual, expected, "trace of {name} changed");
}

#[test]
fn single_building_trace() {
    let (_, v) = run("single-building.toml");
    check_snapshot("single-building.trace", &trace(&v));
}

#[test]
fn set_environment_trace() {
    let (_, v) = run("set-environment.toml");
    check_snapshot("set-environment.trace", &trace(&v));
}

#[test]
fn the_same_scenario_gives_the_same_bytes() {
    let (a, _) = run("single-building.toml");
    let (b, _) = run("single-building.toml");
    assert_eq!(a, b);
}
