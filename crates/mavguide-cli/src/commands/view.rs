//! `mavguide plot` and `mavguide report`: pictures and pages of a saved flight.

use super::{input, read_map, write_file, write_picture};
use crate::args::{PlotArgs, PlotKind, ReportArgs};
use crate::Failure;

pub(super) fn plot(a: PlotArgs) -> Result<(), Failure> {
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
