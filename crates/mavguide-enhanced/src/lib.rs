//! mavguide's enhanced guidance: what a range scan has seen is remembered in a bounded local
//! map, a planner finds the shortest way to the target through it (unknown space assumed
//! free), a pure-pursuit follower flies the path, and a guard lets no command through after
//! which the aircraft could not turn onto a clear full circle, so that it never enters an
//! inevitable collision state with the walls it knows.
//!
//! The design, its parameters and the papers it takes from are in `docs/enhanced-guidance.md`.
//!
//! `no_std` and allocation-free: all memory (the map, the planner's window and queue) is the
//! caller's ([`Workspace`]), sized once; a step allocates nothing. With the `alloc` feature,
//! `Storage` makes that memory on the heap.
//!
//! ```
//! use mavguide_core::{Angle, Guidance, GuidanceInput, Heading, Scan, ScanGeometry, Sensing};
//! use mavguide_core::{TurnCapability, Vec2, YawRate};
//! use mavguide_enhanced::{Enhanced, EnhancedParams, Storage};
//! let cap = TurnCapability { speed_mps: 10.0, usable_yaw_rate_rps: 2.0, yaw_lag_s: 0.04 };
//! let mut storage = Storage::new(1024, 64);
//! let mut g = Enhanced::new(EnhancedParams::default(), cap, storage.workspace()).unwrap();
//! let geometry = ScanGeometry { fov: Angle::from_degrees(240.0), rays: 49, range_m: 30.0 };
//! let ranges = [f64::INFINITY; 49];
//! let out = g.step(&GuidanceInput {
//!     t_s: 0.0,
//!     position: Vec2::new(0.0, 0.0),
//!     heading: Heading::NORTH,
//!     yaw_rate: YawRate::ZERO,
//!     target: Vec2::new(0.0, 100.0),
//!     sensing: Sensing::Scan(Scan { geometry, ranges_m: &ranges }),
//! });
//! assert_eq!(out.state.name, "FOLLOW");
//! assert!(out.yaw_rate_cmd.rps().abs() < 0.05); // nothing in the way: (nearly) straight at it
//! ```
#![no_std]
#![deny(missing_docs)]
#![warn(clippy::std_instead_of_core)]

#[cfg(test)]
extern crate std;

pub mod follow;
pub mod guard;
pub mod map;
pub mod plan;
#[cfg(feature = "alloc")]
mod storage;

pub use map::{Chunk, LocalMap};
pub use plan::{Open, Path, PlanCell, Planner};
#[cfg(feature = "alloc")]
pub use storage::Storage;

use guard::{escape_is_clear, GuardSettings, Side};
use mavguide_core::{
    ray_direction, Guidance, GuidanceInput, GuidanceOutput, Heading, ScanGeometry, Sensing,
    SensorKind, StateChange, StateLabel, TurnCapability, TurnState, Vec2, YawRate,
};

/// The states enhanced guidance reports.
pub const ENHANCED_STATES: [StateLabel; 3] = [
    StateLabel {
        number: 0,
        name: "FOLLOW",
    },
    StateLabel {
        number: 1,
        name: "AVOID",
    },
    StateLabel {
        number: 2,
        name: "ESCAPE",
    },
];
const FOLLOW: StateLabel = ENHANCED_STATES[0];
const AVOID: StateLabel = ENHANCED_STATES[1];
const ESCAPE: StateLabel = ENHANCED_STATES[2];

/// Every tunable of enhanced guidance, with its default. Distances in metres, times in seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnhancedParams {
    /// The share of the vehicle's usable yaw rate the path follower commands (the rest is left
    /// for corrections).
    pub turn_rate_fraction: f64,
    /// The share of the usable yaw rate of the escape turn (1: the tightest sustained turn).
    pub escape_rate_fraction: f64,
    /// The guard keeps every predicted point of an escape at least this far from a remembered
    /// wall, measured between half-metre cells (so at least 0.7 m less between points: the
    /// collision radius is 0.14 m).
    pub guard_margin_m: f64,
    /// The planner's impassable band along walls: a gap narrower than twice this is a wall.
    pub wall_clearance_m: f64,
    /// The planner prefers to keep this far from walls: nearer costs `near_wall_factor` times.
    pub plan_clearance_m: f64,
    /// The cost factor of cells within the planning clearance.
    pub near_wall_factor: f64,
    /// The cost factor of a step from which no escape circle fits beside the aircraft.
    pub no_escape_factor: f64,
    /// Pure-pursuit lookahead.
    pub lookahead_m: f64,
    /// The path is planned again at least this often, and sooner when new walls block it, the
    /// target moves, the aircraft strays from it or nears its end at the planning window's edge.
    pub replan_period_s: f64,
    /// ...but not more often than this.
    pub replan_min_interval_s: f64,
    /// Neighbouring returns closer than this are taken to lie on one surface and the gap
    /// between them is marked as wall (a gap this narrow is no way through for the aircraft).
    pub link_gap_m: f64,
    /// Seconds between the guard's predicted points.
    pub guard_sample_s: f64,
}

impl Default for EnhancedParams {
    fn default() -> Self {
        Self {
            turn_rate_fraction: 0.8,
            escape_rate_fraction: 1.0,
            guard_margin_m: 1.25,
            wall_clearance_m: 1.5,
            plan_clearance_m: 2.0,
            near_wall_factor: 3.0,
            no_escape_factor: 5.0,
            lookahead_m: 8.0,
            replan_period_s: 2.0,
            replan_min_interval_s: 0.1,
            link_gap_m: 3.0,
            guard_sample_s: 0.04,
        }
    }
}

impl EnhancedParams {
    /// The names of the parameters, as the scenario's `[guidance]` table spells them.
    pub const NAMES: [&'static str; 12] = [
        "turn_rate_fraction",
        "escape_rate_fraction",
        "guard_margin_m",
        "wall_clearance_m",
        "plan_clearance_m",
        "near_wall_factor",
        "no_escape_factor",
        "lookahead_m",
        "replan_period_s",
        "replan_min_interval_s",
        "link_gap_m",
        "guard_sample_s",
    ];

    /// A mutable reference to the parameter called `name`, or `None` for an unknown name.
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "turn_rate_fraction" => &mut self.turn_rate_fraction,
            "escape_rate_fraction" => &mut self.escape_rate_fraction,
            "guard_margin_m" => &mut self.guard_margin_m,
            "wall_clearance_m" => &mut self.wall_clearance_m,
            "plan_clearance_m" => &mut self.plan_clearance_m,
            "near_wall_factor" => &mut self.near_wall_factor,
            "no_escape_factor" => &mut self.no_escape_factor,
            "lookahead_m" => &mut self.lookahead_m,
            "replan_period_s" => &mut self.replan_period_s,
            "replan_min_interval_s" => &mut self.replan_min_interval_s,
            "link_gap_m" => &mut self.link_gap_m,
            "guard_sample_s" => &mut self.guard_sample_s,
            _ => return None,
        })
    }

    /// The first parameter out of its range, with the range, if any.
    pub fn check(&self) -> Result<(), (&'static str, &'static str)> {
        let p = self;
        let bad = |ok: bool, name, range| if ok { Ok(()) } else { Err((name, range)) };
        let pos = |x: f64| x.is_finite() && x > 0.0;
        bad(
            p.turn_rate_fraction > 0.0 && p.turn_rate_fraction <= 1.0,
            "turn_rate_fraction",
            "in (0, 1]",
        )?;
        bad(
            p.escape_rate_fraction > 0.0 && p.escape_rate_fraction <= 1.0,
            "escape_rate_fraction",
            "in (0, 1]",
        )?;
        bad(
            p.guard_margin_m.is_finite() && (0.0..=4.0).contains(&p.guard_margin_m),
            "guard_margin_m",
            "in [0, 4] m",
        )?;
        bad(
            p.wall_clearance_m.is_finite() && p.wall_clearance_m >= 0.0,
            "wall_clearance_m",
            ">= 0",
        )?;
        bad(
            p.plan_clearance_m.is_finite() && p.plan_clearance_m >= p.wall_clearance_m,
            "plan_clearance_m",
            ">= wall_clearance_m",
        )?;
        bad(
            p.near_wall_factor.is_finite() && p.near_wall_factor >= 1.0,
            "near_wall_factor",
            ">= 1",
        )?;
        bad(
            p.no_escape_factor.is_finite() && p.no_escape_factor >= 1.0,
            "no_escape_factor",
            ">= 1",
        )?;
        bad(pos(p.lookahead_m), "lookahead_m", "> 0")?;
        bad(pos(p.replan_period_s), "replan_period_s", "> 0")?;
        bad(
            p.replan_min_interval_s.is_finite() && p.replan_min_interval_s >= 0.0,
            "replan_min_interval_s",
            ">= 0",
        )?;
        bad(
            p.link_gap_m.is_finite() && p.link_gap_m >= 0.0,
            "link_gap_m",
            ">= 0",
        )?;
        bad(
            pos(p.guard_sample_s) && p.guard_sample_s <= 0.2,
            "guard_sample_s",
            "in (0, 0.2] s",
        )?;
        Ok(())
    }
}

/// The memory enhanced guidance works in, owned by the caller (see [`Storage`] for one way to
/// make it): the chunks of the local map (a power of two of them) and the planner's square
/// window of `side` x `side` metre cells with its queue.
pub struct Workspace<'a> {
    /// The map's chunks.
    pub chunks: &'a mut [Chunk],
    /// The planning window, `side * side` cells.
    pub cells: &'a mut [PlanCell],
    /// The planner's queue, at least `side * side` entries.
    pub heap: &'a mut [Open],
    /// Side of the planning window, cells of 1 m.
    pub side: usize,
}

/// Why a workspace or the parameters cannot be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetupError {
    /// The chunk count is not a power of two, or zero.
    Chunks,
    /// The window or the queue is smaller than `side * side`, or `side` below 8.
    Window,
    /// A parameter is out of range: its name and range.
    Param(&'static str, &'static str),
    /// The turn capability is not usable (speed, rate, lag).
    Turn,
}

/// The guard's plan in force: hold `command` until `until_s`, then turn `side`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Committed {
    command: YawRate,
    until_s: f64,
    side: Side,
}

/// Enhanced guidance.
pub struct Enhanced<'a> {
    params: EnhancedParams,
    /// The vehicle, at the rate the path follower commands.
    cap: TurnCapability,
    /// The vehicle, at the rate of the escape turn.
    escape: TurnCapability,
    map: LocalMap<'a>,
    planner: Planner<'a>,
    path: Path,
    progress: follow::Progress,
    last_plan_s: f64,
    planned_target: Vec2,
    committed: Option<Committed>,
    state: Option<StateLabel>,
    /// (sin, cos) of each scan ray's offset, for `geometry`.
    offsets: [(f64, f64); ScanGeometry::MAX_RAYS as usize],
    geometry: Option<ScanGeometry>,
}

impl<'a> Enhanced<'a> {
    /// Enhanced guidance for an aircraft that turns as `cap` says, working in `ws`.
    pub fn new(
        params: EnhancedParams,
        cap: TurnCapability,
        ws: Workspace<'a>,
    ) -> Result<Self, SetupError> {
        params.check().map_err(|(n, r)| SetupError::Param(n, r))?;
        if !cap.is_valid() {
            return Err(SetupError::Turn);
        }
        if ws.chunks.is_empty() || !ws.chunks.len().is_power_of_two() {
            return Err(SetupError::Chunks);
        }
        let n = ws.side * ws.side;
        if ws.side < 8 || ws.cells.len() < n || ws.heap.len() < n {
            return Err(SetupError::Window);
        }
        let escape = TurnCapability {
            usable_yaw_rate_rps: cap.usable_yaw_rate_rps * params.escape_rate_fraction,
            ..cap
        };
        let cap = TurnCapability {
            usable_yaw_rate_rps: cap.usable_yaw_rate_rps * params.turn_rate_fraction,
            ..cap
        };
        Ok(Enhanced {
            params,
            cap,
            escape,
            map: LocalMap::new(ws.chunks, params.guard_margin_m),
            planner: Planner::new(ws.cells, ws.heap, ws.side),
            path: Path::EMPTY,
            progress: follow::Progress::default(),
            last_plan_s: f64::NEG_INFINITY,
            planned_target: Vec2::new(f64::NAN, f64::NAN),
            committed: None,
            state: None,
            offsets: [(0.0, 1.0); ScanGeometry::MAX_RAYS as usize],
            geometry: None,
        })
    }

    /// The remembered walls.
    pub fn map(&self) -> &LocalMap<'a> {
        &self.map
    }

    /// The path being followed.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The turn the guidance plans with: the vehicle's, at the commanded share of its rate.
    pub fn turn(&self) -> &TurnCapability {
        &self.cap
    }

    fn costs(&self) -> plan::Costs {
        let p = &self.params;
        plan::Costs {
            wall_m: p.wall_clearance_m,
            clearance_m: p.plan_clearance_m,
            near_wall_factor: p.near_wall_factor,
            escape_radius_m: self.escape.min_turn_radius_m(),
            // The guard's margin, and half a planning cell for the grid.
            escape_clearance_m: p.guard_margin_m + 0.5,
            no_escape_factor: p.no_escape_factor,
            turn_radius_m: self.cap.min_turn_radius_m(),
        }
    }

    /// Remembers this scan's returns; the count of new wall cells.
    fn remember(
        &mut self,
        position: Vec2,
        heading: Heading,
        ranges: &[f64],
        g: ScanGeometry,
    ) -> usize {
        if self.geometry != Some(g) {
            for (i, o) in self.offsets.iter_mut().enumerate().take(g.rays as usize) {
                *o = g.offset_sin_cos(i);
            }
            self.geometry = Some(g);
        }
        let h = heading.radians();
        let hsc = (libm::sin(h), libm::cos(h));
        let n = ranges.len().min(g.rays as usize);
        let mut new = 0;
        let mut prev: Option<(Vec2, bool)> = None;
        for (i, &r) in ranges.iter().enumerate().take(n) {
            if !(r.is_finite() && r >= 0.0 && r <= g.range_m) {
                prev = None;
                continue;
            }
            let p = position + ray_direction(hsc, self.offsets[i]) * r;
            let fresh = self.map.mark(map::cell_of(p));
            new += usize::from(fresh);
            if let Some((q, q_fresh)) = prev {
                if (fresh || q_fresh) && p.distance(q) <= self.params.link_gap_m {
                    new += self.map.mark_segment(q, p);
                }
            }
            prev = Some((p, fresh));
        }
        new
    }

    /// True when the path ahead runs within the guard's margin of a remembered wall.
    fn path_blocked(&self, position: Vec2) -> bool {
        let pts = self.path.points();
        let mut left = 60.0;
        let mut k = self.progress.segment;
        let mut here = position;
        while k + 1 < pts.len() && left > 0.0 {
            let next = pts[k + 1];
            let d = here.distance(next);
            let n = libm::ceil(d / 0.5) as usize;
            for j in 1..=n {
                let p = here + (next - here) * (j as f64 / n as f64);
                if self.map.is_near_point(p) {
                    return true;
                }
            }
            left -= d;
            here = next;
            k += 1;
        }
        false
    }

    fn replan(&mut self, input: &GuidanceInput<'_>) {
        let costs = self.costs();
        if let Some(path) = self.planner.plan(
            &self.map,
            input.position,
            input.heading,
            input.target,
            &costs,
        ) {
            self.path = path;
        } else {
            // Nothing known leads there: head straight for it and let the guard keep it safe.
            self.path = Path::EMPTY;
        }
        self.progress = follow::Progress::default();
        self.last_plan_s = input.t_s;
        self.planned_target = input.target;
    }

    /// True when the aircraft is more than `off_m` from the path, or within `end_m` of the end
    /// of a path that stops at the planning window's edge.
    fn path_stale(&self, position: Vec2, off_m: f64, end_m: f64) -> bool {
        let pts = self.path.points();
        if pts.len() < 2 {
            return true;
        }
        if !self.path.reaches_target && pts[pts.len() - 1].distance(position) < end_m {
            return true;
        }
        let k = self.progress.segment.min(pts.len() - 2);
        let d = mavguide_core::geometry::point_segment_distance(position, pts[k], pts[k + 1]);
        d > off_m
    }

    /// The command the path asks for, and the heading it steers toward.
    fn follow(&mut self, input: &GuidanceInput<'_>) -> (YawRate, Heading) {
        let aim = if self.path.points().len() >= 2 {
            follow::lookahead_point(
                &self.path,
                &mut self.progress,
                input.position,
                self.params.lookahead_m,
            )
            .unwrap_or(input.target)
        } else {
            input.target
        };
        let cmd = follow::pursue(
            input.position,
            input.heading,
            aim,
            self.cap.speed_mps,
            self.cap.usable_yaw_rate_rps,
        );
        (cmd, Heading::bearing(input.position, aim))
    }

    /// The guard: the desired command if an escape stays open after it, else the nearest
    /// command that keeps one, else the escape in force.
    fn guard(&mut self, input: &GuidanceInput<'_>, desired: YawRate) -> (YawRate, StateLabel) {
        let settings = GuardSettings {
            cap: self.escape,
            sample_s: self.params.guard_sample_s,
            hold_s: self.params.guard_sample_s,
        };
        let now = TurnState {
            position: input.position,
            heading: input.heading,
            yaw_rate: input.yaw_rate,
        };
        let preferred = self.committed.map_or(Side::of(desired.rps()), |c| c.side);
        let w = self.escape.usable_yaw_rate_rps;
        let mut candidates = [desired.rps(), w, -w, 0.5 * w, -0.5 * w, 0.0];
        // After the desired one, the others by closeness to it.
        candidates[1..].sort_unstable_by(|a, b| {
            libm::fabs(a - desired.rps())
                .partial_cmp(&libm::fabs(b - desired.rps()))
                .unwrap_or(core::cmp::Ordering::Equal)
        });
        for (k, &c) in candidates.iter().enumerate() {
            let cmd = YawRate::from_rps(c);
            for side in [preferred, preferred.other()] {
                if escape_is_clear(&self.map, now, cmd, side, &settings) {
                    self.committed = Some(Committed {
                        command: cmd,
                        until_s: input.t_s + settings.hold_s,
                        side,
                    });
                    return (cmd, if k == 0 { FOLLOW } else { AVOID });
                }
            }
        }
        // No command keeps an escape: fly the one found last (its hold, then its turn).
        let c = self.committed.unwrap_or(Committed {
            command: YawRate::from_rps(preferred.sign() * w),
            until_s: input.t_s,
            side: preferred,
        });
        self.committed = Some(c);
        let cmd = if input.t_s < c.until_s {
            c.command
        } else {
            YawRate::from_rps(c.side.sign() * w)
        };
        (cmd, ESCAPE)
    }
}

impl Guidance for Enhanced<'_> {
    fn sensor_kind(&self) -> SensorKind {
        SensorKind::Scan
    }

    fn states(&self) -> &'static [StateLabel] {
        &ENHANCED_STATES
    }

    fn step(&mut self, input: &GuidanceInput<'_>) -> GuidanceOutput {
        let new_walls = match input.sensing {
            Sensing::Scan(scan) => {
                self.remember(input.position, input.heading, scan.ranges_m, scan.geometry)
            }
            Sensing::Rays(_) => 0,
        };
        let since = input.t_s - self.last_plan_s;
        let target_moved = input.target.distance(self.planned_target).is_nan()
            || input.target.distance(self.planned_target) >= 2.0;
        let may = since >= self.params.replan_min_interval_s;
        let due = since >= self.params.replan_period_s
            || target_moved
            || (may && self.path_stale(input.position, 3.0, 40.0))
            || (may && new_walls > 0 && self.path_blocked(input.position));
        if due {
            self.replan(input);
        }
        let (desired, heading_cmd) = self.follow(input);
        let (cmd, state) = self.guard(input, desired);
        let state_change = (self.state != Some(state)).then_some(StateChange {
            from: self.state,
            to: state,
        });
        self.state = Some(state);
        GuidanceOutput {
            yaw_rate_cmd: cmd,
            state,
            state_change,
            processing: None,
            heading_cmd: Some(heading_cmd),
            memory_full: self.map.is_full(),
        }
    }
}
