//! The thesis's two-ray sensing per simulation step (`Sensors::sense` with the default
//! `RaySensorSpec`: 20 m, the thesis's distance and ray tests) at 10^3, 10^4, 10^5 and 10^6 wall
//! segments (generated cities of the harvard-like preset's density, seed 1), over a fixed set of
//! poses spread uniformly over each city; and side by side, at up to 10^5 walls, a linear scan of
//! every wall answering the same two ray queries, as the thesis's m-files do (`get_dist_array`
//! over all walls). Before timing, each size checks that the linear scan gives exactly the
//! indexed sensing's answer at the first 256 poses. Prints one table (nanoseconds per step, the
//! least of 7 rounds taking the sizes in turn; growth against the smallest city; the
//! linear/index ratio), then criterion's measurements.
//!
//! `cargo bench -p mavguide-sensors --bench sensing` (`MAVGUIDE_BENCH_SIZES=1000,100000` to pick;
//! the linear scan runs only at sizes up to `MAVGUIDE_BENCH_LINEAR_MAX`, default 100000)

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion};
use mavguide_core::{Detection, Heading, Observation, ObstacleId, RaySensorSpec, Sensing, Vec2};
use mavguide_gen::{generate_city, Preset};
use mavguide_sensors::{SensorConfig, Sensors};
use mavguide_world::{BuildOptions, World};

/// The harvard-like preset scaled up (same density) to about `walls` walls, generated and
/// indexed; with its area `[west, south, east, north]`.
fn city(walls: usize) -> (World, [f64; 4]) {
    let p = Preset::HarvardLike.params().scaled_to(walls);
    let city = generate_city(&p, 1).expect("city generates");
    let area = city.area;
    let (world, _) = World::build(city.features, &BuildOptions::default()).expect("valid city");
    (world, area)
}

/// One step's inputs: position, heading, target.
type Pose = (Vec2, Heading, Vec2);

/// `count` poses spread uniformly over `area` (a fixed xorshift sequence): position and target
/// anywhere in the area, any heading.
fn poses(area: [f64; 4], count: usize) -> Vec<Pose> {
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let [w, so, e, n] = area;
    (0..count)
        .map(|_| {
            let p = Vec2::new(w + u() * (e - w), so + u() * (n - so));
            let h = Heading::from_radians(u() * std::f64::consts::TAU);
            let t = Vec2::new(w + u() * (e - w), so + u() * (n - so));
            (p, h, t)
        })
        .collect()
}

/// The reference: the ray from `pos` along `bearing` tested against every wall of `world` in id
/// order, keeping the closest (the lowest id on ties), with the same distance and ray-hit tests
/// as the sensors.
fn linear_closest(
    world: &World,
    spec: RaySensorSpec,
    pos: Vec2,
    bearing: Heading,
) -> Option<Detection> {
    let mut best: Option<Detection> = None;
    for (i, obstacle) in world.obstacles().iter().enumerate() {
        let d = spec.model.distance(obstacle, pos);
        // NaN distances are never detected.
        if d.partial_cmp(&spec.range_m) != Some(std::cmp::Ordering::Less) {
            continue;
        }
        if best.is_none_or(|b| d < b.distance_m) && spec.model.ray_hits(obstacle, pos, bearing) {
            best = Some(Detection {
                id: ObstacleId(i as u32),
                obstacle: *obstacle,
                distance_m: d,
            });
        }
    }
    best
}

/// The reference's two rays for one step.
fn linear_observe(world: &World, spec: RaySensorSpec, (p, h, t): Pose) -> Observation {
    Observation {
        line_of_sight: linear_closest(world, spec, p, Heading::bearing(p, t)),
        direct_path: linear_closest(world, spec, p, h),
    }
}

fn indexed_observe(sensors: &mut Sensors<'_>, (p, h, t): Pose) -> Observation {
    match sensors.sense(p, h, t) {
        Sensing::Rays(o) => o,
        Sensing::Scan(_) => unreachable!("ray sensors"),
    }
}

/// Mean nanoseconds per call of `f` over `poses`, cycling through them for at least `min`.
fn time_per_step(poses: &[Pose], min: Duration, mut f: impl FnMut(Pose) -> Observation) -> f64 {
    let t0 = Instant::now();
    let mut calls = 0u64;
    loop {
        for &q in poses {
            black_box(f(black_box(q)));
        }
        calls += poses.len() as u64;
        let el = t0.elapsed();
        if el >= min {
            return el.as_secs_f64() * 1e9 / calls as f64;
        }
    }
}

/// Rounds of the table's timing (each size 0.2 s per round).
const ROUNDS: usize = 7;

fn env_sizes(name: &str) -> Option<Vec<usize>> {
    std::env::var(name)
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
}

fn main() {
    let sizes = env_sizes("MAVGUIDE_BENCH_SIZES")
        .unwrap_or_else(|| vec![1_000, 10_000, 100_000, 1_000_000]);
    let linear_max: usize = std::env::var("MAVGUIDE_BENCH_LINEAR_MAX")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(100_000);
    let spec = RaySensorSpec::default();
    let config = SensorConfig::Rays(spec);

    let mut cities = Vec::new();
    for &n in &sizes {
        let t0 = Instant::now();
        let (world, area) = city(n);
        eprintln!(
            "city of {} walls generated and indexed in {:.1} s",
            world.obstacles().len(),
            t0.elapsed().as_secs_f64()
        );
        cities.push((n, world, poses(area, 1024)));
    }

    // The sizes in turn, ROUNDS times, the least mean of each kept: load from other work on
    // the machine only ever adds time, so the least is the one to compare across sizes.
    let mut least = vec![f64::INFINITY; cities.len()];
    for _ in 0..ROUNDS {
        for ((_, world, poses), least) in cities.iter().zip(&mut least) {
            let mut sensors = Sensors::new(world, &config);
            let t = time_per_step(poses, Duration::from_millis(200), |q| {
                indexed_observe(&mut sensors, q)
            });
            *least = least.min(t);
        }
    }
    println!(
        "thesis two-ray sensing per step, nanoseconds (mean over a fixed set of poses, least of {ROUNDS} rounds)"
    );
    println!(
        "{:>9} {:>12} {:>10} {:>14} {:>10} {:>14}",
        "walls", "index", "growth", "linear scan", "ratio", "poses checked"
    );
    for ((n, world, poses), &indexed) in cities.iter().zip(&least) {
        let mut sensors = Sensors::new(world, &config);
        let growth = indexed / least[0];
        let (linear, checked) = if *n <= linear_max {
            // The linear scan is slow at 10^5 walls: check and time it over fewer poses.
            let few = &poses[..256.min(poses.len())];
            for &q in few {
                assert_eq!(
                    linear_observe(world, spec, q),
                    indexed_observe(&mut sensors, q),
                    "linear scan and indexed sensing disagree at {q:?}"
                );
            }
            let t = time_per_step(few, Duration::from_millis(500), |q| {
                linear_observe(world, spec, q)
            });
            (Some(t), few.len())
        } else {
            (None, 0)
        };
        println!(
            "{:>9} {:>12.1} {:>9.2}x {:>14} {:>10} {:>14}",
            world.obstacles().len(),
            indexed,
            growth,
            linear.map_or("-".into(), |t| format!("{t:.0}")),
            linear.map_or("-".into(), |t| format!("{:.0}x", t / indexed)),
            checked
        );
    }

    let mut c = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .configure_from_args();
    let mut g = c.benchmark_group("sense_per_step");
    for (n, world, poses) in &cities {
        let walls = world.obstacles().len();
        let mut sensors = Sensors::new(world, &config);
        let mut k = 0;
        g.bench_with_input(BenchmarkId::new("index", walls), poses, |b, poses| {
            b.iter(|| {
                k = (k + 1) % poses.len();
                indexed_observe(&mut sensors, black_box(poses[k]))
            })
        });
        if *n <= linear_max {
            let mut k = 0;
            g.bench_with_input(BenchmarkId::new("linear", walls), poses, |b, poses| {
                b.iter(|| {
                    k = (k + 1) % poses.len();
                    linear_observe(world, spec, black_box(poses[k]))
                })
            });
        }
    }
    g.finish();
    c.final_summary();
}
