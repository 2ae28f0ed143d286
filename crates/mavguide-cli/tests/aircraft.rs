//! The 6-DOF aircraft through the command line: the examples flown with `--vehicle mav6dof`, and
//! `mavguide analyze` (issue 3's "Done when").

mod common;
use common::*;

use assert_cmd::Command;

/// Issue 3: the Figure 3.4.6 example flown with `mav6dof` still reaches the target with the same
/// state sequence.
#[test]
fn single_building_with_the_6dof_aircraft_keeps_the_narrative() {
    let s = examples().join("single-building.toml");
    let v = json(&["run", s.to_str().unwrap(), "--vehicle", "mav6dof", "--json"]);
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
        "{s:?}"
    );
    assert!(
        s[7..].iter().all(|x| x == "TARGET_HOLD" || x == "STRAIGHT"),
        "{s:?}"
    );
}

#[test]
fn set_environment_with_the_6dof_aircraft_reaches_the_moving_target() {
    let s = examples().join("set-environment.toml");
    let v = json(&["run", s.to_str().unwrap(), "--vehicle", "mav6dof", "--json"]);
    assert_eq!(v["outcome"], "reached", "{v:#}");
}

#[test]
fn a_6dof_trajectory_has_the_aircraft_columns_and_holds_altitude() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    let s = examples().join("single-building.toml");
    json(&[
        "run",
        s.to_str().unwrap(),
        "--vehicle",
        "mav6dof",
        "--json",
        "--trajectory",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[..15],
        [
            "t_s",
            "east_m",
            "north_m",
            "heading_deg",
            "yaw_rate_cmd_rps",
            "yaw_rate_rps",
            "state",
            "altitude_m",
            "speed_mps",
            "bank_deg",
            "pitch_deg",
            "alpha_deg",
            "elevator_deg",
            "rudder_deg",
            "throttle"
        ]
    );
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    let mut max_bank: f64 = 0.0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let h: f64 = f[7].parse().unwrap();
        lo = lo.min(h);
        hi = hi.max(h);
        max_bank = max_bank.max(f[9].parse::<f64>().unwrap().abs());
    }
    // The thesis's band (section 4): 8 to 14 m about the 10 m set-point.
    assert!(lo >= 8.0 && hi <= 14.0, "altitude {lo}..{hi}");
    assert!(max_bank > 20.0, "the turns bank the aircraft: {max_bank}");
}

#[test]
fn analyze_trim_at_10_m_per_s() {
    let v = json(&["analyze", "trim", "--speed", "10", "--json"]);
    for (key, want, tol) in [
        ("alpha_deg", 1.87, 0.02),
        ("elevator_deg", 0.56, 0.02),
        ("throttle", 0.456, 0.005),
        ("thrust_n", 0.109, 0.002),
        ("cl", 0.265, 0.002),
        ("cd", 0.0595, 0.001),
    ] {
        let got = v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v:#}"));
        assert!((got - want).abs() <= tol, "{key}: {got} vs {want}");
    }
}

#[test]
fn analyze_step_gives_the_thesis_40_ms_yaw_response() {
    let v = json(&["analyze", "step", "--yaw-rate", "1.25", "--json"]);
    let rise = v["rise_time_90_s"].as_f64().unwrap();
    assert!((0.030..=0.060).contains(&rise), "rise {rise}");
    for key in [
        "overshoot_frac",
        "max_bank_deg",
        "altitude_min_m",
        "altitude_max_m",
    ] {
        assert!(v[key].is_number(), "{key}: {v:#}");
    }
    let (lo, hi) = (
        v["altitude_min_m"].as_f64().unwrap(),
        v["altitude_max_m"].as_f64().unwrap(),
    );
    assert!(lo >= 8.0 && hi <= 14.0, "{lo}..{hi}");
}

#[test]
fn analyze_turn_capability_has_figure_4_2_1_rows() {
    let v = json(&["analyze", "turn-capability", "--speeds", "4,10", "--json"]);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    // Section 9 of the aircraft spec: with the 1/2, 2.11 rad/s at 4 m/s and 8.03 at 10 m/s.
    assert!((rows[0]["max_turn_rate_rps"].as_f64().unwrap() - 2.11).abs() < 0.01);
    assert!((rows[1]["max_turn_rate_rps"].as_f64().unwrap() - 8.03).abs() < 0.01);
    for r in rows {
        for key in [
            "speed_mps",
            "max_turn_rate_rps",
            "min_radius_m",
            "sustained_turn_rate_rps",
        ] {
            assert!(r[key].is_number(), "{key}: {r:#}");
        }
    }
    // The thesis's "2 rad/s usable" at 10 m/s.
    let sustained = rows[1]["sustained_turn_rate_rps"].as_f64().unwrap();
    assert!((1.9..=2.4).contains(&sustained), "{sustained}");
}

#[test]
fn analyze_draws_figure_4_2_1_and_the_step_response() {
    let dir = tempfile::tempdir().unwrap();
    let turn = dir.path().join("turn.svg");
    let step = dir.path().join("step.png");
    ok(&[
        "analyze",
        "turn-capability",
        "--speeds",
        "6,10,16",
        "--plot",
        turn.to_str().unwrap(),
    ]);
    ok(&[
        "analyze",
        "step",
        "--duration",
        "1",
        "--plot",
        step.to_str().unwrap(),
    ]);
    let svg = std::fs::read_to_string(&turn).unwrap();
    assert!(svg.contains("Speed (m/s)") && svg.contains("sustained"));
    // Every computed speed is a dot; at 16 m/s the aircraft has no level trim, so no sustained
    // rate: a hollow circle on the axis, not a line down to 0, and the caption says why.
    let marks = |class: &str, series: &str| -> Vec<String> {
        let key = format!("class=\"{class}\" data-series=\"{series}\" data-x=\"");
        svg.match_indices(&key)
            .map(|(k, _)| {
                let rest = &svg[k + key.len()..];
                rest[..rest.find('"').unwrap()].to_string()
            })
            .collect()
    };
    assert_eq!(marks("sample", "sustained (simulated)"), ["6", "10"]);
    assert_eq!(marks("no-answer", "sustained (simulated)"), ["16"]);
    assert_eq!(marks("sample", "max (formula)"), ["6", "10", "16"]);
    assert!(
        svg.contains("class=\"note\">no sustained turn at 16 m/s: no level trim above 14.4 m/s (at 16 m/s level flight needs throttle 1.34, full is 1)<"),
        "the caption says why"
    );
    assert_eq!(&std::fs::read(&step).unwrap()[1..4], b"PNG");
}

#[test]
fn analyze_modes_lists_the_classical_modes() {
    let v = json(&["analyze", "modes", "--speed", "10", "--json"]);
    let names: Vec<&str> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    for want in ["short_period", "phugoid", "roll", "dutch_roll", "spiral"] {
        assert!(names.contains(&want), "{names:?}");
    }
}

#[test]
fn analyze_rejects_a_bad_speed_with_exit_2() {
    let out = Command::cargo_bin("mavguide")
        .unwrap()
        .args(["analyze", "trim", "--speed", "-3"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}

/// Issue 13 §5: `analyze loops --json` has, per loop of Figures 4.1.2-4.1.5, the poles and the
/// margins.
#[test]
fn analyze_loops_reports_poles_and_margins_of_the_four_loops() {
    let v = json(&["analyze", "loops", "--json"]);
    assert_eq!(v["speed_mps"], 10.0);
    let loops = v["loops"].as_array().unwrap();
    let names: Vec<&str> = loops.iter().map(|l| l["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["flight_path_angle", "altitude", "speed", "yaw_rate"],
        "{v:#}"
    );
    let figures: Vec<&str> = loops
        .iter()
        .map(|l| l["figure"].as_str().unwrap())
        .collect();
    assert_eq!(figures, ["4.1.2", "4.1.3", "4.1.4", "4.1.5"]);
    let re = |p: &serde_json::Value| p["re"].as_f64().unwrap();
    for l in loops {
        for key in ["break_point", "output", "controller", "gain_units"] {
            assert!(l[key].is_string(), "{key}: {l:#}");
        }
        assert!(l["gain"].as_f64().unwrap() > 0.0);
        let ol = l["open_loop_poles"].as_array().unwrap();
        let cl = l["closed_loop_poles"].as_array().unwrap();
        assert!(!ol.is_empty() && ol.len() == cl.len(), "{l:#}");
        for p in ol.iter().chain(cl) {
            for key in ["re", "im", "wn_rps"] {
                assert!(p[key].is_number(), "{key}: {p}");
            }
        }
        // The thesis's controller is stable at its gains.
        assert!(cl.iter().all(|p| re(p) < 0.0), "{l:#}");
        let m = &l["margins"];
        let pm = m["phase_margin_deg"].as_f64().unwrap();
        assert!(
            pm > 30.0 && m["gain_crossover_rps"].as_f64().unwrap() > 0.0,
            "{m:#}"
        );
        assert!(m["gain_crossovers"].is_array() && m["phase_crossovers"].is_array());
        // Bulky series stay out of the JSON.
        assert!(l.get("frequency_response").is_none() && l.get("root_locus").is_none());
        if l["name"] == "speed" {
            // Its phase tends to −180° without reaching it: no gain margin to report.
            assert!(m["gain_margin_db"].is_null(), "{m:#}");
        } else {
            assert!(m["gain_margin_db"].as_f64().unwrap() > 6.0, "{m:#}");
            assert!(m["phase_crossover_rps"].as_f64().unwrap() > 0.0);
        }
    }
    let all = v["closed_loop_poles"].as_array().unwrap();
    assert_eq!(all.len(), 13);
    assert!(all.iter().all(|p| re(p) < 0.0));
    // The text summary names the loops and their margins.
    let out = ok(&["analyze", "loops"]);
    let text = String::from_utf8(out.stdout).unwrap();
    for want in [
        "Flight-path angle",
        "Altitude",
        "Speed",
        "Yaw rate",
        "gain margin",
        "phase margin",
    ] {
        assert!(text.contains(want), "{want}: {text}");
    }
}

#[test]
fn analyze_loops_draws_figures_4_1_2_to_4_1_5() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("loops.png");
    let svg = dir.path().join("loops.svg");
    ok(&[
        "analyze",
        "loops",
        "--plot",
        png.to_str().unwrap(),
        "--size",
        "900x1000",
    ]);
    ok(&["analyze", "loops", "--plot", svg.to_str().unwrap()]);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // IHDR: width and height, big-endian, at bytes 16..24.
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 900);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 1000);
    let text = std::fs::read_to_string(&svg).unwrap();
    for i in 0..4 {
        for part in ["magnitude", "phase", "locus", "closeup"] {
            assert!(
                text.contains(&format!("id=\"loop-{i}-{part}\"")),
                "{i} {part}"
            );
        }
    }
    assert!(text.contains("Figure 4.1.5") && text.contains("GM 17.2 dB"));
    // A picture it cannot write is refused before any work, and nothing is written.
    let bad = dir.path().join("loops.txt");
    let out = mavguide(&["analyze", "loops", "--plot", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains(".svg or .png"));
    assert!(!bad.exists());
}
