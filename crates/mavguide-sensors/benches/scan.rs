//! The scan sensor's cost per scan in the city of blocks the Python vector environment's bench
//! flies (`python/bench/vector_env.py`: 11 x 11 buildings 20 m square at a 40 m pitch), along
//! paths like flights' (through its streets and buildings alike), with the default scan (49 rays over
//! 240 deg, 30 m). Prints nanoseconds per scan and a checksum of the ranges; run it under
//! callgrind for instructions per scan:
//!
//! `cargo bench -p mavguide-sensors --bench scan [-- SCANS]` (default 200,000 scans), or
//! `valgrind --tool=callgrind target/release/deps/scan-<hash> 20000`.

use std::hint::black_box;
use std::time::Instant;

use mavguide_core::{Heading, Vec2};
use mavguide_sensors::{ScanSensor, DEFAULT_SCAN};
use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};

fn city() -> World {
    let mut features = Vec::new();
    for x in (0..440).step_by(40) {
        for y in (0..440).step_by(40) {
            let (x, y) = (f64::from(x), f64::from(y));
            let ring = vec![
                Vec2::new(x, y),
                Vec2::new(x + 20.0, y),
                Vec2::new(x + 20.0, y + 20.0),
                Vec2::new(x, y + 20.0),
            ];
            features.push(MapFeature {
                index: features.len(),
                part: 0,
                geometry: MapGeometry::Polygon(vec![ring]),
            });
        }
    }
    World::build(features, &BuildOptions::default())
        .expect("valid city")
        .0
}

fn main() {
    let scans: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(200_000);
    let world = city();
    let sensor = ScanSensor::new(&world, DEFAULT_SCAN);
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    // Flights' paths: 0.15 m steps (15 m/s, 10 ms), turning, a new start every 500 steps.
    let (mut p, mut h) = (Vec2::default(), 0.0);
    let poses: Vec<(Vec2, Heading)> = (0..4096)
        .map(|k| {
            if k % 500 == 0 {
                p = Vec2::new(u() * 440.0 - 10.0, u() * 440.0 - 10.0);
                h = u() * std::f64::consts::TAU;
            }
            h += (u() - 0.5) * 0.1;
            p = Vec2::new(p.east + 0.15 * h.sin(), p.north + 0.15 * h.cos());
            (p, Heading::from_radians(h))
        })
        .collect();
    let mut ranges = vec![0.0; usize::from(DEFAULT_SCAN.rays)];
    let mut checksum = 0.0;
    let start = Instant::now();
    for k in 0..scans {
        let (p, h) = poses[k % poses.len()];
        sensor.scan_into(black_box(p), black_box(h), &mut ranges);
        checksum += ranges.iter().filter(|r| r.is_finite()).sum::<f64>();
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / scans as f64;
    println!("{scans} scans: {ns:.0} ns per scan (checksum {checksum:.6})");
}
