//! Where the runs of a batch start and where they go.

use mavguide_core::{Heading, Num, Vec2};
use mavguide_vehicle::Pose;
use mavguide_world::{Bounds, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One run to fly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedRun {
    /// Position in the plan.
    pub index: usize,
    /// Start pose.
    pub start: Pose,
    /// Stationary target.
    pub target: Vec2,
}

/// A start that cannot be flown, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    /// Position in the plan.
    pub index: usize,
    /// Where it would have started.
    pub start: Vec2,
    /// Why not.
    pub reason: String,
}

/// The runs of a batch.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Plan {
    /// Runs to fly.
    pub runs: Vec<PlannedRun>,
    /// Runs that cannot be flown.
    pub skipped: Vec<Skipped>,
}

impl Plan {
    /// Keeps slice `k` of `n` (1-based; `batch --shard K/N`): the runs whose index is `k - 1`
    /// modulo `n`, so that every slice gets runs from all over the plan. The skipped starts
    /// stay with the first slice only, so that the slices together report each once.
    pub fn keep_shard(&mut self, k: usize, n: usize) {
        self.runs.retain(|r| r.index % n == k - 1);
        if k != 1 {
            self.skipped.clear();
        }
    }
}

/// The most runs one batch may plan.
pub const MAX_RUNS: usize = 100_000;

/// The longest side a batch area may have, metres (a city, with room to spare).
pub const MAX_AREA_SIDE_M: f64 = 100_000.0;

/// The most start/target draws the random protocol makes for a whole batch (a pair that takes
/// more than 10,000 is skipped; once this many are spent, the rest are).
pub const MAX_RANDOM_DRAWS: usize = 10_000_000;

/// A plan that cannot be made: an area or a count out of bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanError(pub String);

impl core::fmt::Display for PlanError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlanError {}

fn check_area(area: Bounds) -> Result<(), PlanError> {
    let (w, h) = (
        area.max.east - area.min.east,
        area.max.north - area.min.north,
    );
    if !(w.is_finite() && h.is_finite() && w >= 0.0 && h >= 0.0) {
        return Err(PlanError(format!(
            "the batch area must be finite with west <= east and south <= north, got {} x {} m",
            Num(w),
            Num(h)
        )));
    }
    if w > MAX_AREA_SIDE_M || h > MAX_AREA_SIDE_M {
        return Err(PlanError(format!(
            "the batch area is {} x {} m; at most {MAX_AREA_SIDE_M} m a side",
            Num(w),
            Num(h)
        )));
    }
    Ok(())
}

/// Why `p` can't be a start or target: inside a building, or within `clearance_m` of a wall.
fn blocked(world: &World, p: Vec2, clearance_m: f64) -> Option<String> {
    if let Some(f) = world.contains(p) {
        return Some(format!("inside building feature {f}"));
    }
    match world.nearest_wall(p) {
        Some((id, d)) if d <= clearance_m => Some(format!(
            "{d:.2} m from wall {} (within {clearance_m} m)",
            id.0
        )),
        _ => None,
    }
}

/// The thesis's protocol (section 5.1): starts every `spacing_m` along the edge of `area`,
/// counter-clockwise from its south-west corner, each run's target the point opposite through
/// the centre, initial heading toward the centre. Starts (or targets) inside a building or within
/// `clearance_m` of a wall are skipped. An area wider than [`MAX_AREA_SIDE_M`], or a spacing
/// giving more than [`MAX_RUNS`] starts, is an error.
pub fn perimeter(
    world: &World,
    area: Bounds,
    spacing_m: f64,
    clearance_m: f64,
) -> Result<Plan, PlanError> {
    check_area(area)?;
    let (w, s, e, n) = (area.min.east, area.min.north, area.max.east, area.max.north);
    let width = e - w;
    let height = n - s;
    let perimeter = 2.0 * (width + height);
    if !(spacing_m.is_finite() && spacing_m > 0.0) {
        return Err(PlanError(format!(
            "the spacing must be a positive number of metres, got {}",
            Num(spacing_m)
        )));
    }
    let count = (perimeter / spacing_m).round().max(1.0);
    if count > MAX_RUNS as f64 {
        return Err(PlanError(format!(
            "a start every {} m round a {} m edge is {} runs; at most {MAX_RUNS}",
            Num(spacing_m),
            Num(perimeter.round()),
            Num(count)
        )));
    }
    let count = count as usize;
    let center = Vec2::new((w + e) / 2.0, (s + n) / 2.0);
    let mut plan = Plan::default();
    for index in 0..count {
        // Arc length from the south-west corner, counter-clockwise: south edge east, east edge
        // north, north edge west, west edge south.
        let d = index as f64 * perimeter / count as f64;
        let p = if d < width {
            Vec2::new(w + d, s)
        } else if d < width + height {
            Vec2::new(e, s + (d - width))
        } else if d < 2.0 * width + height {
            Vec2::new(e - (d - width - height), n)
        } else {
            Vec2::new(w, n - (d - 2.0 * width - height))
        };
        let target = center + (center - p);
        push(world, &mut plan, index, p, target, clearance_m);
    }
    Ok(plan)
}

fn push(world: &World, plan: &mut Plan, index: usize, start: Vec2, target: Vec2, clearance_m: f64) {
    if let Some(reason) = blocked(world, start, clearance_m) {
        plan.skipped.push(Skipped {
            index,
            start,
            reason: format!("start {reason}"),
        });
    } else if let Some(reason) = blocked(world, target, clearance_m) {
        plan.skipped.push(Skipped {
            index,
            start,
            reason: format!("target {reason}"),
        });
    } else {
        let heading = if start == target {
            Heading::NORTH
        } else {
            Heading::bearing(start, (start + target) * 0.5)
        };
        plan.runs.push(PlannedRun {
            index,
            start: Pose {
                position: start,
                heading,
            },
            target,
        });
    }
}

/// `runs` random start/target pairs in the free space of `area`, at least `min_distance_m`
/// apart, each clear of every wall by `clearance_m`; initial heading toward the target. Seeded
/// with ChaCha8, so the same seed gives the same pairs on every platform. Gives up on a pair
/// after 10,000 draws and reports it skipped (and on all that are left once
/// [`MAX_RANDOM_DRAWS`] are spent). More than [`MAX_RUNS`] runs, or an area wider than
/// [`MAX_AREA_SIDE_M`], is an error.
pub fn random_pairs(
    world: &World,
    area: Bounds,
    runs: usize,
    seed: u64,
    min_distance_m: f64,
    clearance_m: f64,
) -> Result<Plan, PlanError> {
    check_area(area)?;
    if runs > MAX_RUNS {
        return Err(PlanError(format!("{runs} runs; at most {MAX_RUNS}")));
    }
    let mut budget = MAX_RANDOM_DRAWS;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draw = |rng: &mut ChaCha8Rng| {
        Vec2::new(
            rng.random_range(area.min.east..=area.max.east),
            rng.random_range(area.min.north..=area.max.north),
        )
    };
    let mut plan = Plan::default();
    for index in 0..runs {
        let mut found = None;
        let mut last = area.min;
        for _ in 0..10_000usize.min(budget) {
            budget -= 1;
            let a = draw(&mut rng);
            let b = draw(&mut rng);
            last = a;
            if a.distance(b) >= min_distance_m
                && blocked(world, a, clearance_m).is_none()
                && blocked(world, b, clearance_m).is_none()
            {
                found = Some((a, b));
                break;
            }
        }
        match found {
            Some((a, b)) => plan.runs.push(PlannedRun {
                index,
                start: Pose {
                    position: a,
                    heading: Heading::bearing(a, b),
                },
                target: b,
            }),
            None => plan.skipped.push(Skipped {
                index,
                start: last,
                reason: if budget == 0 {
                    format!("the batch's {MAX_RANDOM_DRAWS} draws are spent")
                } else {
                    "no free start/target pair found in 10000 draws".into()
                },
            }),
        }
    }
    Ok(plan)
}
