//! Every number of the model, grouped as the spec groups them, with the spec's values as
//! defaults, TOML loading and validation.
//!
//! Angles are radians unless a field name ends in `_deg`. Control derivatives are **per degree**
//! (AVL's convention, spec section 1); all other derivatives per radian, rate derivatives with
//! respect to the non-dimensional stability-axis rates p̂ = p_s·b/2V, q̂ = q·c/2V, r̂ = r_s·b/2V.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A parameter set that cannot be used, naming the offending field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// A field is NaN or infinite, or outside its admissible range.
    #[error("parameter `{field}` = {} is invalid: must be {requirement}", mavguide_core::Num(*value))]
    Invalid {
        /// Dotted path of the field, e.g. `mass.mass_kg`.
        field: &'static str,
        /// The value found.
        value: f64,
        /// What the field must be.
        requirement: &'static str,
    },
    /// The TOML text does not parse into the parameter structure.
    #[error("cannot read MAV parameters: {0}")]
    Toml(String),
}

/// The air and gravity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Atmosphere {
    /// Air density ρ, kg/m³ (constant: the MAV flies at 10 m).
    pub density_kg_m3: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity_mps2: f64,
}

impl Default for Atmosphere {
    fn default() -> Self {
        Self {
            density_kg_m3: 1.225,
            gravity_mps2: 9.81,
        }
    }
}

/// Wing geometry (Table A.1.1). The reference chord is c = S/b.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Geometry {
    /// Wingspan b, m (28 cm).
    pub span_m: f64,
    /// Wing reference area S, m² (300 cm²).
    pub area_m2: f64,
}

impl Default for Geometry {
    fn default() -> Self {
        Self {
            span_m: 0.28,
            area_m2: 0.03,
        }
    }
}

impl Geometry {
    /// Reference chord c = S/b, m.
    pub fn chord_m(&self) -> f64 {
        self.area_m2 / self.span_m
    }
    /// Aspect ratio b²/S.
    pub fn aspect_ratio(&self) -> f64 {
        self.span_m * self.span_m / self.area_m2
    }
}

/// Mass and inertia (Table A.1.1 mass; inertias chosen in spec section 4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MassProperties {
    /// Mass m, kg (50 g).
    pub mass_kg: f64,
    /// Roll inertia Jx, kg·m².
    pub jx_kgm2: f64,
    /// Pitch inertia Jy, kg·m².
    pub jy_kgm2: f64,
    /// Yaw inertia Jz, kg·m².
    pub jz_kgm2: f64,
    /// Product of inertia Jxz, kg·m² (0 for the MAV).
    pub jxz_kgm2: f64,
}

impl Default for MassProperties {
    fn default() -> Self {
        Self {
            mass_kg: 0.050,
            jx_kgm2: 8.0e-5,
            jy_kgm2: 2.5e-4,
            jz_kgm2: 3.2e-4,
            jxz_kgm2: 0.0,
        }
    }
}

/// Aerodynamic coefficients of Table A.1.1 (AVL, Prof. Drela), plus the two assumptions of
/// spec section 3 (Oswald factor, smooth stall clip). Lift derivatives are `cl_*`, rolling
/// moment derivatives `croll_*` (AVL's `Cl_*`), pitching `cm_*`, side force `cy_*`, yawing `cn_*`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Aerodynamics {
    /// CD reference speed U_ref, m/s.
    pub u_ref_mps: f64,
    /// Reference angle of attack α0, rad (the 10 m/s AVL point).
    pub alpha0_rad: f64,
    /// Cm at α0 with zero deflection.
    pub cm0: f64,
    /// CL at α0 with zero deflection.
    pub cl0: f64,
    /// Upper stall limit of CL.
    pub cl_max: f64,
    /// Lower stall limit of CL.
    pub cl_min: f64,
    /// Width of the smooth (softplus) CL clip; 0 = hard clip. Away from the limits by more than
    /// about 30 widths the clip is the identity to rounding.
    pub cl_clip_width: f64,
    /// Profile drag CD_prof at U_ref.
    pub cd_prof: f64,
    /// Profile-drag Reynolds scaling exponent: CD_prof·(V/U_ref)^uexp.
    pub uexp_cd: f64,
    /// Oswald efficiency e of the induced drag CL²/(π·e·AR) (assumed, as in Beard & McLain).
    pub oswald_e: f64,
    /// Lift slope CL_a, /rad.
    pub cl_a: f64,
    /// Pitch stability Cm_a, /rad.
    pub cm_a: f64,
    /// Side force due to sideslip CY_b, /rad.
    pub cy_b: f64,
    /// Roll due to sideslip Cl_b, /rad.
    pub croll_b: f64,
    /// Yaw stability Cn_b, /rad.
    pub cn_b: f64,
    /// Lift due to pitch rate CL_q (per q̂).
    pub cl_q: f64,
    /// Pitch damping Cm_q (per q̂).
    pub cm_q: f64,
    /// Side force due to roll rate CY_p (per p̂).
    pub cy_p: f64,
    /// Roll damping Cl_p (per p̂).
    pub croll_p: f64,
    /// Yaw due to roll rate Cn_p (per p̂).
    pub cn_p: f64,
    /// Side force due to yaw rate CY_r (per r̂).
    pub cy_r: f64,
    /// Roll due to yaw rate Cl_r (per r̂).
    pub croll_r: f64,
    /// Yaw damping Cn_r (per r̂).
    pub cn_r: f64,
    /// Lift due to elevator CL_de, per degree.
    pub cl_de: f64,
    /// Pitch due to elevator Cm_de, per degree.
    pub cm_de: f64,
    /// Side force due to rudder CY_dr, per degree.
    pub cy_dr: f64,
    /// Roll due to rudder Cl_dr, per degree.
    pub croll_dr: f64,
    /// Yaw due to rudder Cn_dr, per degree.
    pub cn_dr: f64,
    /// Side force due to aileron CY_da, per degree (the MAV has no ailerons).
    pub cy_da: f64,
    /// Roll due to aileron Cl_da, per degree.
    pub croll_da: f64,
    /// Yaw due to aileron Cn_da, per degree.
    pub cn_da: f64,
}

impl Default for Aerodynamics {
    fn default() -> Self {
        Self {
            u_ref_mps: 10.0,
            alpha0_rad: 0.0349066,
            cm0: 0.019852,
            cl0: 0.266685,
            cl_max: 2.2,
            cl_min: -0.6,
            cl_clip_width: 0.01,
            cd_prof: 0.05,
            uexp_cd: -0.5,
            oswald_e: 0.9,
            cl_a: 4.6199,
            cm_a: -0.39336,
            cy_b: -0.39662,
            croll_b: -0.21680,
            cn_b: 0.08010,
            cl_q: 6.99171,
            cm_q: -11.66099,
            cy_p: -0.33859,
            croll_p: -0.43663,
            cn_p: -0.03182,
            cy_r: 0.34889,
            croll_r: 0.150439,
            cn_r: -0.10557,
            cl_de: 0.016080,
            cm_de: -0.03707,
            cy_dr: 0.00374,
            croll_dr: 0.0,
            cn_dr: -0.001670,
            cy_da: 0.0,
            croll_da: 0.0,
            cn_da: 0.0,
        }
    }
}

/// Propeller and motor (spec section 4): T = T_max·δm·(1 − V/V_p), δ̇m = a·(δt − δm).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Propulsion {
    /// Static thrust at full throttle T_max, N.
    pub thrust_max_n: f64,
    /// Speed at which the propeller's thrust vanishes V_p, m/s.
    pub zero_thrust_speed_mps: f64,
    /// Motor lag pole a, 1/s (the thesis's pole at −3).
    pub motor_pole_per_s: f64,
}

impl Default for Propulsion {
    fn default() -> Self {
        Self {
            thrust_max_n: 0.4,
            zero_thrust_speed_mps: 25.0,
            motor_pole_per_s: 3.0,
        }
    }
}

/// Second-order rudder servo: δ̈r = ω²(δr_c − δr) − 2ζω·δ̇r (poles −150 ± 155i).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RudderServo {
    /// Natural frequency ω_s, rad/s.
    pub omega_rad_s: f64,
    /// Damping ratio ζ_s.
    pub zeta: f64,
    /// Deflection limit |δr|, degrees (the command is saturated at it, and so is the deflection
    /// the aerodynamics see).
    pub limit_deg: f64,
}

impl Default for RudderServo {
    fn default() -> Self {
        Self {
            omega_rad_s: 215.7,
            zeta: 0.695,
            limit_deg: 25.0,
        }
    }
}

/// The inner loops of spec section 5: set-points and gains.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Autopilot {
    /// Altitude set-point h_c, m.
    pub altitude_m: f64,
    /// Airspeed set-point V_c, m/s.
    pub speed_mps: f64,
    /// Altitude gain K_h: γ_c = sat(K_h·(h_c − h)), rad per m.
    pub altitude_gain_rad_per_m: f64,
    /// Limit of the flight-path-angle command |γ_c|, rad.
    pub gamma_cmd_limit_rad: f64,
    /// Flight-path-angle gain: δe = δe_ff − K_γ·(γ_c − γ), degrees of elevator per rad.
    pub gamma_gain_deg_per_rad: f64,
    /// Elevator deflection limit, degrees (not in the spec; far from anything the loops ask).
    pub elevator_limit_deg: f64,
    /// Speed gain: δt = δt_trim + K_V·(V_c − V), throttle per m/s.
    pub speed_gain_per_mps: f64,
    /// Yaw-rate proportional gain: δr_c = −K_r·(e + K_i·∫e), degrees of rudder per rad/s.
    pub yaw_gain_deg_per_rps: f64,
    /// Yaw-rate integral gain K_i, 1/s (the PI zero at −K_i).
    pub yaw_integral_gain_per_s: f64,
    /// Heading-rate commands are saturated to this magnitude, rad/s (protects the loops
    /// against absurd commands; well above the 2 rad/s the thesis uses).
    pub heading_rate_cmd_limit_rps: f64,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self {
            altitude_m: 10.0,
            speed_mps: 10.0,
            altitude_gain_rad_per_m: 0.004,
            gamma_cmd_limit_rad: 0.2,
            gamma_gain_deg_per_rad: 10.0,
            elevator_limit_deg: 25.0,
            speed_gain_per_mps: 0.2,
            yaw_gain_deg_per_rps: 15.0,
            yaw_integral_gain_per_s: 6.0,
            heading_rate_cmd_limit_rps: 4.0,
        }
    }
}

/// The fixed-step RK4 integrator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Integrator {
    /// Internal step h, s (controls are held over each step).
    pub step_s: f64,
}

impl Default for Integrator {
    fn default() -> Self {
        Self { step_s: 0.001 }
    }
}

/// Switches that remove terms from the model, for verification (e.g. the energy check runs
/// with thrust, drag, side force and aerodynamic moments off). All on by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Switches {
    /// Propeller thrust.
    pub thrust: bool,
    /// Drag (profile and induced).
    pub drag: bool,
    /// Lift.
    pub lift: bool,
    /// Aerodynamic side force.
    pub side_force: bool,
    /// Aerodynamic moments (roll, pitch, yaw).
    pub moments: bool,
    /// Gravity.
    pub gravity: bool,
}

impl Default for Switches {
    fn default() -> Self {
        Self {
            thrust: true,
            drag: true,
            lift: true,
            side_force: true,
            moments: true,
            gravity: true,
        }
    }
}

/// The complete parameter set of the 6-DOF MAV. `Default` is the spec.
///
/// ```
/// let p = mavguide_mav6dof::MavParams::from_toml_str("[autopilot]\naltitude_m = 12.0\n").unwrap();
/// assert_eq!(p.autopilot.altitude_m, 12.0);
/// assert_eq!(p.mass.mass_kg, 0.05);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct MavParams {
    /// Air and gravity.
    pub atmosphere: Atmosphere,
    /// Wing geometry.
    pub geometry: Geometry,
    /// Mass and inertia.
    pub mass: MassProperties,
    /// Aerodynamic coefficients.
    pub aero: Aerodynamics,
    /// Propeller and motor.
    pub propulsion: Propulsion,
    /// Rudder servo.
    pub servo: RudderServo,
    /// Inner loops.
    pub autopilot: Autopilot,
    /// Integrator.
    pub integrator: Integrator,
    /// Verification switches.
    pub switches: Switches,
}

fn finite(field: &'static str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value,
            requirement: "finite",
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value,
            requirement: "finite and > 0",
        })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value,
            requirement: "finite and >= 0",
        })
    }
}

impl MavParams {
    /// Reads a parameter set from TOML; missing fields keep the spec's values. Validates.
    pub fn from_toml_str(text: &str) -> Result<Self, ParamError> {
        // The message and where, never the offending line: the file may be anything.
        let p: MavParams = toml::from_str(text).map_err(|e| {
            let at = e.span().map_or(String::new(), |span| {
                let before = text.get(..span.start).unwrap_or("");
                let line = before.matches('\n').count() + 1;
                let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                format!(" at line {line}, column {col}")
            });
            ParamError::Toml(format!("{}{at}", e.message().trim_end()))
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Checks every field: finite everywhere; positive where physics needs it.
    pub fn validate(&self) -> Result<(), ParamError> {
        let a = &self.atmosphere;
        positive("atmosphere.density_kg_m3", a.density_kg_m3)?;
        non_negative("atmosphere.gravity_mps2", a.gravity_mps2)?;
        positive("geometry.span_m", self.geometry.span_m)?;
        positive("geometry.area_m2", self.geometry.area_m2)?;
        let m = &self.mass;
        positive("mass.mass_kg", m.mass_kg)?;
        positive("mass.jx_kgm2", m.jx_kgm2)?;
        positive("mass.jy_kgm2", m.jy_kgm2)?;
        positive("mass.jz_kgm2", m.jz_kgm2)?;
        finite("mass.jxz_kgm2", m.jxz_kgm2)?;
        if m.jx_kgm2 * m.jz_kgm2 - m.jxz_kgm2 * m.jxz_kgm2 <= 0.0 {
            return Err(ParamError::Invalid {
                field: "mass.jxz_kgm2",
                value: m.jxz_kgm2,
                requirement: "such that Jx·Jz − Jxz² > 0",
            });
        }
        let c = &self.aero;
        positive("aero.u_ref_mps", c.u_ref_mps)?;
        positive("aero.oswald_e", c.oswald_e)?;
        non_negative("aero.cl_clip_width", c.cl_clip_width)?;
        non_negative("aero.cd_prof", c.cd_prof)?;
        finite("aero.cl_max", c.cl_max)?;
        finite("aero.cl_min", c.cl_min)?;
        if c.cl_max <= c.cl_min {
            return Err(ParamError::Invalid {
                field: "aero.cl_max",
                value: c.cl_max,
                requirement: "greater than aero.cl_min",
            });
        }
        let rest: [(&'static str, f64); 26] = [
            ("aero.alpha0_rad", c.alpha0_rad),
            ("aero.cm0", c.cm0),
            ("aero.cl0", c.cl0),
            ("aero.uexp_cd", c.uexp_cd),
            ("aero.cl_a", c.cl_a),
            ("aero.cm_a", c.cm_a),
            ("aero.cy_b", c.cy_b),
            ("aero.croll_b", c.croll_b),
            ("aero.cn_b", c.cn_b),
            ("aero.cl_q", c.cl_q),
            ("aero.cm_q", c.cm_q),
            ("aero.cy_p", c.cy_p),
            ("aero.croll_p", c.croll_p),
            ("aero.cn_p", c.cn_p),
            ("aero.cy_r", c.cy_r),
            ("aero.croll_r", c.croll_r),
            ("aero.cn_r", c.cn_r),
            ("aero.cl_de", c.cl_de),
            ("aero.cm_de", c.cm_de),
            ("aero.cy_dr", c.cy_dr),
            ("aero.croll_dr", c.croll_dr),
            ("aero.cn_dr", c.cn_dr),
            ("aero.cy_da", c.cy_da),
            ("aero.croll_da", c.croll_da),
            ("aero.cn_da", c.cn_da),
            ("autopilot.altitude_m", self.autopilot.altitude_m),
        ];
        for (field, value) in rest {
            finite(field, value)?;
        }
        let p = &self.propulsion;
        non_negative("propulsion.thrust_max_n", p.thrust_max_n)?;
        positive("propulsion.zero_thrust_speed_mps", p.zero_thrust_speed_mps)?;
        positive("propulsion.motor_pole_per_s", p.motor_pole_per_s)?;
        let s = &self.servo;
        positive("servo.omega_rad_s", s.omega_rad_s)?;
        positive("servo.zeta", s.zeta)?;
        positive("servo.limit_deg", s.limit_deg)?;
        let ap = &self.autopilot;
        positive("autopilot.speed_mps", ap.speed_mps)?;
        // The model's atmosphere is constant and its ground flat at zero: an altitude hold below
        // the ground or in the stratosphere is a typing error, not a flight.
        if !(0.0..=10_000.0).contains(&ap.altitude_m) {
            return Err(ParamError::Invalid {
                field: "autopilot.altitude_m",
                value: ap.altitude_m,
                requirement: "within 0 to 10,000 m",
            });
        }
        non_negative(
            "autopilot.altitude_gain_rad_per_m",
            ap.altitude_gain_rad_per_m,
        )?;
        positive("autopilot.gamma_cmd_limit_rad", ap.gamma_cmd_limit_rad)?;
        finite(
            "autopilot.gamma_gain_deg_per_rad",
            ap.gamma_gain_deg_per_rad,
        )?;
        positive("autopilot.elevator_limit_deg", ap.elevator_limit_deg)?;
        finite("autopilot.speed_gain_per_mps", ap.speed_gain_per_mps)?;
        finite("autopilot.yaw_gain_deg_per_rps", ap.yaw_gain_deg_per_rps)?;
        non_negative(
            "autopilot.yaw_integral_gain_per_s",
            ap.yaw_integral_gain_per_s,
        )?;
        positive(
            "autopilot.heading_rate_cmd_limit_rps",
            ap.heading_rate_cmd_limit_rps,
        )?;
        positive("integrator.step_s", self.integrator.step_s)?;
        if self.integrator.step_s > 0.1 {
            return Err(ParamError::Invalid {
                field: "integrator.step_s",
                value: self.integrator.step_s,
                requirement: "at most 0.1 s (RK4 with the servo is stable to about 8 ms)",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_derive_the_spec_geometry() {
        let p = MavParams::default();
        p.validate().unwrap();
        assert!((p.geometry.chord_m() - 0.10714).abs() < 1e-5);
        assert!((p.geometry.aspect_ratio() - 2.613).abs() < 1e-3);
    }

    #[test]
    fn validation_names_the_field() {
        let mut p = MavParams::default();
        p.mass.jy_kgm2 = -1.0;
        let e = p.validate().unwrap_err();
        assert!(e.to_string().contains("mass.jy_kgm2"), "{e}");
        let mut p = MavParams::default();
        p.aero.cm_q = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("aero.cm_q"));
    }

    #[test]
    fn toml_rejects_unknown_fields_and_keeps_defaults() {
        assert!(MavParams::from_toml_str("[mass]\nmas_kg = 1.0\n").is_err());
        // A file that is not TOML at all: the error says where, and does not echo it.
        let e = MavParams::from_toml_str("[autopilot]\naltitude_m = -1e300\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("autopilot.altitude_m"), "{e}");
        let e = MavParams::from_toml_str("root:x:0:0:secret:/root:/bin/bash\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1") && !e.contains("secret"), "{e}");
        let p = MavParams::from_toml_str("[integrator]\nstep_s = 0.0005\n").unwrap();
        assert_eq!(p.integrator.step_s, 0.0005);
        assert_eq!(p.aero, Aerodynamics::default());
        assert!(MavParams::from_toml_str("[mass]\nmass_kg = 0.0\n").is_err());
    }
}
