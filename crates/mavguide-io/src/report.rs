//! The `run --json` object of DESIGN.md.

use mavguide_sim::FlightResult;
use serde::Serialize;

/// One flight, as `mavguide run --json` prints it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RunReport {
    /// `"reached"`, `"collided"` or `"timeout"`.
    pub outcome: &'static str,
    /// When the flight ended, s.
    pub time_s: f64,
    /// Distance flown, m.
    pub path_length_m: f64,
    /// Closest approach to any wall, m.
    pub min_clearance_m: f64,
    /// Closest approach to the target, m.
    pub min_target_distance_m: f64,
    /// The collision, or `null`.
    pub collision: Option<CollisionReport>,
    /// Every state change, the start-up one (`from: null`) first.
    pub transitions: Vec<TransitionReport>,
    /// The states entered, in order (the `to` of every transition); an extension of DESIGN.md.
    pub state_sequence: Vec<&'static str>,
}

/// A collision in the report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CollisionReport {
    /// s.
    pub t_s: f64,
    /// m.
    pub east: f64,
    /// m.
    pub north: f64,
    /// Index of the wall hit (its obstacle id).
    pub obstacle: u32,
}

/// A transition in the report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TransitionReport {
    /// s.
    pub t_s: f64,
    /// State left, `null` at start-up.
    pub from: Option<&'static str>,
    /// State entered.
    pub to: &'static str,
    /// m.
    pub east: f64,
    /// m.
    pub north: f64,
    /// Heading then, degrees (an extension of DESIGN.md).
    pub heading_deg: f64,
}

impl RunReport {
    /// The report of `result`.
    pub fn new(result: &FlightResult) -> Self {
        let transitions: Vec<TransitionReport> = result
            .transitions
            .iter()
            .map(|t| TransitionReport {
                t_s: round(t.t_s, 1e6),
                from: t.from.map(|s| s.name()),
                to: t.to.name(),
                east: t.position.east,
                north: t.position.north,
                heading_deg: t.heading.degrees(),
            })
            .collect();
        RunReport {
            outcome: result.outcome.name(),
            time_s: round(result.time_s, 1e6),
            path_length_m: result.path_length_m,
            min_clearance_m: result.min_clearance_m,
            min_target_distance_m: result.min_target_distance_m,
            collision: result.collision.map(|c| CollisionReport {
                t_s: round(c.t_s, 1e6),
                east: c.position.east,
                north: c.position.north,
                obstacle: c.obstacle.0,
            }),
            state_sequence: transitions.iter().map(|t| t.to).collect(),
            transitions,
        }
    }

    /// Pretty JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report always serializes")
    }
}

/// Step times are `k * dt`; print them without the binary-fraction tail (8.100000000000001).
fn round(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}
