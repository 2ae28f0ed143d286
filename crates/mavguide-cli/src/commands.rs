//! The commands behind the parsed command line.

use crate::args::{
    CheckArgs, Cli, Command, GuidanceArg, MapArgs, RunArgs, SensorModelArg, VehicleArg,
};
use crate::Failure;
use mavguide_io::{RunReport, ScenarioFile};
use mavguide_maps::{load_map, Frame, LoadedMap, MapOptions};
use std::path::Path;

/// Runs the command.
pub fn dispatch(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Run(a) => run(a),
        Command::Check(a) => check(a),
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
    if let Some(v) = a.vehicle {
        file.vehicle.model = Some(
            match v {
                VehicleArg::Kinematic => "kinematic",
                VehicleArg::Mav6dof => "mav6dof",
            }
            .into(),
        );
    }
    if let Some(g) = a.guidance {
        file.guidance.mode = Some(
            match g {
                GuidanceArg::Thesis => "thesis",
                GuidanceArg::Enhanced => "enhanced",
            }
            .into(),
        );
    }
    if let Some(r) = a.range {
        file.sensor.range_m = Some(r);
    }
    if let Some(m) = a.sensor_model {
        file.sensor.model = Some(
            match m {
                SensorModelArg::Thesis => "thesis",
                SensorModelArg::Exact => "exact",
            }
            .into(),
        );
    }
    if let Some(t) = a.max_time {
        file.sim.max_time_s = Some(t);
    }
    let origin = a
        .scenario
        .as_ref()
        .map_or_else(|| "command line".to_owned(), |p| p.display().to_string());
    let mut built = file.build(&origin).map_err(input)?;
    built.scenario.sim.record_trajectory = a.trajectory.is_some();
    let map = read_map(&built.map, &a.map_args)?;
    let result = mavguide_sim::fly(&map.world, &built.scenario)
        .map_err(|e| Failure::Input(format!("{origin}: {e}")))?;
    if let Some(path) = &a.trajectory {
        mavguide_io::write_trajectory_csv(path, &result.trajectory)
            .map_err(|e| Failure::Other(e.to_string()))?;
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

fn check(a: CheckArgs) -> Result<(), Failure> {
    let map = read_map(&a.map, &a.map_args)?;
    let s = map.world.stats();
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
        println!("warnings: {}", map.warnings.len());
    }
    Ok(())
}
