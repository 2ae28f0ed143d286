//! Speed of the shortest-path judge: `new()` plus the 64 perimeter queries on the generated
//! harvard-like city (1,283 walls), and queries on a generated city of about 10^5 walls.
//! Prints one timed pass of each with the search's counts, then criterion's measurements.
//!
//! `cargo bench -p mavguide-judge --bench shortest`

use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use mavguide_core::Vec2;
use mavguide_gen::{generate_city, Preset};
use mavguide_judge::{SearchStats, ShortestPaths};
use mavguide_world::{BuildOptions, World};

/// The collision radius the simulator uses, metres.
const CLEARANCE_M: f64 = 0.14;

/// The perimeter protocol (as `mavguide_experiments::perimeter`): `count` starts evenly round
/// the edge of `area` (`[west, south, east, north]`), counter-clockwise from the south-west
/// corner, each with the target opposite through the centre.
fn perimeter(area: [f64; 4], count: usize) -> Vec<(Vec2, Vec2)> {
    let [w, s, e, n] = area;
    let (width, height) = (e - w, n - s);
    let total = 2.0 * (width + height);
    let centre = Vec2::new((w + e) / 2.0, (s + n) / 2.0);
    (0..count)
        .map(|i| {
            let d = i as f64 * total / count as f64;
            let p = if d < width {
                Vec2::new(w + d, s)
            } else if d < width + height {
                Vec2::new(e, s + (d - width))
            } else if d < 2.0 * width + height {
                Vec2::new(e - (d - width - height), n)
            } else {
                Vec2::new(w, n - (d - 2.0 * width - height))
            };
            (p, centre + (centre - p))
        })
        .collect()
}

fn city(params: &mavguide_gen::CityParams, seed: u64) -> (World, [f64; 4]) {
    let city = generate_city(params, seed).expect("city generates");
    let area = city.area;
    let (world, _) = World::build(city.features, &BuildOptions::default()).expect("valid city");
    (world, area)
}

/// Runs `pairs` once, printing the time and what the search did.
fn timed_pass(label: &str, world: &World, pairs: &[(Vec2, Vec2)]) {
    let t0 = Instant::now();
    let sp = ShortestPaths::new(world, CLEARANCE_M);
    let t_new = t0.elapsed().as_secs_f64();
    let mut total = SearchStats::default();
    let (mut found, mut length_m, mut worst_s) = (0, 0.0, 0.0_f64);
    let t1 = Instant::now();
    for &(from, to) in pairs {
        let tq = Instant::now();
        let (path, s) = sp.shortest_with_stats(from, to);
        worst_s = worst_s.max(tq.elapsed().as_secs_f64());
        if let Some(p) = path {
            found += 1;
            length_m += p.length_m;
        }
        total.windows += s.windows;
        total.pops += s.pops;
        total.pushes += s.pushes;
        total.visibility_checks += s.visibility_checks;
    }
    let t_queries = t1.elapsed().as_secs_f64();
    println!(
        "{label}: {} walls, {} vertices; new() {:.3} s, {} queries {:.3} s (slowest {:.3} s), \
         total {:.3} s; {found} paths, {:.0} m in all; {} windows, {} pops, {} pushes, {} visibility checks",
        world.obstacles().len(),
        sp.vertex_count(),
        t_new,
        pairs.len(),
        t_queries,
        worst_s,
        t_new + t_queries,
        length_m,
        total.windows,
        total.pops,
        total.pushes,
        total.visibility_checks,
    );
}

fn harvard(c: &mut Criterion) {
    let (world, area) = city(&Preset::HarvardLike.params(), 1);
    let pairs = perimeter(area, 64);
    timed_pass("harvard-like seed 1, 64 perimeter pairs", &world, &pairs);
    let every_25m = perimeter(area, 224);
    timed_pass(
        "harvard-like seed 1, 224 pairs (every 25 m)",
        &world,
        &every_25m,
    );
    let mut group = c.benchmark_group("harvard-like");
    group.sample_size(10);
    group.bench_function("new + 64 perimeter queries", |b| {
        b.iter(|| {
            let sp = ShortestPaths::new(&world, CLEARANCE_M);
            pairs
                .iter()
                .filter(|&&(f, t)| sp.shortest(f, t).is_some())
                .count()
        })
    });
    group.finish();
}

fn big(c: &mut Criterion) {
    let t0 = Instant::now();
    let (world, area) = city(&Preset::HarvardLike.params().scaled_to(100_000), 1);
    println!(
        "big city: {} walls, generated and built in {:.1} s",
        world.obstacles().len(),
        t0.elapsed().as_secs_f64()
    );
    let [w, s, e, n] = area;
    let centre = Vec2::new((w + e) / 2.0, (s + n) / 2.0);
    // From the centre out to 1, 2 and 4 km east and north-east, and one right across.
    let mut pairs: Vec<(Vec2, Vec2)> = [1000.0, 2000.0, 4000.0]
        .iter()
        .flat_map(|&d| {
            [
                (centre, centre + Vec2::new(d, 0.0)),
                (
                    centre,
                    centre + Vec2::new(d, d) * std::f64::consts::FRAC_1_SQRT_2,
                ),
            ]
        })
        .collect();
    pairs.push((Vec2::new(w, s), Vec2::new(e, n)));
    // Ends must be in free space: nudge each to the nearest clear point along its diagonal.
    let sp = ShortestPaths::new(&world, CLEARANCE_M);
    let free = |p: Vec2| {
        (0..200)
            .map(|i| p + Vec2::new(i as f64, i as f64) * 0.5)
            .find(|&q| sp.is_free(q))
            .expect("a free point nearby")
    };
    let pairs: Vec<(Vec2, Vec2)> = pairs.into_iter().map(|(a, b)| (free(a), free(b))).collect();
    for (i, &(a, b)) in pairs.iter().enumerate() {
        let t = Instant::now();
        let (p, st) = sp.shortest_with_stats(a, b);
        println!(
            "big city query {i}: {:.0} m apart, path {:.1} m, {:.3} s, {} windows, {} pops, {} visibility checks",
            a.distance(b),
            p.map_or(f64::NAN, |p| p.length_m),
            t.elapsed().as_secs_f64(),
            st.windows,
            st.pops,
            st.visibility_checks
        );
    }
    timed_pass("big city, the 7 queries above", &world, &pairs);
    let mut group = c.benchmark_group("big city");
    group.sample_size(10);
    group.bench_function("new", |b| {
        b.iter(|| ShortestPaths::new(&world, CLEARANCE_M).vertex_count())
    });
    group.bench_function("1 km query", |b| {
        b.iter(|| sp.shortest(pairs[0].0, pairs[0].1).is_some())
    });
    group.bench_function("4 km diagonal query", |b| {
        b.iter(|| sp.shortest(pairs[5].0, pairs[5].1).is_some())
    });
    group.finish();
}

criterion_group!(benches, harvard, big);
criterion_main!(benches);
