//! The fixed-step simulation of one flight: target track, sensing, guidance, vehicle, then the
//! collision and capture checks, and the metrics of DESIGN.md's `run --json`.
//!
//! Only this crate knows the step order. One step at time `t`:
//! 1. the target's position at `t` (`get_t_ang.m`: linear between track points, held before and
//!    after);
//! 2. the sensors observe from the vehicle's pose;
//! 3. the automaton executes once (transitions, else the active state's `during` action) and
//!    gives a yaw-rate command;
//! 4. the vehicle advances by `dt` with that command held;
//! 5. the swept segment of the step is checked against every wall near it (a collision is a wall
//!    crossed or passed closer than the collision radius, half the 0.28 m wingspan), then against
//!    the target (captured within the capture radius).
#![deny(missing_docs)]

mod target;

pub use target::TargetTrack;

use mavguide_core::geometry::point_segment_distance;
use mavguide_core::{
    Automaton, GuidanceInput, GuidanceOutput, Heading, ObstacleId, SensorModel, State,
    ThesisParams, Vec2, YawRate,
};
use mavguide_mav6dof::{Mav6Dof, MavParams};
use mavguide_sensors::{RangeSensors, SensorConfig};
use mavguide_vehicle::{Kinematic, KinematicParams, Pose, Telemetry, Vehicle};
use mavguide_world::World;

/// Below this closest approach, a step looks for nearer walls with a bounded R-tree query.
const CLEARANCE_QUERY_MAX_M: f64 = 50.0;

/// Which guidance flies the aircraft.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Guidance {
    /// The thesis's automaton with these parameters.
    Thesis(ThesisParams),
}

/// Which aircraft model is flown.
#[derive(Clone, Debug, PartialEq)]
pub enum VehicleModel {
    /// Constant speed, first-order yaw-rate lag.
    Kinematic(KinematicParams),
    /// The thesis's nonlinear 6-DOF MAV with its inner loops (Appendix A.1, section 4), started
    /// trimmed in level flight at its speed and altitude set-points.
    Mav6dof(Box<MavParams>),
}

/// Time step, limits and the judging radii.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Step, seconds; guidance runs every step (thesis: 0.01 s).
    pub dt_s: f64,
    /// A flight neither captured nor collided by then is a timeout (thesis: 150 s).
    pub max_time_s: f64,
    /// Reached when within this of the target, metres.
    pub capture_radius_m: f64,
    /// Collided when a step's path comes closer than this to a wall, metres (half the wingspan).
    pub collision_radius_m: f64,
    /// Keep every step's sample (for `--trajectory`); metrics don't need it.
    pub record_trajectory: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            max_time_s: 150.0,
            capture_radius_m: 1.0,
            collision_radius_m: 0.14,
            record_trajectory: false,
        }
    }
}

/// Everything one flight needs besides the map.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Start pose.
    pub start: Pose,
    /// Where the target is over time.
    pub target: TargetTrack,
    /// The two sensors.
    pub sensor: SensorConfig,
    /// The guidance.
    pub guidance: Guidance,
    /// The aircraft.
    pub vehicle: VehicleModel,
    /// Stepping and judging.
    pub sim: SimConfig,
}

/// How a flight ended (DESIGN.md "Outcomes").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Came within the capture radius of the target.
    Reached,
    /// Crossed a wall or came closer to one than the collision radius.
    Collided,
    /// Neither within the time limit.
    Timeout,
}

impl Outcome {
    /// DESIGN.md's name.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Collided => "collided",
            Outcome::Timeout => "timeout",
        }
    }
}

/// Where and when a collision happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// Time at the end of the colliding step, seconds.
    pub t_s: f64,
    /// Position at the end of the colliding step.
    pub position: Vec2,
    /// The wall hit.
    pub obstacle: ObstacleId,
}

/// One change of the automaton's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransitionRecord {
    /// Time, seconds.
    pub t_s: f64,
    /// State left (`None` at start-up).
    pub from: Option<State>,
    /// State entered.
    pub to: State,
    /// Where the aircraft was.
    pub position: Vec2,
    /// Its heading then.
    pub heading: Heading,
}

/// One simulation step, as the trajectory CSV prints it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time, seconds.
    pub t_s: f64,
    /// Position.
    pub position: Vec2,
    /// Heading.
    pub heading: Heading,
    /// The guidance's command this step.
    pub yaw_rate_cmd: YawRate,
    /// The vehicle's heading rate.
    pub yaw_rate: YawRate,
    /// The automaton's state after this step.
    pub state: State,
    /// The obstacle the automaton is processing.
    pub processing: Option<ObstacleId>,
    /// The heading the automaton steers toward (see `GuidanceOutput::heading_cmd`).
    pub heading_cmd: Option<Heading>,
    /// The target's position.
    pub target: Vec2,
    /// Extra vehicle quantities.
    pub telemetry: Telemetry,
}

/// The judged flight.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightResult {
    /// How it ended.
    pub outcome: Outcome,
    /// When it ended, seconds.
    pub time_s: f64,
    /// Distance flown, metres.
    pub path_length_m: f64,
    /// Closest approach to any wall over the flight, metres (exact distance).
    pub min_clearance_m: f64,
    /// Closest approach to the target, metres.
    pub min_target_distance_m: f64,
    /// The collision, if any.
    pub collision: Option<Collision>,
    /// Every state change, the start-up one first.
    pub transitions: Vec<TransitionRecord>,
    /// Every step, when [`SimConfig::record_trajectory`] is set.
    pub trajectory: Vec<Sample>,
}

/// A scenario that cannot be flown on its map.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// The scenario field at fault, e.g. `start.position`.
    pub field: &'static str,
    /// What is wrong.
    pub problem: String,
}

impl core::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}: {}", self.field, self.problem)
    }
}

impl std::error::Error for ScenarioError {}

fn err(field: &'static str, problem: impl Into<String>) -> ScenarioError {
    ScenarioError {
        field,
        problem: problem.into(),
    }
}

/// Checks that `scenario` makes sense on `world`: finite, positive settings; start and target in
/// free space, clear of every wall.
pub fn validate(world: &World, scenario: &Scenario) -> Result<(), ScenarioError> {
    let s = scenario;
    let positive = |field, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(err(
                field,
                format!("must be a positive finite number, got {v}"),
            ))
        }
    };
    positive("sim.dt_s", s.sim.dt_s)?;
    positive("sim.max_time_s", s.sim.max_time_s)?;
    positive("sim.capture_radius_m", s.sim.capture_radius_m)?;
    positive("sensor.range_m", s.sensor.range_m)?;
    if !(s.sim.collision_radius_m.is_finite() && s.sim.collision_radius_m >= 0.0) {
        return Err(err("sim.collision_radius_m", "must be finite and >= 0"));
    }
    match &s.vehicle {
        VehicleModel::Kinematic(k) => {
            positive("vehicle.speed_mps", k.speed_mps)?;
            positive("vehicle.max_yaw_rate_rps", k.max_yaw_rate_rps)?;
            if !(k.yaw_time_constant_s.is_finite() && k.yaw_time_constant_s >= 0.0) {
                return Err(err(
                    "vehicle.yaw_time_constant_s",
                    "must be finite and >= 0",
                ));
            }
        }
        VehicleModel::Mav6dof(p) => {
            p.validate()
                .map_err(|e| err("vehicle", format!("6-DOF parameters: {e}")))?;
        }
    }
    let Guidance::Thesis(p) = &s.guidance;
    let mut p = *p;
    for name in ThesisParams::NAMES {
        let v = *p.field_mut(name).expect("listed name");
        if !v.is_finite() || v < 0.0 {
            return Err(err(
                "guidance",
                format!("{name} must be finite and >= 0, got {v}"),
            ));
        }
    }
    if !s.start.position.is_finite() || !s.start.heading.radians().is_finite() {
        return Err(err("start", "position and heading must be finite"));
    }
    check_free(
        world,
        "start.position",
        s.start.position,
        s.sim.collision_radius_m,
    )?;
    for (i, p) in s.target.points().enumerate() {
        if !p.is_finite() {
            return Err(err("target", format!("point {i} is not finite")));
        }
        check_free(world, "target", p, 0.0)?;
    }
    s.target.check()?;
    Ok(())
}

fn check_free(
    world: &World,
    field: &'static str,
    p: Vec2,
    clearance: f64,
) -> Result<(), ScenarioError> {
    if let Some(feature) = world.contains(p) {
        return Err(err(
            field,
            format!(
                "({:.2}, {:.2}) is inside building feature {feature}",
                p.east, p.north
            ),
        ));
    }
    if let Some((id, d)) = world.nearest_wall(p) {
        if d <= clearance {
            return Err(err(
                field,
                format!(
                    "({:.2}, {:.2}) is {d:.3} m from wall {} (feature {}), within the collision radius",
                    p.east,
                    p.north,
                    id.0,
                    world.obstacle_feature(id)
                ),
            ));
        }
    }
    Ok(())
}

/// Flies `scenario` over `world` and judges the flight. Validates first.
pub fn fly(world: &World, scenario: &Scenario) -> Result<FlightResult, ScenarioError> {
    validate(world, scenario)?;
    let mut vehicle: Box<dyn Vehicle> = match &scenario.vehicle {
        VehicleModel::Kinematic(p) => Box::new(Kinematic::new(*p, scenario.start)),
        VehicleModel::Mav6dof(p) => Box::new(
            Mav6Dof::trimmed(**p, scenario.start)
                .map_err(|e| err("vehicle", format!("cannot start the 6-DOF aircraft: {e}")))?,
        ),
    };
    Ok(fly_vehicle(world, scenario, vehicle.as_mut()))
}

/// One row of the trajectory: the vehicle as it is now, the guidance's last output.
fn sample(t_s: f64, vehicle: &dyn Vehicle, out: &GuidanceOutput, target: Vec2) -> Sample {
    let pose = vehicle.pose();
    Sample {
        t_s,
        position: pose.position,
        heading: pose.heading,
        yaw_rate_cmd: out.yaw_rate_cmd,
        yaw_rate: vehicle.yaw_rate(),
        state: out.state,
        processing: out.processing,
        heading_cmd: out.heading_cmd,
        target,
        telemetry: vehicle.telemetry(),
    }
}

/// Flies an already validated `scenario` with the given vehicle.
pub fn fly_vehicle(world: &World, scenario: &Scenario, vehicle: &mut dyn Vehicle) -> FlightResult {
    let cfg = scenario.sim;
    let sensors = RangeSensors::new(world, scenario.sensor);
    let Guidance::Thesis(mut params) = scenario.guidance;
    params.detection_range_m = scenario.sensor.range_m;
    let model: SensorModel = scenario.sensor.model;
    let mut guidance = Automaton::with_sensor_model(params, model);

    let mut transitions = Vec::new();
    let mut trajectory = Vec::new();
    let mut path_length = 0.0;
    let start = vehicle.pose().position;
    let mut min_clearance = world.nearest_wall(start).map_or(f64::INFINITY, |(_, d)| d);
    let mut min_target = start.distance(scenario.target.position_at(0.0));
    let mut collision = None;
    let mut outcome = Outcome::Timeout;
    let max_steps = (cfg.max_time_s / cfg.dt_s).round() as u64;
    let mut step: u64 = 0;
    let mut t = 0.0;
    loop {
        let pose = vehicle.pose();
        let target = scenario.target.position_at(t);
        let observation = sensors.observe(pose.position, pose.heading, target);
        let out = guidance.step(&GuidanceInput {
            position: pose.position,
            heading: pose.heading,
            target,
            observation,
        });
        if let Some(tr) = out.transition {
            transitions.push(TransitionRecord {
                t_s: t,
                from: tr.from,
                to: tr.to,
                position: pose.position,
                heading: pose.heading,
            });
        }
        if cfg.record_trajectory {
            trajectory.push(sample(t, &*vehicle, &out, target));
        }
        if step >= max_steps {
            break;
        }
        vehicle.advance(out.yaw_rate_cmd, cfg.dt_s);
        step += 1;
        t = step as f64 * cfg.dt_s;
        let p1 = vehicle.pose().position;
        path_length += pose.position.distance(p1);
        // Closest approach so far: only walls nearer than it can lower it, so a bounded query
        // (no allocation) suffices once it is small; far from everything, the nearest wall.
        let nearer = if min_clearance <= CLEARANCE_QUERY_MAX_M {
            world.closest_wall_to_segment(p1, p1, min_clearance)
        } else {
            world.nearest_wall(p1)
        };
        if let Some((_, d)) = nearer {
            min_clearance = min_clearance.min(d);
        }
        if let Some((id, d)) =
            world.closest_wall_to_segment(pose.position, p1, cfg.collision_radius_m)
        {
            min_clearance = min_clearance.min(d);
            if d <= cfg.collision_radius_m {
                collision = Some(Collision {
                    t_s: t,
                    position: p1,
                    obstacle: id,
                });
                outcome = Outcome::Collided;
            }
        }
        let target_now = scenario.target.position_at(t);
        let miss = point_segment_distance(target_now, pose.position, p1);
        min_target = min_target.min(miss);
        if outcome == Outcome::Timeout && miss <= cfg.capture_radius_m {
            outcome = Outcome::Reached;
        }
        if outcome != Outcome::Timeout {
            if cfg.record_trajectory {
                // The end point, with the last step's command and state.
                trajectory.push(sample(t, &*vehicle, &out, target_now));
            }
            break;
        }
    }
    FlightResult {
        outcome,
        time_s: t,
        path_length_m: path_length,
        min_clearance_m: min_clearance,
        min_target_distance_m: min_target,
        collision,
        transitions,
        trajectory,
    }
}
