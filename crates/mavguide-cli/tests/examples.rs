//! The bundled examples, flown through the `mavguide` binary as a user would.

mod common;
use common::*;

/// `mavguide args... --json`.
fn run_json(args: &[&str]) -> serde_json::Value {
    let mut a = args.to_vec();
    a.push("--json");
    json(&a)
}

use assert_cmd::Command;
use serde_json::Value;

/// Issue 2: Figure 3.4.6's narrative (section 3.4.12), state for state, and the target reached.
#[test]
fn single_building_flies_the_narrative_of_figure_3_4_6() {
    let scenario = examples().join("single-building.toml");
    let v = run_json(&["run", scenario.to_str().unwrap()]);
    assert_eq!(v["outcome"], "reached", "{v:#}");
    let s = states(&v);
    assert_eq!(
        s[..7],
        [
            "STRAIGHT",
            "MAX_TURN",
            "HOLD_ALONG_OBS",
            "STRAIGHT",
            "HEAD_TO_CORNER",
            "TARGET_HOLD",
            "STRAIGHT"
        ],
        "{v:#}"
    );
    // "Some minor corrections are made along the final stretch": only TARGET_HOLD and
    // STRAIGHT after that.
    assert!(
        s[7..].iter().all(|x| x == "TARGET_HOLD" || x == "STRAIGHT"),
        "{s:?}"
    );
    let t = &v["transitions"][0];
    assert_eq!(t["from"], Value::Null);
    assert_eq!(t["t_s"], 0.0);
    assert_eq!(v["transitions"][1]["from"], "STRAIGHT");
    assert!(v["collision"].is_null());
    assert!(v["min_target_distance_m"].as_f64().unwrap() <= 1.0);
    assert!(v["min_clearance_m"].as_f64().unwrap() > 0.14);
    // Straight-line distance is 200 m; the detour round the building is longer.
    let len = v["path_length_m"].as_f64().unwrap();
    assert!(len > 200.0 && len < 320.0, "path length {len}");
    let time = v["time_s"].as_f64().unwrap();
    assert!(
        (time * 10.0 - len).abs() < 0.5,
        "10 m/s: {time} s for {len} m"
    );
}

/// Issue 2: `set_environment.m`'s example reaches its moving target.
#[test]
fn set_environment_reaches_the_moving_target() {
    let scenario = examples().join("set-environment.toml");
    let v = run_json(&["run", scenario.to_str().unwrap()]);
    assert_eq!(v["outcome"], "reached", "{v:#}");
    // The target moves north at 2 m/s from (0, 200); it is caught north of its start.
    let last = v["time_s"].as_f64().unwrap();
    assert!(last > 20.0, "{last}");
    let s = states(&v);
    assert_eq!(s[0], "STRAIGHT");
    assert!(
        s.contains(&"MAX_TURN".to_owned()),
        "building 1 is straight ahead: {s:?}"
    );
}

#[test]
fn flags_alone_fly_a_scenario_and_override_the_file() {
    let map = examples().join("single-building.geojson");
    let v = run_json(&[
        "run",
        "--map",
        map.to_str().unwrap(),
        "--start",
        "0,0",
        "--heading",
        "0",
        "--target",
        "0,200",
    ]);
    assert_eq!(v["outcome"], "reached");
    // A 1 s limit on the same scenario file: a timeout.
    let scenario = examples().join("single-building.toml");
    let v = run_json(&["run", scenario.to_str().unwrap(), "--max-time", "1"]);
    assert_eq!(v["outcome"], "timeout");
    assert!((v["time_s"].as_f64().unwrap() - 1.0).abs() < 1e-9);
}

#[test]
fn trajectory_csv_has_the_design_columns_and_one_row_per_step() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    let scenario = examples().join("single-building.toml");
    let v = run_json(&[
        "run",
        scenario.to_str().unwrap(),
        "--trajectory",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("t_s,east_m,north_m,heading_deg,yaw_rate_cmd_rps,yaw_rate_rps,state")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let steps = (v["time_s"].as_f64().unwrap() / 0.01).round() as usize;
    assert_eq!(rows.len(), steps + 1, "a row at t = 0 and one per step");
    assert_eq!(rows[0][0], "0.000");
    assert_eq!(rows[0][6], "STRAIGHT");
    let states: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[6]).collect();
    assert!(states.contains("HEAD_TO_CORNER"));
    // The commanded heading: empty in STRAIGHT, the aimpoint's bearing in HEAD_TO_CORNER.
    let cmd = header
        .split(',')
        .position(|c| c == "heading_cmd_deg")
        .unwrap();
    assert!(rows
        .iter()
        .filter(|r| r[6] == "STRAIGHT")
        .all(|r| r[cmd].is_empty()));
    assert!(rows
        .iter()
        .filter(|r| r[6] == "HEAD_TO_CORNER")
        .all(|r| r[cmd].parse::<f64>().is_ok()));
    // The heading column is degrees: the flight turns right to 60 deg along wall A.
    let max_heading = rows
        .iter()
        .map(|r| r[3].parse::<f64>().unwrap())
        .fold(f64::MIN, f64::max);
    assert!(max_heading > 55.0 && max_heading < 180.0, "{max_heading}");
}

#[test]
fn check_prints_the_figures_the_thesis_gives_for_its_environments() {
    let map = examples().join("single-building.geojson");
    let out = Command::cargo_bin("mavguide")
        .unwrap()
        .args(["check", map.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("obstacles: 6 wall segments"), "{text}");
    assert!(
        text.contains("min 30.0 m, mean 30.0 m, max 30.0 m"),
        "{text}"
    );
    assert!(text.contains("bounding box"), "{text}");
    let v = run_check_json(&map);
    assert_eq!(v["obstacles"], 6);
    assert_eq!(v["outside_corners"], 4);
    assert!((v["bounds"]["east"].as_f64().unwrap() - 39.0).abs() < 1e-9);
    let v = run_check_json(&examples().join("set-environment.geojson"));
    assert_eq!(v["obstacles"], 8);
    assert_eq!(v["buildings"], 2);
    assert!((v["segment_length_m"]["min"].as_f64().unwrap() - 10.0).abs() < 1e-9);
    assert!((v["segment_length_m"]["max"].as_f64().unwrap() - 25.0).abs() < 1e-9);
}

fn run_check_json(map: &std::path::Path) -> Value {
    let out = Command::cargo_bin("mavguide")
        .unwrap()
        .args(["check", map.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Found while testing the HTML report: in thesis mode a ray that passes exactly through a
/// building's corner sees neither wall meeting there, because `get_dist_array.m` accepts a
/// crossing only strictly between a wall's endpoints. Faithful to the m-files, documented in
/// docs/thesis-mapping.md; the exact sensor model does not have the blind spot.
#[test]
fn thesis_rays_through_a_corner_see_neither_wall_but_exact_ones_do() {
    let map = examples().join("single-building.geojson");
    let args = |model: &str| {
        vec![
            "run".to_owned(),
            "--map".to_owned(),
            map.to_str().unwrap().to_owned(),
            "--start".to_owned(),
            "100,100".to_owned(),
            "--heading".to_owned(),
            "-90".to_owned(),
            "--target".to_owned(),
            "-100,100".to_owned(),
            "--sensor-model".to_owned(),
            model.to_owned(),
        ]
    };
    let a = args("thesis");
    let v = run_json(&a.iter().map(String::as_str).collect::<Vec<_>>());
    // Both rays run along north = 100 through the corner at (39, 100): never detected.
    assert_eq!(v["outcome"], "collided", "{v:#}");
    assert_eq!(states(&v), ["STRAIGHT"]);
    let a = args("exact");
    let v = run_json(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(v["outcome"], "reached", "{v:#}");
}
