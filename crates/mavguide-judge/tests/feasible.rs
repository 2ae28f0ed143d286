//! Feasible starts: open space, walls near and far, dead-end alleys, a long corridor.

use mavguide_core::{Heading, TurnCapability, TurnState, Vec2, YawRate};
use mavguide_judge::{start_is_feasible, Feasibility, FeasibilityOptions, Infeasible};
use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};

/// 10 m/s and 1 rad/s: a 10 m turn radius, with a 0.2 s lag.
const CAP: TurnCapability = TurnCapability::with_one_lag(10.0, 1.0, 0.2);
const R: f64 = 0.14;

fn world(geoms: Vec<MapGeometry>) -> World {
    let features = geoms
        .into_iter()
        .enumerate()
        .map(|(index, geometry)| MapFeature {
            index,
            part: 0,
            geometry,
        })
        .collect();
    World::build(features, &BuildOptions::default())
        .expect("valid map")
        .0
}

fn line(points: &[(f64, f64)]) -> MapGeometry {
    MapGeometry::LineString(points.iter().map(|&(e, n)| Vec2::new(e, n)).collect())
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> MapGeometry {
    MapGeometry::Polygon(vec![vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ]])
}

/// A dead-end alley `width` wide from north = 0 to `length`, closed at the north end: a
/// U of free-standing walls, open to the south.
fn alley(width: f64, length: f64) -> World {
    let h = width / 2.0;
    world(vec![line(&[
        (-h, 0.0),
        (-h, length),
        (h, length),
        (h, 0.0),
    ])])
}

/// Re-flies an escape with `TurnState::advanced` in fine steps, and checks that it and a
/// few revolutions of its loiter stay clear of every wall.
fn fly_escape(w: &World, p: Vec2, psi: Heading, f: &Feasibility) {
    let Feasibility::Feasible { escape } = f else {
        panic!("not feasible: {f:?}");
    };
    let mut s = TurnState {
        position: p,
        heading: psi,
        yaw_rate: YawRate::ZERO,
    };
    let dt = 0.01;
    let mut legs: Vec<(YawRate, f64)> = escape
        .segments
        .iter()
        .map(|x| (x.command, x.duration_s))
        .collect();
    legs.push((escape.loiter, 30.0));
    for (cmd, dur) in legs {
        for _ in 0..(dur / dt).round() as usize {
            let n = s.advanced(cmd, dt, &CAP);
            assert!(
                w.closest_wall_to_segment(s.position, n.position, R)
                    .is_none(),
                "escape {escape:?} hits a wall at {:?}",
                n.position
            );
            s = n;
        }
    }
}

#[test]
fn open_space_is_feasible_at_once() {
    let w = world(vec![rect(500.0, 500.0, 520.0, 520.0)]);
    let (p, psi) = (Vec2::new(0.0, 0.0), Heading::NORTH);
    let f = start_is_feasible(&w, p, psi, &CAP, R);
    match &f {
        Feasibility::Feasible { escape } => assert!(escape.segments.is_empty()),
        _ => panic!("{f:?}"),
    }
    fly_escape(&w, p, psi, &f);
}

#[test]
fn a_wall_2_m_ahead_is_infeasible_30_m_ahead_feasible() {
    let w = world(vec![line(&[(-100.0, 0.0), (100.0, 0.0)])]);
    let near = Vec2::new(0.0, -2.0);
    let f = start_is_feasible(&w, near, Heading::NORTH, &CAP, R);
    assert!(
        matches!(f, Feasibility::Infeasible(Infeasible::NoEscape { .. })),
        "{f:?}"
    );
    let far = Vec2::new(0.0, -30.0);
    let f = start_is_feasible(&w, far, Heading::NORTH, &CAP, R);
    fly_escape(&w, far, Heading::NORTH, &f);
    // Heading along the wall 2 m off it: turn away.
    let f = start_is_feasible(&w, near, Heading::from_degrees(90.0), &CAP, R);
    fly_escape(&w, near, Heading::from_degrees(90.0), &f);
}

#[test]
fn a_narrow_dead_end_alley_facing_its_end_is_infeasible_facing_out_feasible() {
    // 15 m wide (less than the 20 m turn diameter), 60 m deep.
    let w = alley(15.0, 60.0);
    let p = Vec2::new(0.0, 30.0);
    let f = start_is_feasible(&w, p, Heading::NORTH, &CAP, R);
    assert!(
        matches!(f, Feasibility::Infeasible(Infeasible::NoEscape { .. })),
        "{f:?}"
    );
    let out = Heading::from_degrees(180.0);
    let f = start_is_feasible(&w, p, out, &CAP, R);
    fly_escape(&w, p, out, &f);
    let Feasibility::Feasible { escape } = f else {
        unreachable!()
    };
    // Out of the alley first: at least 30 m straight.
    assert!(escape.lead_in_s() >= 3.0, "{escape:?}");
    // An alley wide enough to turn in is feasible either way.
    let w = alley(30.0, 60.0);
    let f = start_is_feasible(&w, Vec2::new(0.0, 20.0), Heading::NORTH, &CAP, R);
    fly_escape(&w, Vec2::new(0.0, 20.0), Heading::NORTH, &f);
}

#[test]
fn a_long_corridor_is_flown_to_its_end() {
    // 12 m wide, 250 m long, open at both ends: fly straight out (25 s), then circle.
    let w = world(vec![
        line(&[(-6.0, 0.0), (-6.0, 250.0)]),
        line(&[(6.0, 0.0), (6.0, 250.0)]),
    ]);
    let p = Vec2::new(0.0, 20.0);
    let f = start_is_feasible(&w, p, Heading::NORTH, &CAP, R);
    fly_escape(&w, p, Heading::NORTH, &f);
    // Closed at its far end: no way to turn round in 12 m, truly infeasible.
    let w = world(vec![line(&[
        (-6.0, 0.0),
        (-6.0, 250.0),
        (6.0, 250.0),
        (6.0, 0.0),
    ])]);
    let f = start_is_feasible(&w, p, Heading::NORTH, &CAP, R);
    assert!(!f.is_feasible(), "{f:?}");
    // Open, but 600 m long: flying straight out for 58 s would escape, but that is beyond the
    // horizon's longest straight (32 s), so the judge calls it infeasible (conservative).
    let w = world(vec![
        line(&[(-6.0, 0.0), (-6.0, 600.0)]),
        line(&[(6.0, 0.0), (6.0, 600.0)]),
    ]);
    let f = start_is_feasible(&w, p, Heading::NORTH, &CAP, R);
    assert!(!f.is_feasible(), "{f:?}");
    // With a longer straight allowed it is found.
    let opts = FeasibilityOptions {
        longest_straight_s: 64.0,
        ..Default::default()
    };
    let f = opts.check(&w, p, Heading::NORTH, &CAP, R);
    fly_escape(&w, p, Heading::NORTH, &f);
}

#[test]
fn bad_inputs_and_starts_in_collision() {
    let w = world(vec![rect(0.0, 0.0, 20.0, 20.0)]);
    let bad = Feasibility::Infeasible(Infeasible::InvalidInput);
    let at = Vec2::new(-50.0, 0.0);
    assert_eq!(
        start_is_feasible(&w, Vec2::new(f64::NAN, 0.0), Heading::NORTH, &CAP, R),
        bad
    );
    assert_eq!(
        start_is_feasible(&w, at, Heading::from_radians(f64::INFINITY), &CAP, R),
        bad
    );
    assert_eq!(
        start_is_feasible(&w, at, Heading::NORTH, &CAP, f64::NAN),
        bad
    );
    assert_eq!(start_is_feasible(&w, at, Heading::NORTH, &CAP, -1.0), bad);
    let no_turn = TurnCapability {
        usable_yaw_rate_rps: 0.0,
        ..CAP
    };
    assert_eq!(start_is_feasible(&w, at, Heading::NORTH, &no_turn, R), bad);
    let opts = FeasibilityOptions {
        step_s: 0.0,
        ..Default::default()
    };
    assert_eq!(opts.check(&w, at, Heading::NORTH, &CAP, R), bad);
    let in_collision = Feasibility::Infeasible(Infeasible::StartInCollision);
    assert_eq!(
        start_is_feasible(&w, Vec2::new(10.0, 10.0), Heading::NORTH, &CAP, R),
        in_collision
    );
    assert_eq!(
        start_is_feasible(&w, Vec2::new(-0.1, 10.0), Heading::NORTH, &CAP, R),
        in_collision
    );
}
