//! The check cases of spec section 8 (and the formula table of section 9), each with its
//! tolerance. Expected values are the spec's; "measured" comments give what this
//! implementation produced when the tolerances were set.

use mavguide_core::{Heading, Vec2, YawRate};
use mavguide_mav6dof::analysis::{sustained_turn_rate, SustainCriterion};
use mavguide_mav6dof::dynamics::{Inputs, State};
use mavguide_mav6dof::integrator::rk4_step;
use mavguide_mav6dof::math::quat_from_euler;
use mavguide_mav6dof::{
    modes, step_response, trim_level, turn_capability, Mav6Dof, MavParams, Model,
};
use mavguide_vehicle::{Pose, Vehicle};

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} ± {tol}"
    );
}

fn origin() -> Pose {
    Pose {
        position: Vec2::new(0.0, 0.0),
        heading: Heading::from_radians(0.7),
    }
}

/// Trim at 10 m/s: α 1.87°, δe +0.56°, δt 0.456, T 0.109 N, CL 0.265, CD 0.0595.
/// Tolerance: ±0.01 in the last printed digit's units (measured 1.8674°, 0.5601°, 0.4558,
/// 0.10940 N, 0.26500, 0.059504).
#[test]
fn trim_at_10_mps() {
    let t = trim_level(&MavParams::default(), 10.0).unwrap();
    close(t.alpha_deg, 1.87, 0.01, "alpha");
    close(t.elevator_deg, 0.56, 0.01, "elevator");
    close(t.throttle, 0.456, 0.001, "throttle");
    close(t.thrust_n, 0.109, 0.001, "thrust");
    close(t.cl, 0.265, 0.001, "CL");
    close(t.cd, 0.0595, 0.0001, "CD");
}

/// Trim at 8 / 12 m/s: α 3.76° / 0.83°, δe +0.21° / +0.75°, δt 0.34 / 0.64.
/// Tolerance ±0.01° and ±0.005 (measured 3.759°/0.833°, 0.210°/0.752°, 0.3417/0.6394).
#[test]
fn trim_at_8_and_12_mps() {
    let p = MavParams::default();
    let t8 = trim_level(&p, 8.0).unwrap();
    close(t8.alpha_deg, 3.76, 0.01, "alpha 8");
    close(t8.elevator_deg, 0.21, 0.01, "elevator 8");
    close(t8.throttle, 0.34, 0.005, "throttle 8");
    let t12 = trim_level(&p, 12.0).unwrap();
    close(t12.alpha_deg, 0.83, 0.01, "alpha 12");
    close(t12.elevator_deg, 0.75, 0.01, "elevator 12");
    close(t12.throttle, 0.64, 0.005, "throttle 12");
}

/// 10 s straight closed-loop flight from the trimmed start: h, V, α drift < 1e-8
/// (measured: 0, the trim is an exact fixed point of the discrete closed loop).
#[test]
fn straight_flight_holds_h_v_alpha() {
    let mut mav = Mav6Dof::trimmed(MavParams::default(), origin()).unwrap();
    let a0 = mav.air_data();
    let h0 = mav.state().altitude();
    let (mut dh, mut dv, mut da) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..1000 {
        mav.advance(YawRate::ZERO, 0.01);
        let a = mav.air_data();
        dh = dh.max((mav.state().altitude() - h0).abs());
        dv = dv.max((a.airspeed - a0.airspeed).abs());
        da = da.max((a.alpha - a0.alpha).abs());
    }
    assert!(
        dh < 1e-8 && dv < 1e-8 && da < 1e-8,
        "drift h {dh} V {dv} α {da}"
    );
    close(h0, 10.0, 1e-12, "start altitude");
    close(a0.airspeed, 10.0, 1e-12, "start speed");
}

/// Open-loop modes at 10 m/s: short period −33.2 ± 3.4i; roll −40.5; Dutch roll
/// −1.34 ± 13.45i; phugoid −0.22 ± 0.69i; spiral −0.21. Tolerance 2 % of |λ| plus 0.01
/// (measured −33.22 ± 3.43i, −40.50, −1.340 ± 13.446i, −0.2216 ± 0.6930i, −0.2081).
#[test]
fn open_loop_modes_at_10_mps() {
    let m = modes(&MavParams::default(), 10.0).unwrap();
    let want = [
        ("short_period", -33.2f64, 3.4f64),
        ("roll", -40.5, 0.0),
        ("dutch_roll", -1.34, 13.45),
        ("phugoid", -0.22, 0.69),
        ("spiral", -0.21, 0.0),
    ];
    assert_eq!(m.len(), 5, "{m:?}");
    for (name, re, im) in want {
        let mode = m
            .iter()
            .find(|x| x.name == name)
            .unwrap_or_else(|| panic!("{name} in {m:?}"));
        let tol = 0.02 * re.hypot(im) + 0.01;
        close(mode.re, re, tol, name);
        close(mode.im, im, tol, name);
    }
}

/// Step to ψ̇_c = 1.25 rad/s: 90 % rise within 30–60 ms (spec: r 43 ms; thesis: about 40 ms);
/// peak δr 17.7° ± 0.5°; bank overshoot 84° ± 2°; after 20 s steady φ 50.9° ± 0.5°,
/// α 4.1° ± 0.1°, δe −1.56° ± 0.05°, V 9.6 ± 0.05 m/s, ψ̇ 1.25 ± 0.01.
/// Measured: ψ̇ 42.0 ms, r 42.8 ms, course 256 ms; 17.8°; 83.7°; 50.9°, 4.13°, −1.56°, 9.61.
#[test]
fn step_to_1_25_rad_per_s() {
    let s = step_response(&MavParams::default(), 1.25, 20.0).unwrap();
    let rise = s.rise_time_90_s.unwrap();
    assert!((0.030..=0.060).contains(&rise), "ψ̇ rise {rise}");
    let rise_r = s.yaw_rate_rise_time_90_s.unwrap();
    close(rise_r, 0.043, 0.003, "r rise");
    close(s.max_rudder_deg, 17.7, 0.5, "peak rudder");
    close(s.max_bank_deg, 84.0, 2.0, "peak bank");
    close(s.final_bank_deg, 50.9, 0.5, "steady bank");
    close(s.final_alpha_deg, 4.1, 0.1, "steady alpha");
    close(s.final_elevator_deg, -1.56, 0.05, "steady elevator");
    close(s.final_airspeed_mps, 9.6, 0.05, "steady speed");
    close(s.final_heading_rate_rps, 1.25, 0.01, "steady heading rate");
    // The velocity over ground turns later: bank and lift must build up first.
    assert!(s.course_rate_rise_time_90_s.unwrap() > rise);
}

/// Lowest and highest altitude of a 20 s turn at `rate` followed by 10 s straight.
fn band_with_exit(rate: f64) -> (f64, f64) {
    let mut mav = Mav6Dof::trimmed(MavParams::default(), origin()).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..3000 {
        let cmd = if k < 2000 { rate } else { 0.0 };
        mav.advance(YawRate::from_rps(cmd), 0.01);
        let h = mav.state().altitude();
        lo = lo.min(h);
        hi = hi.max(h);
    }
    (lo, hi)
}

/// 20 s turn at 1.25 rad/s, entry and exit (10 s straight after): altitude within the
/// thesis's 8–14 m band, and 8.7–10.4 m ± 0.1 m as the spec has it (measured 8.74–10.42 m).
#[test]
fn twenty_second_turn_keeps_altitude_band() {
    let (lo, hi) = band_with_exit(1.25);
    assert!(lo >= 8.0 && hi <= 14.0, "h {lo}..{hi}");
    close(lo, 8.7, 0.1, "lowest altitude");
    close(hi, 10.4, 0.1, "highest altitude");
}

/// 0.6 and 2 rad/s turns (20 s, then 10 s straight): φ 31.3° ± 0.3°, h 9.7–10.15 m ± 0.1 m;
/// ψ̇ 2.00 ± 0.01, φ 61.8° ± 0.5°, h dips to 5.6 m ± 0.1 m (measured 31.3°, 9.73–10.15 m;
/// 2.001 rad/s, 61.8°, 5.60 m).
#[test]
fn turns_at_0_6_and_2_rad_per_s() {
    let p = MavParams::default();
    let s = step_response(&p, 0.6, 20.0).unwrap();
    close(s.final_bank_deg, 31.3, 0.3, "bank 0.6");
    let (lo, hi) = band_with_exit(0.6);
    close(lo, 9.7, 0.1, "h min 0.6");
    close(hi, 10.15, 0.1, "h max 0.6");
    let s = step_response(&p, 2.0, 20.0).unwrap();
    close(s.final_heading_rate_rps, 2.0, 0.01, "rate 2");
    close(s.final_bank_deg, 61.8, 0.5, "bank 2");
    let (lo, _) = band_with_exit(2.0);
    close(lo, 5.6, 0.1, "h min 2");
}

/// 3 rad/s is not sustainable: the criterion rejects it (measured: h −2.7 m after 20 s).
#[test]
fn three_rad_per_s_is_not_sustained() {
    let p = MavParams::default();
    let crit = SustainCriterion::default();
    assert!(!mavguide_mav6dof::analysis::sustains_turn(
        &p, 10.0, 3.0, &crit
    ));
    assert!(mavguide_mav6dof::analysis::sustains_turn(
        &p, 10.0, 1.25, &crit
    ));
}

/// Sustained turn rate at 10 m/s by the default criterion, at a 0.05 rad/s resolution:
/// between 2.0 and 2.3 rad/s, the thesis's "we only reliably achieve 2 rad/s".
#[test]
fn sustained_turn_rate_at_10_mps() {
    let crit = SustainCriterion {
        resolution_rps: 0.05,
        ..SustainCriterion::default()
    };
    let r = sustained_turn_rate(&MavParams::default(), 10.0, &crit);
    assert!((2.0..=2.3).contains(&r), "sustained {r}");
}

/// Section 9 table (with the ½): n, ψ̇_max, R_min at 4…16 m/s, to the printed 2 decimals
/// (± 0.006); R tends to 2m/(ρS·CL_max) = 1.24 m.
#[test]
fn turn_formula_table() {
    use mavguide_mav6dof::analysis::turn_formula;
    let m = Model::new(MavParams::default()).unwrap();
    let table = [
        (4.0, 1.32, 2.11, 1.90),
        (6.0, 2.97, 4.57, 1.31),
        (8.0, 5.27, 6.35, 1.26),
        (10.0, 8.24, 8.03, 1.25),
        (12.0, 11.87, 9.67, 1.24),
        (14.0, 16.15, 11.30, 1.24),
        (16.0, 21.10, 12.92, 1.24),
    ];
    for (u, n, rate, radius) in table {
        let (gn, gr, g_radius) = turn_formula(&m, u);
        close(gn, n, 0.006, "n");
        close(gr, rate, 0.006, "rate");
        close(g_radius, radius, 0.006, "radius");
    }
    let (_, rate, radius) = turn_formula(&m, 3.0);
    assert_eq!(rate, 0.0);
    assert!(radius.is_infinite());
}

/// turn_capability wires the formula and the sustained rate together (one speed, so the
/// test stays fast): 16 m/s is above top speed, so nothing is sustained there.
#[test]
fn turn_capability_rows() {
    let rows = turn_capability(&MavParams::default(), &[16.0]).unwrap();
    close(rows[0].max_turn_rate_rps, 12.92, 0.006, "rate 16");
    assert_eq!(rows[0].sustained_turn_rate_rps, 0.0);
    assert!(turn_capability(&MavParams::default(), &[f64::NAN]).is_err());
}

fn energy_drift(p: MavParams, beta: f64, euler: (f64, f64, f64), rates: [f64; 3]) -> f64 {
    let model = Model::new(p).unwrap();
    let (alpha, v) = (4f64.to_radians(), 12.0);
    let mut x = State {
        position_ned: [0.0, 0.0, -50.0],
        velocity_body: [
            v * alpha.cos() * beta.cos(),
            v * beta.sin(),
            v * alpha.sin() * beta.cos(),
        ],
        quaternion: quat_from_euler(euler.0, euler.1, euler.2),
        rates_body: rates,
        ..State::default()
    };
    let e0 = x.energy(&model);
    let u = Inputs::default();
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        x = rk4_step(&model, &x, &u, 1e-3);
        worst = worst.max(((x.energy(&model) - e0) / e0).abs());
        let n: f64 = x.quaternion.iter().map(|q| q * q).sum::<f64>().sqrt();
        assert!((n - 1.0).abs() < 1e-12, "quaternion norm {n}");
    }
    worst
}

/// Energy and consistency, 3-D: thrust, drag, lift, side force and aerodynamic moments off,
/// controls zero; a body tumbling at (3, −1, 2) rad/s and falling for 10 s conserves total
/// energy (translational + rotational kinetic + potential) to 1e-6 relative (measured
/// ~1e-13), and its quaternion stays unit to 1e-12.
#[test]
fn energy_is_conserved_tumbling_without_aerodynamics() {
    let mut p = MavParams::default();
    p.switches.thrust = false;
    p.switches.drag = false;
    p.switches.lift = false;
    p.switches.side_force = false;
    p.switches.moments = false;
    let worst = energy_drift(p, 2f64.to_radians(), (0.2, 0.1, 0.5), [3.0, -1.0, 2.0]);
    assert!(worst < 1e-6, "relative energy error {worst}");
}

/// Energy with lift on (thrust, drag, side force, moments off): lift is perpendicular to the
/// air velocity, so it does no work. Symmetric flight (β = 0) pitching freely at 2 rad/s:
/// the lift bends the path into loops (α up to 17°); energy conserved to 1e-6 relative over
/// 10 s (measured 5e-13). In 3-D this configuration is not a fair test: with no side force
/// and no yaw stiffness β drifts to 90°, where α = atan2(w, u) and with it the lift
/// direction become singular.
#[test]
fn energy_is_conserved_with_lift_in_symmetric_flight() {
    let mut p = MavParams::default();
    p.switches.thrust = false;
    p.switches.drag = false;
    p.switches.side_force = false;
    p.switches.moments = false;
    let worst = energy_drift(p, 0.0, (0.0, 0.1, 0.5), [0.0, 2.0, 0.0]);
    assert!(worst < 1e-6, "relative energy error {worst}");
}

/// Through the Vehicle trait: 20 s at ψ̇_c = 0.6 rad/s turns the course by 12 rad ± 0.1
/// (measured 11.967: the loop takes a few tenths of a second to establish the turn),
/// altitude within 9.5–10.5 m, speed over ground within 9.5–10.1 m/s.
#[test]
fn vehicle_trait_turn_at_0_6() {
    let mut mav = Mav6Dof::trimmed(MavParams::default(), origin()).unwrap();
    let mut total = 0.0;
    let mut prev = mav.pose().heading;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..2000 {
        mav.advance(YawRate::from_rps(0.6), 0.01);
        let h = mav.pose().heading;
        total += prev.turn_to(h).radians();
        prev = h;
        let t = mav.telemetry();
        lo = lo.min(t.altitude_m.unwrap());
        hi = hi.max(t.altitude_m.unwrap());
        let s = mav.speed_mps();
        assert!((9.5..=10.1).contains(&s), "speed {s}");
    }
    close(total, 12.0, 0.1, "heading change");
    assert!(lo >= 9.5 && hi <= 10.5, "h {lo}..{hi}");
    close(mav.yaw_rate().rps(), 0.6, 0.01, "steady yaw rate");
    close(mav.time_s(), 20.0, 1e-9, "time");
}

/// A guidance period that is not a multiple of the internal step is flown exactly: whole
/// steps then one shorter step (0.0105 s = 10 steps + 0.5 ms).
#[test]
fn uneven_guidance_period_is_flown_exactly() {
    let mut mav = Mav6Dof::trimmed(MavParams::default(), origin()).unwrap();
    for _ in 0..100 {
        mav.advance(YawRate::from_rps(0.3), 0.0105);
    }
    close(mav.time_s(), 1.05, 1e-9, "time");
    // Nonsense inputs neither panic nor move the aircraft.
    let before = *mav.state();
    mav.advance(YawRate::from_rps(0.3), f64::NAN);
    mav.advance(YawRate::from_rps(0.3), -1.0);
    assert_eq!(*mav.state(), before);
    mav.advance(YawRate::from_rps(f64::NAN), 0.01);
    assert!(mav.state().altitude().is_finite());
}

/// Same inputs, same results, bit for bit.
#[test]
fn deterministic() {
    let fly = || {
        let mut mav = Mav6Dof::trimmed(MavParams::default(), origin()).unwrap();
        for k in 0..300 {
            let cmd = if (k / 100) % 2 == 0 { 1.25 } else { -0.6 };
            mav.advance(YawRate::from_rps(cmd), 0.01);
        }
        *mav.state()
    };
    assert_eq!(fly().to_array(), fly().to_array());
}

/// Guidance plans with the turn the closed-loop aircraft really flies, not a constant: up to its
/// sustained rate, with its measured lag from level flight and a longer one in reversals, fitted
/// so that the prediction bounds a reversal from outside.
#[test]
fn guidance_turn_capability_bounds_the_aircraft_in_a_reversal() {
    let cap = mavguide_mav6dof::guidance_turn_capability(&MavParams::default()).unwrap();
    assert_eq!(cap.speed_mps, 10.0);
    assert!(
        cap.usable_yaw_rate_rps > 1.5 && cap.usable_yaw_rate_rps <= 2.125 + 1e-9,
        "{cap:?}"
    );
    assert!(cap.yaw_lag_s > 0.1 && cap.yaw_lag_s < 0.3, "{cap:?}");
    assert!(cap.reversal_lag_s > cap.yaw_lag_s, "{cap:?}");
    let mut slow = MavParams::default();
    slow.autopilot.speed_mps = 8.0;
    let slow = mavguide_mav6dof::guidance_turn_capability(&slow).unwrap();
    assert_eq!(slow.speed_mps, 8.0);
    assert!(slow.is_valid(), "{slow:?}");
}
