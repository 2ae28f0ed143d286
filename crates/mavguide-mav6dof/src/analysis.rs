//! Analyses as pure functions returning plain structs (the CLI prints them as JSON): the level
//! trim, the heading-rate step response, the turn capability (thesis formula of Fig. 4.2.1 and
//! the rate the simulated aircraft sustains), and the open-loop modes.

use mavguide_core::{Heading, TurnCapability, TurnState, Vec2, YawRate};
use mavguide_vehicle::{Pose, Vehicle};
use serde::Serialize;

use crate::aircraft::{Mav6Dof, Mav6DofError};
use crate::dynamics::{derivative, State};
use crate::math::{eigenvalues, quat_from_euler, Complex};
use crate::model::Model;
use crate::params::MavParams;
use crate::trim::{level_trim, LevelTrim};

/// Level-flight trim at one speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrimReport {
    /// Airspeed, m/s.
    pub speed_mps: f64,
    /// Angle of attack (= pitch), degrees.
    pub alpha_deg: f64,
    /// Elevator, degrees (positive = trailing edge down).
    pub elevator_deg: f64,
    /// Throttle, 0…1.
    pub throttle: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient.
    pub cd: f64,
}

/// Level trim of the aircraft at airspeed `speed` m/s.
pub fn trim_level(params: &MavParams, speed: f64) -> Result<TrimReport, Mav6DofError> {
    let model = Model::new(*params)?;
    let t = level_trim(&model, speed)?;
    Ok(TrimReport {
        speed_mps: speed,
        alpha_deg: t.alpha_rad.to_degrees(),
        elevator_deg: t.elevator_rad.to_degrees(),
        throttle: t.throttle,
        thrust_n: t.thrust_n,
        cl: t.cl,
        cd: t.cd,
    })
}

/// Closed-loop response to a heading-rate step from trimmed level flight.
///
/// Three rates rise at different speeds: the yaw loop turns the nose at once (Euler heading
/// rate ψ̇ and body rate r reach 90 % in about 43 ms, the thesis's 40 ms), while the velocity
/// over ground follows only as bank and lift build up (course rate χ̇, about 0.25 s).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepReport {
    /// Commanded heading rate ψ̇_c, rad/s (after the autopilot's limit).
    pub command_rps: f64,
    /// Time for the Euler heading rate ψ̇ = (q·sinφ + r·cosφ)/cosθ to first reach 90 % of the
    /// command, s (linearly interpolated between steps); `None` if it never does.
    pub rise_time_90_s: Option<f64>,
    /// Time for the body yaw rate r to first reach 90 % of the loop's command
    /// r_c = ψ̇_c·cosθ·cosφ (the spec's "r reaches 90 %"), s.
    pub yaw_rate_rise_time_90_s: Option<f64>,
    /// Time for the heading rate over ground χ̇ (what [`mavguide_vehicle::Vehicle::yaw_rate`]
    /// reports) to first reach 90 % of the command, s.
    pub course_rate_rise_time_90_s: Option<f64>,
    /// (max ψ̇ − ψ̇_c)/ψ̇_c over the run, Euler heading rate, signs folded; 0 for a zero command.
    pub overshoot_frac: f64,
    /// The same for the course rate χ̇.
    pub course_rate_overshoot_frac: f64,
    /// Largest |bank|, degrees.
    pub max_bank_deg: f64,
    /// Largest |rudder deflection|, degrees.
    pub max_rudder_deg: f64,
    /// Lowest altitude, m.
    pub altitude_min_m: f64,
    /// Highest altitude, m.
    pub altitude_max_m: f64,
    /// Heading rate over ground at the end, rad/s.
    pub final_heading_rate_rps: f64,
    /// Bank at the end, degrees.
    pub final_bank_deg: f64,
    /// Angle of attack at the end, degrees.
    pub final_alpha_deg: f64,
    /// Elevator at the end, degrees.
    pub final_elevator_deg: f64,
    /// Airspeed at the end, m/s.
    pub final_airspeed_mps: f64,
    /// (t s, Euler heading rate ψ̇ rad/s, bank degrees, altitude m): every integration step for
    /// the first 0.2 s, then every 10 ms. Not in the JSON (`analyze step --plot` draws it).
    #[serde(skip)]
    pub series: Vec<(f64, f64, f64, f64)>,
}

/// First time `value` reaches `level` (both folded to the command's sign), interpolated.
#[derive(Default)]
struct Rise {
    prev: Option<(f64, f64)>,
    at: Option<f64>,
}

impl Rise {
    fn feed(&mut self, t: f64, excess: f64) {
        if self.at.is_some() {
            return;
        }
        if excess >= 0.0 {
            self.at = Some(match self.prev {
                Some((t0, e0)) if excess != e0 => t0 + (0.0 - e0) / (excess - e0) * (t - t0),
                _ => t,
            });
        }
        self.prev = Some((t, excess));
    }
}

/// Flies `duration_s` seconds at heading-rate command `yaw_rate_rps` from trimmed level flight
/// at the autopilot's set-points and reports the response.
pub fn step_response(
    params: &MavParams,
    yaw_rate_rps: f64,
    duration_s: f64,
) -> Result<StepReport, Mav6DofError> {
    if !yaw_rate_rps.is_finite() {
        return Err(Mav6DofError::Argument {
            name: "yaw_rate_rps",
            value: yaw_rate_rps,
            requirement: "finite",
        });
    }
    if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= 3600.0) {
        return Err(Mav6DofError::Argument {
            name: "duration_s",
            value: duration_s,
            requirement: "in (0, 3600] s",
        });
    }
    let pose = Pose {
        position: Vec2::new(0.0, 0.0),
        heading: Heading::NORTH,
    };
    let mut mav = Mav6Dof::trimmed(*params, pose)?;
    mav.set_command(yaw_rate_rps);
    let cmd = mav.heading_rate_cmd_rps();
    let sign = if cmd < 0.0 { -1.0 } else { 1.0 };
    let target = 0.9 * cmd.abs();
    let h = params.integrator.step_s;
    let steps = (duration_s / h).round().max(1.0) as u64;

    let mut series = Vec::new();
    let (mut rise_euler, mut rise_r, mut rise_course) =
        (Rise::default(), Rise::default(), Rise::default());
    let (mut max_euler, mut max_course) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let (mut max_bank, mut max_rudder) = (0.0f64, 0.0f64);
    let (mut hmin, mut hmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut next_sample = 0.0;
    for k in 0..=steps {
        let t = k as f64 * h;
        if k > 0 {
            mav.step(h);
        }
        let euler_rate = mav.euler_yaw_rate_rps();
        let course = mav.course_rate_rps();
        let (_, signals) = mav.current_inputs();
        let (phi, _, _) = mav.euler();
        let alt = mav.state().altitude();
        if cmd != 0.0 {
            rise_euler.feed(t, sign * euler_rate - target);
            rise_course.feed(t, sign * course - target);
            rise_r.feed(
                t,
                sign * (mav.state().rates_body[2] - 0.9 * signals.yaw_rate_cmd_rps),
            );
        }
        max_euler = max_euler.max(sign * euler_rate);
        max_course = max_course.max(sign * course);
        max_bank = max_bank.max(phi.abs());
        max_rudder = max_rudder.max(mav.state().rudder_rad.abs());
        hmin = hmin.min(alt);
        hmax = hmax.max(alt);
        if t <= 0.2 + 1e-12 || t + 1e-9 >= next_sample {
            series.push((t, euler_rate, phi.to_degrees(), alt));
            if t + 1e-9 >= next_sample {
                next_sample += 0.01;
            }
        }
    }
    let overshoot = |max: f64| {
        if cmd != 0.0 {
            (max - cmd.abs()) / cmd.abs()
        } else {
            0.0
        }
    };
    let (phi, _, _) = mav.euler();
    let air = mav.air_data();
    Ok(StepReport {
        command_rps: cmd,
        rise_time_90_s: rise_euler.at,
        yaw_rate_rise_time_90_s: rise_r.at,
        course_rate_rise_time_90_s: rise_course.at,
        overshoot_frac: overshoot(max_euler),
        course_rate_overshoot_frac: overshoot(max_course),
        max_bank_deg: max_bank.to_degrees(),
        max_rudder_deg: max_rudder.to_degrees(),
        altitude_min_m: hmin,
        altitude_max_m: hmax,
        final_heading_rate_rps: mav.course_rate_rps(),
        final_bank_deg: phi.to_degrees(),
        final_alpha_deg: air.alpha.to_degrees(),
        final_elevator_deg: mav.current_inputs().0.elevator_rad.to_degrees(),
        final_airspeed_mps: air.airspeed,
        series,
    })
}

/// One row of the turn-capability table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TurnRow {
    /// Speed u, m/s.
    pub speed_mps: f64,
    /// Load factor n_max = ½ρu²S·CL_max/W of the thesis formula (with the ½).
    pub load_factor_max: f64,
    /// Instantaneous maximum turn rate (g/u)·√(n_max² − 1), rad/s; 0 when n_max ≤ 1.
    pub max_turn_rate_rps: f64,
    /// Minimum radius u/ψ̇_max, m; infinite (JSON null) when n_max ≤ 1.
    pub min_radius_m: f64,
    /// Largest heading-rate command the closed-loop aircraft holds by [`SustainCriterion`]
    /// (default), rad/s; 0 when the aircraft cannot even trim level at this speed.
    pub sustained_turn_rate_rps: f64,
}

/// When a commanded turn counts as sustained: starting from level trim at the test speed (the
/// speed set-point is set to it), the aircraft flies the command for `duration_s`; the turn is
/// sustained if the altitude stays within `altitude_band_m` of the set-point throughout, the
/// airspeed at the end is within `speed_drop_mps` of the set-point and not falling faster
/// than `max_speed_decay_mps2` over the last quarter, and the mean heading rate over the last
/// quarter is within `rate_tolerance_frac` of the command.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SustainCriterion {
    /// Length of each trial turn, s.
    pub duration_s: f64,
    /// Allowed altitude deviation, m.
    pub altitude_band_m: f64,
    /// Allowed speed loss at the end, m/s.
    pub speed_drop_mps: f64,
    /// Allowed mean deceleration over the last quarter, m/s².
    pub max_speed_decay_mps2: f64,
    /// Allowed relative heading-rate error over the last quarter.
    pub rate_tolerance_frac: f64,
    /// Bisection stops when the bracket is narrower than this, rad/s.
    pub resolution_rps: f64,
}

impl Default for SustainCriterion {
    fn default() -> Self {
        Self {
            duration_s: 20.0,
            altitude_band_m: 5.0,
            speed_drop_mps: 1.5,
            max_speed_decay_mps2: 0.05,
            rate_tolerance_frac: 0.05,
            resolution_rps: 0.01,
        }
    }
}

/// Whether the closed-loop aircraft sustains heading rate `rate` at `speed` by `crit`.
pub fn sustains_turn(params: &MavParams, speed: f64, rate: f64, crit: &SustainCriterion) -> bool {
    let mut p = *params;
    p.autopilot.speed_mps = speed;
    let pose = Pose {
        position: Vec2::new(0.0, 0.0),
        heading: Heading::NORTH,
    };
    let Ok(mut mav) = Mav6Dof::trimmed(p, pose) else {
        return false;
    };
    mav.set_command(rate);
    let h = p.integrator.step_s;
    let steps = (crit.duration_s / h).round() as u64;
    let tail_start = steps - steps / 4;
    let h_c = p.autopilot.altitude_m;
    let (mut heading_sum, mut n_tail) = (0.0, 0u64);
    let mut v_tail_start = 0.0;
    for k in 1..=steps {
        mav.step(h);
        let alt = mav.state().altitude();
        if !alt.is_finite() || (alt - h_c).abs() > crit.altitude_band_m {
            return false;
        }
        if k == tail_start {
            v_tail_start = mav.air_data().airspeed;
        }
        if k > tail_start {
            heading_sum += mav.course_rate_rps();
            n_tail += 1;
        }
    }
    let v_end = mav.air_data().airspeed;
    let tail_time = (steps - tail_start) as f64 * h;
    let mean_rate = heading_sum / n_tail.max(1) as f64;
    v_end >= speed - crit.speed_drop_mps
        && (v_end - v_tail_start) / tail_time >= -crit.max_speed_decay_mps2
        && (mean_rate - rate).abs() <= crit.rate_tolerance_frac * rate.abs()
}

/// The largest sustained heading rate at `speed` by bisection on [0, command limit].
pub fn sustained_turn_rate(params: &MavParams, speed: f64, crit: &SustainCriterion) -> f64 {
    let mut hi = params.autopilot.heading_rate_cmd_limit_rps;
    if sustains_turn(params, speed, hi, crit) {
        return hi;
    }
    let mut lo = 0.0;
    if !sustains_turn(params, speed, 0.0, crit) {
        return 0.0;
    }
    let res = crit.resolution_rps.max(1e-6);
    while hi - lo > res {
        let mid = 0.5 * (lo + hi);
        if sustains_turn(params, speed, mid, crit) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// `analyze turn-capability --json`: one row per speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TurnCapabilityReport {
    /// The rows, in the order of the speeds asked for.
    pub rows: Vec<TurnRow>,
}

/// `analyze modes --json`: the open-loop modes about level trim at a speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModesReport {
    /// The trim speed, m/s.
    pub speed_mps: f64,
    /// The modes.
    pub modes: Vec<Mode>,
}

/// Turn capability at each speed: the thesis formula (Fig. 4.2.1, with the ½ of the dynamic
/// pressure) and the sustained rate by the default [`SustainCriterion`].
pub fn turn_capability(params: &MavParams, speeds: &[f64]) -> Result<Vec<TurnRow>, Mav6DofError> {
    turn_capability_with(params, speeds, &SustainCriterion::default())
}

/// [`turn_capability`] with an explicit criterion.
pub fn turn_capability_with(
    params: &MavParams,
    speeds: &[f64],
    crit: &SustainCriterion,
) -> Result<Vec<TurnRow>, Mav6DofError> {
    let model = Model::new(*params)?;
    let mut rows = Vec::with_capacity(speeds.len());
    for &u in speeds {
        if !(u.is_finite() && u > 0.0) {
            return Err(Mav6DofError::Argument {
                name: "speeds",
                value: u,
                requirement: "finite and > 0",
            });
        }
        let (n, rate, radius) = turn_formula(&model, u);
        rows.push(TurnRow {
            speed_mps: u,
            load_factor_max: n,
            max_turn_rate_rps: rate,
            min_radius_m: radius,
            sustained_turn_rate_rps: sustained_turn_rate(params, u, crit),
        });
    }
    Ok(rows)
}

/// How the closed-loop aircraft turns at its speed set-point, as guidance needs to know it.
///
/// Guidance predicts the aircraft as a point whose yaw rate follows the command through a
/// first-order lag (`TurnState::advanced`: one lag for turning from straight or the same way,
/// another while reversing a turn), and needs that prediction to bound the aircraft from
/// outside: an escape turn checked clear must not be flown wider. The lag is the time the
/// course rate takes to reach 1 - 1/e of a step from level flight. The reversal lag and the
/// usable rate are fitted to the hardest manoeuvre guidance asks for, a full reversal from a
/// steady turn one way to the same rate the other way: the usable rate is the highest, at most
/// the sustained one ([`SustainCriterion`]), for which a reversal lag (a multiple of the
/// reversal's measured one, the smallest that does) keeps the aircraft within
/// [`REVERSAL_TOLERANCE_M`] of the outside of the predicted turn over the 3 s after the
/// reversal; how far it does stray is the capability's `prediction_error_m`. For the thesis
/// MAV at 10 m/s: 2.1 rad/s, a 0.17 s lag, a 0.47 s reversal lag, 0.4 m.
///
/// Costs some tens of milliseconds: compute it once per set of parameters.
pub fn guidance_turn_capability(params: &MavParams) -> Result<TurnCapability, Mav6DofError> {
    let speed = params.autopilot.speed_mps;
    Model::new(*params)?;
    let sustained = sustained_turn_rate(params, speed, &SustainCriterion::default());
    if sustained.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(Mav6DofError::Argument {
            name: "autopilot.speed_mps",
            value: speed,
            requirement: "a speed at which the aircraft can sustain a turn",
        });
    }
    // Of the rates up to the sustained one at which some reversal lag makes the prediction
    // hold, the highest.
    let mut best = None;
    for i in 0..10 {
        let rate = sustained * (1.0 - 0.6 * f64::from(i) / 9.0);
        let step_lag = step_lag_s(params, rate)?;
        let measured = reversal_lag_s(params, rate)?;
        for k in [1.0, 1.25, 1.5, 2.0, 3.0] {
            let mut cap = TurnCapability {
                speed_mps: speed,
                usable_yaw_rate_rps: rate,
                yaw_lag_s: step_lag,
                reversal_lag_s: (k * measured).max(step_lag),
                prediction_error_m: REVERSAL_TOLERANCE_M,
            };
            let stray = reversal_strays_m(params, &cap)?;
            if stray <= REVERSAL_TOLERANCE_M {
                cap.prediction_error_m = stray;
                best = Some(cap);
                break;
            }
        }
        if best.is_some() {
            break;
        }
    }
    best.ok_or(Mav6DofError::Argument {
        name: "autopilot",
        value: sustained,
        requirement: "an aircraft whose turns a first-order lag describes",
    })
}

/// The time the course rate takes to reach 1 - 1/e of a step to `rate` from level flight, s.
fn step_lag_s(params: &MavParams, rate: f64) -> Result<f64, Mav6DofError> {
    let pose = Pose {
        position: Vec2::new(0.0, 0.0),
        heading: Heading::NORTH,
    };
    let mut mav = Mav6Dof::trimmed(*params, pose)?;
    mav.set_command(rate);
    let h = params.integrator.step_s;
    let target = (1.0 - (-1.0f64).exp()) * rate;
    let mut rise = Rise::default();
    for k in 0..=(2.0 / h).round() as u64 {
        if k > 0 {
            mav.step(h);
        }
        rise.feed(k as f64 * h, mav.course_rate_rps() - target);
        if rise.at.is_some() {
            break;
        }
    }
    Ok(rise.at.unwrap_or(2.0))
}

/// How far outside the predicted turn the aircraft may stray in a reversal, m.
pub const REVERSAL_TOLERANCE_M: f64 = 0.45;

/// The lag of the course rate in a reversal: from a steady turn at `-rate` (3 s after a step
/// from level flight), the time the course rate takes, after the command is reversed to
/// `+rate`, to cover 1 - 1/e of the way, s. A reversal is slower than a step from level
/// flight: the aircraft must roll through twice the bank.
fn reversal_lag_s(params: &MavParams, rate: f64) -> Result<f64, Mav6DofError> {
    let pose = Pose {
        position: Vec2::new(0.0, 0.0),
        heading: Heading::NORTH,
    };
    let mut mav = Mav6Dof::trimmed(*params, pose)?;
    let h = params.integrator.step_s;
    mav.set_command(-rate);
    for _ in 0..(3.0 / h).round() as u64 {
        mav.step(h);
    }
    let from = mav.course_rate_rps();
    mav.set_command(rate);
    let target = from + (1.0 - (-1.0f64).exp()) * (rate - from);
    let mut rise = Rise::default();
    let steps = (3.0 / h).round() as u64;
    for k in 0..=steps {
        if k > 0 {
            mav.step(h);
        }
        rise.feed(k as f64 * h, mav.course_rate_rps() - target);
        if rise.at.is_some() {
            break;
        }
    }
    Ok(rise.at.unwrap_or(3.0))
}

/// From a steady turn at `-usable` (3 s after a step from level flight), the command reversed
/// to `+usable`: the largest distance, over the 3 s after, by which the aircraft is outside
/// (to the left of) the path `TurnState::advanced` predicts from the same state, m.
fn reversal_strays_m(params: &MavParams, cap: &TurnCapability) -> Result<f64, Mav6DofError> {
    let rate = cap.usable_yaw_rate_rps;
    let pose = Pose {
        position: Vec2::new(0.0, 0.0),
        heading: Heading::NORTH,
    };
    let mut mav = Mav6Dof::trimmed(*params, pose)?;
    let h = params.integrator.step_s;
    let guidance_dt = 0.01;
    let sub = (guidance_dt / h).round().max(1.0) as u64;
    mav.set_command(-rate);
    for _ in 0..(3.0 / h).round() as u64 {
        mav.step(h);
    }
    let p = mav.pose();
    let mut model = TurnState {
        position: p.position,
        heading: p.heading,
        yaw_rate: YawRate::from_rps(mav.course_rate_rps()),
    };
    mav.set_command(rate);
    let mut worst: f64 = 0.0;
    for _ in 0..(3.0 / guidance_dt).round() as u64 {
        for _ in 0..sub {
            mav.step(h);
        }
        model = model.advanced(YawRate::from_rps(rate), guidance_dt, cap);
        // Outside a right turn is to the left of the predicted heading.
        let f = Vec2::from_heading(model.heading);
        let left = Vec2::new(-f.north, f.east);
        worst = worst.max((mav.pose().position - model.position).dot(left));
    }
    Ok(worst)
}

/// (n_max, ψ̇_max, R_min) of the thesis's coordinated-turn formula with ½ρu².
pub fn turn_formula(model: &Model, u: f64) -> (f64, f64, f64) {
    let p = model.params();
    let n = model.qbar_s(u) * p.aero.cl_max / model.weight_n();
    if n > 1.0 {
        let rate = p.atmosphere.gravity_mps2 / u * (n * n - 1.0).sqrt();
        (n, rate, u / rate)
    } else {
        (n, 0.0, f64::INFINITY)
    }
}

/// An open-loop mode: one eigenvalue (for a complex pair, the one with im > 0).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mode {
    /// `short_period`, `phugoid`, `roll`, `dutch_roll`, `spiral` (or, where the roots do not
    /// fall into the classical pattern, e.g. `short_period_1`).
    pub name: String,
    /// Real part, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s.
    pub im: f64,
}

fn euler_form_derivative(model: &Model, trim: &LevelTrim, x: &[f64; 8]) -> [f64; 8] {
    let [u, v, w, p, q, r, phi, theta] = *x;
    let mut s: State = trim.state(0.0, 0.0, 10.0, 0.0);
    s.velocity_body = [u, v, w];
    s.rates_body = [p, q, r];
    s.quaternion = quat_from_euler(phi, theta, 0.0);
    let d = derivative(model, &s, &trim.inputs());
    let phi_dot = p + (q * phi.sin() + r * phi.cos()) * theta.tan();
    let theta_dot = q * phi.cos() - r * phi.sin();
    [
        d.velocity_body[0],
        d.velocity_body[1],
        d.velocity_body[2],
        d.rates_body[0],
        d.rates_body[1],
        d.rates_body[2],
        phi_dot,
        theta_dot,
    ]
}

/// Jacobian of the open-loop rigid body in Euler form, states (u, v, w, p, q, r, φ, θ), about
/// level trim at `speed`, controls and motor held at trim (central differences).
pub fn linearize(model: &Model, trim: &LevelTrim) -> [[f64; 8]; 8] {
    let x0 = [
        trim.speed_mps * trim.alpha_rad.cos(),
        0.0,
        trim.speed_mps * trim.alpha_rad.sin(),
        0.0,
        0.0,
        0.0,
        0.0,
        trim.alpha_rad,
    ];
    let mut a = [[0.0; 8]; 8];
    for j in 0..8 {
        let h = 1e-6 * (1.0 + x0[j].abs());
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        let fp = euler_form_derivative(model, trim, &xp);
        let fm = euler_form_derivative(model, trim, &xm);
        for i in 0..8 {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    a
}

fn sub4(a: &[[f64; 8]; 8], idx: [usize; 4]) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (i, &r) in idx.iter().enumerate() {
        for (j, &c) in idx.iter().enumerate() {
            m[i][j] = a[r][c];
        }
    }
    m
}

fn mode(name: &str, z: Complex) -> Mode {
    Mode {
        name: name.to_string(),
        re: z.re,
        im: z.im.abs(),
    }
}

/// Splits roots into complex pairs (one representative, im > 0) and reals, reals sorted by
/// decreasing |λ|, pairs by decreasing |λ|.
fn pairs_and_reals(roots: &[Complex]) -> (Vec<Complex>, Vec<Complex>) {
    let mut pairs: Vec<Complex> = roots.iter().copied().filter(|z| z.im > 0.0).collect();
    let mut reals: Vec<Complex> = roots.iter().copied().filter(|z| z.im == 0.0).collect();
    let mag = |z: &Complex| z.re.hypot(z.im);
    pairs.sort_by(|a, b| mag(b).total_cmp(&mag(a)));
    reals.sort_by(|a, b| mag(b).total_cmp(&mag(a)));
    (pairs, reals)
}

/// The open-loop modes about level trim at `speed`: the longitudinal (u, w, q, θ) and lateral
/// (v, p, r, φ) blocks of the linearisation (decoupled in symmetric flight), classified by
/// their pattern. The motor pole (−3) and the neutral heading and position are left out.
pub fn modes(params: &MavParams, speed: f64) -> Result<Vec<Mode>, Mav6DofError> {
    let model = Model::new(*params)?;
    let trim = level_trim(&model, speed)?;
    let a = linearize(&model, &trim);
    let mut out = Vec::new();

    let (pairs, reals) = pairs_and_reals(&eigenvalues(&sub4(&a, [0, 2, 4, 7])));
    match (pairs.len(), reals.len()) {
        (2, 0) => {
            out.push(mode("short_period", pairs[0]));
            out.push(mode("phugoid", pairs[1]));
        }
        (1, 2) => {
            // A pair and two reals: the pair is the faster or the slower mode by magnitude.
            if pairs[0].re.hypot(pairs[0].im) > reals[0].re.abs() {
                out.push(mode("short_period", pairs[0]));
                out.push(mode("phugoid_1", reals[0]));
                out.push(mode("phugoid_2", reals[1]));
            } else {
                out.push(mode("short_period_1", reals[0]));
                out.push(mode("short_period_2", reals[1]));
                out.push(mode("phugoid", pairs[0]));
            }
        }
        _ => {
            let names = ["short_period_1", "short_period_2", "phugoid_1", "phugoid_2"];
            for (name, z) in names.iter().zip(reals) {
                out.push(mode(name, z));
            }
        }
    }

    let (pairs, reals) = pairs_and_reals(&eigenvalues(&sub4(&a, [1, 3, 5, 6])));
    match (pairs.len(), reals.len()) {
        (1, 2) => {
            out.push(mode("roll", reals[0]));
            out.push(mode("dutch_roll", pairs[0]));
            out.push(mode("spiral", reals[1]));
        }
        (2, 0) => {
            out.push(mode("dutch_roll", pairs[0]));
            out.push(mode("roll_spiral", pairs[1]));
        }
        _ => {
            let names = ["roll", "dutch_roll_1", "dutch_roll_2", "spiral"];
            for (name, z) in names.iter().zip(reals) {
                out.push(mode(name, z));
            }
        }
    }
    Ok(out)
}
