use super::*;
use mavguide_core::Vec2;
use mavguide_experiments::{perimeter, run_batch};
use mavguide_scenario::{fly, Scenario};
use mavguide_world::Bounds;
use serde_json::Value;
use std::path::Path;

fn example() -> (World, Scenario) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let build = mavguide_io::ScenarioFile::read(&dir.join("single-building.toml"))
        .unwrap()
        .build("single-building.toml")
        .unwrap();
    let world = mavguide_maps::load_map(&build.map, &Default::default())
        .unwrap()
        .world;
    let mut scenario = build.scenario;
    scenario.sim.record_trajectory = true;
    (world, scenario)
}

fn run_html(world: &World, scenario: &Scenario, result: &FlightResult, title: &str) -> String {
    run_report(
        world,
        &RunView {
            result,
            target: &scenario.target,
            sensor_range_m: scenario.sensor.range_m(),
            title: title.into(),
        },
    )
}

/// The state name the trace shows at `t` (last sample at or before it).
fn trace_state_at(data: &Value, trace: &Value, t: f64) -> String {
    let ts = trace["t"].as_array().unwrap();
    let i = ts
        .iter()
        .rposition(|x| x.as_f64().unwrap() <= t + 1e-9)
        .unwrap_or(0);
    let s = trace["s"][i].as_u64().unwrap() as usize;
    data["states"][s].as_str().unwrap().to_owned()
}

/// Every `src=` / `href=` value in `html`.
fn references(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=", "href="] {
        let mut rest = html;
        while let Some(i) = rest.to_ascii_lowercase().find(attr) {
            let v = rest[i + attr.len()..].trim_start_matches(['"', '\'']);
            let end = v.find(['"', '\'', ' ', '>']).unwrap_or(v.len());
            out.push(v[..end].to_owned());
            rest = &rest[i + attr.len()..];
        }
    }
    out
}

#[test]
fn run_report_embeds_the_flight() {
    let (world, scenario) = example();
    let result = fly(&world, &scenario).unwrap();
    let html = run_html(&world, &scenario, &result, "single building");
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.trim_end().ends_with("</html>"));
    let data = embedded_data(&html).expect("the JSON blob parses");
    assert_eq!(data["kind"], "run");
    assert_eq!(data["buildings"].as_array().unwrap().len(), 1);
    assert_eq!(
        data["buildings"].as_array().unwrap().len(),
        world.footprints().count()
    );
    assert_eq!(
        data["walls"].as_array().unwrap().len(),
        world.obstacles().len()
    );
    assert_eq!(data["sensor_range_m"], 20.0);
    let run = &data["runs"][0];
    assert_eq!(run["outcome"], result.verdict.outcome.name());
    let trace = &run["trace"];
    let n = result.trajectory.len();
    assert!(n > 1000 && n <= MAX_SAMPLES, "{n} samples");
    for key in ["t", "e", "n", "h", "y", "s", "p", "te", "tn"] {
        assert_eq!(trace[key].as_array().unwrap().len(), n, "column {key}");
    }
    assert_eq!(trace["samples_total"], n);
    assert_eq!(trace["step"], 1);
    // The transitions are there and the trace agrees with them.
    let ts = run["transitions"].as_array().unwrap();
    assert_eq!(ts.len(), result.transitions.len());
    assert_eq!(ts[0]["to"], "STRAIGHT");
    assert!(ts.iter().any(|t| t["to"] == "HEAD_TO_CORNER"));
    for t in &result.transitions {
        assert_eq!(trace_state_at(&data, trace, t.t_s), t.to.name);
    }
    // Some sample processes a wall, by its index in "walls".
    let walls = world.obstacles().len() as i64;
    assert!(trace["p"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| (0..walls).contains(&p.as_i64().unwrap())));
    // The bounds hold the start and the target.
    let b: Vec<f64> = data["bounds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        b[0] <= 0.0 && b[1] <= 0.0 && b[2] >= 0.0 && b[3] >= 200.0,
        "{b:?}"
    );
    // The elements the viewer and the browser test rely on.
    for id in [
        "id=\"map\"",
        "id=\"slider\"",
        "id=\"play\"",
        "id=\"state\"",
        "id=\"time\"",
        "type=\"range\"",
    ] {
        assert!(html.contains(id), "{id}");
    }
    assert!(
        !html.contains("id=\"runs\""),
        "no batch table in a run report"
    );
}

#[test]
fn reports_fetch_nothing() {
    let (world, scenario) = example();
    let result = fly(&world, &scenario).unwrap();
    let run = run_html(
        &world,
        &scenario,
        &result,
        "a title with http://example.com in it",
    );
    let batch = BatchResult {
        runs: Vec::new(),
        skipped: Vec::new(),
    };
    let batch = batch_report(&world, &BatchView::new(&batch, "empty"));
    for html in [&run, &batch] {
        let refs = references(html);
        assert!(!refs.is_empty(), "the favicon link at least");
        for r in &refs {
            assert!(
                !r.contains("://") && !r.starts_with("//"),
                "external reference {r}"
            );
        }
        let lower = html.to_ascii_lowercase();
        assert!(!lower.contains("<script src"), "scripts are inline");
        assert!(!lower.contains("rel=\"stylesheet\""), "styles are inline");
        assert!(!lower.contains("@import"), "no imported styles");
        assert!(!lower.contains("url(http"), "no fetched CSS resources");
        // The only other URL is the SVG namespace the script creates elements in (and the
        // title, which is text).
        let urls = lower.matches("http://").count() + lower.matches("https://").count();
        let ns = lower.matches("http://www.w3.org/2000/svg").count();
        let title = lower.matches("http://example.com").count();
        assert_eq!(urls, ns + title, "unexpected URLs");
    }
}

#[test]
fn the_blob_and_the_title_are_escaped() {
    let (world, scenario) = example();
    let result = fly(&world, &scenario).unwrap();
    let nasty = "</script><script>alert(1)</script> <!-- & \"quotes\" 'single' ü";
    let html = run_html(&world, &scenario, &result, nasty);
    assert!(!html.contains("<script>alert"));
    assert!(!html.contains("<!-- &"));
    // Exactly the two script elements of the page end.
    assert_eq!(html.matches("</script>").count(), 2);
    let data = embedded_data(&html).unwrap();
    assert_eq!(data["title"], nasty);
    assert!(html.contains("<title>&lt;/script&gt;&lt;script&gt;alert(1)"));
}

#[test]
fn long_trajectories_are_decimated_keeping_every_transition() {
    let (world, mut scenario) = example();
    scenario.sim.dt_s = 0.001;
    let result = fly(&world, &scenario).unwrap();
    let n = result.trajectory.len();
    assert!(n > MAX_SAMPLES, "{n} samples");
    let html = run_html(&world, &scenario, &result, "fine steps");
    let data = embedded_data(&html).unwrap();
    let trace = &data["runs"][0]["trace"];
    let kept = trace["t"].as_array().unwrap().len();
    assert_eq!(trace["samples_total"], n);
    let changes = result
        .trajectory
        .windows(2)
        .filter(|w| w[0].state != w[1].state || w[0].processing != w[1].processing)
        .count();
    assert!(
        kept <= MAX_SAMPLES + 2 * changes + 1 && kept >= n / 2,
        "{kept} of {n} kept"
    );
    for t in &result.transitions {
        assert_eq!(trace_state_at(&data, trace, t.t_s), t.to.name);
        if let Some(from) = t.from {
            assert_eq!(trace_state_at(&data, trace, t.t_s - 1e-4), from.name);
        }
    }
    let last = trace["t"].as_array().unwrap().last().unwrap().as_f64();
    assert_eq!(last, Some(round6(result.trajectory[n - 1].t_s)));

    // The index rule itself.
    let idx = decimation_indices(&result.trajectory, MAX_SAMPLES);
    assert!(idx.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(idx.first(), Some(&0));
    assert_eq!(idx.last(), Some(&(n - 1)));
    let short = &result.trajectory[..100];
    assert_eq!(
        decimation_indices(short, 1000),
        (0..100).collect::<Vec<_>>()
    );
}

fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

#[test]
fn a_flight_without_a_trajectory_still_reports() {
    let (world, mut scenario) = example();
    scenario.sim.record_trajectory = false;
    let result = fly(&world, &scenario).unwrap();
    let html = run_html(&world, &scenario, &result, "no trajectory");
    let data = embedded_data(&html).unwrap();
    let run = &data["runs"][0];
    assert!(run["trace"].is_null());
    assert_eq!(
        run["path"].as_array().unwrap().len(),
        result.transitions.len()
    );
}

#[test]
fn batch_report_has_one_row_per_run() {
    let (world, scenario) = example();
    let area = Bounds {
        min: Vec2::new(-100.0, -20.0),
        max: Vec2::new(100.0, 220.0),
    };
    let plan = perimeter(&world, area, 80.0, 1.0).unwrap();
    let batch = run_batch(&world, &scenario, &plan, 2, &|| {}).unwrap();
    assert!(batch.runs.len() >= 5);
    // A full trajectory for the second run only.
    let rec = &batch.runs[1];
    let mut s = scenario.clone();
    s.start = rec.start;
    s.target = TargetTrack::Fixed(rec.target);
    let flown = fly(&world, &s).unwrap();
    let mut view = BatchView::new(&batch, "perimeter");
    view.trajectories.push(RunTrajectory {
        run: rec.index,
        samples: &flown.trajectory,
        scans: flown.scans.as_ref(),
    });
    let html = batch_report(&world, &view);
    let data = embedded_data(&html).unwrap();
    assert_eq!(data["kind"], "batch");
    assert!(html.contains("id=\"runs\""));
    let runs = data["runs"].as_array().unwrap();
    assert_eq!(runs.len(), batch.runs.len());
    for (row, rec) in runs.iter().zip(&batch.runs) {
        assert_eq!(row["index"], rec.index);
        assert_eq!(row["outcome"], rec.verdict.outcome.name());
        assert_eq!(row["class"], rec.class.name());
        for key in [
            "start",
            "target",
            "time_s",
            "path_length_m",
            "min_clearance_m",
            "min_target_distance_m",
        ] {
            assert!(!row[key].is_null(), "{key}");
        }
        if rec.index == batch.runs[1].index {
            assert_eq!(
                row["trace"]["t"].as_array().unwrap().len(),
                flown.trajectory.len()
            );
        } else {
            assert!(row["trace"].is_null());
            assert_eq!(row["path"].as_array().unwrap().len(), rec.path.len());
        }
    }
    assert_eq!(
        data["skipped"].as_array().unwrap().len(),
        batch.skipped.len()
    );
}

/// An enhanced flight's report names its own states and embeds its scans, a fan of rays per
/// scan with a range (or null, no return) for each.
#[test]
fn an_enhanced_flight_embeds_its_states_and_scans() {
    let (world, mut scenario) = example();
    scenario.guidance = mavguide_scenario::GuidanceConfig::Enhanced(Default::default());
    scenario.sensor = mavguide_sensors::SensorConfig::Scan(mavguide_sensors::DEFAULT_SCAN);
    let result = fly(&world, &scenario).unwrap();
    let html = run_html(&world, &scenario, &result, "enhanced");
    let data = embedded_data(&html).unwrap();
    assert_eq!(
        data["states"],
        serde_json::json!(["FOLLOW", "AVOID", "ESCAPE"])
    );
    assert_eq!(data["scan"]["rays"], 49);
    assert_eq!(data["scan"]["fov_deg"], 240.0);
    let trace = &data["runs"][0]["trace"];
    let scans = trace["scan"].as_array().unwrap();
    assert_eq!(scans.len(), trace["scan_t"].as_array().unwrap().len());
    assert!(
        scans.len() <= MAX_SCANS && scans.len() > 100,
        "{}",
        scans.len()
    );
    assert!(scans.iter().all(|s| s.as_array().unwrap().len() == 49));
    // The building is seen: some returns are numbers, the rest nulls.
    assert!(scans
        .iter()
        .flat_map(|s| s.as_array().unwrap())
        .any(Value::is_number));
    assert!(scans
        .iter()
        .flat_map(|s| s.as_array().unwrap())
        .any(Value::is_null));
}
