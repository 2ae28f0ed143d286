//! Propeller thrust and motor lag (spec section 4): T = T_max·δm·(1 − V/V_p) along body x
//! through the CG, δ̇m = a·(δt − δm).

use crate::model::Model;

/// Thrust at motor state `motor` (0…1) and airspeed `v`, N. Zero beyond V_p (the propeller
/// windmills no drag in this model) and with thrust switched off.
pub fn thrust_n(model: &Model, motor: f64, v: f64) -> f64 {
    let p = &model.params().propulsion;
    if !model.params().switches.thrust {
        return 0.0;
    }
    p.thrust_max_n * motor * (1.0 - v / p.zero_thrust_speed_mps).max(0.0)
}

/// δ̇m for throttle command `throttle` (clamped to 0…1).
pub fn motor_rate(model: &Model, motor: f64, throttle: f64) -> f64 {
    model.params().propulsion.motor_pole_per_s * (throttle.clamp(0.0, 1.0) - motor)
}

/// The throttle that gives thrust `thrust` at airspeed `v` in steady state (may be outside
/// 0…1 when the motor cannot deliver it).
pub fn throttle_for_thrust(model: &Model, thrust: f64, v: f64) -> f64 {
    let p = &model.params().propulsion;
    let per_unit = p.thrust_max_n * (1.0 - v / p.zero_thrust_speed_mps).max(0.0);
    if per_unit > 0.0 {
        thrust / per_unit
    } else {
        f64::INFINITY
    }
}
