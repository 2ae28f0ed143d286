//! One test per transition of thesis section 3.4 (3.4.1 to 3.4.11), each built from a hand-made
//! observation, through the automaton's public interface. The chart reacts one step after it
//! senses (Stateflow: transitions are tested before the `during` action that senses).

use mavguide_core::{
    Automaton, ChartInput, ChartOutput, Detection, Heading, Observation, Obstacle, ObstacleId,
    State, ThesisParams, Transition, Vec2,
};

fn deg(d: f64) -> Heading {
    Heading::from_degrees(d)
}

fn wall(a: (f64, f64), b: (f64, f64), va: f64, vb: f64) -> Obstacle {
    Obstacle {
        a: Vec2::new(a.0, a.1),
        b: Vec2::new(b.0, b.1),
        voronoi_a: deg(va),
        voronoi_b: deg(vb),
    }
}

fn seen(id: u32, o: Obstacle, pos: Vec2) -> Detection {
    Detection {
        id: ObstacleId(id),
        obstacle: o,
        distance_m: mavguide_core::SensorModel::Thesis.distance(&o, pos),
    }
}

struct Rig {
    aut: Automaton,
}

impl Rig {
    fn new() -> Self {
        let mut aut = Automaton::new(ThesisParams::default());
        let first = aut.execute(&input((0.0, 0.0), 0.0, (0.0, 200.0), None, None));
        assert_eq!(
            first.transition,
            Some(Transition {
                from: None,
                to: State::Straight
            })
        );
        Rig { aut }
    }

    fn step(
        &mut self,
        pos: (f64, f64),
        heading_deg: f64,
        target: (f64, f64),
        los: Option<Detection>,
        path: Option<Detection>,
    ) -> ChartOutput {
        self.aut
            .execute(&input(pos, heading_deg, target, los, path))
    }

    /// Steps with the same input until a transition, at most `n` steps; returns it.
    fn until_transition(
        &mut self,
        n: usize,
        pos: (f64, f64),
        heading_deg: f64,
        target: (f64, f64),
        los: Option<Detection>,
        path: Option<Detection>,
    ) -> (usize, Transition) {
        for i in 1..=n {
            let out = self.step(pos, heading_deg, target, los, path);
            if let Some(t) = out.transition {
                return (i, t);
            }
        }
        panic!("no transition within {n} steps");
    }
}

fn input(
    pos: (f64, f64),
    heading_deg: f64,
    target: (f64, f64),
    los: Option<Detection>,
    path: Option<Detection>,
) -> ChartInput {
    ChartInput {
        position: Vec2::new(pos.0, pos.1),
        heading: deg(heading_deg),
        target: Vec2::new(target.0, target.1),
        observation: Observation {
            line_of_sight: los,
            direct_path: path,
        },
    }
}

fn tr(from: State, to: State) -> Transition {
    Transition {
        from: Some(from),
        to,
    }
}

/// An east-west wall 10 m ahead of the origin (the south face of a building), with straight
/// continuations at both ends (no corners).
fn cross_wall() -> Obstacle {
    wall((-15.0, 10.0), (15.0, 10.0), 180.0, 180.0)
}

/// A north-running wall 5 m east of the origin (the west face of a building), with an outside
/// corner at its north end `b` (Voronoi vector north-west) and a straight continuation at `a`.
fn parallel_wall_with_corner() -> Obstacle {
    wall((5.0, -10.0), (5.0, 10.0), -90.0, -45.0)
}

#[test]
fn t3_4_1_straight_to_target_hold_when_off_target_and_nothing_seen() {
    let mut r = Rig::new();
    // Heading east, target due north: the first step senses, the second transitions.
    let first = r.step((0.0, 0.0), 90.0, (0.0, 200.0), None, None);
    assert_eq!(
        first.transition, None,
        "the chart reacts one step after it senses"
    );
    let out = r.step((0.0, 0.0), 90.0, (0.0, 200.0), None, None);
    assert_eq!(out.transition, Some(tr(State::Straight, State::TargetHold)));
}

#[test]
fn straight_stays_straight_when_pointed_at_target() {
    let mut r = Rig::new();
    for _ in 0..10 {
        let out = r.step((0.0, 0.0), 1.0, (0.0, 200.0), None, None); // 0.017 rad < 0.03
        assert_eq!(out.transition, None);
        assert_eq!(out.yaw_rate_cmd.rps(), 0.0);
    }
}

#[test]
fn t3_4_2_straight_to_max_turn_for_an_obstacle_in_the_direct_path() {
    let mut r = Rig::new();
    let o = seen(7, cross_wall(), Vec2::new(0.0, 0.0));
    let (steps, t) = r.until_transition(3, (0.0, 0.0), 0.0, (0.0, 200.0), Some(o), Some(o));
    assert_eq!((steps, t), (2, tr(State::Straight, State::MaxTurn)));
    // MAX_TURN turns at the sharp rate toward the nearer parallel heading. Both are 90 deg
    // away; the tie goes to endpoint 2 (east), a right turn: positive in mavguide's convention.
    let out = r.step((0.0, 0.0), 0.0, (0.0, 200.0), Some(o), Some(o));
    assert_eq!(out.state, State::MaxTurn);
    assert_eq!(out.yaw_rate_cmd.rps(), 1.25);
    assert_eq!(out.processing, Some(ObstacleId(7)));
}

#[test]
fn t3_4_2_straight_to_max_turn_for_a_non_parallel_line_of_sight_obstacle() {
    let mut r = Rig::new();
    // Target north-east; a wall crosses the line of sight but not the heading (north).
    let o = seen(
        1,
        wall((5.0, 15.0), (20.0, 5.0), 0.0, 0.0),
        Vec2::new(0.0, 0.0),
    );
    let (_, t) = r.until_transition(3, (0.0, 0.0), 0.0, (100.0, 100.0), Some(o), None);
    assert_eq!(t, tr(State::Straight, State::MaxTurn));
}

#[test]
fn t3_4_2_line_of_sight_obstacle_entirely_behind_is_ignored() {
    let mut r = Rig::new();
    // Target behind (south); the wall in the line of sight is behind too: no MAX_TURN, the
    // aircraft turns toward the target instead.
    let o = seen(
        1,
        wall((-10.0, -10.0), (10.0, -10.0), 0.0, 0.0),
        Vec2::new(0.0, 0.0),
    );
    let (_, t) = r.until_transition(3, (0.0, 0.0), 0.0, (0.0, -200.0), Some(o), None);
    assert_eq!(t, tr(State::Straight, State::TargetHold));
}

#[test]
fn t3_4_3_straight_to_head_to_corner_along_a_parallel_line_of_sight_wall() {
    let mut r = Rig::new();
    let o = seen(2, parallel_wall_with_corner(), Vec2::new(0.0, 0.0));
    let (steps, t) = r.until_transition(3, (0.0, 0.0), 0.0, (30.0, 40.0), Some(o), None);
    assert_eq!((steps, t), (2, tr(State::Straight, State::HeadToCorner)));
    // Heading for the aimpoint 5 m out from the corner (5, 10) along the Voronoi vector
    // (north-west): (1.46, 13.54), slightly right of north.
    let out = r.step((0.0, 0.0), 0.0, (30.0, 40.0), Some(o), None);
    let aim = Heading::bearing(
        Vec2::new(0.0, 0.0),
        Vec2::new(5.0 - 5.0 * 0.5f64.sqrt(), 10.0 + 5.0 * 0.5f64.sqrt()),
    );
    assert!((out.yaw_rate_cmd.rps() - 1.2 * aim.radians()).abs() < 1e-12);
}

#[test]
fn parallel_line_of_sight_wall_without_a_corner_keeps_straight() {
    let mut r = Rig::new();
    // Same wall, but a straight continuation at its north end: Ocurr = -1, stay STRAIGHT even
    // though the target is well off the heading.
    let o = seen(
        2,
        wall((5.0, -10.0), (5.0, 10.0), -90.0, -90.0),
        Vec2::new(0.0, 0.0),
    );
    for _ in 0..5 {
        let out = r.step((0.0, 0.0), 0.0, (30.0, 40.0), Some(o), None);
        assert_eq!(out.transition, None);
        assert_eq!(out.state, State::Straight);
    }
}

fn into_target_hold(r: &mut Rig) {
    let (_, t) = r.until_transition(3, (0.0, 0.0), 90.0, (0.0, 200.0), None, None);
    assert_eq!(t, tr(State::Straight, State::TargetHold));
}

#[test]
fn t3_4_4_target_hold_to_straight_when_pointed_at_target() {
    let mut r = Rig::new();
    into_target_hold(&mut r);
    // Proportional command toward the target: error -90 deg, saturated at 0.6 rad/s left.
    let out = r.step((0.0, 0.0), 90.0, (0.0, 200.0), None, None);
    assert_eq!(out.yaw_rate_cmd.rps(), -0.6);
    let out = r.step((0.0, 0.0), 0.5, (0.0, 200.0), None, None); // within 0.02 rad
    assert_eq!(out.transition, None);
    let out = r.step((0.0, 0.0), 0.5, (0.0, 200.0), None, None);
    assert_eq!(out.transition, Some(tr(State::TargetHold, State::Straight)));
}

#[test]
fn t3_4_4_target_hold_to_straight_along_a_parallel_line_of_sight_wall() {
    let mut r = Rig::new();
    into_target_hold(&mut r);
    let o = seen(
        2,
        wall((5.0, -10.0), (5.0, 10.0), -90.0, -90.0),
        Vec2::new(0.0, 0.0),
    );
    let (_, t) = r.until_transition(3, (0.0, 0.0), 0.0, (30.0, 40.0), Some(o), None);
    assert_eq!(t, tr(State::TargetHold, State::Straight));
}

#[test]
fn t3_4_5_target_hold_to_max_turn_for_an_obstacle_in_the_direct_path() {
    let mut r = Rig::new();
    into_target_hold(&mut r);
    let o = seen(3, cross_wall(), Vec2::new(0.0, 0.0));
    let (_, t) = r.until_transition(3, (0.0, 0.0), 20.0, (0.0, 200.0), Some(o), Some(o));
    assert_eq!(t, tr(State::TargetHold, State::MaxTurn));
}

#[test]
fn t3_4_6_target_hold_to_head_to_corner() {
    let mut r = Rig::new();
    into_target_hold(&mut r);
    let o = seen(2, parallel_wall_with_corner(), Vec2::new(0.0, 0.0));
    let (_, t) = r.until_transition(3, (0.0, 0.0), 0.0, (30.0, 40.0), Some(o), None);
    assert_eq!(t, tr(State::TargetHold, State::HeadToCorner));
}

fn into_max_turn(r: &mut Rig, o: Detection) {
    let (_, t) = r.until_transition(3, (0.0, 0.0), 0.0, (0.0, 200.0), Some(o), Some(o));
    assert_eq!(t, tr(State::Straight, State::MaxTurn));
}

#[test]
fn t3_4_7_max_turn_to_hold_along_obs_when_nearly_parallel() {
    let mut r = Rig::new();
    let o = seen(7, cross_wall(), Vec2::new(0.0, 0.0));
    into_max_turn(&mut r, o);
    // 45 deg off the 90 deg command: not yet within 0.7 rad (40 deg).
    let out = r.step((0.0, 0.0), 45.0, (0.0, 200.0), None, None);
    assert_eq!(out.transition, None);
    let out = r.step((0.0, 0.0), 55.0, (0.0, 200.0), None, None);
    assert_eq!(
        out.transition, None,
        "senses nearly-parallel now, reacts next step"
    );
    let out = r.step((0.0, 0.0), 55.0, (0.0, 200.0), None, None);
    assert_eq!(
        out.transition,
        Some(tr(State::MaxTurn, State::HoldAlongObs))
    );
}

#[test]
fn t3_4_8_max_turn_to_head_to_corner_for_a_line_of_sight_obstacle_with_outside_corner() {
    let mut r = Rig::new();
    // The same wall, now the south face of a building with outside corners at both ends.
    let o = seen(
        7,
        wall((-15.0, 10.0), (15.0, 10.0), -135.0, 135.0),
        Vec2::new(0.0, 0.0),
    );
    into_max_turn(&mut r, o);
    let out = r.step((0.0, 0.0), 0.0, (0.0, 200.0), Some(o), Some(o));
    assert_eq!(
        out.transition,
        Some(tr(State::MaxTurn, State::HeadToCorner))
    );
    // The aimpoint is 5 m out from the east corner along its Voronoi vector (south-east).
    let out = r.step((0.0, 0.0), 0.0, (0.0, 200.0), Some(o), Some(o));
    assert!(
        out.yaw_rate_cmd.rps() > 0.0,
        "turns right toward the east corner"
    );
}

#[test]
fn max_turn_avoids_turning_toward_an_inside_corner() {
    let mut r = Rig::new();
    // A wall ahead, slanted so that endpoint 2 (east) is the nearer heading, but endpoint 2 is
    // an inside corner (Voronoi vector 30 deg off the wall, i.e. 60 deg of free space): turn
    // toward endpoint 1 (west), a left turn, since that needs less than 135 deg.
    let o = seen(
        4,
        wall((-15.0, 12.0), (15.0, 8.0), 180.0, -70.0),
        Vec2::new(0.0, 0.0),
    );
    into_max_turn(&mut r, o);
    let out = r.step((0.0, 0.0), 0.0, (0.0, 200.0), Some(o), Some(o));
    assert_eq!(out.yaw_rate_cmd.rps(), -1.25);
}

fn into_hold_along_obs(r: &mut Rig) -> Detection {
    let o = seen(7, cross_wall(), Vec2::new(0.0, 0.0));
    into_max_turn(r, o);
    r.step((0.0, 0.0), 60.0, (0.0, 200.0), None, None);
    let out = r.step((0.0, 0.0), 60.0, (0.0, 200.0), None, None);
    assert_eq!(
        out.transition,
        Some(tr(State::MaxTurn, State::HoldAlongObs))
    );
    o
}

#[test]
fn t3_4_9_hold_along_obs_to_straight_when_parallel() {
    let mut r = Rig::new();
    into_hold_along_obs(&mut r);
    // Proportional toward the 90 deg command: 30 deg error, 1.2 * 0.52 = 0.63 -> limited to 0.6.
    let out = r.step((0.0, 0.0), 60.0, (0.0, 200.0), None, None);
    assert_eq!(out.yaw_rate_cmd.rps(), 0.6);
    r.step((0.0, 0.0), 89.0, (0.0, 200.0), None, None); // within 0.03 rad
    let out = r.step((0.0, 0.0), 89.0, (0.0, 200.0), None, None);
    assert_eq!(
        out.transition,
        Some(tr(State::HoldAlongObs, State::Straight))
    );
    assert_eq!(
        out.yaw_rate_cmd.rps(),
        0.0,
        "STRAIGHT's entry zeroes the command"
    );
}

#[test]
fn t3_4_9_hold_along_obs_to_straight_when_obstacle_out_of_range() {
    let mut r = Rig::new();
    into_hold_along_obs(&mut r);
    // Far south of the wall: its 5-point distance exceeds the 20 m range.
    r.step((0.0, -30.0), 60.0, (0.0, 200.0), None, None);
    let out = r.step((0.0, -30.0), 60.0, (0.0, 200.0), None, None);
    assert_eq!(
        out.transition,
        Some(tr(State::HoldAlongObs, State::Straight))
    );
}

#[test]
fn t3_4_10_hold_along_obs_to_max_turn_for_a_new_obstacle_in_the_direct_path() {
    let mut r = Rig::new();
    let paralleled = into_hold_along_obs(&mut r);
    // The same obstacle in the direct path is not new; nor is one with its heading.
    let twin = seen(
        8,
        wall((20.0, 10.0), (50.0, 10.0), 180.0, 180.0),
        Vec2::new(0.0, 0.0),
    );
    for path in [paralleled, twin] {
        r.step((0.0, 0.0), 60.0, (0.0, 200.0), None, Some(path));
        let out = r.step((0.0, 0.0), 60.0, (0.0, 200.0), None, Some(path));
        assert_eq!(out.transition, None);
    }
    let new = seen(
        9,
        wall((10.0, 0.0), (10.0, 20.0), 90.0, 90.0),
        Vec2::new(0.0, 0.0),
    );
    r.step((0.0, 0.0), 60.0, (0.0, 200.0), None, Some(new));
    let out = r.step((0.0, 0.0), 60.0, (0.0, 200.0), None, Some(new));
    assert_eq!(
        out.transition,
        Some(tr(State::HoldAlongObs, State::MaxTurn))
    );
    assert_eq!(out.processing, Some(ObstacleId(9)));
}

#[test]
fn t3_4_11_head_to_corner_to_target_hold_once_out_of_the_line_of_sight() {
    let mut r = Rig::new();
    let o = seen(2, parallel_wall_with_corner(), Vec2::new(0.0, 0.0));
    let (_, t) = r.until_transition(3, (0.0, 0.0), 0.0, (30.0, 40.0), Some(o), None);
    assert_eq!(t, tr(State::Straight, State::HeadToCorner));
    // Still behind the wall as seen from the target: stays.
    for _ in 0..3 {
        let out = r.step((0.0, 2.0), 0.0, (30.0, 40.0), None, None);
        assert_eq!(out.transition, None);
    }
    // Past the corner: the line of sight (to (30, 40) from (0, 12)) clears the wall.
    r.step((0.0, 12.0), 0.0, (30.0, 40.0), None, None);
    let out = r.step((0.0, 12.0), 0.0, (30.0, 40.0), None, None);
    assert_eq!(
        out.transition,
        Some(tr(State::HeadToCorner, State::TargetHold))
    );
}

#[test]
fn the_commanded_heading_is_the_states_goal() {
    let mut r = Rig::new();
    let out = r.step((0.0, 0.0), 0.0, (0.0, 200.0), None, None);
    assert_eq!(
        out.heading_cmd, None,
        "STRAIGHT holds whatever heading it has"
    );
    into_target_hold(&mut r);
    let out = r.step((0.0, 0.0), 90.0, (100.0, 100.0), None, None);
    let goal = out.heading_cmd.expect("TARGET_HOLD steers to the target");
    assert!((goal.degrees() - 45.0).abs() < 1e-9, "{goal:?}");
    // MAX_TURN: the wall's heading toward the chosen endpoint (east, 90 deg).
    let mut r = Rig::new();
    let o = seen(7, cross_wall(), Vec2::new(0.0, 0.0));
    into_max_turn(&mut r, o);
    let out = r.step((0.0, 0.0), 0.0, (0.0, 200.0), Some(o), Some(o));
    assert!((out.heading_cmd.unwrap().degrees() - 90.0).abs() < 1e-9);
}
