//! `mavguide plot` and `mavguide report`: pictures and pages of a saved flight.

use super::{input, read_map, write_file, write_picture};
use crate::args::{PlotArgs, PlotKind, ReportArgs};
use crate::Failure;

/// A run's JSON report has no trajectory to draw or replay: say what to give instead.
fn refuse_run_json(path: &std::path::Path) -> Result<(), Failure> {
    if path.extension().is_some_and(|e| e == "json") {
        return Err(Failure::Input(format!(
            "{}: a run's JSON holds no trajectory; write one with `mavguide run ... --trajectory FILE.csv` (or use `run --plot` / `run --report`)",
            path.display()
        )));
    }
    Ok(())
}

pub(super) fn plot(a: PlotArgs) -> Result<(), Failure> {
    refuse_run_json(&a.input)?;
    if mavguide_io::is_runs_csv(&a.input) {
        let map = read_map(&a.map, &a.map_args)?;
        let batch = refly(&a.input, &a.map, a.scenario.as_deref(), &map.world)?.batch;
        let runs: Vec<mavguide_plot::BatchRunView> = batch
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
        return write_picture(&a.output, &a.picture, |opts, format| {
            mavguide_plot::batch_map(&map.world, &runs, opts, format)
        });
    }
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

pub(super) fn report(a: ReportArgs) -> Result<(), Failure> {
    refuse_run_json(&a.input)?;
    if mavguide_io::is_runs_csv(&a.input) {
        let map = read_map(&a.map, &a.map_args)?;
        let Reflown {
            batch,
            flights,
            sensor_range_m,
        } = refly(&a.input, &a.map, a.scenario.as_deref(), &map.world)?;
        let mut view = mavguide_report::BatchView::new(
            &batch,
            format!("mavguide batch: {}", a.input.display()),
        );
        view.sensor_range_m = sensor_range_m;
        view.trajectories = flights
            .iter()
            .map(|(i, f)| mavguide_report::RunTrajectory {
                run: *i,
                samples: &f.trajectory,
            })
            .collect();
        return write_file(
            &a.output,
            mavguide_report::batch_report(&map.world, &view).as_bytes(),
        );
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

/// A batch re-flown from its runs CSV.
struct Reflown {
    batch: mavguide_experiments::BatchResult,
    /// Full flights (every step) of some runs, by run index.
    flights: Vec<(usize, mavguide_sim::FlightResult)>,
    sensor_range_m: f64,
}

/// Re-flies the runs of a `batch --out` file (the first sweep value's, for a sweep) with the
/// batch's scenario settings, checking that each reproduces the outcome and time written in the
/// file. Returns the batch, the full flights of its first run and of the first
/// [`REPORT_FAILED_TRAJECTORIES`](super::REPORT_FAILED_TRAJECTORIES) failures (for a
/// report's time slider), and the sensor range.
fn refly(
    csv: &std::path::Path,
    map_path: &std::path::Path,
    scenario: Option<&std::path::Path>,
    world: &mavguide_world::World,
) -> Result<Reflown, Failure> {
    let rows = mavguide_io::read_runs_csv(csv).map_err(input)?;
    let first_sweep = rows[0].sweep.clone();
    let rows: Vec<_> = rows
        .into_iter()
        .filter(|r| r.sweep == first_sweep)
        .collect();
    if let Some((p, v)) = &first_sweep {
        eprintln!(
            "note: {}: a sweep over {p}; showing its first value, {v}",
            csv.display()
        );
    }
    let mut source = match scenario {
        Some(p) => mavguide_io::ScenarioSource::read(p).map_err(input)?,
        None => mavguide_io::ScenarioSource::default(),
    };
    if let Some((p, v)) = &first_sweep {
        source
            .set(p, v)
            .map_err(|e| Failure::Input(format!("{}: sweep {p}: {e}", csv.display())))?;
    }
    let mut file = source.parse().map_err(input)?;
    file.map = Some(map_path.to_owned());
    file.start = Default::default();
    file.target = mavguide_io::TargetSpec {
        position: Some([0.0, 0.0]),
        track: None,
    };
    let label = scenario.map_or_else(
        || "default settings".to_owned(),
        |p| p.display().to_string(),
    );
    let template = file.build(&label).map_err(input)?.scenario;
    let mut runs = Vec::with_capacity(rows.len());
    let mut flights = Vec::new();
    let mut failures = 0;
    for (k, row) in rows.iter().enumerate() {
        let planned = mavguide_experiments::PlannedRun {
            index: row.index,
            start: mavguide_vehicle::Pose {
                position: row.start,
                heading: row.heading,
            },
            target: row.target,
        };
        let (record, flight) = mavguide_experiments::fly_run(world, &template, &planned)
            .map_err(|e| Failure::Input(format!("{}: {e}", csv.display())))?;
        let time = (record.time_s * 1e6).round() / 1e6;
        if record.outcome.name() != row.outcome || time != row.time_s {
            return Err(Failure::Input(format!(
                "{}: run {} does not reproduce ({} after {} s in the file, {} after {} s now): \
                 give the batch's --scenario (and the same map options)",
                csv.display(),
                row.index,
                row.outcome,
                row.time_s,
                record.outcome.name(),
                time
            )));
        }
        // As `batch --report`: full flights for the first run and the first failures.
        let failed = record.outcome != mavguide_sim::Outcome::Reached;
        if failed {
            failures += 1;
        }
        if k == 0 || (failed && failures <= super::REPORT_FAILED_TRAJECTORIES) {
            flights.push((record.index, flight));
        }
        runs.push(record);
    }
    Ok(Reflown {
        batch: mavguide_experiments::BatchResult {
            runs,
            skipped: Vec::new(),
        },
        flights,
        sensor_range_m: template.sensor.range_m,
    })
}
