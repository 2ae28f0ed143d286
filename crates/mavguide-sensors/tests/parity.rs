//! The indexed sensors against a brute-force scan of every obstacle, hit for hit.

use mavguide_core::{closest_on_ray, Heading, ObstacleId, SensorModel, Vec2};
use mavguide_sensors::{RangeSensors, SensorConfig};
use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};

/// A deterministic city of 15 x 15 square blocks, 30 m wide on a 50 m pitch, split into 10 m
/// walls, with a small LCG for query points.
fn city() -> World {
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
        max_segment_m: Some(10.0),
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
                SensorConfig {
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
