//! Re-flying the runs of a batch from what its runs file recorded: the flights are pure
//! functions of map, scenario, start and target, so they come back bit for bit, and a run that
//! does not is a sign of the wrong scenario or map, reported as such.

use crate::{judge_and_fly, BatchError, BatchResult, Judge, PlannedRun, RunRecord};
use mavguide_core::Vec2;
use mavguide_scenario::Scenario;
use mavguide_sim::{FlightResult, Outcome};
use mavguide_vehicle::Pose;
use mavguide_world::World;

/// A run as a runs file records it.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedRun {
    /// Plan index.
    pub index: usize,
    /// Start pose.
    pub start: Pose,
    /// Stationary target.
    pub target: Vec2,
    /// The outcome's name as recorded.
    pub outcome: String,
    /// Flight time as recorded, s (to the microsecond).
    pub time_s: f64,
}

/// A batch flown again from its record.
#[derive(Clone, Debug)]
pub struct Reflown {
    /// The runs, judged as in the batch.
    pub batch: BatchResult,
    /// Every step of the runs [`first_and_failures`] picks, by run index.
    pub flights: Vec<(usize, FlightResult)>,
}

/// The first run and the first `max_failed` runs that did not reach, in plan order: the runs a
/// batch report shows step by step.
pub fn first_and_failures(runs: &[RunRecord], max_failed: usize) -> Vec<usize> {
    let mut chosen: Vec<usize> = runs
        .iter()
        .filter(|r| !matches!(r.verdict.outcome, Outcome::Reached | Outcome::Infeasible))
        .map(|r| r.index)
        .take(max_failed)
        .collect();
    if let Some(r) = runs.first() {
        if !chosen.contains(&r.index) {
            chosen.insert(0, r.index);
        }
    }
    chosen
}

/// Flies `recorded` again with `template`'s settings, checking each run reproduces its recorded
/// outcome and time; keeps every step of [`first_and_failures`]`(.., max_failed)`.
pub fn refly(
    world: &World,
    template: &Scenario,
    recorded: &[RecordedRun],
    max_failed: usize,
) -> Result<Reflown, BatchError> {
    let prepared = template
        .prepare()
        .map_err(|e| BatchError(format!("scenario: {e}")))?;
    let judge = Judge::new(world, &prepared)?;
    let mut runs = Vec::with_capacity(recorded.len());
    let mut flights = Vec::new();
    let mut failures = 0;
    for (k, row) in recorded.iter().enumerate() {
        let planned = PlannedRun {
            index: row.index,
            start: row.start,
            target: row.target,
        };
        let (record, flight) = judge_and_fly(world, &prepared, &judge, &planned)?;
        let time = mavguide_sim::round_micro(record.verdict.time_s);
        if record.verdict.outcome.name() != row.outcome || time != row.time_s {
            return Err(BatchError(format!(
                "run {} does not reproduce ({} after {} s recorded, {} after {} s now): \
                 was it flown with another scenario or map?",
                row.index,
                row.outcome,
                row.time_s,
                record.verdict.outcome.name(),
                time
            )));
        }
        let failed = !matches!(
            record.verdict.outcome,
            Outcome::Reached | Outcome::Infeasible
        );
        failures += usize::from(failed);
        if let Some(flight) = flight.filter(|_| k == 0 || (failed && failures <= max_failed)) {
            flights.push((record.index, flight));
        }
        runs.push(record);
    }
    Ok(Reflown {
        batch: BatchResult {
            runs,
            skipped: Vec::new(),
        },
        flights,
    })
}
