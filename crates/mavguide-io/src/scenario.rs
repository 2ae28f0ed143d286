//! Scenario files: DESIGN.md's TOML, every field optional with the thesis's default, unknown
//! fields rejected.

use crate::InputError;
use mavguide_core::{Heading, SensorModel, ThesisParams, Vec2};
use mavguide_mav6dof::MavParams;
use mavguide_sim::{Guidance, Scenario, SimConfig, TargetTrack, VehicleModel};
use mavguide_vehicle::{KinematicParams, Pose};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A scenario file as written. Command-line flags overwrite these fields before [`ScenarioFile::build`].
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// The map, relative to the scenario file (resolved by [`ScenarioFile::read`]).
    pub map: Option<PathBuf>,
    /// Start pose.
    #[serde(default)]
    pub start: StartSpec,
    /// The target.
    #[serde(default)]
    pub target: TargetSpec,
    /// The sensors.
    #[serde(default)]
    pub sensor: SensorSpec,
    /// The guidance.
    #[serde(default)]
    pub guidance: GuidanceSpec,
    /// The aircraft.
    #[serde(default)]
    pub vehicle: VehicleSpec,
    /// Stepping and judging.
    #[serde(default)]
    pub sim: SimSpec,
}

/// `[start]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// `[east, north]`, metres. Default `[0, 0]`.
    pub position: Option<[f64; 2]>,
    /// Degrees from north, clockwise. Default 0.
    pub heading_deg: Option<f64>,
}

/// `[target]`: a `position` or a `track`, not both.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// `[east, north]`, metres.
    pub position: Option<[f64; 2]>,
    /// `[[t_s, east, north], ...]`: linear between points, held before and after.
    pub track: Option<Vec<[f64; 3]>>,
}

/// `[sensor]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Detection range, metres. Default 20.
    pub range_m: Option<f64>,
    /// `"thesis"` (5-point distances, `get_intersect.m` ray test; the default) or `"exact"`.
    pub model: Option<String>,
}

/// `[guidance]`: `mode` and any Table A.2.1 parameter by name (see `docs/thesis-mapping.md`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GuidanceSpec {
    /// `"thesis"` (default).
    pub mode: Option<String>,
    /// Parameter overrides, in file order.
    pub params: Vec<(String, f64)>,
}

impl<'de> Deserialize<'de> for GuidanceSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let table = toml::Table::deserialize(d)?;
        let mut spec = GuidanceSpec::default();
        for (key, value) in table {
            if key == "mode" {
                match value {
                    toml::Value::String(s) => spec.mode = Some(s),
                    other => {
                        return Err(D::Error::custom(format!(
                            "guidance.mode must be a string, got {}",
                            other.type_str()
                        )))
                    }
                }
                continue;
            }
            if key == "detection_range_m" {
                return Err(D::Error::custom(
                    "guidance.detection_range_m: set the detection range as sensor.range_m",
                ));
            }
            if !ThesisParams::NAMES.contains(&key.as_str()) {
                return Err(D::Error::custom(format!(
                    "unknown guidance parameter `{key}`; expected `mode` or one of: {}",
                    ThesisParams::NAMES[1..].join(", ")
                )));
            }
            let v = match value {
                toml::Value::Float(f) => f,
                toml::Value::Integer(i) => i as f64,
                other => {
                    return Err(D::Error::custom(format!(
                        "guidance.{key} must be a number, got {}",
                        other.type_str()
                    )))
                }
            };
            spec.params.push((key, v));
        }
        Ok(spec)
    }
}

/// `[vehicle]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// `"kinematic"` (default) or `"mav6dof"`.
    pub model: Option<String>,
    /// m/s. Default 10.
    pub speed_mps: Option<f64>,
    /// Yaw-rate lag time constant, s. Default 0.04.
    pub yaw_time_constant_s: Option<f64>,
    /// Yaw-rate command saturation, rad/s. Default 2. Kinematic only.
    pub max_yaw_rate_rps: Option<f64>,
    /// Altitude set-point of the 6-DOF aircraft's altitude hold, m. Default 10. `mav6dof` only.
    pub altitude_m: Option<f64>,
    /// A TOML file of 6-DOF aircraft parameters (see `docs/aircraft-model.md`), relative to the
    /// scenario file; fields not given keep the thesis MAV's values. `mav6dof` only.
    pub params: Option<PathBuf>,
}

/// `[sim]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Step, s. Default 0.01.
    pub dt_s: Option<f64>,
    /// Time limit, s. Default 150.
    pub max_time_s: Option<f64>,
    /// Capture radius, m. Default 1.
    pub capture_radius_m: Option<f64>,
}

/// A scenario file's table before it is checked, so that a sweep can set any field by its
/// dotted name (`sensor.range_m`) and then parse each variant with the same checks.
#[derive(Debug, Clone, Default)]
pub struct ScenarioSource {
    /// The file, if any (`None`: flags only).
    pub path: Option<PathBuf>,
    table: toml::Table,
}

impl ScenarioSource {
    /// Reads `path` as TOML.
    pub fn read(path: &Path) -> Result<ScenarioSource, InputError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Io {
            path: path.to_owned(),
            source,
        })?;
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| InputError::Parse {
                path: path.to_owned(),
                message: e.to_string().trim_end().to_owned(),
            })?;
        Ok(ScenarioSource {
            path: Some(path.to_owned()),
            table,
        })
    }

    /// Sets the field `key` (dotted: `sensor.range_m`) to `value`, read as a TOML value (a
    /// number, a boolean, a quoted string) or else as a bare string (`vehicle.model=kinematic`).
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
        let parsed = format!("v = {value}")
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(value.to_owned()));
        let mut parts: Vec<&str> = key.split('.').collect();
        let last = parts
            .pop()
            .filter(|s| !s.is_empty())
            .ok_or_else(|| format!("empty parameter name `{key}`"))?;
        let mut table = &mut self.table;
        for p in parts {
            let entry = table
                .entry(p.to_owned())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            table = entry
                .as_table_mut()
                .ok_or_else(|| format!("`{p}` in `{key}` is not a table"))?;
        }
        table.insert(last.to_owned(), parsed);
        Ok(())
    }

    /// Checks the table as a scenario file; a relative `map` is resolved against the file's folder.
    pub fn parse(&self) -> Result<ScenarioFile, InputError> {
        let label = self
            .path
            .clone()
            .unwrap_or_else(|| PathBuf::from("command line"));
        let mut file: ScenarioFile =
            ScenarioFile::deserialize(self.table.clone()).map_err(|e| InputError::Parse {
                path: label,
                message: e.to_string().trim_end().to_owned(),
            })?;
        if let Some(path) = &self.path {
            let base = path.parent().unwrap_or(Path::new("."));
            for p in [&mut file.map, &mut file.vehicle.params]
                .into_iter()
                .flatten()
            {
                if p.is_relative() {
                    *p = base.join(&*p);
                }
            }
        }
        Ok(file)
    }
}

/// A built scenario and the map it flies over.
#[derive(Debug, Clone)]
pub struct ScenarioBuild {
    /// The map file.
    pub map: PathBuf,
    /// The scenario.
    pub scenario: Scenario,
}

impl ScenarioFile {
    /// Reads and parses `path`; a relative `map` is resolved against the file's folder.
    pub fn read(path: &Path) -> Result<ScenarioFile, InputError> {
        ScenarioSource::read(path)?.parse()
    }

    /// Parses scenario text; the error is the parser's message with line and column.
    pub fn parse(text: &str) -> Result<ScenarioFile, String> {
        toml::from_str(text).map_err(|e| e.to_string().trim_end().to_owned())
    }

    /// The scenario with every missing field at its default. `origin` names where the values
    /// came from, for error messages.
    pub fn build(&self, origin: &str) -> Result<ScenarioBuild, InputError> {
        let field = |field: &str, problem: String| InputError::Field {
            origin: origin.to_owned(),
            field: field.to_owned(),
            problem,
        };
        let finite2 = |name: &str, v: [f64; 2]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(Vec2::new(v[0], v[1]))
            } else {
                Err(field(name, format!("must be finite, got {v:?}")))
            }
        };
        let map = self
            .map
            .clone()
            .ok_or_else(|| field("map", "no map given (set `map` or pass --map)".into()))?;
        let position = finite2("start.position", self.start.position.unwrap_or([0.0, 0.0]))?;
        let heading_deg = self.start.heading_deg.unwrap_or(0.0);
        if !heading_deg.is_finite() {
            return Err(field(
                "start.heading_deg",
                format!("must be finite, got {heading_deg}"),
            ));
        }
        let target = match (&self.target.position, &self.target.track) {
            (Some(_), Some(_)) => {
                return Err(field(
                    "target",
                    "give either `position` or `track`, not both".into(),
                ))
            }
            (Some(p), None) => TargetTrack::Fixed(finite2("target.position", *p)?),
            (None, Some(track)) => {
                if track.is_empty() {
                    return Err(field(
                        "target.track",
                        "needs at least one [t_s, east, north] point".into(),
                    ));
                }
                let mut pts = Vec::with_capacity(track.len());
                for (i, [t, e, n]) in track.iter().copied().enumerate() {
                    if !(t.is_finite() && e.is_finite() && n.is_finite()) {
                        return Err(field("target.track", format!("point {i} must be finite")));
                    }
                    pts.push((t, Vec2::new(e, n)));
                }
                TargetTrack::Track(pts)
            }
            (None, None) => {
                return Err(field(
                    "target",
                    "no target given (set `position` or `track`, or pass --target)".into(),
                ))
            }
        };
        let model = match self.sensor.model.as_deref() {
            None | Some("thesis") => SensorModel::Thesis,
            Some("exact") => SensorModel::Exact,
            Some(other) => {
                return Err(field(
                    "sensor.model",
                    format!("unknown model `{other}`; expected `thesis` or `exact`"),
                ))
            }
        };
        let sensor = mavguide_sensors::SensorConfig {
            range_m: self.sensor.range_m.unwrap_or(20.0),
            model,
        };
        let guidance = match self.guidance.mode.as_deref() {
            None | Some("thesis") => {
                let mut p = ThesisParams::default();
                for (name, v) in &self.guidance.params {
                    *p.field_mut(name).expect("checked when parsed") = *v;
                }
                Guidance::Thesis(p)
            }
            Some("enhanced") => {
                return Err(field(
                    "guidance.mode",
                    "`enhanced` guidance is not implemented yet; use `thesis`".into(),
                ))
            }
            Some(other) => {
                return Err(field(
                    "guidance.mode",
                    format!("unknown mode `{other}`; expected `thesis`"),
                ))
            }
        };
        let v = &self.vehicle;
        let vehicle = match v.model.as_deref() {
            None | Some("kinematic") => {
                if v.altitude_m.is_some() || v.params.is_some() {
                    return Err(field(
                        "vehicle",
                        "`altitude_m` and `params` are for the `mav6dof` model; the kinematic aircraft is planar".into(),
                    ));
                }
                let d = KinematicParams::default();
                VehicleModel::Kinematic(KinematicParams {
                    speed_mps: v.speed_mps.unwrap_or(d.speed_mps),
                    yaw_time_constant_s: v.yaw_time_constant_s.unwrap_or(d.yaw_time_constant_s),
                    max_yaw_rate_rps: v.max_yaw_rate_rps.unwrap_or(d.max_yaw_rate_rps),
                })
            }
            Some("mav6dof") => {
                if v.yaw_time_constant_s.is_some() || v.max_yaw_rate_rps.is_some() {
                    return Err(field(
                        "vehicle",
                        "`yaw_time_constant_s` and `max_yaw_rate_rps` are for the `kinematic` model; the 6-DOF aircraft's yaw loop is set in its `params` file".into(),
                    ));
                }
                let mut p = match &v.params {
                    None => MavParams::default(),
                    Some(path) => {
                        let text =
                            std::fs::read_to_string(path).map_err(|source| InputError::Io {
                                path: path.clone(),
                                source,
                            })?;
                        MavParams::from_toml_str(&text).map_err(|e| InputError::Parse {
                            path: path.clone(),
                            message: e.to_string(),
                        })?
                    }
                };
                if let Some(speed) = v.speed_mps {
                    p.autopilot.speed_mps = speed;
                }
                if let Some(h) = v.altitude_m {
                    p.autopilot.altitude_m = h;
                }
                p.validate().map_err(|e| field("vehicle", e.to_string()))?;
                VehicleModel::Mav6dof(Box::new(p))
            }
            Some(other) => {
                return Err(field(
                    "vehicle.model",
                    format!("unknown model `{other}`; expected `kinematic` or `mav6dof`"),
                ))
            }
        };
        let d = SimConfig::default();
        let sim = SimConfig {
            dt_s: self.sim.dt_s.unwrap_or(d.dt_s),
            max_time_s: self.sim.max_time_s.unwrap_or(d.max_time_s),
            capture_radius_m: self.sim.capture_radius_m.unwrap_or(d.capture_radius_m),
            ..d
        };
        Ok(ScenarioBuild {
            map,
            scenario: Scenario {
                start: Pose {
                    position,
                    heading: Heading::from_degrees(heading_deg),
                },
                target,
                sensor,
                guidance,
                vehicle,
                sim,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_file_parses_and_builds() {
        let f = ScenarioFile::parse(
            r#"
map = "city.geojson"
[start]
position = [1.0, 2.0]
heading_deg = 90
[target]
track = [[0, 0, 200], [50, 0, 300]]
[sensor]
range_m = 15.0
model = "exact"
[guidance]
mode = "thesis"
turn_gain_per_s = 2
[vehicle]
model = "kinematic"
speed_mps = 12.0
[sim]
dt_s = 0.02
max_time_s = 100.0
capture_radius_m = 2.0
"#,
        )
        .unwrap();
        let b = f.build("test").unwrap();
        let Guidance::Thesis(p) = b.scenario.guidance;
        assert_eq!(p.turn_gain_per_s, 2.0);
        assert_eq!(b.scenario.sensor.range_m, 15.0);
        assert_eq!(b.scenario.sim.dt_s, 0.02);
        assert!((b.scenario.start.heading.degrees() - 90.0).abs() < 1e-12);
    }

    #[test]
    fn a_sweep_sets_any_field_by_its_dotted_name_and_keeps_the_checks() {
        let mut src = ScenarioSource::default();
        src.set("sensor.range_m", "15").unwrap();
        src.set("vehicle.model", "kinematic").unwrap();
        src.set("guidance.turn_gain_per_s", "2.5").unwrap();
        let f = src.parse().unwrap();
        assert_eq!(f.sensor.range_m, Some(15.0));
        assert_eq!(f.vehicle.model.as_deref(), Some("kinematic"));
        assert_eq!(f.guidance.params, vec![("turn_gain_per_s".to_owned(), 2.5)]);
        src.set("sensor.rnage_m", "15").unwrap();
        let e = src.parse().unwrap_err().to_string();
        assert!(e.contains("rnage_m"), "{e}");
    }

    #[test]
    fn unknown_fields_are_errors_naming_them() {
        let e = ScenarioFile::parse("map = \"m\"\n[sim]\ndt = 0.1\n").unwrap_err();
        assert!(e.contains("dt"), "{e}");
        let e = ScenarioFile::parse("[guidance]\nturn_gain = 1.0\n").unwrap_err();
        assert!(e.contains("turn_gain"), "{e}");
        let e = ScenarioFile::parse("colour = 1\n").unwrap_err();
        assert!(e.contains("colour"), "{e}");
    }
}
