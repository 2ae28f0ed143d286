//! The scan against the implementation it replaced (every ray of each wall's wedge tested, in
//! the index's order, `reference_scan` below) and against a brute-force scan of every wall, bit
//! for bit (the sign of a zero too; the brute force, which takes either zero, as numbers), on many random poses: in a city of blocks like the Python
//! vector environment's bench, in one with walls split short and crowded, and on poses built
//! to be awkward (on walls, at corners, on a wall's line, rays along the walls).

use mavguide_core::geometry::{point_segment_distance, ray_segment_hit_along};
use mavguide_core::{ray_direction, Angle, Heading, ScanGeometry, Vec2};
use mavguide_sensors::{brute_force_scan, ScanSensor, DEFAULT_SCAN};
use mavguide_world::{BuildOptions, MapFeature, MapGeometry, NearbyWalls, World};

/// The scan as it was before walls were sorted and occluded rays skipped.
fn reference_scan(
    world: &World,
    geometry: ScanGeometry,
    position: Vec2,
    heading: Heading,
) -> Vec<f64> {
    let geometry = ScanGeometry {
        rays: geometry.rays.clamp(1, ScanGeometry::MAX_RAYS),
        ..geometry
    };
    let offsets: Vec<_> = (0..geometry.rays as usize)
        .map(|i| geometry.offset_sin_cos(i))
        .collect();
    let pseudo: Vec<f64> = offsets.iter().map(|&(s, c)| pseudo_angle(s, c)).collect();
    let n = offsets.len();
    let mut ranges = vec![f64::INFINITY; n];
    if !position.is_finite() || !heading.radians().is_finite() {
        return ranges;
    }
    let range = geometry.range_m;
    let r = heading.radians();
    let hsc = (r.sin(), r.cos());
    let to_body = |v: Vec2| {
        (
            v.east * hsc.1 - v.north * hsc.0,
            v.east * hsc.0 + v.north * hsc.1,
        )
    };
    for (_, o) in world.candidates_within(position, range) {
        let (ra, rb) = (o.a - position, o.b - position);
        let mut test = |lo: usize, hi: usize| {
            for (i, r) in ranges.iter_mut().enumerate().take(hi.min(n)).skip(lo) {
                let d = ray_direction(hsc, offsets[i]);
                if let Some(t) = ray_segment_hit_along(o.a, o.b, position, d) {
                    if t < range && t < *r {
                        *r = t;
                    }
                }
            }
        };
        if point_segment_distance(position, o.a, o.b) < 1e-9 {
            test(0, n);
            continue;
        }
        let (w1, w2) = if ra.cross(rb) <= 0.0 {
            (ra, rb)
        } else {
            (rb, ra)
        };
        let (p1, p2) = (
            pseudo_angle(to_body(w1).0, to_body(w1).1),
            pseudo_angle(to_body(w2).0, to_body(w2).1),
        );
        let back = Vec2::new(-hsc.0, -hsc.1);
        let crosses_back = w1.cross(back) <= 0.0 && back.cross(w2) <= 0.0;
        let first_at_or_after = |p: f64| pseudo.partition_point(|&q| q < p);
        let last_before_or_at = |p: f64| pseudo.partition_point(|&q| q <= p);
        if crosses_back {
            test(first_at_or_after(p1).saturating_sub(1), n);
            test(0, last_before_or_at(p2) + 1);
        } else {
            test(
                first_at_or_after(p1).saturating_sub(1),
                last_before_or_at(p2) + 1,
            );
        }
    }
    ranges
}

fn pseudo_angle(right: f64, forward: f64) -> f64 {
    let sum = right.abs() + forward.abs();
    if sum == 0.0 {
        return 0.0;
    }
    let q = right / sum;
    if forward >= 0.0 {
        q
    } else if right >= 0.0 {
        2.0 - q
    } else {
        -2.0 - q
    }
}

/// Square buildings of side `side` at `pitch` over `count` x `count`, walls split into pieces
/// of at most `split` m.
fn blocks(count: usize, side: f64, pitch: f64, split: Option<f64>) -> World {
    let mut features = Vec::new();
    for i in 0..count {
        for j in 0..count {
            let (e, n) = (i as f64 * pitch, j as f64 * pitch);
            let ring = vec![
                Vec2::new(e, n),
                Vec2::new(e + side, n),
                Vec2::new(e + side, n + side),
                Vec2::new(e, n + side),
            ];
            features.push(MapFeature {
                index: features.len(),
                part: 0,
                geometry: MapGeometry::Polygon(vec![ring]),
            });
        }
    }
    // Free-standing walls, one long and slanted, crossing streets.
    for (a, b) in [((-5.0, 10.0), (150.0, 37.0)), ((30.0, -3.0), (30.0, 95.0))] {
        features.push(MapFeature {
            index: features.len(),
            part: 0,
            geometry: MapGeometry::LineString(vec![Vec2::new(a.0, a.1), Vec2::new(b.0, b.1)]),
        });
    }
    let opts = BuildOptions {
        max_segment_m: split,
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

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Asserts the scan from (`p`, `h`), asked afresh and through the walls `nearby` kept since the
/// last poses, is the reference's, bit for bit, and if `brute`, the brute force's; returns its
/// hits.
fn check(
    world: &World,
    sensor: &ScanSensor,
    nearby: &mut NearbyWalls,
    (p, h): (Vec2, Heading),
    ranges: &mut [f64],
    brute: bool,
) -> usize {
    let geometry = sensor.geometry();
    let reference = reference_scan(world, geometry, p, h);
    sensor.scan_into_near(nearby, p, h, ranges);
    assert_eq!(
        bits(ranges),
        bits(&reference),
        "kept walls, at {p:?} heading {h:?} {geometry:?}: {ranges:?} vs {reference:?}"
    );
    sensor.scan_into(p, h, ranges);
    assert_eq!(
        bits(ranges),
        bits(&reference),
        "at {p:?} heading {h:?} {geometry:?}: {ranges:?} vs {reference:?}"
    );
    if brute {
        // The brute force's minimum does not choose between -0 and +0: equal as numbers.
        let brute = brute_force_scan(world, geometry, p, h);
        assert_eq!(ranges, &brute[..], "brute force at {p:?} heading {h:?}");
    }
    ranges.iter().filter(|r| r.is_finite()).count()
}

fn geometries() -> [ScanGeometry; 5] {
    let g = |fov_deg: f64, rays, range_m| ScanGeometry {
        fov: Angle::from_degrees(fov_deg),
        rays,
        range_m,
    };
    [
        DEFAULT_SCAN,
        g(360.0, 72, 25.0),
        g(90.0, 31, 40.0),
        g(1.0, 1, 20.0),
        g(359.0, 360, 15.0),
    ]
}

#[test]
fn the_scan_matches_the_reference_on_random_poses() {
    let mut rng = Lcg(5);
    for world in [
        blocks(11, 20.0, 40.0, None),
        blocks(8, 20.0, 40.0, Some(0.7)),
    ] {
        let mut hits = 0;
        for geometry in geometries() {
            let sensor = ScanSensor::new(&world, geometry);
            let mut nearby = NearbyWalls::for_flight();
            let mut ranges = vec![0.0; geometry.rays as usize];
            for k in 0..600 {
                let p = Vec2::new(rng.next() * 460.0 - 20.0, rng.next() * 460.0 - 20.0);
                let h = Heading::from_radians(rng.next() * 6.4 - 3.2);
                hits += check(
                    &world,
                    &sensor,
                    &mut nearby,
                    (p, h),
                    &mut ranges,
                    k % 5 == 0,
                );
            }
        }
        assert!(
            hits > 50_000,
            "the scans should hit walls often, got {hits}"
        );
    }
}

#[test]
fn the_scan_matches_the_reference_on_awkward_poses() {
    let mut rng = Lcg(9);
    let world = blocks(4, 20.0, 40.0, None);
    let corners: Vec<Vec2> = world.obstacles().iter().flat_map(|o| [o.a, o.b]).collect();
    let mut hits = 0;
    for geometry in geometries() {
        let sensor = ScanSensor::new(&world, geometry);
        let mut nearby = NearbyWalls::for_flight();
        let mut ranges = vec![0.0; geometry.rays as usize];
        for k in 0..1500 {
            let c = corners[(rng.next() * corners.len() as f64) as usize];
            let tiny = [0.0, 1e-12, 1e-9, 1e-6, 1e-3][k % 5];
            let p = match k % 4 {
                // On a corner, or a hair from it.
                0 => Vec2::new(c.east + tiny, c.north - tiny),
                // On a wall's line, away from the wall (grazing rays meet it end on).
                1 => Vec2::new(c.east + tiny, c.north + (rng.next() - 0.5) * 60.0),
                2 => Vec2::new(c.east + (rng.next() - 0.5) * 60.0, c.north - tiny),
                // On a grid of whole metres.
                _ => Vec2::new(
                    (rng.next() * 170.0).round() - 5.0,
                    (rng.next() * 170.0).round() - 5.0,
                ),
            };
            // Headings on the axes and the diagonals, where rays run along walls.
            let h = match rng.next() {
                x if x < 0.5 => Heading::from_degrees((x * 16.0).floor() * 45.0),
                x => Heading::from_radians(x * 6.4 - 3.2),
            };
            hits += check(&world, &sensor, &mut nearby, (p, h), &mut ranges, false);
        }
    }
    assert!(
        hits > 50_000,
        "the scans should hit walls often, got {hits}"
    );
}

/// Along flights' paths (steps of centimetres, turning), where the scan answers from the walls
/// it kept near the aircraft, with jumps now and then, and in a crowded city (too many walls to
/// keep or sort).
#[test]
fn the_scan_matches_the_reference_along_paths() {
    let mut rng = Lcg(13);
    for world in [
        blocks(11, 20.0, 40.0, None),
        blocks(8, 20.0, 40.0, Some(0.7)),
    ] {
        let mut hits = 0;
        for geometry in geometries() {
            let sensor = ScanSensor::new(&world, geometry);
            let mut nearby = NearbyWalls::for_flight();
            let mut ranges = vec![0.0; geometry.rays as usize];
            let mut p = Vec2::new(rng.next() * 400.0, rng.next() * 400.0);
            let mut h = rng.next() * 6.3;
            for k in 0..1500 {
                if k % 500 == 0 {
                    p = Vec2::new(rng.next() * 400.0, rng.next() * 400.0);
                }
                h += (rng.next() - 0.5) * 0.2;
                let step = 0.05 + rng.next() * 0.25;
                p = Vec2::new(p.east + step * h.sin(), p.north + step * h.cos());
                hits += check(
                    &world,
                    &sensor,
                    &mut nearby,
                    (p, Heading::from_radians(h)),
                    &mut ranges,
                    false,
                );
            }
        }
        assert!(
            hits > 200_000,
            "the scans should hit walls often, got {hits}"
        );
    }
}
