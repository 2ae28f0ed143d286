//! The failure modes of thesis section 5.2, recognised from a flight.

use mavguide_core::{Heading, State, Vec2};
use mavguide_sim::{FlightResult, Outcome, TransitionRecord};

/// A loop revisits a place at least this long after it was last there.
pub const LOOP_MIN_INTERVAL_S: f64 = 10.0;
/// ...within this distance, metres...
const LOOP_RADIUS_M: f64 = 3.0;
/// ...with a heading within this, radians (15 deg).
const LOOP_HEADING_RAD: f64 = 0.26;

/// What became of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailureClass {
    /// Reached the target.
    Reached,
    /// Timed out going round the same loop (Figure 5.2.1: a courtyard).
    Loop,
    /// Timed out otherwise.
    Timeout,
    /// Collided while heading more than 90 deg away from the target (Figure 5.2.2: skewed
    /// obstacle shadows).
    CollisionHeadingAway,
    /// Collided otherwise.
    Collision,
}

impl FailureClass {
    /// The name in CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            FailureClass::Reached => "reached",
            FailureClass::Loop => "loop",
            FailureClass::Timeout => "timeout",
            FailureClass::CollisionHeadingAway => "collision_heading_away",
            FailureClass::Collision => "collision",
        }
    }
}

/// Classifies a flight; `samples` are `(t, position, heading)` along it (decimated).
pub fn classify(result: &FlightResult, samples: &[(f64, Vec2, Heading)]) -> FailureClass {
    match result.outcome {
        Outcome::Reached => FailureClass::Reached,
        Outcome::Timeout if revisits(samples) => FailureClass::Loop,
        Outcome::Timeout => FailureClass::Timeout,
        Outcome::Collided => {
            let away = match (result.collision, result.trajectory.last()) {
                (Some(_), Some(last)) => {
                    last.heading
                        .separation(Heading::bearing(last.position, last.target))
                        > core::f64::consts::FRAC_PI_2
                }
                _ => false,
            };
            if away {
                FailureClass::CollisionHeadingAway
            } else {
                FailureClass::Collision
            }
        }
    }
}

/// True when the path comes back to a place it passed at least [`LOOP_MIN_INTERVAL_S`] earlier,
/// with about the same heading.
pub fn revisits(samples: &[(f64, Vec2, Heading)]) -> bool {
    for (i, &(t1, p1, h1)) in samples.iter().enumerate() {
        for &(t2, p2, h2) in &samples[i + 1..] {
            if t2 - t1 >= LOOP_MIN_INTERVAL_S
                && p1.distance(p2) <= LOOP_RADIUS_M
                && h1.separation(h2) <= LOOP_HEADING_RAD
            {
                return true;
            }
        }
    }
    false
}

/// HEAD_TO_CORNER exits with the aircraft heading more than 90 deg off the target (Figure
/// 5.2.3: flying closer to the wall than the aimpoint distance, it turns away from the corner).
pub fn missed_corners(transitions: &[TransitionRecord], target: Vec2) -> usize {
    transitions
        .iter()
        .filter(|t| {
            t.from == Some(State::HeadToCorner)
                && t.heading.separation(Heading::bearing(t.position, target))
                    > core::f64::consts::FRAC_PI_2
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_flown_twice_is_a_loop_a_straight_line_is_not() {
        let circle: Vec<_> = (0..400)
            .map(|i| {
                let t = i as f64 * 0.1;
                let a = t * 0.5; // 0.5 rad/s: one lap in 12.6 s
                (
                    t,
                    Vec2::new(10.0 * a.sin(), 10.0 * a.cos()),
                    Heading::from_radians(a + core::f64::consts::FRAC_PI_2),
                )
            })
            .collect();
        assert!(revisits(&circle));
        let line: Vec<_> = (0..400)
            .map(|i| (i as f64 * 0.1, Vec2::new(0.0, i as f64), Heading::NORTH))
            .collect();
        assert!(!revisits(&line));
    }
}
