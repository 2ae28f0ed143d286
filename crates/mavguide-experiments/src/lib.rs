//! Batches of flights over one map: the thesis's protocol of section 5.1 (starts every 25 m
//! around the edge of the environment, target opposite through the centre, initial heading
//! toward the centre) and seeded random start/target pairs; run in parallel, judged, classified
//! by failure mode (section 5.2), and summarised.
//!
//! Results are identical, bit for bit, at any thread count: each run is a pure function of the
//! map, the scenario template and its start/target, and results are kept in plan order.
#![deny(missing_docs)]

mod classify;
mod plan;
mod refly;
mod stats;

pub use classify::{FailureClass, HEADING_AWAY_WINDOW_S, LOOP_MIN_INTERVAL_S};
pub use plan::{
    perimeter, random_pairs, Plan, PlanError, PlannedRun, Skipped, MAX_AREA_SIDE_M,
    MAX_RANDOM_DRAWS, MAX_RUNS,
};
pub use refly::{first_and_failures, refly, RecordedRun, Reflown};
pub use stats::{median, quantile, wilson_interval, Summary};

use mavguide_core::Vec2;
use mavguide_scenario::{Prepared, Scenario};
use mavguide_sim::{Outcome, Verdict};
use mavguide_vehicle::Pose;
use mavguide_world::World;
use rayon::prelude::*;

/// Every how many steps a batch keeps a point of each path (for loop detection and plots).
pub const PATH_DECIMATION: usize = 10;

/// Yaw-rate commands smaller than this, rad/s, are "straight" when turn reversals are counted.
pub const TURN_DEAD_BAND_RPS: f64 = 0.05;

/// The number of times the commanded turn changes direction over `samples`.
pub fn turn_reversals(samples: &[mavguide_sim::Sample]) -> usize {
    let mut last = 0.0f64;
    let mut count = 0;
    for s in samples {
        let c = s.yaw_rate_cmd.rps();
        if c.abs() < TURN_DEAD_BAND_RPS {
            continue;
        }
        let sign = c.signum();
        if last != 0.0 && sign != last {
            count += 1;
        }
        last = sign;
    }
    count
}

fn per_second(count: usize, time_s: f64) -> f64 {
    if time_s > 0.0 {
        count as f64 / time_s
    } else {
        0.0
    }
}

/// One judged run of a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// Position in the plan (0-based).
    pub index: usize,
    /// Start pose.
    pub start: Pose,
    /// Stationary target.
    pub target: Vec2,
    /// How it ended and what it measured (an infeasible run: not flown, no distance).
    pub verdict: Verdict,
    /// Number of state changes (not counting the start-up one).
    pub transitions: usize,
    /// State changes per second of flight: the chatter measure.
    pub transitions_per_s: f64,
    /// Changes of commanded turn direction (left to right or back; commands within
    /// [`TURN_DEAD_BAND_RPS`] of zero count as neither): chatter measured the same way for
    /// every guidance mode.
    pub turn_reversals: usize,
    /// Turn reversals per second of flight.
    pub turn_reversals_per_s: f64,
    /// HEAD_TO_CORNER left with the aircraft heading more than 90 deg off the target (Fig. 5.2.3).
    pub missed_corners: usize,
    /// Failure mode (section 5.2).
    pub class: FailureClass,
    /// Length of the shortest path from the start to the target keeping the collision radius
    /// from every wall, m (`mavguide-judge`); `None` when there is none.
    pub optimal_length_m: Option<f64>,
    /// Success weighted by path length (Anderson et al. 2018): `S l / max(p, l)` with `S` 1 if
    /// reached, `l` the optimum, `p` the flown length; `None` for an infeasible run.
    pub spl: Option<f64>,
    /// Why the judge did not fly the run, if it did not.
    pub infeasible: Option<String>,
    /// The path, every [`PATH_DECIMATION`] steps, with the end point.
    pub path: Vec<Vec2>,
}

/// A whole batch.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchResult {
    /// Flown runs, in plan order.
    pub runs: Vec<RunRecord>,
    /// Starts that could not be flown.
    pub skipped: Vec<Skipped>,
}

/// A batch could not be set up.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchError(pub String);

impl core::fmt::Display for BatchError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BatchError {}

/// The most worker threads a batch may ask for.
pub const MAX_THREADS: usize = 1024;

/// Flies every planned run of `plan` with `template`'s sensors, guidance, vehicle and sim
/// settings, on `threads` worker threads (0 = rayon's default; at most [`MAX_THREADS`]),
/// calling `on_done` after each run (from any thread, in any order: for a progress bar only).
pub fn run_batch(
    world: &World,
    template: &Scenario,
    plan: &Plan,
    threads: usize,
    on_done: &(dyn Fn() + Sync),
) -> Result<BatchResult, BatchError> {
    if threads > MAX_THREADS {
        return Err(BatchError(format!(
            "{threads} threads; at most {MAX_THREADS}"
        )));
    }
    let prepared = template
        .prepare()
        .map_err(|e| BatchError(format!("scenario: {e}")))?;
    let judge = Judge::new(world, &prepared)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BatchError(format!("cannot start {threads} threads: {e}")))?;
    let runs = pool.install(|| {
        plan.runs
            .par_iter()
            .map(|planned| {
                let r = judge_and_fly(world, &prepared, &judge, planned).map(|(record, _)| record);
                on_done();
                r
            })
            .collect::<Result<Vec<_>, _>>()
    })?;
    Ok(BatchResult {
        runs,
        skipped: plan.skipped.clone(),
    })
}

/// A guidance flown from outside mavguide (a Python callable, a script) in a batch, in the
/// place of the scenario's own: told when each run starts, and asked when it ends whether its
/// steps went well (an agent cannot fail a step: it records its failure and reports it here).
pub trait Agent {
    /// The guidance that flies the runs.
    fn guidance(&mut self) -> &mut dyn mavguide_core::Guidance;
    /// Run `run` is about to fly.
    fn start_run(&mut self, run: &PlannedRun) -> Result<(), BatchError>;
    /// The run that started last has ended.
    fn end_run(&mut self) -> Result<(), BatchError>;
}

/// [`run_batch`] with `agent` flying every run, one after another on the calling thread (an
/// agent may hold a lock, as Python's), judged the same way: the runs of `plan` with the
/// sensor, vehicle, faults and sim settings of `prepared` (by [`Scenario::prepare_agent`]; its
/// guidance mode is not flown).
pub fn run_batch_agent(
    world: &World,
    prepared: &Prepared<'_>,
    plan: &Plan,
    agent: &mut dyn Agent,
    on_done: &dyn Fn(),
) -> Result<BatchResult, BatchError> {
    let judge = Judge::new(world, prepared)?;
    let mut runs = Vec::with_capacity(plan.runs.len());
    for planned in &plan.runs {
        let (record, _) = judge_then(world, &judge, planned, |planned| {
            agent.start_run(planned)?;
            let flown = prepared.fly_run_with(
                world,
                planned.start,
                planned.target,
                true,
                planned.index as u64,
                agent.guidance(),
            );
            agent.end_run()?;
            flown.map_err(|e| BatchError(format!("run {}: {e}", planned.index)))
        })?;
        runs.push(record);
        on_done();
    }
    Ok(BatchResult {
        runs,
        skipped: plan.skipped.clone(),
    })
}

/// Flies one planned run with `template`'s settings, as [`run_batch`] does, and returns both its
/// record and the whole flight (every step recorded): to re-fly runs of a batch for a report or a
/// picture, the same flight bit for bit.
pub fn fly_run(
    world: &World,
    template: &Scenario,
    planned: &PlannedRun,
) -> Result<(RunRecord, Option<mavguide_sim::FlightResult>), BatchError> {
    let prepared = template
        .prepare()
        .map_err(|e| BatchError(format!("scenario: {e}")))?;
    let judge = Judge::new(world, &prepared)?;
    judge_and_fly(world, &prepared, &judge, planned)
}

/// What the judge knows of a batch's map and aircraft (`mavguide-judge`): the shortest paths
/// and how the aircraft turns.
pub(crate) struct Judge<'w> {
    paths: mavguide_judge::ShortestPaths<'w>,
    turn: mavguide_core::TurnCapability,
    collision_radius_m: f64,
}

impl<'w> Judge<'w> {
    pub(crate) fn new(world: &'w World, prepared: &Prepared<'_>) -> Result<Self, BatchError> {
        let turn = prepared
            .judge_turn_capability()
            .map_err(|e| BatchError(format!("scenario: {e}")))?;
        let collision_radius_m = prepared.scenario().sim.collision_radius_m;
        Ok(Judge {
            paths: mavguide_judge::ShortestPaths::new(world, collision_radius_m),
            turn,
            collision_radius_m,
        })
    }

    /// The optimum, and why the run cannot be flown if it cannot.
    fn judge(&self, world: &World, planned: &PlannedRun) -> (Option<f64>, Option<String>) {
        let j = mavguide_judge::judge_run(
            &self.paths,
            world,
            planned.start.position,
            planned.start.heading,
            planned.target,
            &self.turn,
            self.collision_radius_m,
        );
        let optimal = j.optimal.as_ref().map(|p| p.length_m);
        let why = if !j.feasible_start() {
            Some("no manoeuvre of the aircraft avoids the walls from the start".to_owned())
        } else if optimal.is_none() {
            Some("no collision-free path leads from the start to the target".to_owned())
        } else {
            None
        };
        (optimal, why)
    }
}

/// Judges a planned run and, if it can be flown, flies it: the record, and the flight (every
/// step) unless the run was infeasible.
pub(crate) fn judge_and_fly(
    world: &World,
    prepared: &Prepared<'_>,
    judge: &Judge<'_>,
    planned: &PlannedRun,
) -> Result<(RunRecord, Option<mavguide_sim::FlightResult>), BatchError> {
    judge_then(world, judge, planned, |planned| {
        prepared
            .fly_run(
                world,
                planned.start,
                planned.target,
                true,
                planned.index as u64,
            )
            .map_err(|e| BatchError(format!("run {}: {e}", planned.index)))
    })
}

/// Judges a planned run and, if it can be flown, flies it by `fly` (every step recorded).
fn judge_then(
    world: &World,
    judge: &Judge<'_>,
    planned: &PlannedRun,
    fly: impl FnOnce(&PlannedRun) -> Result<mavguide_sim::FlightResult, BatchError>,
) -> Result<(RunRecord, Option<mavguide_sim::FlightResult>), BatchError> {
    let (optimal, infeasible) = judge.judge(world, planned);
    if let Some(why) = infeasible {
        return Ok((infeasible_record(planned, optimal, why), None));
    }
    let (mut record, flight) = record_of(world, planned, fly(planned)?);
    record.optimal_length_m = optimal;
    record.spl = optimal.map(|l| {
        let s = if record.verdict.outcome == Outcome::Reached {
            1.0
        } else {
            0.0
        };
        s * l / record.verdict.path_length_m.max(l)
    });
    Ok((record, Some(flight)))
}

fn infeasible_record(planned: &PlannedRun, optimal: Option<f64>, why: String) -> RunRecord {
    RunRecord {
        index: planned.index,
        start: planned.start,
        target: planned.target,
        verdict: Verdict {
            outcome: Outcome::Infeasible,
            time_s: 0.0,
            path_length_m: 0.0,
            min_clearance_m: f64::INFINITY,
            min_target_distance_m: planned.start.position.distance(planned.target),
            collision: None,
        },
        transitions: 0,
        transitions_per_s: 0.0,
        turn_reversals: 0,
        turn_reversals_per_s: 0.0,
        missed_corners: 0,
        class: FailureClass::Infeasible,
        optimal_length_m: optimal,
        spl: None,
        infeasible: Some(why),
        path: vec![planned.start.position],
    }
}

/// The record of `planned`'s flight `result` (before the judge's optimum is added).
fn record_of(
    world: &World,
    planned: &PlannedRun,
    result: mavguide_sim::FlightResult,
) -> (RunRecord, mavguide_sim::FlightResult) {
    let mut path: Vec<Vec2> = result
        .trajectory
        .iter()
        .step_by(PATH_DECIMATION)
        .map(|s| s.position)
        .collect();
    if let Some(last) = result.trajectory.last() {
        if path.last() != Some(&last.position) {
            path.push(last.position);
        }
    }
    let headings: Vec<_> = result
        .trajectory
        .iter()
        .step_by(PATH_DECIMATION)
        .map(|s| (s.t_s, s.position, s.heading))
        .collect();
    let transitions = result.transitions.len().saturating_sub(1);
    let reversals = turn_reversals(&result.trajectory);
    let missed_corners = classify::missed_corners(&result.transitions, planned.target);
    let class = classify::classify(world, &result, &headings);
    let record = RunRecord {
        index: planned.index,
        start: planned.start,
        target: planned.target,
        verdict: result.verdict,
        transitions,
        transitions_per_s: per_second(transitions, result.verdict.time_s),
        turn_reversals: reversals,
        turn_reversals_per_s: per_second(reversals, result.verdict.time_s),
        missed_corners,
        class,
        optimal_length_m: None,
        spl: None,
        infeasible: None,
        path,
    };
    (record, result)
}
