//! Every size a user controls has a limit: past it, exit 2 at once with a message naming the
//! size and the limit (never a hang, never memory without bound). The limits are listed in
//! docs/limits.md.

mod common;
use common::*;

/// Runs mavguide, expects exit 2 quickly, returns stderr.
fn refused(args: &[&str]) -> String {
    let started = std::time::Instant::now();
    let out = mavguide(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "mavguide {args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // Refused up front, not after the work: a generous bound for a debug build on a busy
    // machine, far below what the refused work would take.
    assert!(
        started.elapsed().as_secs() < 60,
        "{args:?} took {:?}",
        started.elapsed()
    );
    stderr
}

fn map() -> String {
    examples()
        .join("single-building.geojson")
        .to_str()
        .unwrap()
        .to_owned()
}

#[test]
fn batch_sizes_are_bounded() {
    let m = map();
    let e = refused(&["batch", "--map", &m, "--spacing", "1e-300"]);
    assert!(
        e.contains("1e-300 m") && e.contains("at most 100000"),
        "{e}"
    );
    let e = refused(&["batch", "--map", &m, "--area=-1e300,-1e300,1e300,1e300"]);
    assert!(
        e.contains("2e300 x 2e300 m") && e.contains("at most 100000 m a side"),
        "{e}"
    );
    let e = refused(&[
        "batch",
        "--map",
        &m,
        "--protocol",
        "random",
        "--runs",
        "1000000000",
    ]);
    assert!(e.contains("1000000000 runs; at most 100000"), "{e}");
    let e = refused(&["batch", "--map", &m, "--threads", "100000"]);
    assert!(e.contains("--threads 100000: at most 1024"), "{e}");
    let many: Vec<String> = (1..=101).map(|v| v.to_string()).collect();
    let sweep = format!("sensor.range_m={}", many.join(","));
    let e = refused(&["batch", "--map", &m, "--sweep", &sweep]);
    assert!(e.contains("101 values; at most 100"), "{e}");
}

#[test]
fn map_and_city_sizes_are_bounded() {
    let e = refused(&["check", &map(), "--max-segment", "1e-9"]);
    assert!(
        e.contains("wall segments split at 1e-9 m; at most 5000000"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big.geojson");
    let e = refused(&[
        "gen",
        "city",
        "--preset",
        "thesis-env1",
        "--seed",
        "1",
        "--area-size",
        "1e9,1e9",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(e.contains("1e9 x 1e9 m; at most 100000 m a side"), "{e}");
    assert!(!out.exists());
}

#[test]
fn flights_are_bounded_in_steps_and_recorded_steps() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = |sim: &str| {
        let p = dir.path().join("s.toml");
        std::fs::write(
            &p,
            format!(
                "map = {:?}\n[target]\nposition = [0.0, 200.0]\n[sim]\n{sim}\n",
                map()
            ),
        )
        .unwrap();
        p
    };
    let s = scenario("dt_s = 1e-8");
    let e = refused(&["run", s.to_str().unwrap()]);
    assert!(
        e.contains("sim.dt_s") && e.contains("limit of 20000000"),
        "{e}"
    );
    // A long flight may run, but not with every step kept.
    let s = scenario("max_time_s = 30000.0");
    let csv = dir.path().join("t.csv");
    let e = refused(&[
        "run",
        s.to_str().unwrap(),
        "--trajectory",
        csv.to_str().unwrap(),
    ]);
    assert!(
        e.contains("sim.max_time_s") && e.contains("at most 2000000"),
        "{e}"
    );
    assert!(!csv.exists());
    ok(&["run", s.to_str().unwrap()]);
}

#[test]
fn input_files_are_bounded_in_size() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.toml");
    std::fs::write(&big, format!("# {}\n", "x".repeat(2 << 20))).unwrap();
    let e = refused(&["run", big.to_str().unwrap()]);
    assert!(
        e.contains("big.toml: larger than a scenario file may be (1048576 bytes)"),
        "{e}"
    );
    let e = refused(&["analyze", "trim", "--params", big.to_str().unwrap()]);
    assert!(e.contains("larger than a parameter file may be"), "{e}");
}
