//! Real-time factor of the closed-loop 6-DOF: a 60 s flight at a 10 ms guidance period with
//! alternating turns (1.25 rad/s right, straight, 0.6 rad/s left, straight; 3 s each), flown
//! several times. Requirement: at least 500x real time. Run with `cargo bench -p
//! mavguide-mav6dof`.

use std::hint::black_box;
use std::time::Instant;

use mavguide_core::{Heading, Vec2, YawRate};
use mavguide_mav6dof::{Mav6Dof, MavParams};
use mavguide_vehicle::{Pose, Vehicle};

fn flight() -> f64 {
    let pose = Pose {
        position: Vec2::new(0.0, 0.0),
        heading: Heading::NORTH,
    };
    let mut mav = Mav6Dof::trimmed(MavParams::default(), pose).expect("default parameters trim");
    let pattern = [1.25, 0.0, -0.6, 0.0];
    for k in 0..6000 {
        let cmd = pattern[(k / 300) % pattern.len()];
        mav.advance(YawRate::from_rps(cmd), 0.01);
    }
    mav.pose().position.north + mav.telemetry().altitude_m.unwrap_or(0.0)
}

fn main() {
    const RUNS: usize = 10;
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    for _ in 0..RUNS {
        let t0 = Instant::now();
        black_box(flight());
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        best = best.min(ms);
        total += ms;
    }
    let mean = total / RUNS as f64;
    println!(
        "60 s flight: {mean:.1} ms wall, {:.0} x real time (mean of {RUNS}; best {best:.1} ms, {:.0} x)",
        60_000.0 / mean,
        60_000.0 / best
    );
}
