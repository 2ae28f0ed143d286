//! Output safety: a failed write to stdout is exit 1 with a message, never a panic; no output
//! may overwrite an input or another output; every output flag is checked before any file is
//! written.

mod common;
use common::*;

use std::path::Path;

fn code_and_stderr(out: &std::process::Output) -> (Option<i32>, String) {
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn copy_example(dir: &Path, name: &str) -> std::path::PathBuf {
    let to = dir.join(name);
    std::fs::copy(examples().join(name), &to).unwrap();
    to
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_on_stdout_is_exit_1_with_a_message() {
    let map = examples().join("single-building.geojson");
    let scenario = examples().join("single-building.toml");
    let map = map.to_str().unwrap();
    let scenario = scenario.to_str().unwrap();
    for args in [
        vec!["check", map],
        vec!["check", map, "--json"],
        vec!["run", scenario, "--json"],
        vec!["run", scenario],
        vec!["batch", "--map", map, "--json"],
        vec!["analyze", "trim", "--json"],
        vec!["--help"],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = std::process::Command::new(assert_cmd::cargo::cargo_bin("mavguide"))
            .args(&args)
            .stdout(full)
            .output()
            .unwrap();
        let (code, stderr) = code_and_stderr(&out);
        assert_eq!(code, Some(1), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        if args[0] != "--help" {
            assert!(stderr.contains("writing to stdout"), "{args:?}: {stderr}");
        }
    }
}

#[test]
fn no_output_overwrites_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let map = copy_example(dir.path(), "single-building.geojson");
    let scenario = copy_example(dir.path(), "single-building.toml");
    let before = std::fs::read(&map).unwrap();
    let (m, s) = (map.to_str().unwrap(), scenario.to_str().unwrap());
    // The map, reached by another spelling of its path.
    let other_spelling = dir.path().join(".").join("single-building.geojson");
    let cases: Vec<Vec<&str>> = vec![
        vec!["run", s, "--trajectory", m],
        vec!["run", s, "--report", other_spelling.to_str().unwrap()],
        vec!["run", s, "--trajectory", s],
        vec!["batch", "--map", m, "--out", m],
        vec!["batch", "--map", m, "--report", s, "--scenario", s],
    ];
    for args in &cases {
        let (code, stderr) = code_and_stderr(&mavguide(args));
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("also an input"), "{args:?}: {stderr}");
    }
    assert_eq!(std::fs::read(&map).unwrap(), before, "the map is untouched");

    // report -o onto its own trajectory CSV.
    let csv = dir.path().join("t.csv");
    ok(&["run", s, "--trajectory", csv.to_str().unwrap()]);
    let recorded = std::fs::read(&csv).unwrap();
    let out = mavguide(&["report", csv.to_str().unwrap(), "-o", csv.to_str().unwrap()]);
    let (code, stderr) = code_and_stderr(&out);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(std::fs::read(&csv).unwrap(), recorded);

    // import osm x.osm -o x.osm.
    let osm = dir.path().join("city.osm.pbf");
    std::fs::copy(examples().join("osm/helsinki-centre.osm.pbf"), &osm).unwrap();
    let pbf = std::fs::read(&osm).unwrap();
    let o = osm.to_str().unwrap();
    let (code, stderr) = code_and_stderr(&mavguide(&["import", "osm", o, "-o", o]));
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(std::fs::read(&osm).unwrap(), pbf);
}

#[test]
fn two_outputs_onto_one_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.html");
    let s = examples().join("single-building.toml");
    let o = out.to_str().unwrap();
    let (code, stderr) = code_and_stderr(&mavguide(&[
        "run",
        s.to_str().unwrap(),
        "--trajectory",
        o,
        "--report",
        o,
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--trajectory and --report"), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn a_bad_picture_flag_is_caught_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    let s = examples().join("single-building.toml");
    let (code, stderr) = code_and_stderr(&mavguide(&[
        "run",
        s.to_str().unwrap(),
        "--trajectory",
        csv.to_str().unwrap(),
        "--plot",
        dir.path().join("fig.gif").to_str().unwrap(),
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("--plot") && stderr.contains(".svg or .png"),
        "{stderr}"
    );
    assert!(!csv.exists(), "--trajectory was not written");
}
