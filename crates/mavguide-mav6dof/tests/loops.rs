//! The loop analysis (thesis section 4.1, Figures 4.1.2–4.1.5): first the frequency-response,
//! margin and root-locus code on transfer functions whose answers are known in closed form,
//! then the thesis's four loops about level trim.

use mavguide_mav6dof::linear::{log_grid, Siso};
use mavguide_mav6dof::trim::level_trim;
use mavguide_mav6dof::{loops, modes, Loop, LoopReport, LoopsReport, Mav6Dof, MavParams, Model};
use mavguide_vehicle::Vehicle;

/// The controllable canonical form of 1/(s³ + a2·s² + a1·s + a0), times `k`.
fn third_order(a2: f64, a1: f64, a0: f64, k: f64) -> Siso {
    Siso::new(
        &[
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![-a0, -a1, -a2],
        ],
        &[0.0, 0.0, 1.0],
        &[k, 0.0, 0.0],
        0.0,
    )
    .unwrap()
}

fn grid() -> Vec<f64> {
    log_grid(1e-3, 1e3, 60)
}

#[test]
fn bode_of_a_first_order_lag_is_the_analytic_one() {
    // L(s) = 2/(s + 2).
    let l = Siso::new(&[vec![-2.0]], &[1.0], &[2.0], 0.0).unwrap();
    let pts = l.bode(&grid());
    assert_eq!(pts.len(), 361);
    for p in &pts {
        let w = p.omega_rps;
        let mag = 20.0 * (2.0 / (w * w + 4.0).sqrt()).log10();
        let phase = -(w / 2.0).atan().to_degrees();
        assert!((p.magnitude_db - mag).abs() < 1e-9, "{p:?} vs {mag}");
        assert!((p.phase_deg - phase).abs() < 1e-9, "{p:?} vs {phase}");
    }
    // At the corner: −3.01 dB and −45°.
    let corner = l.bode(&[2.0])[0];
    assert!((corner.magnitude_db + 3.0103).abs() < 1e-4);
    assert!((corner.phase_deg + 45.0).abs() < 1e-9);
    // |L| < 1 at every ω > 0 and the phase never reaches −180°: no crossovers at all.
    let m = l.margins(&grid());
    assert_eq!(
        (m.gain_margin_db, m.phase_margin_deg),
        (None, None),
        "{m:?}"
    );
    assert!(m.phase_crossovers.is_empty() && m.gain_crossovers.is_empty());
}

#[test]
fn phase_is_unwrapped_past_minus_180() {
    // L(s) = 1/(s + 1)⁴: −45° per factor at ω = 1, so the phase crossover is at 1 rad/s with
    // |L| = 1/4 (a gain margin of 12.04 dB), and at 10 rad/s the phase is −4·atan(10).
    let l = third_order(3.0, 3.0, 1.0, 1.0); // 1/(s+1)³ …
    let a: Vec<Vec<f64>> = vec![
        vec![-1.0, 0.0, 0.0, 0.0],
        vec![1.0, -1.0, 0.0, 0.0],
        vec![0.0, 1.0, -1.0, 0.0],
        vec![0.0, 0.0, 1.0, -1.0],
    ];
    let l4 = Siso::new(&a, &[1.0, 0.0, 0.0, 0.0], &[0.0, 0.0, 0.0, 1.0], 0.0).unwrap();
    let p = *l4
        .bode(&grid())
        .iter()
        .find(|p| p.omega_rps >= 10.0)
        .unwrap();
    assert!((p.omega_rps - 10.0).abs() < 1e-9);
    assert!(
        (p.phase_deg + 4.0 * 10f64.atan().to_degrees()).abs() < 1e-9,
        "{p:?}"
    );
    let m = l4.margins(&grid());
    assert!((m.phase_crossover_rps.unwrap() - 1.0).abs() < 1e-9, "{m:?}");
    assert!((m.gain_margin_db.unwrap() - 20.0 * 4f64.log10()).abs() < 1e-9);
    // … and the third-order one at ω = √3 (tan 60°), |L| = 1/8: 18.06 dB.
    let m3 = l.margins(&grid());
    assert!((m3.phase_crossover_rps.unwrap() - 3f64.sqrt()).abs() < 1e-9);
    assert!((m3.gain_margin_db.unwrap() - 20.0 * 8f64.log10()).abs() < 1e-9);
}

#[test]
fn margins_of_k_over_s_s_plus_1_s_plus_2() {
    // L(s) = 2/(s(s+1)(s+2)): phase −180° at √2 rad/s where |L| = 2/6, a gain margin of 3;
    // the gain crossover solves ω·√(ω²+1)·√(ω²+4) = 2.
    let l = third_order(3.0, 2.0, 0.0, 2.0);
    let m = l.margins(&grid());
    assert!((m.phase_crossover_rps.unwrap() - 2f64.sqrt()).abs() < 1e-9);
    assert!((m.gain_margin_db.unwrap() - 20.0 * 3f64.log10()).abs() < 1e-9);
    let f = |w: f64| w * (w * w + 1.0).sqrt() * (w * w + 4.0).sqrt() - 2.0;
    let (mut lo, mut hi) = (0.1, 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let wc = 0.5 * (lo + hi);
    let pm = 90.0 - wc.atan().to_degrees() - (wc / 2.0).atan().to_degrees();
    assert!((m.gain_crossover_rps.unwrap() - wc).abs() < 1e-9, "{m:?}");
    assert!(
        (m.phase_margin_deg.unwrap() - pm).abs() < 1e-7,
        "{m:?} vs {pm}"
    );
    // At three times the gain the loop is on the stability boundary: poles ±i√2 and −3.
    let p = l.closed_loop_poles(3.0);
    assert_eq!(p.len(), 3);
    assert!((p[0].re + 3.0).abs() < 1e-9, "{p:?}");
    for z in &p[1..] {
        assert!(
            z.re.abs() < 1e-9 && (z.im.abs() - 2f64.sqrt()).abs() < 1e-9,
            "{p:?}"
        );
    }
    // The open-loop poles are 0, −1, −2, sorted; the root locus starts on them.
    let ol: Vec<f64> = l.poles().iter().map(|p| p.re).collect();
    assert_eq!(ol.len(), 3);
    for (got, want) in ol.iter().zip([-2.0, -1.0, 0.0]) {
        assert!((got - want).abs() < 1e-9, "{ol:?}");
    }
    let locus = l.root_locus(&[0.0, 0.5, 1.0, 3.0, 5.0]);
    assert_eq!(locus.gains, [0.0, 0.5, 1.0, 3.0, 5.0]);
    assert_eq!(locus.branches.len(), 3);
    let mut starts: Vec<f64> = locus.branches.iter().map(|b| b[0].0).collect();
    starts.sort_by(f64::total_cmp);
    for (got, want) in starts.iter().zip([-2.0, -1.0, 0.0]) {
        assert!((got - want).abs() < 1e-9);
    }
    // Beyond the boundary a branch is in the right half-plane.
    assert!(locus.branches.iter().any(|b| b[4].0 > 0.0));
}

#[test]
fn closed_loop_response_is_l_over_1_plus_l() {
    // L = 2/(s+2): L/(1+L) = 2/(s+4).
    let l = Siso::new(&[vec![-2.0]], &[1.0], &[2.0], 0.0).unwrap();
    for p in l.closed_loop_bode(&grid(), 1.0) {
        let w = p.omega_rps;
        assert!((p.magnitude_db - 20.0 * (2.0 / (w * w + 16.0).sqrt()).log10()).abs() < 1e-9);
        assert!((p.phase_deg + (w / 4.0).atan().to_degrees()).abs() < 1e-9);
    }
}

#[test]
fn bad_systems_are_refused() {
    assert!(Siso::new(&[vec![1.0, 2.0]], &[1.0], &[1.0], 0.0).is_err());
    assert!(Siso::new(&[vec![f64::NAN]], &[1.0], &[1.0], 0.0).is_err());
    assert!(Siso::new(&[], &[], &[], 0.0).is_err());
}

fn report() -> LoopsReport {
    loops(&MavParams::default()).unwrap()
}

fn get(r: &LoopsReport, which: Loop) -> &LoopReport {
    r.loops.iter().find(|l| l.name == which).unwrap()
}

#[test]
fn the_thesis_controller_is_stable_at_its_gains() {
    let r = report();
    assert_eq!(r.loops.len(), 4);
    for l in &r.loops {
        assert!(!l.closed_loop_poles.is_empty());
        for p in &l.closed_loop_poles {
            assert!(p.re < 0.0, "{:?}: {p:?}", l.name);
        }
    }
    assert_eq!(r.closed_loop_poles.len(), 13);
    assert!(r.closed_loop_poles.iter().all(|p| p.re < 0.0), "{r:#?}");
}

#[test]
fn margins_are_positive_where_the_loops_cross_over() {
    let r = report();
    // (loop, gain margin dB, its frequency rad/s, phase margin deg, its frequency), as
    // docs/aircraft-model.md tables them.
    let want = [
        (Loop::FlightPathAngle, Some((23.7, 35.9)), (77.0, 4.39)),
        (Loop::Altitude, Some((52.5, 8.85)), (90.8, 0.0298)),
        (Loop::Speed, None, (106.1, 0.791)),
        (Loop::YawRate, Some((17.2, 213.4)), (42.3, 4.72)),
    ];
    for (which, gm, (pm, wc)) in want {
        let m = &get(&r, which).margins;
        match gm {
            Some((gm, wp)) => {
                let got = m.gain_margin_db.unwrap();
                assert!(got > 6.0 && (got - gm).abs() < 0.1, "{which:?}: {m:?}");
                let w = m.phase_crossover_rps.unwrap();
                assert!((w / wp - 1.0).abs() < 0.01, "{which:?}: {m:?}");
            }
            // The speed loop's phase only tends to −180°: an infinite gain margin.
            None => assert!(m.gain_margin_db.is_none() && m.phase_crossovers.is_empty()),
        }
        let got = m.phase_margin_deg.unwrap();
        assert!(got > 30.0 && (got - pm).abs() < 0.1, "{which:?}: {m:?}");
        let w = m.gain_crossover_rps.unwrap();
        assert!((w / wc - 1.0).abs() < 0.01, "{which:?}: {m:?}");
        // The reported crossovers are where they say: |L| = 1, phase −180°.
        let l = &get(&r, which).transfer;
        let at = |w: f64| l.bode(&[w])[0];
        assert!(at(w).magnitude_db.abs() < 1e-6);
        if let Some(wp) = m.phase_crossover_rps {
            let ph = at(wp).phase_deg;
            assert!(
                ((ph + 180.0).rem_euclid(360.0)).min(360.0 - (ph + 180.0).rem_euclid(360.0)) < 1e-6
            );
        }
    }
}

#[test]
fn open_loop_poles_are_the_aircraft_modes() {
    let r = report();
    let m = modes(&MavParams::default(), 10.0).unwrap();
    let mode = |name: &str| m.iter().find(|x| x.name == name).unwrap();
    let has = |poles: &[mavguide_mav6dof::linear::Pole], re: f64, im: f64| {
        poles
            .iter()
            .any(|p| (p.re - re).abs() < 1e-6 && (p.im - im).abs() < 1e-6)
    };
    // Figure 4.1.2's x's: the short period and the phugoid.
    let g = &get(&r, Loop::FlightPathAngle).open_loop_poles;
    assert_eq!(g.len(), 4);
    for name in ["short_period", "phugoid"] {
        let z = mode(name);
        assert!(has(g, z.re, z.im) && has(g, z.re, -z.im), "{name}: {g:?}");
    }
    // The altitude loop adds the integration of altitude (a pole at 0) to the γ loop closed.
    let h = &get(&r, Loop::Altitude).open_loop_poles;
    assert!(has(h, 0.0, 0.0));
    for p in &get(&r, Loop::FlightPathAngle).closed_loop_poles {
        assert!(has(h, p.re, p.im), "{p:?} in {h:?}");
    }
    // The speed loop: the motor's pole at −3 (thesis section 4.1.3).
    assert!(has(&get(&r, Loop::Speed).open_loop_poles, -3.0, 0.0));
    // The yaw loop: roll, Dutch roll and spiral, the servo at −150 ± 155i (thesis section
    // 4.1.4) and the PI's integrator.
    let y = &get(&r, Loop::YawRate).open_loop_poles;
    for name in ["roll", "dutch_roll", "spiral"] {
        let z = mode(name);
        assert!(has(y, z.re, z.im), "{name}: {y:?}");
    }
    assert!(y
        .iter()
        .any(|p| (p.re + 150.0).abs() < 0.5 && (p.im.abs() - 155.0).abs() < 0.5));
    assert!(has(y, 0.0, 0.0));
}

#[test]
fn closed_loops_do_what_the_thesis_says() {
    let r = report();
    // 4.1.1: γ feedback puts the phugoid on the real axis; the short period is real too.
    let g = &get(&r, Loop::FlightPathAngle).closed_loop_poles;
    assert!(g.iter().all(|p| p.im == 0.0), "{g:?}");
    // 4.1.2: "The time constant is around 25 secs" (1/(K_h·V) = 25 s for an ideal γ loop;
    // the γ loop's finite gain makes it longer).
    let slowest = |poles: &[mavguide_mav6dof::linear::Pole]| {
        poles.iter().map(|p| -p.re).fold(f64::INFINITY, f64::min)
    };
    let tau = 1.0 / slowest(&get(&r, Loop::Altitude).closed_loop_poles);
    assert!((25.0..40.0).contains(&tau), "τ_h = {tau}");
    // 4.1.3: the motor pole couples with the stabilised phugoid into a complex pair.
    let v = &get(&r, Loop::Speed).closed_loop_poles;
    assert!(
        v.iter().any(|p| p.im > 0.5 && p.re < -0.5 && p.re > -3.0),
        "{v:?}"
    );
    // 4.1.4: a closed-loop dominant mode at 180 rad/s.
    let y = &get(&r, Loop::YawRate).closed_loop_poles;
    let fastest = y.iter().map(|p| p.wn_rps).fold(0.0, f64::max);
    assert!((fastest - 180.0).abs() < 5.0, "{y:?}");
}

#[test]
fn the_whole_closed_loop_is_the_longitudinal_and_lateral_loops_together() {
    // In level flight the two sets of loops are decoupled: the whole aircraft's closed-loop
    // poles are those of the speed loop (γ, altitude and speed closed) and the yaw loop.
    let r = report();
    let mut parts: Vec<(f64, f64)> = get(&r, Loop::Speed)
        .closed_loop_poles
        .iter()
        .chain(&get(&r, Loop::YawRate).closed_loop_poles)
        .map(|p| (p.re, p.im))
        .collect();
    parts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    assert_eq!(parts.len(), r.closed_loop_poles.len());
    for (a, b) in parts.iter().zip(&r.closed_loop_poles) {
        assert!(
            (a.0 - b.re).abs() < 1e-6 && (a.1 - b.im).abs() < 1e-6,
            "{a:?} {b:?}"
        );
    }
}

#[test]
fn the_root_locus_runs_from_the_open_to_the_closed_loop_poles() {
    let r = report();
    for l in &r.loops {
        let rl = &l.root_locus;
        assert_eq!(rl.gains[0], 0.0);
        assert!(*rl.gains.last().unwrap() >= 9.99);
        let one = rl
            .gains
            .iter()
            .position(|&k| k == 1.0)
            .expect("gain 1 on the grid");
        assert_eq!(rl.branches.len(), l.open_loop_poles.len());
        for (poles, at) in [(&l.open_loop_poles, 0), (&l.closed_loop_poles, one)] {
            for p in poles.iter() {
                assert!(
                    rl.branches
                        .iter()
                        .any(|b| (b[at].0 - p.re).abs() < 1e-9 && (b[at].1 - p.im).abs() < 1e-9),
                    "{:?}: {p:?} at gain {}",
                    l.name,
                    rl.gains[at]
                );
            }
        }
    }
}

#[test]
fn the_linearisation_predicts_the_nonlinear_aircraft() {
    // Released 1 m below the set-point, the simulated aircraft climbs back at the slowest
    // closed-loop pole of the linearisation (everything else has died out after 20 s).
    let r = report();
    let slow = r
        .closed_loop_poles
        .iter()
        .map(|p| p.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let p = MavParams::default();
    let trim = level_trim(&Model::new(p).unwrap(), p.autopilot.speed_mps).unwrap();
    let mut mav = Mav6Dof::with_state(p, trim.state(0.0, 0.0, 9.0, 0.0)).unwrap();
    let err = |m: &Mav6Dof| p.autopilot.altitude_m - m.telemetry().altitude_m.unwrap();
    mav.fly(0.0, 20.0);
    let e20 = err(&mav);
    mav.fly(0.0, 20.0);
    let e40 = err(&mav);
    let measured = (e40 / e20).ln() / 20.0;
    assert!((measured / slow - 1.0).abs() < 0.02, "{measured} vs {slow}");
}

#[test]
fn deterministic() {
    assert_eq!(report(), report());
}
