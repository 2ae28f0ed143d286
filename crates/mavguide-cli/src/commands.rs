//! The commands behind the parsed command line.

use crate::args::{
    AircraftArgs, AnalyzeArgs, AnalyzeWhat, BatchArgs, CheckArgs, CityArgs, Cli, Command, GenArgs,
    GenWhat, GuidanceArg, MapArgs, PictureArgs, PlotArgs, PlotKind, ProtocolArg, ReportArgs,
    RunArgs, ScenarioFlags, SensorModelArg, VehicleArg,
};
use crate::Failure;
use mavguide_io::{BatchReport, BatchRows, RunReport, ScenarioFile, ScenarioSource};
use mavguide_maps::{load_map, Frame, LoadedMap, MapOptions};
use mavguide_world::Bounds;
use std::path::Path;

/// Runs the command.
pub fn dispatch(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Run(a) => run(a),
        Command::Check(a) => check(a),
        Command::Batch(a) => batch(a),
        Command::Analyze(a) => analyze(a),
        Command::Gen(a) => gen(a),
        Command::Plot(a) => plot(a),
        Command::Report(a) => report(a),
    }
}

fn input<E: std::fmt::Display>(e: E) -> Failure {
    Failure::Input(e.to_string())
}

fn read_map(path: &Path, args: &MapArgs) -> Result<LoadedMap, Failure> {
    if let Some(m) = args.max_segment {
        if !(m.is_finite() && m > 0.0) {
            return Err(Failure::Input(format!(
                "--max-segment must be a positive number, got {m}"
            )));
        }
    }
    let opts = MapOptions {
        origin: args.origin,
        max_segment_m: args.max_segment,
    };
    let map = load_map(path, &opts).map_err(input)?;
    for w in &map.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(map)
}

fn run(a: RunArgs) -> Result<(), Failure> {
    let mut file = match &a.scenario {
        Some(p) => ScenarioFile::read(p).map_err(input)?,
        None => ScenarioFile::default(),
    };
    if let Some(m) = &a.map {
        file.map = Some(m.clone());
    }
    if let Some((e, n)) = a.start {
        file.start.position = Some([e, n]);
    }
    if let Some(h) = a.heading {
        file.start.heading_deg = Some(h);
    }
    if let Some((e, n)) = a.target {
        file.target.position = Some([e, n]);
        file.target.track = None;
    }
    apply_flags(&mut file, &a.flags);
    let origin = a
        .scenario
        .as_ref()
        .map_or_else(|| "command line".to_owned(), |p| p.display().to_string());
    let mut built = file.build(&origin).map_err(input)?;
    built.scenario.sim.record_trajectory =
        a.trajectory.is_some() || a.plot.is_some() || a.report.is_some();
    let map = read_map(&built.map, &a.map_args)?;
    let result = mavguide_sim::fly(&map.world, &built.scenario)
        .map_err(|e| Failure::Input(format!("{origin}: {e}")))?;
    if let Some(path) = &a.trajectory {
        mavguide_io::write_trajectory_csv(path, &result)
            .map_err(|e| Failure::Other(e.to_string()))?;
    }
    if let Some(path) = &a.plot {
        let target = &built.scenario.target;
        let view = mavguide_plot::FlightView::of(&result, target);
        write_picture(path, &a.picture, |opts, format| {
            mavguide_plot::map_flight(&map.world, &view, opts, format)
        })?;
    }
    if let Some(path) = &a.report {
        let view = mavguide_report::RunView {
            result: &result,
            target: &built.scenario.target,
            sensor_range_m: built.scenario.sensor.range_m,
            title: format!("mavguide run: {origin}"),
        };
        write_file(
            path,
            mavguide_report::run_report(&map.world, &view).as_bytes(),
        )?;
    }
    let report = RunReport::new(&result);
    if a.json {
        println!("{}", report.to_json());
    } else {
        println!("outcome: {} after {:.2} s", report.outcome, report.time_s);
        println!("path length: {:.1} m", report.path_length_m);
        println!(
            "closest approach to a wall: {:.2} m",
            report.min_clearance_m
        );
        println!(
            "closest approach to the target: {:.2} m",
            report.min_target_distance_m
        );
        if let Some(c) = &report.collision {
            println!(
                "collision: wall {} at ({:.2}, {:.2}), t = {:.2} s",
                c.obstacle, c.east, c.north, c.t_s
            );
        }
        println!("transitions:");
        for t in &report.transitions {
            println!(
                "  {:>7.2} s  ({:>8.2}, {:>8.2})  {} -> {}",
                t.t_s,
                t.east,
                t.north,
                t.from.unwrap_or("start"),
                t.to
            );
        }
    }
    Ok(())
}

/// The least turn radius of the default kinematic aircraft, m: 10 m/s at its 2 rad/s limit.
const MIN_TURN_RADIUS_M: f64 = 5.0;

fn check(a: CheckArgs) -> Result<(), Failure> {
    let map = read_map(&a.map, &a.map_args)?;
    let s = map.world.stats();
    let passage = mavguide_gen::narrowest_passage(&map.world);
    let too_narrow = 2.0 * MIN_TURN_RADIUS_M;
    if let Some(p) = &passage {
        if p.narrowest_m < too_narrow {
            eprintln!(
                "warning: {}: features {} and {} are only {:.2} m apart near ({:.1}, {:.1}), narrower than the aircraft can turn in (2 x {MIN_TURN_RADIUS_M} m)",
                a.map.display(),
                p.between.0,
                p.between.1,
                p.narrowest_m,
                p.at.0.east,
                p.at.0.north
            );
        }
    }
    let passage_json = passage.as_ref().map(|p| {
        serde_json::json!({
            "width_m": p.narrowest_m,
            "between": [p.between.0, p.between.1],
            "at": [[p.at.0.east, p.at.0.north], [p.at.1.east, p.at.1.north]],
            "narrower_than_turn_m": p.narrowest_m < too_narrow,
        })
    });
    let frame = match map.frame {
        Frame::Local => serde_json::json!({"kind": "local"}),
        Frame::Wgs84 {
            origin_lat_deg,
            origin_lon_deg,
        } => {
            serde_json::json!({"kind": "wgs84", "origin_lat_deg": origin_lat_deg, "origin_lon_deg": origin_lon_deg})
        }
    };
    if a.json {
        let v = serde_json::json!({
            "map": a.map.display().to_string(),
            "frame": frame,
            "obstacles": s.obstacles,
            "buildings": s.buildings,
            "walls": s.walls,
            "rings": s.rings,
            "holes": s.holes,
            "segment_length_m": {"min": s.min_segment_m, "mean": s.mean_segment_m, "max": s.max_segment_m},
            "bounds": {"west": s.bounds.min.east, "south": s.bounds.min.north, "east": s.bounds.max.east, "north": s.bounds.max.north},
            "inside_corners": s.inside_corners,
            "outside_corners": s.outside_corners,
            "skipped_geometries": map.skipped_geometries,
            "narrowest_passage": passage_json,
            "area": map.area.map(|b| [b.min.east, b.min.north, b.max.east, b.max.north]),
            "warnings": map.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!("map: {}", a.map.display());
        match map.frame {
            Frame::Local => println!("frame: local (east, north metres)"),
            Frame::Wgs84 {
                origin_lat_deg,
                origin_lon_deg,
            } => println!(
                "frame: WGS84, projected about lat {origin_lat_deg:.6}, lon {origin_lon_deg:.6}"
            ),
        }
        println!(
            "obstacles: {} wall segments ({} buildings, {} free-standing walls, {} courtyards)",
            s.obstacles, s.buildings, s.walls, s.holes
        );
        println!(
            "segment length: min {:.1} m, mean {:.1} m, max {:.1} m",
            s.min_segment_m, s.mean_segment_m, s.max_segment_m
        );
        println!(
            "bounding box: east {:.1} to {:.1} m, north {:.1} to {:.1} m ({:.1} x {:.1} m)",
            s.bounds.min.east,
            s.bounds.max.east,
            s.bounds.min.north,
            s.bounds.max.north,
            s.bounds.max.east - s.bounds.min.east,
            s.bounds.max.north - s.bounds.min.north
        );
        println!(
            "corners: {} inside (< 120 deg free space), {} outside (> 240 deg)",
            s.inside_corners, s.outside_corners
        );
        match &passage {
            Some(p) => println!(
                "narrowest passage between buildings: {:.2} m (features {} and {}, near ({:.1}, {:.1}))",
                p.narrowest_m, p.between.0, p.between.1, p.at.0.east, p.at.0.north
            ),
            None => println!("narrowest passage between buildings: none (fewer than two)"),
        }
        if let Some(b) = map.area {
            println!(
                "declared area: east {:.1} to {:.1} m, north {:.1} to {:.1} m",
                b.min.east, b.max.east, b.min.north, b.max.north
            );
        }
        println!("warnings: {}", map.warnings.len());
    }
    Ok(())
}

/// Flags that override the scenario file's fields, for `run` and `batch`.
fn apply_flags(file: &mut ScenarioFile, f: &ScenarioFlags) {
    if let Some(v) = f.vehicle {
        file.vehicle.model = Some(
            match v {
                VehicleArg::Kinematic => "kinematic",
                VehicleArg::Mav6dof => "mav6dof",
            }
            .into(),
        );
    }
    if let Some(g) = f.guidance {
        file.guidance.mode = Some(
            match g {
                GuidanceArg::Thesis => "thesis",
                GuidanceArg::Enhanced => "enhanced",
            }
            .into(),
        );
    }
    if let Some(r) = f.range {
        file.sensor.range_m = Some(r);
    }
    if let Some(m) = f.sensor_model {
        file.sensor.model = Some(
            match m {
                SensorModelArg::Thesis => "thesis",
                SensorModelArg::Exact => "exact",
            }
            .into(),
        );
    }
    if let Some(t) = f.max_time {
        file.sim.max_time_s = Some(t);
    }
}

fn batch(a: BatchArgs) -> Result<(), Failure> {
    if !(a.spacing.is_finite() && a.spacing > 0.0) {
        return Err(Failure::Input(format!(
            "--spacing must be a positive number of metres, got {}",
            a.spacing
        )));
    }
    if !(a.min_distance.is_finite() && a.min_distance >= 0.0) {
        return Err(Failure::Input(format!(
            "--min-distance must be >= 0, got {}",
            a.min_distance
        )));
    }
    if a.threads == Some(0) {
        return Err(Failure::Input("--threads must be at least 1".into()));
    }
    let source = match &a.scenario {
        Some(p) => ScenarioSource::read(p).map_err(input)?,
        None => ScenarioSource::default(),
    };
    let origin = a
        .scenario
        .as_ref()
        .map_or_else(|| "command line".to_owned(), |p| p.display().to_string());
    // One batch per sweep value, or one batch.
    let (sweep_param, sweep_values): (Option<String>, Vec<Option<String>>) = match &a.sweep {
        None => (None, vec![None]),
        Some(spec) => {
            let (param, values) = spec.split_once('=').ok_or_else(|| {
                Failure::Input(format!("--sweep: expected PARAM=v1,v2,..., got `{spec}`"))
            })?;
            let values: Vec<Option<String>> = values
                .split(',')
                .map(|v| v.trim())
                .filter(|v| !v.is_empty())
                .map(|v| Some(v.to_owned()))
                .collect();
            if values.is_empty() {
                return Err(Failure::Input(format!("--sweep {param}: no values given")));
            }
            (Some(param.trim().to_owned()), values)
        }
    };
    let mut templates = Vec::new();
    for value in &sweep_values {
        let mut src = source.clone();
        if let (Some(p), Some(v)) = (&sweep_param, value) {
            if p.starts_with("start.") || p.starts_with("target.") || p == "map" {
                return Err(Failure::Input(format!(
                    "--sweep {p}: the batch protocol sets starts, targets and the map"
                )));
            }
            src.set(p, v)
                .map_err(|e| Failure::Input(format!("--sweep {p}: {e}")))?;
        }
        let mut file = src.parse().map_err(input)?;
        if let Some(m) = &a.map {
            file.map = Some(m.clone());
        }
        apply_flags(&mut file, &a.flags);
        // The protocol sets every run's start and target.
        file.start = Default::default();
        file.target = mavguide_io::TargetSpec {
            position: Some([0.0, 0.0]),
            track: None,
        };
        let label = match (&sweep_param, value) {
            (Some(p), Some(v)) => format!("{origin} with {p} = {v}"),
            _ => origin.clone(),
        };
        templates.push(file.build(&label).map_err(input)?);
    }
    let map_path = templates[0].map.clone();
    let map = read_map(&map_path, &a.map_args)?;
    let world = &map.world;
    let area = match a.area {
        Some((w, s, e, n)) => Bounds {
            min: mavguide_core::Vec2::new(w, s),
            max: mavguide_core::Vec2::new(e, n),
        },
        None => map.area.unwrap_or_else(|| world.bounds()),
    };
    let clearance = templates[0].scenario.sim.capture_radius_m;
    let plan = match a.protocol {
        ProtocolArg::Perimeter => {
            mavguide_experiments::perimeter(world, area, a.spacing, clearance)
        }
        ProtocolArg::Random => mavguide_experiments::random_pairs(
            world,
            area,
            a.runs,
            a.seed,
            a.min_distance,
            clearance,
        ),
    };
    let threads = a.threads.unwrap_or(0);
    let total = (plan.runs.len() * templates.len()) as u64;
    let progress = progress_bar(total, a.json);
    let mut results = Vec::new();
    for t in &templates {
        let tick = || {
            if let Some(p) = &progress {
                p.inc(1);
            }
        };
        let r = mavguide_experiments::run_batch(world, &t.scenario, &plan, threads, &tick)
            .map_err(|e| Failure::Input(e.to_string()))?;
        results.push(r);
    }
    if let Some(p) = &progress {
        p.finish_and_clear();
    }
    if let Some(out) = &a.out {
        let rows: Vec<BatchRows> = results
            .iter()
            .zip(&sweep_values)
            .map(|(b, v)| BatchRows {
                sweep: sweep_param.as_deref().zip(v.as_deref()),
                batch: b,
            })
            .collect();
        mavguide_io::write_runs_csv(out, &rows).map_err(|e| Failure::Other(e.to_string()))?;
    }
    if let Some(path) = &a.plot {
        let runs: Vec<mavguide_plot::BatchRunView> = results[0]
            .runs
            .iter()
            .map(|r| mavguide_plot::BatchRunView {
                path: &r.path,
                start: r.start.position,
                target: r.target,
                outcome: r.outcome,
                collision: r.collision.map(|c| c.position),
            })
            .collect();
        write_picture(path, &a.picture, |opts, format| {
            mavguide_plot::batch_map(world, &runs, opts, format)
        })?;
    }
    if let Some(path) = &a.report {
        let first = &results[0];
        // Re-fly the failures (and the first run) with every step recorded, so that the report's
        // time slider works for them. Deterministic: the same flights as in the batch.
        let mut chosen: Vec<usize> = first
            .runs
            .iter()
            .filter(|r| r.outcome != mavguide_sim::Outcome::Reached)
            .map(|r| r.index)
            .take(12)
            .collect();
        if let Some(r) = first.runs.first() {
            if !chosen.contains(&r.index) {
                chosen.insert(0, r.index);
            }
        }
        let template = &templates[0].scenario;
        let mut flown = Vec::new();
        for r in first.runs.iter().filter(|r| chosen.contains(&r.index)) {
            let mut s = template.clone();
            s.start = r.start;
            s.target = mavguide_sim::TargetTrack::Fixed(r.target);
            s.sim.record_trajectory = true;
            let f = mavguide_sim::fly(world, &s).map_err(|e| Failure::Other(e.to_string()))?;
            flown.push((r.index, f));
        }
        let mut view = mavguide_report::BatchView::new(
            first,
            format!("mavguide batch: {}", map_path.display()),
        );
        view.sensor_range_m = template.sensor.range_m;
        view.trajectories = flown
            .iter()
            .map(|(i, f)| mavguide_report::RunTrajectory {
                run: *i,
                samples: &f.trajectory,
            })
            .collect();
        write_file(path, mavguide_report::batch_report(world, &view).as_bytes())?;
    }
    let reports: Vec<BatchReport> = results.iter().map(BatchReport::new).collect();
    if a.json {
        let v = match &sweep_param {
            None => serde_json::to_value(&reports[0]).expect("json"),
            Some(p) => serde_json::json!({
                "sweep": {
                    "param": p,
                    "points": sweep_values.iter().zip(&reports).map(|(v, r)| {
                        let mut o = serde_json::to_value(r).expect("json");
                        o["value"] = serde_json::Value::String(v.clone().unwrap_or_default());
                        o
                    }).collect::<Vec<_>>(),
                }
            }),
        };
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        print_batch_table(
            &map_path,
            area,
            &plan,
            &sweep_param,
            &sweep_values,
            &results,
            &reports,
        );
    }
    Ok(())
}

fn progress_bar(total: u64, quiet: bool) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed} elapsed, {eta} left",
        )
        .expect("template"),
    );
    Some(bar)
}

fn fmt_m(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{v:.2}"))
}

fn print_batch_table(
    map: &Path,
    area: Bounds,
    plan: &mavguide_experiments::Plan,
    sweep_param: &Option<String>,
    sweep_values: &[Option<String>],
    results: &[mavguide_experiments::BatchResult],
    reports: &[BatchReport],
) {
    println!(
        "batch over {}: area east {:.1}..{:.1} m, north {:.1}..{:.1} m; {} runs planned, {} skipped",
        map.display(),
        area.min.east,
        area.max.east,
        area.min.north,
        area.max.north,
        plan.runs.len(),
        plan.skipped.len()
    );
    for k in &plan.skipped {
        println!(
            "  skipped start {} at ({:.1}, {:.1}): {}",
            k.index, k.start.east, k.start.north, k.reason
        );
    }
    println!();
    let param = sweep_param.as_deref().unwrap_or("");
    println!(
        "{:>12} {:>5} {:>7} {:>8} {:>7} {:>17} {:>10} {:>10} {:>6} {:>7} {:>9}",
        if param.is_empty() { "" } else { "value" },
        "runs",
        "reached",
        "collided",
        "timeout",
        "success (95% CI)",
        "clear. m",
        "miss med m",
        "loops",
        "missed",
        "trans/s"
    );
    for (v, r) in sweep_values.iter().zip(reports) {
        println!(
            "{:>12} {:>5} {:>7} {:>8} {:>7} {:>5.1}% ({:>4.1}-{:>5.1}) {:>10} {:>10} {:>6} {:>7} {:>9.3}",
            v.as_deref().unwrap_or(""),
            r.runs,
            r.reached,
            r.collided,
            r.timeout,
            100.0 * r.success_rate,
            100.0 * r.success_ci95[0],
            100.0 * r.success_ci95[1],
            fmt_m(r.min_clearance_m),
            fmt_m(r.median_min_target_distance_m),
            r.loops,
            r.missed_corners,
            r.mean_transitions_per_s
        );
    }
    if !param.is_empty() {
        println!("(sweep over {param})");
    }
    for (v, b) in sweep_values.iter().zip(results) {
        let failures: Vec<_> = b
            .runs
            .iter()
            .filter(|r| r.outcome != mavguide_sim::Outcome::Reached)
            .collect();
        if failures.is_empty() {
            continue;
        }
        println!();
        match v {
            Some(v) => println!("failures at {param} = {v}:"),
            None => println!("failures:"),
        }
        for r in failures {
            println!(
                "  run {:>3}: ({:>7.1}, {:>7.1}) -> ({:>7.1}, {:>7.1})  {:<9} {:<22} after {:.1} s",
                r.index,
                r.start.position.east,
                r.start.position.north,
                r.target.east,
                r.target.north,
                r.outcome.name(),
                r.class.name(),
                r.time_s
            );
        }
    }
}

/// Renders a picture in the format `path`'s extension names and writes it.
fn write_picture(
    path: &Path,
    picture: &PictureArgs,
    draw: impl FnOnce(
        &mavguide_plot::PlotOptions,
        mavguide_plot::Format,
    ) -> Result<Vec<u8>, mavguide_plot::PlotError>,
) -> Result<(), Failure> {
    let format = mavguide_plot::Format::from_path(path).ok_or_else(|| {
        Failure::Input(format!(
            "{}: the picture must be .svg or .png",
            path.display()
        ))
    })?;
    let mut opts = mavguide_plot::PlotOptions::default();
    if let Some(size) = picture.size {
        opts.size_px = size;
    }
    opts.zoom = picture.zoom;
    opts.show_endpoints = picture.endpoints;
    opts.title = picture.title.clone();
    let bytes =
        draw(&opts, format).map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
    std::fs::write(path, bytes).map_err(|e| Failure::Other(format!("{}: {e}", path.display())))
}

fn plot(a: PlotArgs) -> Result<(), Failure> {
    let flight = mavguide_io::read_trajectory_csv(&a.input).map_err(input)?;
    let map = read_map(&a.map, &a.map_args)?;
    let (target, collision) = replay(&flight, &map.world);
    let view = mavguide_plot::FlightView {
        samples: &flight.samples,
        transitions: &flight.transitions,
        collision,
        target: &target,
        label: None,
    };
    write_picture(&a.output, &a.picture, |opts, format| match a.kind {
        PlotKind::Map => mavguide_plot::map_flight(&map.world, &view, opts, format),
        PlotKind::Series => mavguide_plot::time_series(&view, Some(&map.world), opts, format),
    })
}

fn aircraft_params(a: &AircraftArgs) -> Result<mavguide_mav6dof::MavParams, Failure> {
    match &a.params {
        None => Ok(mavguide_mav6dof::MavParams::default()),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
            mavguide_mav6dof::MavParams::from_toml_str(&text)
                .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))
        }
    }
}

fn print_json(v: &impl serde::Serialize) {
    println!("{}", serde_json::to_string_pretty(v).expect("json"));
}

fn analyze(a: AnalyzeArgs) -> Result<(), Failure> {
    use mavguide_mav6dof::analysis;
    let bad = |e: mavguide_mav6dof::Mav6DofError| Failure::Input(e.to_string());
    match a.what {
        AnalyzeWhat::Trim { speed, aircraft } => {
            let p = aircraft_params(&aircraft)?;
            let t = analysis::trim_level(&p, speed).map_err(bad)?;
            if aircraft.json {
                print_json(&t);
            } else {
                println!("level trim at {:.2} m/s:", t.speed_mps);
                println!("  alpha     {:8.3} deg", t.alpha_deg);
                println!("  elevator  {:8.3} deg", t.elevator_deg);
                println!("  throttle  {:8.4}", t.throttle);
                println!("  thrust    {:8.4} N", t.thrust_n);
                println!("  CL        {:8.4}", t.cl);
                println!("  CD        {:8.4}", t.cd);
            }
        }
        AnalyzeWhat::Step {
            yaw_rate,
            duration,
            plot,
            aircraft,
        } => {
            let p = aircraft_params(&aircraft)?;
            let r = analysis::step_response(&p, yaw_rate, duration).map_err(bad)?;
            if let Some(path) = &plot {
                write_step_plot(path, &r)?;
            }
            if aircraft.json {
                let mut v = serde_json::to_value(&r).expect("json");
                v.as_object_mut().expect("object").remove("series");
                print_json(&v);
            } else {
                let ms =
                    |x: Option<f64>| x.map_or("never".to_owned(), |s| format!("{:.1} ms", s * 1e3));
                println!(
                    "heading-rate step to {:.3} rad/s from level trim:",
                    r.command_rps
                );
                println!("  rise to 90 % (heading rate) {}", ms(r.rise_time_90_s));
                println!(
                    "  rise to 90 % (body yaw rate) {}",
                    ms(r.yaw_rate_rise_time_90_s)
                );
                println!(
                    "  rise to 90 % (course rate)  {}",
                    ms(r.course_rate_rise_time_90_s)
                );
                println!(
                    "  overshoot                   {:.1} %",
                    100.0 * r.overshoot_frac
                );
                println!("  max bank                    {:.1} deg", r.max_bank_deg);
                println!("  max rudder                  {:.1} deg", r.max_rudder_deg);
                println!(
                    "  altitude band               {:.2} to {:.2} m",
                    r.altitude_min_m, r.altitude_max_m
                );
                println!("  steady: heading rate {:.3} rad/s, bank {:.1} deg, alpha {:.2} deg, elevator {:.2} deg, airspeed {:.2} m/s",
                    r.final_heading_rate_rps, r.final_bank_deg, r.final_alpha_deg, r.final_elevator_deg, r.final_airspeed_mps);
            }
        }
        AnalyzeWhat::TurnCapability { speeds, aircraft } => {
            let p = aircraft_params(&aircraft)?;
            let rows = analysis::turn_capability(&p, &speeds).map_err(bad)?;
            if aircraft.json {
                print_json(&serde_json::json!({ "rows": rows }));
            } else {
                println!(
                    "turn capability (Figure 4.2.1; formula with the 1/2 of the dynamic pressure):"
                );
                println!(
                    "{:>9} {:>12} {:>14} {:>12} {:>16}",
                    "speed m/s", "n max", "max rate rad/s", "min radius m", "sustained rad/s"
                );
                for r in rows {
                    println!(
                        "{:>9.1} {:>12.2} {:>14.2} {:>12.2} {:>16.2}",
                        r.speed_mps,
                        r.load_factor_max,
                        r.max_turn_rate_rps,
                        r.min_radius_m,
                        r.sustained_turn_rate_rps
                    );
                }
            }
        }
        AnalyzeWhat::Modes { speed, aircraft } => {
            let p = aircraft_params(&aircraft)?;
            let modes = analysis::modes(&p, speed).map_err(bad)?;
            if aircraft.json {
                print_json(&serde_json::json!({ "speed_mps": speed, "modes": modes }));
            } else {
                println!("open-loop modes about level trim at {speed:.2} m/s:");
                for m in modes {
                    println!("  {:<16} {:>9.3} {:>+9.3}i", m.name, m.re, m.im);
                }
            }
        }
    }
    Ok(())
}

/// The step response as a time series, through the plotting crate's flight view.
fn write_step_plot(path: &Path, r: &mavguide_mav6dof::StepReport) -> Result<(), Failure> {
    use mavguide_core::{Heading, State, Vec2, YawRate};
    let mut heading = 0.0;
    let mut last_t = 0.0;
    let samples: Vec<mavguide_sim::Sample> = r
        .series
        .iter()
        .map(|&(t, rate, bank_deg, altitude)| {
            heading += rate * (t - last_t);
            last_t = t;
            mavguide_sim::Sample {
                t_s: t,
                position: Vec2::default(),
                heading: Heading::from_radians(heading),
                yaw_rate_cmd: YawRate::from_rps(r.command_rps),
                yaw_rate: YawRate::from_rps(rate),
                state: State::Straight,
                processing: None,
                target: Vec2::default(),
                telemetry: mavguide_vehicle::Telemetry {
                    altitude_m: Some(altitude),
                    bank_rad: Some(bank_deg.to_radians()),
                    ..Default::default()
                },
            }
        })
        .collect();
    let target = mavguide_sim::TargetTrack::Fixed(Vec2::default());
    let view = mavguide_plot::FlightView {
        samples: &samples,
        transitions: &[],
        collision: None,
        target: &target,
        label: Some(format!("heading-rate step to {:.2} rad/s", r.command_rps)),
    };
    write_picture(path, &PictureArgs::default(), |opts, format| {
        mavguide_plot::time_series(&view, None, opts, format)
    })
}

fn gen(a: GenArgs) -> Result<(), Failure> {
    let GenWhat::City(c) = a.what;
    city(c)
}

fn city(c: CityArgs) -> Result<(), Failure> {
    let preset: mavguide_gen::Preset = c.preset.parse().map_err(input)?;
    let mut params = preset.params();
    if let Some((w, h)) = c.area_size {
        params.area_m = (w, h);
    }
    if let Some(w) = c.street_width {
        params.street_width_m = w;
    }
    if let Some(n) = c.obstacles {
        params.obstacles = n;
    }
    if let Some(s) = &c.segments {
        params.segment_length_m = (s[0], s[1], s[2]);
    }
    if let Some(j) = c.jitter {
        params.jitter_m = j;
    }
    let city = mavguide_gen::generate_city(&params, c.seed).map_err(input)?;
    let text = mavguide_maps::write::to_geojson_local(&city.features, Some(city.properties()));
    std::fs::write(&c.output, text)
        .map_err(|e| Failure::Other(format!("{}: {e}", c.output.display())))?;
    let (world, _) = mavguide_world::World::build(city.features.clone(), &Default::default())
        .map_err(|e| Failure::Other(format!("generated map is invalid: {e}")))?;
    let s = world.stats();
    eprintln!(
        "wrote {}: {} ({} buildings, {} wall segments, {:.1}/{:.1}/{:.1} m min/mean/max, seed {})",
        c.output.display(),
        preset.name(),
        s.buildings,
        s.obstacles,
        s.min_segment_m,
        s.mean_segment_m,
        s.max_segment_m,
        c.seed
    );
    Ok(())
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    std::fs::write(path, bytes).map_err(|e| Failure::Other(format!("{}: {e}", path.display())))
}

fn report(a: ReportArgs) -> Result<(), Failure> {
    if a.input.extension().is_some_and(|e| e == "json") {
        return Err(Failure::Input(format!(
            "{}: a run's JSON holds no trajectory; write one with `mavguide run ... --trajectory FILE.csv` (or use `run --report`)",
            a.input.display()
        )));
    }
    if !(a.range.is_finite() && a.range > 0.0) {
        return Err(Failure::Input(format!(
            "--range must be positive, got {}",
            a.range
        )));
    }
    let flight = mavguide_io::read_trajectory_csv(&a.input).map_err(input)?;
    let map = read_map(&a.map, &a.map_args)?;
    let (target, collision) = replay(&flight, &map.world);
    let last = flight.samples.last().expect("a trajectory file has rows");
    let first = flight.samples.first().expect("a trajectory file has rows");
    let outcome = match flight.outcome.as_deref() {
        Some("reached") => mavguide_sim::Outcome::Reached,
        Some("collided") => mavguide_sim::Outcome::Collided,
        _ => mavguide_sim::Outcome::Timeout,
    };
    let path_length_m = flight
        .samples
        .windows(2)
        .map(|w| w[0].position.distance(w[1].position))
        .sum();
    let result = mavguide_sim::FlightResult {
        outcome,
        time_s: last.t_s - first.t_s,
        path_length_m,
        min_clearance_m: flight
            .samples
            .iter()
            .filter_map(|s| map.world.nearest_wall(s.position).map(|(_, d)| d))
            .fold(f64::INFINITY, f64::min),
        min_target_distance_m: flight
            .samples
            .iter()
            .map(|s| s.position.distance(s.target))
            .fold(f64::INFINITY, f64::min),
        collision,
        transitions: flight.transitions.clone(),
        trajectory: flight.samples.clone(),
    };
    let view = mavguide_report::RunView {
        result: &result,
        target: &target,
        sensor_range_m: a.range,
        title: format!("mavguide run: {}", a.input.display()),
    };
    write_file(
        &a.output,
        mavguide_report::run_report(&map.world, &view).as_bytes(),
    )
}

/// The target track and the collision a trajectory file implies.
fn replay(
    flight: &mavguide_io::TrajectoryFile,
    world: &mavguide_world::World,
) -> (mavguide_sim::TargetTrack, Option<mavguide_sim::Collision>) {
    let last = flight.samples.last().expect("a trajectory file has rows");
    let collision =
        (flight.outcome.as_deref() == Some("collided")).then(|| mavguide_sim::Collision {
            t_s: last.t_s,
            position: last.position,
            obstacle: world
                .nearest_wall(last.position)
                .map_or(mavguide_core::ObstacleId(0), |(id, _)| id),
        });
    let mut track: Vec<(f64, mavguide_core::Vec2)> = Vec::new();
    for s in &flight.samples {
        if track.last().map(|&(_, p)| p) != Some(s.target) {
            track.push((s.t_s, s.target));
        }
    }
    let target = if track.len() == 1 {
        mavguide_sim::TargetTrack::Fixed(track[0].1)
    } else {
        mavguide_sim::TargetTrack::Track(track)
    };
    (target, collision)
}
