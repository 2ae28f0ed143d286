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
    /// When the guidance's bounded memory filled up, s, or `null` (an extension).
    pub memory_full_at_s: Option<f64>,
    /// The scenario flown, every field filled in (the scenario file's fields, the map path
    /// included): `mavguide report RUN.json` re-flies it (an extension).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<serde_json::Value>,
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
    /// The report of `result`, flown from `scenario` if known.
    pub fn new(result: &FlightResult, scenario: Option<&crate::ScenarioFile>) -> Self {
        let transitions: Vec<TransitionReport> = result
            .transitions
            .iter()
            .map(|t| TransitionReport {
                t_s: round(t.t_s, 1e6),
                from: t.from.map(|s| s.name),
                to: t.to.name,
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
            memory_full_at_s: result.memory_full_at_s.map(|t| round(t, 1e6)),
            scenario: scenario.map(crate::ScenarioFile::to_json),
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

/// What `mavguide report RUN.json` needs of a run's JSON: how it ended and the scenario that
/// flies it again.
#[derive(Debug, Clone)]
pub struct RunJsonFile {
    /// `outcome`.
    pub outcome: String,
    /// `time_s`.
    pub time_s: f64,
    /// `scenario`, if recorded.
    pub scenario: Option<crate::ScenarioFile>,
}

/// Reads a run's JSON (`mavguide run --json > RUN.json`).
pub fn read_run_json(path: &std::path::Path) -> Result<RunJsonFile, crate::InputError> {
    let bad = |message: String| crate::InputError::Parse {
        path: path.to_owned(),
        message,
    };
    let text = crate::limits::read_text(path, crate::MAX_RUN_JSON_BYTES, "run's JSON")?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let outcome = v["outcome"]
        .as_str()
        .ok_or_else(|| bad("no `outcome`: not a run's JSON (`mavguide run --json`)".into()))?
        .to_owned();
    let time_s = v["time_s"]
        .as_f64()
        .ok_or_else(|| bad("no `time_s` number".into()))?;
    let scenario = match v.get("scenario") {
        None | Some(serde_json::Value::Null) => None,
        Some(s) => Some(crate::ScenarioFile::from_json(s, path)?),
    };
    Ok(RunJsonFile {
        outcome,
        time_s,
        scenario,
    })
}
