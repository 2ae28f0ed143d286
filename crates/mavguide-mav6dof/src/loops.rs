//! The four loops of the thesis's flight control system (section 4.1, Figures 4.1.2–4.1.5),
//! analysed about level trim at the autopilot's speed set-point: flight-path angle, altitude,
//! speed and yaw rate.
//!
//! The aircraft with its rudder servo and motor is linearised numerically (central differences
//! of [`crate::dynamics::derivative`]) in Euler-angle form, states
//! (h, u, v, w, p, q, r, φ, θ, δr, δ̇r, δm), inputs (δe, δt, δr_c), outputs (γ, h, V, r);
//! heading and horizontal position, on which nothing depends, are left out. Each loop is then
//! broken at the point where its controller's output enters what it controls, the loops inside
//! it closed at their gains and the loops outside it open, as the thesis did (it analysed the
//! altitude loop "with the flight path angle loop closed", and speed feedback "further damps"
//! the phugoid the γ loop already damped):
//!
//! | loop | broken at | measured | closed meanwhile | controller (spec §5) |
//! |---|---|---|---|---|
//! | flight-path angle (Fig. 4.1.2) | elevator δe | γ | – | δe = δe_ff − K_γ(γ_c − γ) |
//! | altitude (Fig. 4.1.3) | γ_c (the γ loop's command) | h | γ | γ_c = K_h(h_c − h) |
//! | speed (Fig. 4.1.4) | throttle δt | V | γ, altitude | δt = δt_trim + K_V(V_c − V) |
//! | yaw rate (Fig. 4.1.5) | rudder command δr_c | r | (longitudinal, decoupled) | δr_c = −K_r(e + K_i∫e), e = r_c − r |
//!
//! Each loop transfer function L(s) is the return ratio at its break point (negative-feedback
//! convention, see [`crate::linear`]); closing it at the chosen gains is L's loop at k = 1. The
//! longitudinal loops use the longitudinal states (u, w, q, θ; then h; then δm), the yaw loop
//! the lateral ones (v, p, r, φ, δr, δ̇r) and the PI's integrator: in symmetric level flight the
//! two sets are decoupled, and a state the loop's input does not move (the motor, under the
//! elevator) or that nothing in the loop sees (altitude, under the γ loop alone) is left out of
//! that loop so that its poles are the transfer function's. [`LoopsReport::closed_loop_poles`] is the whole aircraft with all four
//! loops closed, coupling terms included.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::aircraft::Mav6DofError;
use crate::dynamics::{derivative, Inputs, State};
use crate::linear::{eigenvalues, log_grid, FrequencyPoint, Margins, Pole, RootLocus, Siso};
use crate::math::quat_from_euler;
use crate::model::Model;
use crate::params::MavParams;
use crate::trim::{level_trim, LevelTrim};

/// Number of plant states of the linearisation.
const NX: usize = 12;
const H: usize = 0;
const U: usize = 1;
const V: usize = 2;
const W: usize = 3;
const P: usize = 4;
const Q: usize = 5;
const R: usize = 6;
const PHI: usize = 7;
const THETA: usize = 8;
const RUDDER: usize = 9;
const RUDDER_RATE: usize = 10;
const MOTOR: usize = 11;
/// Inputs.
const ELEVATOR: usize = 0;
const THROTTLE: usize = 1;
const RUDDER_CMD: usize = 2;
/// Outputs.
const GAMMA: usize = 0;
const ALT: usize = 1;
const SPEED: usize = 2;
const YAW_RATE: usize = 3;

/// The frequency grid of the responses and margins: 10⁻³ to 10³ rad/s, 60 points a decade.
pub const FREQUENCIES_RPS: (f64, f64, usize) = (1e-3, 1e3, 60);
/// The root locus scales each loop's gain from 0 to this multiple of the chosen one.
pub const LOCUS_MAX_GAIN: f64 = 10.0;

/// One of the thesis's four loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Loop {
    /// Flight-path angle γ on the elevator (Figure 4.1.2).
    FlightPathAngle,
    /// Altitude h through the γ command (Figure 4.1.3).
    Altitude,
    /// Airspeed V on the throttle (Figure 4.1.4).
    Speed,
    /// Yaw rate r on the rudder through its servo (Figure 4.1.5).
    YawRate,
}

impl Loop {
    /// The four, in the thesis's order.
    pub const ALL: [Loop; 4] = [
        Loop::FlightPathAngle,
        Loop::Altitude,
        Loop::Speed,
        Loop::YawRate,
    ];

    /// The thesis figure.
    pub fn figure(self) -> &'static str {
        match self {
            Loop::FlightPathAngle => "4.1.2",
            Loop::Altitude => "4.1.3",
            Loop::Speed => "4.1.4",
            Loop::YawRate => "4.1.5",
        }
    }

    /// A title for pictures and summaries.
    pub fn title(self) -> &'static str {
        match self {
            Loop::FlightPathAngle => "Flight-path angle",
            Loop::Altitude => "Altitude",
            Loop::Speed => "Speed",
            Loop::YawRate => "Yaw rate",
        }
    }
}

/// One loop's analysis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopReport {
    /// Which loop.
    pub name: Loop,
    /// The thesis figure it reproduces.
    pub figure: &'static str,
    /// Where the loop is broken: the signal L(s) runs from and back to.
    pub break_point: &'static str,
    /// The measured output.
    pub output: &'static str,
    /// The loops closed (at their gains) while this one is analysed.
    pub closed: Vec<Loop>,
    /// The controller, as the autopilot computes it.
    pub controller: &'static str,
    /// The chosen gain, in `gain_units` (the parameter file's).
    pub gain: f64,
    /// Units of `gain`.
    pub gain_units: &'static str,
    /// Poles of L(s), sorted by real then imaginary part (the controller's own included).
    pub open_loop_poles: Vec<Pole>,
    /// Poles of the loop closed at the chosen gain.
    pub closed_loop_poles: Vec<Pole>,
    /// Gain and phase margins over [`FREQUENCIES_RPS`].
    pub margins: Margins,
    /// The frequency response of L(iω) over [`FREQUENCIES_RPS`]. Not in the JSON
    /// (`analyze loops --plot` draws it).
    #[serde(skip)]
    pub frequency_response: Vec<FrequencyPoint>,
    /// The closed loop's response L/(1 + L) over the same grid: the output's response to its
    /// command (γ/γ_c, h/h_c, V/V_c, r/r_c). Not in the JSON.
    #[serde(skip)]
    pub closed_loop_response: Vec<FrequencyPoint>,
    /// Closed-loop poles as the gain is scaled from 0 to [`LOCUS_MAX_GAIN`] times the chosen
    /// one (`gains` are those multiples). Not in the JSON.
    #[serde(skip)]
    pub root_locus: RootLocus,
    /// L(s) itself.
    #[serde(skip)]
    pub transfer: Siso,
}

/// `analyze loops --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopsReport {
    /// The trim speed (the autopilot's set-point), m/s.
    pub speed_mps: f64,
    /// The four loops, in the thesis's order.
    pub loops: Vec<LoopReport>,
    /// Poles of the whole linearised aircraft with all four loops closed at their gains,
    /// longitudinal–lateral coupling terms included.
    pub closed_loop_poles: Vec<Pole>,
}

/// The plant state of an Euler-form vector about a trim.
fn state_of(x: &[f64; NX]) -> State {
    State {
        position_ned: [0.0, 0.0, -x[H]],
        velocity_body: [x[U], x[V], x[W]],
        quaternion: quat_from_euler(x[PHI], x[THETA], 0.0),
        rates_body: [x[P], x[Q], x[R]],
        rudder_rad: x[RUDDER],
        rudder_rate: x[RUDDER_RATE],
        motor: x[MOTOR],
        yaw_integral: 0.0,
    }
}

fn plant_derivative(model: &Model, x: &[f64; NX], u: &[f64; 3]) -> [f64; NX] {
    let s = state_of(x);
    let inputs = Inputs {
        elevator_rad: u[ELEVATOR],
        aileron_rad: 0.0,
        rudder_cmd_rad: u[RUDDER_CMD],
        throttle: u[THROTTLE],
        yaw_integral_rate: 0.0,
    };
    let d = derivative(model, &s, &inputs);
    let (phi, theta) = (x[PHI], x[THETA]);
    let (p, q, r) = (x[P], x[Q], x[R]);
    let mut out = [0.0; NX];
    out[H] = -d.position_ned[2];
    out[U] = d.velocity_body[0];
    out[V] = d.velocity_body[1];
    out[W] = d.velocity_body[2];
    out[P] = d.rates_body[0];
    out[Q] = d.rates_body[1];
    out[R] = d.rates_body[2];
    out[PHI] = p + (q * phi.sin() + r * phi.cos()) * theta.tan();
    out[THETA] = q * phi.cos() - r * phi.sin();
    out[RUDDER] = d.rudder_rad;
    out[RUDDER_RATE] = d.rudder_rate;
    out[MOTOR] = d.motor;
    out
}

/// (γ, h, V, r) as the autopilot measures them (`control::InnerLoops::inputs`).
fn plant_outputs(x: &[f64; NX]) -> [f64; 4] {
    let s = state_of(x);
    let vn = s.velocity_ned();
    let ground = (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2]).sqrt();
    let gamma = (-vn[2] / ground).clamp(-1.0, 1.0).asin();
    let [u, v, w] = s.velocity_body;
    [gamma, x[H], (u * u + v * v + w * w).sqrt(), x[R]]
}

/// The linearised plant: ẋ = A·x + B·u, y = C·x about `trim` (central differences).
struct Plant {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
}

fn linearize_plant(model: &Model, trim: &LevelTrim, altitude_m: f64) -> Plant {
    let mut x0 = [0.0; NX];
    x0[H] = altitude_m;
    x0[U] = trim.speed_mps * trim.alpha_rad.cos();
    x0[W] = trim.speed_mps * trim.alpha_rad.sin();
    x0[THETA] = trim.alpha_rad;
    x0[MOTOR] = trim.throttle;
    let u0 = [trim.elevator_rad, trim.throttle, 0.0];
    let step = |v: f64| 1e-6 * (1.0 + v.abs());
    let mut a = DMatrix::zeros(NX, NX);
    let mut c = DMatrix::zeros(4, NX);
    for j in 0..NX {
        let h = step(x0[j]);
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (
            plant_derivative(model, &xp, &u0),
            plant_derivative(model, &xm, &u0),
        );
        let (yp, ym) = (plant_outputs(&xp), plant_outputs(&xm));
        for i in 0..NX {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
        for i in 0..4 {
            c[(i, j)] = (yp[i] - ym[i]) / (2.0 * h);
        }
    }
    let mut b = DMatrix::zeros(NX, 3);
    for j in 0..3 {
        let h = step(u0[j]);
        let (mut up, mut um) = (u0, u0);
        up[j] += h;
        um[j] -= h;
        let (fp, fm) = (
            plant_derivative(model, &x0, &up),
            plant_derivative(model, &x0, &um),
        );
        for i in 0..NX {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Plant { a, b, c }
}

/// The loop gains in radians (spec §5; `Autopilot`).
#[derive(Clone, Copy)]
struct Gains {
    /// K_γ, rad of elevator per rad.
    gamma: f64,
    /// K_h, rad per m.
    altitude: f64,
    /// K_V, throttle per m/s.
    speed: f64,
    /// K_r, rad of rudder per rad/s.
    yaw: f64,
    /// K_i, 1/s.
    yaw_integral: f64,
}

fn sub_matrix(m: &DMatrix<f64>, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

fn sub_column(m: &DMatrix<f64>, rows: &[usize], col: usize) -> DVector<f64> {
    DVector::from_fn(rows.len(), |i, _| m[(rows[i], col)])
}

fn sub_row(m: &DMatrix<f64>, row: usize, cols: &[usize]) -> DVector<f64> {
    DVector::from_fn(cols.len(), |j, _| m[(row, cols[j])])
}

const LONG_GAMMA: [usize; 4] = [U, W, Q, THETA];
const LONG_ALT: [usize; 5] = [U, W, Q, THETA, H];
const LONG_SPEED: [usize; 6] = [U, W, Q, THETA, H, MOTOR];
const LATERAL: [usize; 6] = [V, P, R, PHI, RUDDER, RUDDER_RATE];

/// The four loop transfer functions.
fn loop_transfer(plant: &Plant, k: &Gains, which: Loop) -> Siso {
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    match which {
        Loop::FlightPathAngle => {
            // δe = K_γ·γ (+ reference): L = −K_γ·γ/δe.
            let s = &LONG_GAMMA;
            Siso::from_parts(
                sub_matrix(a, s, s),
                sub_column(b, s, ELEVATOR),
                sub_row(c, GAMMA, s) * -k.gamma,
                0.0,
            )
        }
        Loop::Altitude => {
            // γ loop closed: δe = K_γ·γ − K_γ·γ_c; γ_c = −K_h·h: L = K_h·h/γ_c.
            let s = &LONG_ALT;
            let be = sub_column(b, s, ELEVATOR);
            let a_in = sub_matrix(a, s, s) + &be * sub_row(c, GAMMA, s).transpose() * k.gamma;
            Siso::from_parts(a_in, be * -k.gamma, sub_row(c, ALT, s) * k.altitude, 0.0)
        }
        Loop::Speed => {
            // γ and altitude loops closed; δt = −K_V·V: L = K_V·V/δt.
            let s = &LONG_SPEED;
            let be = sub_column(b, s, ELEVATOR);
            let fb = sub_row(c, GAMMA, s) * k.gamma + sub_row(c, ALT, s) * (k.gamma * k.altitude);
            let a_in = sub_matrix(a, s, s) + be * fb.transpose();
            Siso::from_parts(
                a_in,
                sub_column(b, s, THROTTLE),
                sub_row(c, SPEED, s) * k.speed,
                0.0,
            )
        }
        Loop::YawRate => {
            // States (lateral, z = ∫e), ż = e = −r; δr_c = K_r·r − K_r·K_i·z:
            // L = −δr_c(returned)/δr_c(injected).
            let s = &LATERAL;
            let n = s.len() + 1;
            let cr = sub_row(c, YAW_RATE, s);
            let mut a_y = DMatrix::zeros(n, n);
            a_y.view_mut((0, 0), (n - 1, n - 1))
                .copy_from(&sub_matrix(a, s, s));
            for j in 0..n - 1 {
                a_y[(n - 1, j)] = -cr[j];
            }
            let mut b_y = DVector::zeros(n);
            b_y.rows_mut(0, n - 1)
                .copy_from(&sub_column(b, s, RUDDER_CMD));
            let mut c_y = DVector::zeros(n);
            c_y.rows_mut(0, n - 1).copy_from(&(cr * -k.yaw));
            c_y[n - 1] = k.yaw * k.yaw_integral;
            Siso::from_parts(a_y, b_y, c_y, 0.0)
        }
    }
}

/// The whole aircraft (12 plant states and the yaw integrator) with all four loops closed.
fn all_closed(plant: &Plant, k: &Gains) -> DMatrix<f64> {
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    let row = |i: usize| c.row(i).transpose();
    // u = F·x + f·z.
    let mut f = DMatrix::zeros(3, NX);
    f.set_row(
        ELEVATOR,
        &((row(GAMMA) * k.gamma + row(ALT) * (k.gamma * k.altitude)).transpose()),
    );
    f.set_row(THROTTLE, &((row(SPEED) * -k.speed).transpose()));
    f.set_row(RUDDER_CMD, &((row(YAW_RATE) * k.yaw).transpose()));
    let mut fz = DVector::zeros(3);
    fz[RUDDER_CMD] = -k.yaw * k.yaw_integral;
    let n = NX + 1;
    let mut m = DMatrix::zeros(n, n);
    m.view_mut((0, 0), (NX, NX)).copy_from(&(a + b * &f));
    m.view_mut((0, NX), (NX, 1)).copy_from(&(b * fz));
    m.view_mut((NX, 0), (1, NX))
        .copy_from(&(c.row(YAW_RATE) * -1.0));
    m
}

/// The four loops about level trim at the autopilot's speed and altitude set-points.
pub fn loops(params: &MavParams) -> Result<LoopsReport, Mav6DofError> {
    let model = Model::new(*params)?;
    let ap = params.autopilot;
    let trim = level_trim(&model, ap.speed_mps)?;
    let plant = linearize_plant(&model, &trim, ap.altitude_m);
    let gains = Gains {
        gamma: ap.gamma_gain_deg_per_rad.to_radians(),
        altitude: ap.altitude_gain_rad_per_m,
        speed: ap.speed_gain_per_mps,
        yaw: ap.yaw_gain_deg_per_rps.to_radians(),
        yaw_integral: ap.yaw_integral_gain_per_s,
    };
    let (lo, hi, per) = FREQUENCIES_RPS;
    let omegas = log_grid(lo, hi, per);
    let mut locus_gains = vec![0.0];
    locus_gains.extend(log_grid(1e-3, LOCUS_MAX_GAIN, 60));
    let mut out = Vec::with_capacity(4);
    for which in Loop::ALL {
        let l = loop_transfer(&plant, &gains, which);
        let (break_point, output, closed, controller, gain, gain_units) = match which {
            Loop::FlightPathAngle => (
                "elevator δe",
                "flight-path angle γ",
                vec![],
                "δe = δe_ff − K_γ·(γ_c − γ)",
                ap.gamma_gain_deg_per_rad,
                "deg of elevator per rad",
            ),
            Loop::Altitude => (
                "flight-path-angle command γ_c",
                "altitude h",
                vec![Loop::FlightPathAngle],
                "γ_c = K_h·(h_c − h)",
                ap.altitude_gain_rad_per_m,
                "rad per m",
            ),
            Loop::Speed => (
                "throttle δt",
                "airspeed V",
                vec![Loop::FlightPathAngle, Loop::Altitude],
                "δt = δt_trim + K_V·(V_c − V)",
                ap.speed_gain_per_mps,
                "throttle per m/s",
            ),
            Loop::YawRate => (
                "rudder command δr_c",
                "body yaw rate r",
                vec![],
                "δr_c = −K_r·(e + K_i·∫e), e = r_c − r (K_i = yaw_integral_gain_per_s)",
                ap.yaw_gain_deg_per_rps,
                "deg of rudder per rad/s",
            ),
        };
        out.push(LoopReport {
            name: which,
            figure: which.figure(),
            break_point,
            output,
            closed,
            controller,
            gain,
            gain_units,
            open_loop_poles: l.poles(),
            closed_loop_poles: l.closed_loop_poles(1.0),
            margins: l.margins(&omegas),
            frequency_response: l.bode(&omegas),
            closed_loop_response: l.closed_loop_bode(&omegas, 1.0),
            root_locus: l.root_locus(&locus_gains),
            transfer: l,
        });
    }
    let closed_loop_poles = eigenvalues(&all_closed(&plant, &gains))
        .into_iter()
        .map(|z| Pole::new(z.re, z.im))
        .collect();
    Ok(LoopsReport {
        speed_mps: ap.speed_mps,
        loops: out,
        closed_loop_poles,
    })
}
