//! Feasible starts: can the aircraft, from this position and heading, fly *some* manoeuvre that
//! never comes within the collision radius of a wall? (Fraichard & Asama 2004: a state from
//! which every trajectory collides is an inevitable collision state.)
//!
//! The answer is a search, bounded in depth and time, over manoeuvres of a few constant-command
//! segments ending in a loiter circle (a state that can be held forever in a static world). See
//! the crate docs for the definition, the horizon and how conservative it is.

use core::f64::consts::PI;

use mavguide_core::{Heading, TurnCapability, TurnState, Vec2, YawRate};
use mavguide_world::World;

/// One piece of a manoeuvre: a yaw-rate command held for a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The command, rad/s (positive = right): 0 or plus or minus the usable rate.
    pub command: YawRate,
    /// How long it is held, s.
    pub duration_s: f64,
}

/// A manoeuvre that avoids every wall forever: the segments in order, then `loiter` (plus or
/// minus the usable rate) held for ever, a circle that the search checked is clear.
#[derive(Clone, Debug, PartialEq)]
pub struct Escape {
    /// The segments flown before the loiter (none: loiter straight away).
    pub segments: Vec<Segment>,
    /// The command of the final, endless turn.
    pub loiter: YawRate,
}

impl Escape {
    /// Time flown before the loiter starts, s.
    pub fn lead_in_s(&self) -> f64 {
        self.segments.iter().map(|s| s.duration_s).sum()
    }
}

/// Why a start is not feasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Infeasible {
    /// A non-finite position or heading, an invalid [`TurnCapability`], a negative or
    /// non-finite collision radius, or options that make no sense.
    InvalidInput,
    /// The start is already within the collision radius of a wall, or inside a building.
    StartInCollision,
    /// Every manoeuvre within the horizon collides.
    NoEscape {
        /// How many manoeuvres (lead-in and loiter) were checked to the end or to a collision.
        manoeuvres_tried: usize,
    },
}

/// The verdict on a start.
#[derive(Clone, Debug, PartialEq)]
pub enum Feasibility {
    /// Some manoeuvre avoids the walls forever; the first one found.
    Feasible {
        /// The manoeuvre.
        escape: Escape,
    },
    /// None does, within the horizon; why.
    Infeasible(Infeasible),
}

impl Feasibility {
    /// True for [`Feasibility::Feasible`].
    pub fn is_feasible(&self) -> bool {
        matches!(self, Feasibility::Feasible { .. })
    }
}

/// The shape and size of the manoeuvre search. The defaults bound the work to a few thousand
/// manoeuvres (see the crate docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeasibilityOptions {
    /// Integration step, s: each step's chord is checked against the walls with the radius
    /// widened by the chord's sagitta, so the true arc is covered.
    pub step_s: f64,
    /// The shortest segment, s; segment durations double from it.
    pub shortest_segment_s: f64,
    /// The longest straight segment, s (turns are at most one loiter period: longer is the
    /// loiter itself).
    pub longest_straight_s: f64,
    /// The most segments before the loiter.
    pub max_segments: usize,
    /// Before the loiter circle counts as settled, the lag gets this many time constants.
    pub settle_time_constants: f64,
}

impl Default for FeasibilityOptions {
    fn default() -> Self {
        Self {
            step_s: 0.05,
            shortest_segment_s: 0.25,
            longest_straight_s: 32.0,
            max_segments: 3,
            settle_time_constants: 10.0,
        }
    }
}

impl FeasibilityOptions {
    fn is_valid(&self) -> bool {
        self.step_s.is_finite()
            && self.step_s > 0.0
            && self.shortest_segment_s.is_finite()
            && self.shortest_segment_s >= self.step_s
            && self.longest_straight_s.is_finite()
            && self.longest_straight_s >= self.shortest_segment_s
            && self.longest_straight_s / self.step_s <= 1e6
            && self.settle_time_constants.is_finite()
            && self.settle_time_constants >= 0.0
            && self.max_segments <= 8
    }

    /// Is there a manoeuvre from `position`, `heading` (yaw rate zero) that keeps more than
    /// `collision_radius_m` from every wall forever? See [`start_is_feasible`].
    pub fn check(
        &self,
        world: &World,
        position: Vec2,
        heading: Heading,
        cap: &TurnCapability,
        collision_radius_m: f64,
    ) -> Feasibility {
        let valid = self.is_valid()
            && cap.is_valid()
            && position.is_finite()
            && heading.radians().is_finite()
            && collision_radius_m.is_finite()
            && collision_radius_m >= 0.0;
        if !valid {
            return Feasibility::Infeasible(Infeasible::InvalidInput);
        }
        let flight = Flight::new(world, cap, collision_radius_m, self);
        if world.contains(position).is_some()
            || world
                .closest_wall_to_segment(position, position, collision_radius_m)
                .is_some()
        {
            return Feasibility::Infeasible(Infeasible::StartInCollision);
        }
        let start = TurnState {
            position,
            heading,
            yaw_rate: YawRate::ZERO,
        };
        flight.search(start, self)
    }
}

/// Is there a manoeuvre of the aircraft, from `position` and `heading` with zero yaw rate, at
/// constant speed, whose path never comes within `collision_radius_m` of a wall? With
/// [`FeasibilityOptions::default`]; non-finite or invalid inputs are
/// [`Infeasible::InvalidInput`].
///
/// ```
/// use mavguide_core::{Heading, TurnCapability, Vec2};
/// use mavguide_judge::start_is_feasible;
/// use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};
/// // A wall across the way, 2 m ahead of an aircraft that turns on a 10 m radius.
/// let wall = MapGeometry::LineString(vec![Vec2::new(-50.0, 2.0), Vec2::new(50.0, 2.0)]);
/// let feature = MapFeature { index: 0, part: 0, geometry: wall };
/// let (world, _) = World::build(vec![feature], &BuildOptions::default()).unwrap();
/// let cap = TurnCapability::with_one_lag(10.0, 1.0, 0.1);
/// let at = Vec2::new(0.0, 0.0);
/// assert!(!start_is_feasible(&world, at, Heading::NORTH, &cap, 0.14).is_feasible());
/// assert!(start_is_feasible(&world, at, Heading::from_degrees(180.0), &cap, 0.14).is_feasible());
/// ```
pub fn start_is_feasible(
    world: &World,
    position: Vec2,
    heading: Heading,
    cap: &TurnCapability,
    collision_radius_m: f64,
) -> Feasibility {
    FeasibilityOptions::default().check(world, position, heading, cap, collision_radius_m)
}

/// The three commands: straight, right, left.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cmd {
    Straight,
    Right,
    Left,
}

/// A manoeuvre prefix that stayed clear, and where it leaves the aircraft.
#[derive(Clone, Debug)]
struct Node {
    state: TurnState,
    segments: Vec<Segment>,
    last: Option<Cmd>,
}

/// The aircraft and the walls, for stepping and checking.
struct Flight<'w> {
    world: &'w World,
    cap: TurnCapability,
    dt_s: f64,
    /// The collision radius plus the sagitta of one step's chord at the tightest turn.
    step_radius_m: f64,
    /// [`Self::step_radius_m`] plus the bound on how far the lag's leftover can move the
    /// settled loiter circle.
    loiter_radius_m: f64,
    settle_s: f64,
    period_s: f64,
    straight_marks: Vec<usize>,
    turn_marks: Vec<usize>,
}

impl<'w> Flight<'w> {
    fn new(
        world: &'w World,
        cap: &TurnCapability,
        radius_m: f64,
        opts: &FeasibilityOptions,
    ) -> Self {
        let u = cap.usable_yaw_rate_rps;
        let v = cap.speed_mps;
        let dt = opts.step_s;
        let tau = cap.yaw_lag_s;
        let period_s = 2.0 * PI / u;
        let settle_s = opts.settle_time_constants * tau;
        // Chord of one step at curvature u / v: sagitta (v dt)^2 (u / v) / 8.
        let step_radius_m = radius_m + v * u * dt * dt / 8.0;
        // After the settle time the heading lags the ideal circle by at most 2u tau e^(-T/tau);
        // each later revolution moves the path by at most v P times that, summed geometrically.
        let drift_m = if tau > 0.0 {
            v * period_s * 2.0 * u * tau * (-settle_s / tau).exp() / (1.0 - (-period_s / tau).exp())
        } else {
            0.0
        };
        let marks = |max_s: f64| {
            let mut out = Vec::new();
            let mut d = opts.shortest_segment_s;
            while d <= max_s * (1.0 + 1e-9) {
                out.push(((d / dt).round() as usize).max(1));
                d *= 2.0;
            }
            out
        };
        Self {
            world,
            cap: *cap,
            dt_s: dt,
            step_radius_m,
            loiter_radius_m: step_radius_m + drift_m,
            settle_s,
            period_s,
            straight_marks: marks(opts.longest_straight_s),
            turn_marks: marks(period_s.max(opts.shortest_segment_s)),
        }
    }

    fn rate(&self, c: Cmd) -> YawRate {
        let u = self.cap.usable_yaw_rate_rps;
        YawRate::from_rps(match c {
            Cmd::Straight => 0.0,
            Cmd::Right => u,
            Cmd::Left => -u,
        })
    }

    /// One step; `None` if its chord comes within `radius` of a wall.
    fn step(&self, s: TurnState, c: Cmd, radius: f64) -> Option<TurnState> {
        let next = s.advanced(self.rate(c), self.dt_s, &self.cap);
        let hit = self
            .world
            .closest_wall_to_segment(s.position, next.position, radius)
            .is_some();
        (!hit).then_some(next)
    }

    /// Holding `c` (a turn) from `s` for ever is clear: checked step by step through the lag's
    /// settling and one full revolution, with the radius widened by the drift bound.
    fn loiter_clear(&self, mut s: TurnState, c: Cmd) -> bool {
        let steps = ((self.settle_s + self.period_s) / self.dt_s).ceil() as usize + 1;
        for _ in 0..steps {
            match self.step(s, c, self.loiter_radius_m) {
                Some(n) => s = n,
                None => return false,
            }
        }
        true
    }

    /// The clear prefixes one more segment of `c` gives from `node`: one per duration mark,
    /// up to the first collision.
    fn extend(&self, node: &Node, c: Cmd, out: &mut Vec<Node>) {
        let marks = match c {
            Cmd::Straight => &self.straight_marks,
            _ => &self.turn_marks,
        };
        let mut s = node.state;
        let mut done = 0;
        for &m in marks {
            while done < m {
                match self.step(s, c, self.step_radius_m) {
                    Some(n) => s = n,
                    None => return,
                }
                done += 1;
            }
            let mut segments = node.segments.clone();
            segments.push(Segment {
                command: self.rate(c),
                duration_s: m as f64 * self.dt_s,
            });
            out.push(Node {
                state: s,
                segments,
                last: Some(c),
            });
        }
    }

    /// Breadth first over prefixes of 0, 1, .. `max_segments` segments (no two alike in a
    /// row), trying both loiters at each: the first clear one found, with the fewest segments.
    fn search(&self, start: TurnState, opts: &FeasibilityOptions) -> Feasibility {
        let mut level = vec![Node {
            state: start,
            segments: Vec::new(),
            last: None,
        }];
        let mut tried = 0;
        for depth in 0..=opts.max_segments {
            for node in &level {
                for c in [Cmd::Right, Cmd::Left] {
                    // Loitering the way the last segment turned is that segment held longer:
                    // its parent already tried it.
                    if node.last == Some(c) {
                        continue;
                    }
                    tried += 1;
                    if self.loiter_clear(node.state, c) {
                        let escape = Escape {
                            segments: node.segments.clone(),
                            loiter: self.rate(c),
                        };
                        return Feasibility::Feasible { escape };
                    }
                }
            }
            if depth == opts.max_segments {
                break;
            }
            let mut next = Vec::new();
            for node in &level {
                for c in [Cmd::Straight, Cmd::Right, Cmd::Left] {
                    if node.last != Some(c) {
                        self.extend(node, c, &mut next);
                    }
                }
            }
            level = next;
        }
        Feasibility::Infeasible(Infeasible::NoEscape {
            manoeuvres_tried: tried,
        })
    }
}
