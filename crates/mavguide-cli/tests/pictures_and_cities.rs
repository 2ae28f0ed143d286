//! `gen city`, `run --plot`, `plot` and `batch --plot` through the binary.

mod common;
use common::*;

use assert_cmd::Command;
use serde_json::Value;
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn gen_city_is_reproducible_and_matches_the_thesis_statistics() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.geojson");
    let b = dir.path().join("b.geojson");
    ok(&[
        "gen",
        "city",
        "--preset",
        "thesis-env1",
        "--seed",
        "1",
        "-o",
        s(&a),
    ]);
    ok(&[
        "gen",
        "city",
        "--preset",
        "thesis-env1",
        "--seed",
        "1",
        "-o",
        s(&b),
    ]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let out = ok(&["check", s(&a), "--json"]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let within = |got: f64, want: f64| (got - want).abs() <= 0.1 * want;
    assert!(within(v["obstacles"].as_f64().unwrap(), 222.0), "{v:#}");
    assert!(within(v["segment_length_m"]["min"].as_f64().unwrap(), 2.8));
    assert!(within(
        v["segment_length_m"]["mean"].as_f64().unwrap(),
        13.5
    ));
    assert!(within(v["segment_length_m"]["max"].as_f64().unwrap(), 26.7));
    assert!(v["narrowest_passage"]["width_m"].as_f64().unwrap() >= 20.0);
    assert_eq!(v["area"], serde_json::json!([-200.0, -200.0, 200.0, 200.0]));
    let out = Command::cargo_bin("mavguide")
        .unwrap()
        .args(["gen", "city", "--preset", "paris", "-o", s(&a)])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn batch_on_a_generated_city_uses_its_declared_area() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("env1.geojson");
    ok(&[
        "gen",
        "city",
        "--preset",
        "thesis-env1",
        "--seed",
        "1",
        "-o",
        s(&map),
    ]);
    let png = dir.path().join("batch.png");
    let out = ok(&["batch", "--map", s(&map), "--json", "--plot", s(&png)]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    // 64 starts 25 m apart around the 400 x 400 m area, as the thesis.
    assert_eq!(
        v["runs"].as_u64().unwrap() + v["skipped"].as_u64().unwrap(),
        64
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

#[test]
fn run_plot_writes_an_svg_with_the_flight() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("fig.svg");
    let scenario = examples().join("single-building.toml");
    ok(&["run", s(&scenario), "--plot", s(&svg)]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") || text.starts_with("<?xml"),
        "{}",
        &text[..80]
    );
    assert!(text.contains("id=\"trajectory\""));
    assert_eq!(text.matches("class=\"building\"").count(), 1);
    // A bad extension is an input error.
    let out = Command::cargo_bin("mavguide")
        .unwrap()
        .args([
            "run",
            s(&scenario),
            "--plot",
            s(&dir.path().join("fig.gif")),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn plot_reads_a_trajectory_csv_back() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    let scenario = examples().join("single-building.toml");
    let map = examples().join("single-building.geojson");
    ok(&["run", s(&scenario), "--trajectory", s(&csv)]);
    let png = dir.path().join("fig.png");
    ok(&[
        "plot",
        s(&csv),
        "--map",
        s(&map),
        "-o",
        s(&png),
        "--size",
        "400x300",
    ]);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // Width and height of the IHDR chunk.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (400, 300));
    let series = dir.path().join("series.svg");
    ok(&[
        "plot",
        s(&csv),
        "--map",
        s(&map),
        "-o",
        s(&series),
        "--kind",
        "series",
    ]);
    let text = std::fs::read_to_string(&series).unwrap();
    assert!(text.contains("panel"), "time series has panels");
    // The same labels as the flight's transitions: the digits 0..4 appear.
    let labels = std::fs::read_to_string({
        let svg = dir.path().join("fig.svg");
        ok(&["plot", s(&csv), "--map", s(&map), "-o", s(&svg)]);
        svg
    })
    .unwrap();
    assert!(labels.matches("state-label").count() >= 7);
}

#[test]
fn plot_and_report_re_fly_a_batch_runs_csv_and_check_it_reproduces() {
    let dir = tempfile::tempdir().unwrap();
    let map = examples().join("single-building.geojson");
    let runs = dir.path().join("runs.csv");
    ok(&[
        "batch",
        "--map",
        s(&map),
        "--area",
        "-100,-20,100,220",
        "--spacing",
        "40",
        "--out",
        s(&runs),
    ]);
    let png = dir.path().join("batch.png");
    ok(&["plot", s(&runs), "--map", s(&map), "-o", s(&png)]);
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let html = dir.path().join("batch.html");
    ok(&["report", s(&runs), "--map", s(&map), "-o", s(&html)]);
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("report-data"));
    // With other settings than the batch's, the runs don't reproduce: an input error, not a
    // picture of other flights.
    let other = dir.path().join("other.toml");
    std::fs::write(&other, "[sensor]\nrange_m = 12.0\n").unwrap();
    let out = mavguide(&[
        "plot",
        s(&runs),
        "--map",
        s(&map),
        "-o",
        s(&png),
        "--scenario",
        s(&other),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not reproduce"));
}

#[test]
fn gen_city_takes_segment_lengths_in_the_form_its_help_shows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.geojson");
    let o = out.to_str().unwrap();
    let args = [
        "gen",
        "city",
        "--preset",
        "thesis-env1",
        "--seed",
        "1",
        "-o",
        o,
    ];
    let mut with = args.to_vec();
    with.extend(["--segments", "2,10,30"]);
    let done = ok(&with);
    let said = String::from_utf8_lossy(&done.stderr);
    assert!(said.contains("2.0/") && said.contains("/30.0 m"), "{said}");
    let mut short = args.to_vec();
    short.extend(["--segments", "2,10"]);
    let out = mavguide(&short);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("three numbers"));
}
