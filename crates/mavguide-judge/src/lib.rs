//! mavguide-judge: what the judge knows that the aircraft does not.
//!
//! With the full map in hand, the judge answers two questions about a run:
//!
//! 1. **How short could the flight have been?** [`ShortestPaths`] precomputes, per map and
//!    clearance, the convex corners pushed out by the clearance and an index over them, and
//!    [`ShortestPaths::shortest`] gives the shortest path from a start to a target that keeps
//!    more than the clearance from every wall ([`OptimalPath`]), or `None`.
//! 2. **Could this start be flown at all?** [`start_is_feasible`] searches for a manoeuvre of
//!    the aircraft (constant speed, lagged turns, [`TurnState::advanced`]) that never comes
//!    within the collision radius of a wall ([`Feasibility`]).
//!
//! [`judge_run`] answers both for one run. `docs/judge.md` has the definitions and the
//! measured speed; in short:
//!
//! # Shortest paths: what is computed, exactly
//!
//! The points within the clearance `c` of a wall form `S`, a union of stadiums. Its boundary
//! is straight lines parallel to walls and circular arcs of radius `c` around convex corners
//! (gaps wider than 180 deg between the walls meeting at a point, free wall ends included),
//! each arc spanning `gap - 180 deg`. The search replaces each arc by its circumscribed polygon
//! of `k = ceil(arc / 30 deg)` equal pieces (a *cap*), giving a polygonal obstacle `Q`,
//! `S ⊂ Q ⊂ S'` where `S'` is `S` for the clearance `c / cos(15 deg) = 1.035 c`. The answer is
//! the exact shortest path around `Q` (Lozano-Pérez & Wesley 1979: it bends only at convex
//! vertices of `Q`, the caps' outer vertices, along edges tangent to `Q` at both ends), so
//!
//! * it keeps more than `c` from every wall (it avoids `Q ⊃ S`), and
//! * its length is between the true optimum for `c` and the true optimum for `1.035 c`;
//! * where the true path wraps a corner whose arc spans `a`, the polygon is longer than the
//!   arc by at most `c (2k tan(a / 2k) - a) <= 0.0235 c a`: 5 mm for a right angle and 1 cm
//!   for a free wall end (half a turn) at the collision radius `c = 0.14 m`.
//!
//! Passages narrower than `2 x 1.035 c` may be found shut that `c` alone would leave open. A
//! start or target inside a building, within `c` of a wall, or in the sliver between a
//! corner's clearance disc and its cap (at most `0.035 c` beyond it) has no path (`None`).
//! Rounding: vertices sit `2 slack` outside the clearance and edges are tested against the
//! clearance plus `slack`, `slack = 1e-9 m + 1e-14 x` the map's largest coordinate.
//!
//! **Search.** A* from the start with the straight-line distance to the target, in a window:
//! only edges to vertices `w` with `g + |u w| + |w to| <= L` are considered, `L` an assumed
//! bound (the straight distance `D` plus an excess of `0.05 D + 25 m`, the excess times 4
//! until it holds, unbounded once the window would hold every vertex). It is exact: every
//! point `p` of a path no longer than `L` has `|p - from| + |p - to| <= L` (the ellipse), and
//! A* with a consistent heuristic prunes no edge of it, so a path found is the shortest of
//! all and none found means none within `L`. Edges are generated from the vertex index (the
//! window and the bend's wedge as R-tree selection), kept only when tangent at both ends and
//! turning around the corner at the bend (exact: a taut path does both), and checked for
//! visibility (an R-tree query over walls and caps, tried first against the blockers last
//! found at either end) only when popped for a vertex not yet settled. A second search from
//! the target, one step in four, runs dry fast when the target is shut in (an enclosed
//! courtyard), proving `None` without exploring the rest of the city.
//!
//! # Feasible starts
//!
//! A start is *feasible* when some manoeuvre from it, starting at zero yaw rate, at constant
//! speed, never comes within the collision radius `r` of a wall. The search tries manoeuvres
//! of up to 3 segments of constant command (0 or plus or minus the usable rate; no two alike in
//! a row; straights of 0.25, 0.5, .. 32 s, turns of 0.25 s doubling up to one revolution)
//! ending in a **loiter circle** at the usable rate held forever, breadth first, so the escape
//! reported has the fewest segments. Flight is predicted with [`TurnState::advanced`] in
//! 0.05 s steps; each step's chord is checked (R-tree query) with `r` widened by the chord's
//! sagitta, and the loiter through the lag's settling (10 time constants) and one revolution
//! with `r` widened again by a bound on the lag's leftover drift, so a clear verdict is never
//! optimistic. Beyond this horizon a start is called infeasible: needing more than 3 segments
//! (e.g. a slalom), a straight longer than 32 s before there is room to circle, or a finer
//! timing than the doubling durations offer. The work is bounded: at the defaults and a usable
//! rate of 1 rad/s (five turn durations), at most 2,719 lead-ins and 3,848 loiter checks of at
//! most 166 steps each (`settle + 2 pi / rate`); most branches end at their first collision.
//!
//! ```
//! use mavguide_core::{Heading, TurnCapability, Vec2};
//! use mavguide_judge::{judge_run, ShortestPaths};
//! use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};
//! // One 20 m square building between the start and the target.
//! let square = vec![
//!     Vec2::new(-10.0, -10.0),
//!     Vec2::new(10.0, -10.0),
//!     Vec2::new(10.0, 10.0),
//!     Vec2::new(-10.0, 10.0),
//! ];
//! let feature = MapFeature { index: 0, part: 0, geometry: MapGeometry::Polygon(vec![square]) };
//! let (world, _) = World::build(vec![feature], &BuildOptions::default()).unwrap();
//! let paths = ShortestPaths::new(&world, 0.14);
//! let (from, to) = (Vec2::new(0.0, -40.0), Vec2::new(0.0, 40.0));
//! let best = paths.shortest(from, to).unwrap();
//! // Around one side: two tangents to the corners and the 20 m wall between, give or take the
//! // clearance.
//! let around = 2.0 * (10.0_f64.powi(2) + 30.0_f64.powi(2)).sqrt() + 20.0;
//! assert!(best.length_m > around && best.length_m < around + 0.5);
//! assert_eq!(best.waypoints.first(), Some(&from));
//!
//! let cap = TurnCapability::with_one_lag(10.0, 1.0, 0.1);
//! let run = judge_run(&paths, &world, from, Heading::NORTH, to, &cap, 0.14);
//! assert!(run.feasible_start() && run.optimal.is_some());
//! ```
#![deny(missing_docs)]

mod brute;
mod corners;
mod feasible;
mod geom;
mod obstruction;
mod paths;

use mavguide_core::{Heading, TurnCapability, Vec2};
use mavguide_world::World;

pub use brute::{brute_force_shortest, BruteForce};
pub use corners::MAX_CAP_STEP_RAD;
pub use feasible::{
    start_is_feasible, Escape, Feasibility, FeasibilityOptions, Infeasible, Segment,
};
pub use paths::{
    OptimalPath, SearchStats, ShortestPaths, EXCESS_GROWTH, INITIAL_EXCESS_M, INITIAL_EXCESS_RATIO,
};

#[doc(no_inline)]
pub use mavguide_core::TurnState;

/// The judge's verdict on one run: the best it could have done, and whether it could be flown.
#[derive(Clone, Debug, PartialEq)]
pub struct RunJudgement {
    /// The shortest path from the start to the target with the [`ShortestPaths`]' clearance;
    /// `None` when there is none.
    pub optimal: Option<OptimalPath>,
    /// Whether the start can be flown at all, and the escape found.
    pub feasibility: Feasibility,
}

impl RunJudgement {
    /// True when some manoeuvre from the start avoids the walls forever.
    pub fn feasible_start(&self) -> bool {
        self.feasibility.is_feasible()
    }
}

/// Both judgements for one run: the shortest path from `start_pos` to `target` (with the
/// clearance `paths` was built for) and [`start_is_feasible`] for the start pose.
pub fn judge_run(
    paths: &ShortestPaths<'_>,
    world: &World,
    start_pos: Vec2,
    start_heading: Heading,
    target: Vec2,
    cap: &TurnCapability,
    collision_radius_m: f64,
) -> RunJudgement {
    RunJudgement {
        optimal: paths.shortest(start_pos, target),
        feasibility: start_is_feasible(world, start_pos, start_heading, cap, collision_radius_m),
    }
}
