//! The thesis's failure modes (section 5.2), each on a small hand-made map (cut from a
//! generated city where the thesis's automaton showed it): thesis mode fails as the thesis
//! describes, enhanced mode flies the same run to the target without touching a wall.

use mavguide_core::{Heading, Vec2};
use mavguide_experiments::{fly_run, FailureClass, PlannedRun, RunRecord};
use mavguide_scenario::{GuidanceConfig, Scenario, VehicleConfig};
use mavguide_sensors::{RaySensorSpec, SensorConfig};
use mavguide_sim::{Outcome, SimConfig};
use mavguide_vehicle::Pose;
use mavguide_world::World;
use std::path::Path;

fn map(name: &str) -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name);
    mavguide_maps::load_map(&path, &Default::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .world
}

/// The run from `start` (heading in degrees) to `target`, flown with `guidance` (its default
/// sensor, the thesis's 15 m rays as over Harvard Square when `thesis_range` says so).
fn fly(
    world: &World,
    start: (f64, f64),
    heading_deg: f64,
    target: (f64, f64),
    guidance: GuidanceConfig,
    thesis_range_m: f64,
) -> RunRecord {
    fly_for(
        world,
        start,
        heading_deg,
        target,
        guidance,
        thesis_range_m,
        150.0,
    )
}

fn fly_for(
    world: &World,
    start: (f64, f64),
    heading_deg: f64,
    target: (f64, f64),
    guidance: GuidanceConfig,
    thesis_range_m: f64,
    max_time_s: f64,
) -> RunRecord {
    let sensor = match guidance {
        GuidanceConfig::Thesis(_) => SensorConfig::Rays(RaySensorSpec {
            range_m: thesis_range_m,
            ..RaySensorSpec::default()
        }),
        _ => guidance.default_sensor(),
    };
    let template = Scenario {
        sensor,
        guidance,
        vehicle: VehicleConfig::default(),
        sim: SimConfig {
            max_time_s,
            ..SimConfig::default()
        },
        ..Scenario::default()
    };
    let planned = PlannedRun {
        index: 0,
        start: Pose {
            position: Vec2::new(start.0, start.1),
            heading: Heading::from_degrees(heading_deg),
        },
        target: Vec2::new(target.0, target.1),
    };
    fly_run(world, &template, &planned).unwrap().0
}

fn thesis() -> GuidanceConfig {
    GuidanceConfig::Thesis(Default::default())
}

fn enhanced() -> GuidanceConfig {
    GuidanceConfig::Enhanced(Default::default())
}

/// The record without its path, for messages.
fn brief(r: &RunRecord) -> String {
    format!(
        "{} ({:?}) after {:.2} s, clearance {:.2} m, {} transitions ({:.2}/s), {} missed corners, {:.2} turn reversals/s",
        r.verdict.outcome.name(),
        r.class,
        r.verdict.time_s,
        r.verdict.min_clearance_m,
        r.transitions,
        r.transitions_per_s,
        r.missed_corners,
        r.turn_reversals_per_s
    )
}

fn assert_enhanced_reaches(r: &RunRecord) {
    let b = brief(r);
    assert_eq!(r.verdict.outcome, Outcome::Reached, "{b}");
    assert!(
        r.verdict.collision.is_none() && r.verdict.min_clearance_m > 0.14,
        "{b}"
    );
    assert!(r.turn_reversals_per_s <= 0.3, "{b}");
}

/// Figure 5.2.1: a U-shaped building open toward the start, the target behind it. The thesis's
/// automaton follows the courtyard's walls round and round; enhanced guidance remembers them and
/// goes round the outside.
#[test]
fn loop_in_a_u_courtyard() {
    let w = map("u-courtyard.geojson");
    let t = fly(&w, (0.0, 0.0), 0.0, (0.0, 200.0), thesis(), 20.0);
    assert_eq!(t.verdict.outcome, Outcome::Timeout, "{}", brief(&t));
    assert_eq!(t.class, FailureClass::Loop, "{}", brief(&t));
    let e = fly(&w, (0.0, 0.0), 0.0, (0.0, 200.0), enhanced(), 20.0);
    assert_enhanced_reaches(&e);
}

/// Figure 5.2.2: flying away from the target along a building, a second one slides in from the
/// side, which neither ray sees in time.
#[test]
fn collision_while_heading_away() {
    let w = map("heading-away.geojson");
    let (start, heading, target) = ((1177.115, 204.581), 137.591, (1375.0, 0.0));
    let t = fly(&w, start, heading, target, thesis(), 15.0);
    assert_eq!(t.verdict.outcome, Outcome::Collided, "{}", brief(&t));
    assert_eq!(t.class, FailureClass::CollisionHeadingAway, "{}", brief(&t));
    assert_enhanced_reaches(&fly(&w, start, heading, target, enhanced(), 15.0));
}

/// Figure 5.2.3: HEAD_TO_CORNER is left with the aircraft heading away from the target (a
/// missed outside corner), and the flight ends on a wall.
#[test]
fn missed_outside_corner() {
    let w = map("missed-corner.geojson");
    let (start, heading, target) = ((881.436, 379.271), -0.697, (850.0, 1200.0));
    let t = fly(&w, start, heading, target, thesis(), 15.0);
    assert!(t.missed_corners >= 1, "{}", brief(&t));
    assert_ne!(t.verdict.outcome, Outcome::Reached, "{}", brief(&t));
    assert_enhanced_reaches(&fly(&w, start, heading, target, enhanced(), 15.0));
}

/// The corner blind spot of the m-files' ray test (docs/thesis-mapping.md): both rays run
/// exactly through a building's corner and see neither wall meeting there.
#[test]
fn the_corner_blind_spot() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/single-building.geojson");
    let w = mavguide_maps::load_map(&path, &Default::default())
        .unwrap()
        .world;
    let (start, heading, target) = ((100.0, 100.0), -90.0, (-100.0, 100.0));
    let t = fly(&w, start, heading, target, thesis(), 20.0);
    assert_eq!(t.verdict.outcome, Outcome::Collided, "{}", brief(&t));
    assert_eq!(t.transitions, 0, "no state change: the wall is never seen");
    assert_enhanced_reaches(&fly(&w, start, heading, target, enhanced(), 20.0));
}

/// Chatter: along a long wall the thesis's automaton switches state again and again (here more
/// than once a second) before it hits; enhanced guidance flies it with few turn reversals.
#[test]
fn chatter_along_a_wall() {
    let w = map("chatter.geojson");
    let (start, heading, target) = ((5.012, 326.723), 71.030, (1600.0, 875.0));
    let t = fly(&w, start, heading, target, thesis(), 15.0);
    assert!(t.transitions_per_s > 1.0, "{}", brief(&t));
    assert_ne!(t.verdict.outcome, Outcome::Reached, "{}", brief(&t));
    // The target is 1.6 km away.
    let e = fly_for(&w, start, heading, target, enhanced(), 15.0, 400.0);
    assert_enhanced_reaches(&e);
}
