//! The indexed sensors against a brute-force scan of every obstacle, hit for hit.

use mavguide_core::{closest_on_ray, Heading, ObstacleId, SensorModel, Vec2};
use mavguide_core::{Angle, ScanGeometry};
use mavguide_sensors::{brute_force_scan, RangeSensors, RaySensorSpec, ScanSensor};
use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};

/// A deterministic city of 15 x 15 square blocks, 30 m wide on a 50 m pitch, split into 10 m
/// walls, with a small LCG for query points.
fn city() -> World {
    city_split(10.0)
}

/// The same city with its walls split into pieces of at most `max_segment_m`.
fn city_split(max_segment_m: f64) -> World {
    let mut features = Vec::new();
    for i in 0..15 {
        for j in 0..15 {
            let (e, n) = (i as f64 * 50.0, j as f64 * 50.0);
            let ring = vec![
                Vec2::new(e, n),
                Vec2::new(e + 30.0, n),
                Vec2::new(e + 30.0, n + 30.0 + (i % 3) as f64),
                Vec2::new(e, n + 30.0),
            ];
            features.push(MapFeature {
                index: features.len(),
                part: 0,
                geometry: MapGeometry::Polygon(vec![ring]),
            });
        }
    }
    let opts = BuildOptions {
        max_segment_m: Some(max_segment_m),
    };
    World::build(features, &opts).expect("valid city").0
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn indexed_sensors_match_a_scan_of_every_obstacle() {
    let world = city();
    let all: Vec<(ObstacleId, _)> = world
        .obstacles()
        .iter()
        .enumerate()
        .map(|(i, o)| (ObstacleId(i as u32), *o))
        .collect();
    let mut rng = Lcg(7);
    let mut hits = 0;
    for model in [SensorModel::Thesis, SensorModel::Exact] {
        for range in [10.0, 20.0, 35.0] {
            let sensors = RangeSensors::new(
                &world,
                RaySensorSpec {
                    range_m: range,
                    model,
                },
            );
            for _ in 0..2000 {
                let p = Vec2::new(rng.next() * 760.0 - 5.0, rng.next() * 760.0 - 5.0);
                let h = Heading::from_radians(rng.next() * 6.4 - 3.2);
                let indexed = sensors.closest_along(p, h);
                let scanned = closest_on_ray(all.iter().copied(), p, h, range, model);
                assert_eq!(
                    indexed, scanned,
                    "at {p:?} heading {h:?} range {range} {model:?}"
                );
                hits += indexed.is_some() as usize;
            }
        }
    }
    assert!(
        hits > 1000,
        "the queries should hit walls often, got {hits}"
    );
}

/// Both rays of one step (`observe`, which finds the walls in range once for both) against a
/// scan of every obstacle per ray, bit for bit, on cities where few and where many (more than
/// the 32 `observe` sorts on the stack) walls are in range.
#[test]
fn both_rays_match_a_scan_of_every_obstacle() {
    let mut rng = Lcg(3);
    let (mut hits, mut crowded, mut sparse) = (0, 0, 0);
    for split in [10.0, 0.5] {
        let world = city_split(split);
        let all: Vec<(ObstacleId, _)> = world
            .obstacles()
            .iter()
            .enumerate()
            .map(|(i, o)| (ObstacleId(i as u32), *o))
            .collect();
        for model in [SensorModel::Thesis, SensorModel::Exact] {
            for range in [15.0, 20.0] {
                let spec = RaySensorSpec {
                    range_m: range,
                    model,
                };
                let sensors = RangeSensors::new(&world, spec);
                for _ in 0..1500 {
                    let p = Vec2::new(rng.next() * 760.0 - 5.0, rng.next() * 760.0 - 5.0);
                    let t = Vec2::new(rng.next() * 760.0 - 5.0, rng.next() * 760.0 - 5.0);
                    // Headings on the axes too, where the thesis's ray test is at its edge.
                    let h = match rng.next() {
                        x if x < 0.1 => Heading::from_degrees((x * 80.0).floor() * 45.0),
                        x => Heading::from_radians(x * 6.4 - 3.2),
                    };
                    let obs = sensors.observe(p, h, t);
                    let los = Heading::bearing(p, t);
                    let scan = |b| closest_on_ray(all.iter().copied(), p, b, range, model);
                    assert_eq!(obs.line_of_sight, scan(los), "los at {p:?} to {t:?}");
                    assert_eq!(obs.direct_path, scan(h), "at {p:?} heading {h:?}");
                    hits +=
                        obs.line_of_sight.is_some() as usize + obs.direct_path.is_some() as usize;
                    let in_range = all
                        .iter()
                        .filter(|(_, o)| model.distance(o, p) < range)
                        .count();
                    crowded += (in_range > 32) as usize;
                    sparse += (in_range > 0 && in_range <= 32) as usize;
                }
            }
        }
    }
    assert!(
        hits > 3000,
        "the queries should hit walls often, got {hits}"
    );
    assert!(
        crowded > 100 && sparse > 1000,
        "{crowded} crowded, {sparse} sparse poses"
    );
}

/// A flight's sensing, which keeps the walls around the aircraft between steps
/// (`observe_near`), sees what asking the index afresh every step sees, along paths that
/// wander through crowded and sparse streets, jump, and turn on the spot.
#[test]
fn sensing_through_kept_walls_is_sensing_afresh() {
    let mut rng = Lcg(11);
    for split in [10.0, 0.5] {
        let world = city_split(split);
        for model in [SensorModel::Thesis, SensorModel::Exact] {
            let spec = RaySensorSpec {
                range_m: 20.0,
                model,
            };
            let sensors = RangeSensors::new(&world, spec);
            let mut nearby = mavguide_world::NearbyWalls::for_flight();
            let mut p = Vec2::new(380.0, 380.0);
            let mut h = Heading::NORTH;
            for k in 0..20_000 {
                h = Heading::from_radians(h.radians() + (rng.next() - 0.5) * 0.2);
                p = if k % 5000 == 4999 {
                    Vec2::new(rng.next() * 760.0, rng.next() * 760.0)
                } else {
                    p.offset(h, 0.1 + rng.next() * 0.4)
                };
                let t = Vec2::new(rng.next() * 760.0, rng.next() * 760.0);
                assert_eq!(
                    sensors.observe_near(&mut nearby, p, h, t),
                    sensors.observe(p, h, t),
                    "step {k} at {p:?}"
                );
            }
        }
    }
}

#[test]
fn indexed_scan_matches_every_ray_against_every_wall() {
    let world = city();
    let mut rng = Lcg(11);
    let mut hits = 0usize;
    for (fov_deg, rays, range) in [
        (240.0, 49u16, 30.0),
        (360.0, 72, 25.0),
        (90.0, 31, 40.0),
        (1.0, 1, 20.0),
        (359.0, 360, 15.0),
    ] {
        let geometry = ScanGeometry {
            fov: Angle::from_degrees(fov_deg),
            rays,
            range_m: range,
        };
        let sensor = ScanSensor::new(&world, geometry);
        let mut ranges = vec![0.0; rays as usize];
        for _ in 0..150 {
            let p = Vec2::new(rng.next() * 760.0 - 5.0, rng.next() * 760.0 - 5.0);
            let h = Heading::from_radians(rng.next() * 6.4 - 3.2);
            sensor.scan_into(p, h, &mut ranges);
            let reference = brute_force_scan(&world, geometry, p, h);
            assert_eq!(ranges, reference, "at {p:?} heading {h:?} fov {fov_deg}");
            hits += ranges.iter().filter(|r| r.is_finite()).count();
        }
    }
    assert!(hits > 2000, "the scans should hit walls often, got {hits}");
}

#[test]
fn a_scan_reports_the_distance_to_the_first_wall_along_each_ray() {
    // One wall across the heading, 10 m north, from 10 m west to 10 m east.
    let wall = MapFeature {
        index: 0,
        part: 0,
        geometry: MapGeometry::LineString(vec![Vec2::new(-10.0, 10.0), Vec2::new(10.0, 10.0)]),
    };
    let world = World::build(vec![wall], &BuildOptions::default())
        .unwrap()
        .0;
    let geometry = ScanGeometry {
        fov: Angle::from_degrees(180.0),
        rays: 5,
        range_m: 30.0,
    };
    let mut r = vec![0.0; 5];
    ScanSensor::new(&world, geometry).scan_into(Vec2::new(0.0, 0.0), Heading::NORTH, &mut r);
    // Rays at -90, -45, 0, 45, 90 deg: the side rays run parallel to the wall, the diagonal
    // ones meet it at its ends (10 * sqrt 2), the middle one straight ahead.
    assert_eq!(r[0], f64::INFINITY);
    assert!((r[1] - 10.0 * 2f64.sqrt()).abs() < 1e-9, "{r:?}");
    assert!((r[2] - 10.0).abs() < 1e-12, "{r:?}");
    assert!((r[3] - 10.0 * 2f64.sqrt()).abs() < 1e-9, "{r:?}");
    assert_eq!(r[4], f64::INFINITY);
    // Out of range: nothing.
    let short = ScanGeometry {
        range_m: 9.0,
        ..geometry
    };
    ScanSensor::new(&world, short).scan_into(Vec2::new(0.0, 0.0), Heading::NORTH, &mut r);
    assert!(r.iter().all(|x| x.is_infinite()), "{r:?}");
}
