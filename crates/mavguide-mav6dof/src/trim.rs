//! Trim (spec section 7): level flight and steady level coordinated turns, by Newton's method
//! with a finite-difference Jacobian on the body accelerations of the full model.

use thiserror::Error;

use crate::dynamics::{derivative, loads, Inputs, State};
use crate::math::{quat_from_euler, solve};
use crate::model::Model;

/// Why a trim could not be found.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrimError {
    /// Newton's method did not converge (e.g. the speed is below stall).
    #[error("trim at {speed_mps} m/s, heading rate {heading_rate_rps} rad/s did not converge (residual {residual:e})")]
    NoConvergence {
        /// Requested airspeed, m/s.
        speed_mps: f64,
        /// Requested heading rate, rad/s.
        heading_rate_rps: f64,
        /// Largest residual acceleration left, m/s² or rad/s².
        residual: f64,
    },
    /// The trim needs a throttle outside 0…1.
    #[error("trim at {speed_mps} m/s, heading rate {heading_rate_rps} rad/s needs throttle {throttle:.3}, outside 0..1")]
    ThrottleOutOfRange {
        /// Requested airspeed, m/s.
        speed_mps: f64,
        /// Requested heading rate, rad/s.
        heading_rate_rps: f64,
        /// Throttle the trim needs.
        throttle: f64,
    },
    /// The trim lies beyond the stall limits of CL (the model's linear Cm would let the aircraft
    /// "hang" on its propeller there).
    #[error("trim at {speed_mps} m/s, heading rate {heading_rate_rps} rad/s is stalled (linear CL {cl_linear:.3} outside the CL limits)")]
    Stalled {
        /// Requested airspeed, m/s.
        speed_mps: f64,
        /// Requested heading rate, rad/s.
        heading_rate_rps: f64,
        /// The linear CL the trim needs.
        cl_linear: f64,
    },
    /// The speed or heading rate is not a finite positive number.
    #[error("cannot trim at speed {0} m/s (must be finite and > 0)")]
    BadSpeed(f64),
}

/// Trimmed level flight: θ = α, φ = β = 0, no rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelTrim {
    /// Airspeed, m/s.
    pub speed_mps: f64,
    /// Angle of attack = pitch, rad.
    pub alpha_rad: f64,
    /// Elevator, rad.
    pub elevator_rad: f64,
    /// Throttle = motor state, 0…1.
    pub throttle: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient.
    pub cd: f64,
}

impl LevelTrim {
    /// The trimmed state flying along `course_rad` (0 = north, clockwise) at `north`, `east`,
    /// altitude `altitude_m`.
    pub fn state(&self, north: f64, east: f64, altitude_m: f64, course_rad: f64) -> State {
        State {
            position_ned: [north, east, -altitude_m],
            velocity_body: [
                self.speed_mps * self.alpha_rad.cos(),
                0.0,
                self.speed_mps * self.alpha_rad.sin(),
            ],
            quaternion: quat_from_euler(0.0, self.alpha_rad, course_rad),
            rates_body: [0.0; 3],
            rudder_rad: 0.0,
            rudder_rate: 0.0,
            motor: self.throttle,
            yaw_integral: 0.0,
        }
    }

    /// The inputs that hold the trim.
    pub fn inputs(&self) -> Inputs {
        Inputs {
            elevator_rad: self.elevator_rad,
            throttle: self.throttle,
            ..Inputs::default()
        }
    }
}

/// A steady level coordinated turn (constant heading rate, γ = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurnTrim {
    /// Airspeed, m/s.
    pub speed_mps: f64,
    /// Heading rate ψ̇, rad/s, positive right.
    pub heading_rate_rps: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Bank φ, rad.
    pub bank_rad: f64,
    /// Pitch θ, rad.
    pub pitch_rad: f64,
    /// Body rates (p, q, r), rad/s.
    pub rates_body: [f64; 3],
    /// Elevator, rad.
    pub elevator_rad: f64,
    /// Rudder, rad.
    pub rudder_rad: f64,
    /// Throttle, 0…1.
    pub throttle: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient.
    pub cd: f64,
}

/// Newton's method on `f` from `x0` with a forward-difference Jacobian and step halving.
fn newton<const N: usize>(
    f: impl Fn(&[f64; N]) -> [f64; N],
    x0: [f64; N],
) -> Result<[f64; N], f64> {
    let norm = |r: &[f64; N]| r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut x = x0;
    let mut r = f(&x);
    let mut rn = norm(&r);
    for _ in 0..100 {
        if !rn.is_finite() {
            return Err(rn);
        }
        if rn < 1e-13 {
            return Ok(x);
        }
        let mut jac = [[0.0; N]; N];
        for j in 0..N {
            let h = 1e-7 * (1.0 + x[j].abs());
            let mut xp = x;
            xp[j] += h;
            let rp = f(&xp);
            for i in 0..N {
                jac[i][j] = (rp[i] - r[i]) / h;
            }
        }
        let mut neg = r;
        for v in neg.iter_mut() {
            *v = -*v;
        }
        let Some(dx) = solve(jac, neg) else {
            return Err(rn);
        };
        let mut t = 1.0;
        let mut improved = false;
        for _ in 0..30 {
            let mut xt = x;
            for i in 0..N {
                xt[i] += t * dx[i];
            }
            let rt = f(&xt);
            let rtn = norm(&rt);
            if rtn.is_finite() && rtn < rn {
                x = xt;
                r = rt;
                rn = rtn;
                improved = true;
                break;
            }
            t *= 0.5;
        }
        if !improved {
            // No further progress: rounding floor.
            return if rn < 1e-9 { Ok(x) } else { Err(rn) };
        }
    }
    if rn < 1e-9 {
        Ok(x)
    } else {
        Err(rn)
    }
}

fn check_stall(model: &Model, speed: f64, rate: f64, cl_linear: f64) -> Result<(), TrimError> {
    let a = &model.params().aero;
    if cl_linear > a.cl_max || cl_linear < a.cl_min {
        Err(TrimError::Stalled {
            speed_mps: speed,
            heading_rate_rps: rate,
            cl_linear,
        })
    } else {
        Ok(())
    }
}

fn level_state(speed: f64, alpha: f64, throttle: f64) -> State {
    LevelTrim {
        speed_mps: speed,
        alpha_rad: alpha,
        elevator_rad: 0.0,
        throttle,
        thrust_n: 0.0,
        cl: 0.0,
        cd: 0.0,
    }
    .state(0.0, 0.0, 0.0, 0.0)
}

/// Level flight at airspeed `speed`: solves u̇ = ẇ = q̇ = 0 for (α, δe, δt).
pub fn level_trim(model: &Model, speed: f64) -> Result<LevelTrim, TrimError> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(TrimError::BadSpeed(speed));
    }
    let residual = |x: &[f64; 3]| {
        let s = level_state(speed, x[0], x[2]);
        let u = Inputs {
            elevator_rad: x[1],
            throttle: x[2],
            ..Inputs::default()
        };
        let d = derivative(model, &s, &u);
        [d.velocity_body[0], d.velocity_body[2], d.rates_body[1]]
    };
    let a0 = model.params().aero.alpha0_rad;
    let x = newton(residual, [a0, 0.0, 0.5]).map_err(|residual| TrimError::NoConvergence {
        speed_mps: speed,
        heading_rate_rps: 0.0,
        residual,
    })?;
    if !(0.0..=1.0).contains(&x[2]) {
        return Err(TrimError::ThrottleOutOfRange {
            speed_mps: speed,
            heading_rate_rps: 0.0,
            throttle: x[2],
        });
    }
    let s = level_state(speed, x[0], x[2]);
    let u = Inputs {
        elevator_rad: x[1],
        throttle: x[2],
        ..Inputs::default()
    };
    let (_, out, thrust) = loads(model, &s, &u);
    check_stall(model, speed, 0.0, out.cl_linear)?;
    Ok(LevelTrim {
        speed_mps: speed,
        alpha_rad: x[0],
        elevator_rad: x[1],
        throttle: x[2],
        thrust_n: thrust,
        cl: out.cl,
        cd: out.cd,
    })
}

/// Pitch of a level (γ = 0) flight with wind angles α, β and bank φ.
fn level_pitch(alpha: f64, beta: f64, phi: f64) -> f64 {
    let a = alpha.cos() * beta.cos();
    let b = phi.sin() * beta.sin() + phi.cos() * alpha.sin() * beta.cos();
    b.atan2(a)
}

fn turn_state(speed: f64, rate: f64, x: &[f64; 6]) -> (State, Inputs) {
    let (alpha, beta, phi) = (x[0], x[1], x[2]);
    let theta = level_pitch(alpha, beta, phi);
    let s = State {
        position_ned: [0.0; 3],
        velocity_body: [
            speed * alpha.cos() * beta.cos(),
            speed * beta.sin(),
            speed * alpha.sin() * beta.cos(),
        ],
        quaternion: quat_from_euler(phi, theta, 0.0),
        rates_body: [
            -rate * theta.sin(),
            rate * phi.sin() * theta.cos(),
            rate * phi.cos() * theta.cos(),
        ],
        rudder_rad: x[4],
        rudder_rate: 0.0,
        motor: x[5],
        yaw_integral: 0.0,
    };
    let u = Inputs {
        elevator_rad: x[3],
        aileron_rad: 0.0,
        rudder_cmd_rad: x[4],
        throttle: x[5],
        yaw_integral_rate: 0.0,
    };
    (s, u)
}

/// A steady level coordinated turn at airspeed `speed` and heading rate `rate`: solves the six
/// body accelerations for (α, β, φ, δe, δr, δt).
pub fn turn_trim(model: &Model, speed: f64, rate: f64) -> Result<TurnTrim, TrimError> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(TrimError::BadSpeed(speed));
    }
    if !rate.is_finite() {
        return Err(TrimError::NoConvergence {
            speed_mps: speed,
            heading_rate_rps: rate,
            residual: f64::NAN,
        });
    }
    let level =
        level_trim(model, speed).or_else(|_| level_trim(model, model.params().aero.u_ref_mps));
    let (a_guess, e_guess, t_guess) = match level {
        Ok(l) => (l.alpha_rad, l.elevator_rad, l.throttle),
        Err(_) => (model.params().aero.alpha0_rad, 0.0, 0.5),
    };
    let g = model.params().atmosphere.gravity_mps2;
    let phi0 = (speed * rate / g).atan();
    let residual = |x: &[f64; 6]| {
        let (s, u) = turn_state(speed, rate, x);
        let d = derivative(model, &s, &u);
        [
            d.velocity_body[0],
            d.velocity_body[1],
            d.velocity_body[2],
            d.rates_body[0],
            d.rates_body[1],
            d.rates_body[2],
        ]
    };
    let x = newton(
        residual,
        [a_guess / phi0.cos(), 0.0, phi0, e_guess, 0.0, t_guess],
    )
    .map_err(|residual| TrimError::NoConvergence {
        speed_mps: speed,
        heading_rate_rps: rate,
        residual,
    })?;
    if !(0.0..=1.0).contains(&x[5]) {
        return Err(TrimError::ThrottleOutOfRange {
            speed_mps: speed,
            heading_rate_rps: rate,
            throttle: x[5],
        });
    }
    let (s, u) = turn_state(speed, rate, &x);
    let (_, out, thrust) = loads(model, &s, &u);
    check_stall(model, speed, rate, out.cl_linear)?;
    Ok(TurnTrim {
        speed_mps: speed,
        heading_rate_rps: rate,
        alpha_rad: x[0],
        beta_rad: x[1],
        bank_rad: x[2],
        pitch_rad: level_pitch(x[0], x[1], x[2]),
        rates_body: s.rates_body,
        elevator_rad: x[3],
        rudder_rad: x[4],
        throttle: x[5],
        thrust_n: thrust,
        cl: out.cl,
        cd: out.cd,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::MavParams;

    fn model() -> Model {
        Model::new(MavParams::default()).unwrap()
    }

    #[test]
    fn level_trim_residual_is_at_rounding() {
        let m = model();
        let t = level_trim(&m, 10.0).unwrap();
        let d = derivative(&m, &t.state(0.0, 0.0, 10.0, 0.3), &t.inputs());
        for v in d.velocity_body.iter().chain(d.rates_body.iter()) {
            assert!(v.abs() < 1e-12, "{d:?}");
        }
    }

    #[test]
    fn turn_trim_at_zero_rate_is_level_trim() {
        let m = model();
        let l = level_trim(&m, 10.0).unwrap();
        let t = turn_trim(&m, 10.0, 0.0).unwrap();
        assert!((l.alpha_rad - t.alpha_rad).abs() < 1e-9);
        assert!(t.bank_rad.abs() < 1e-9 && t.beta_rad.abs() < 1e-9);
    }

    #[test]
    fn below_stall_does_not_trim() {
        let m = model();
        assert!(matches!(
            level_trim(&m, 2.0),
            Err(TrimError::Stalled { .. })
        ));
        assert!(matches!(
            level_trim(&m, 3.0),
            Err(TrimError::Stalled { .. })
        ));
        assert!(level_trim(&m, 3.5).is_ok());
        assert!(matches!(
            level_trim(&m, 15.0),
            Err(TrimError::ThrottleOutOfRange { .. })
        ));
        assert!(level_trim(&m, f64::NAN).is_err());
    }
}
