//! Shortest paths against the brute-force reference on hand-made and random small maps.

use mavguide_core::Vec2;
use mavguide_judge::{BruteForce, ShortestPaths};
use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};

const C: f64 = 0.14;

fn polygon(rings: Vec<Vec<Vec2>>) -> MapGeometry {
    MapGeometry::Polygon(rings)
}

fn world(geoms: Vec<MapGeometry>) -> World {
    let features = geoms
        .into_iter()
        .enumerate()
        .map(|(index, geometry)| MapFeature {
            index,
            part: 0,
            geometry,
        })
        .collect();
    World::build(features, &BuildOptions::default())
        .expect("valid map")
        .0
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Vec2> {
    vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ]
}

/// A U open to the north: outer `x0..x1` by `y0..y1`, walls `t` thick.
fn u_shape(x0: f64, y0: f64, x1: f64, y1: f64, t: f64) -> Vec<Vec2> {
    vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x1 - t, y1),
        Vec2::new(x1 - t, y0 + t),
        Vec2::new(x0 + t, y0 + t),
        Vec2::new(x0 + t, y1),
        Vec2::new(x0, y1),
    ]
}

/// Checks the search against the reference for every pair of `points`, both ways.
fn agree(world: &World, clearance: f64, points: &[Vec2]) -> (usize, usize) {
    let fast = ShortestPaths::new(world, clearance);
    let brute = BruteForce::new(world, clearance);
    let (mut some, mut none) = (0, 0);
    for (i, &a) in points.iter().enumerate() {
        for &b in &points[i + 1..] {
            for (from, to) in [(a, b), (b, a)] {
                let got = fast.shortest(from, to);
                let want = brute.shortest(from, to);
                match (&got, want) {
                    (Some(p), Some(w)) => {
                        assert!(
                            (p.length_m - w).abs() <= 1e-9 * w.max(1.0),
                            "{from:?} -> {to:?}: search {} reference {w} ({} m apart)",
                            p.length_m,
                            p.length_m - w
                        );
                        check_path(world, clearance, p, from, to);
                        some += 1;
                    }
                    (None, None) => none += 1,
                    _ => panic!("{from:?} -> {to:?}: search {got:?}, reference {want:?}"),
                }
            }
        }
    }
    (some, none)
}

/// The path starts and ends where asked, adds up, and keeps the clearance from every wall.
fn check_path(
    world: &World,
    clearance: f64,
    p: &mavguide_judge::OptimalPath,
    from: Vec2,
    to: Vec2,
) {
    assert_eq!(p.waypoints.first(), Some(&from));
    assert_eq!(p.waypoints.last(), Some(&to));
    let total: f64 = p.waypoints.windows(2).map(|w| w[0].distance(w[1])).sum();
    assert!((total - p.length_m).abs() <= 1e-9 * total.max(1.0));
    for w in p.waypoints.windows(2) {
        for o in world.obstacles() {
            let d = mavguide_core::geometry::segment_segment_distance(w[0], w[1], o.a, o.b);
            assert!(d > clearance, "{w:?} passes {d} m from a wall");
        }
    }
}

#[test]
fn one_square_around_either_side() {
    let w = world(vec![polygon(vec![rect(-10.0, -10.0, 10.0, 10.0)])]);
    let sp = ShortestPaths::new(&w, C);
    let p = sp
        .shortest(Vec2::new(0.0, -40.0), Vec2::new(0.0, 40.0))
        .unwrap();
    // Tangent to two corners with the side wall between: 2 x sqrt(10^2 + 30^2) + 20, plus
    // a little for the clearance.
    let around = 2.0 * (100.0_f64 + 900.0).sqrt() + 20.0;
    assert!(p.length_m > around && p.length_m < around + 0.3, "{p:?}");
    assert_eq!(p.waypoints.len(), 4, "{p:?}");
    agree(
        &w,
        C,
        &[
            Vec2::new(0.0, -40.0),
            Vec2::new(0.0, 40.0),
            Vec2::new(-30.0, 3.0),
            Vec2::new(25.0, -1.0),
            Vec2::new(10.2, 0.0),
        ],
    );
}

#[test]
fn direct_line_of_sight_is_the_straight_segment() {
    let w = world(vec![polygon(vec![rect(-10.0, -10.0, 10.0, 10.0)])]);
    let sp = ShortestPaths::new(&w, C);
    let (a, b) = (Vec2::new(-20.0, -20.0), Vec2::new(20.0, -10.5));
    let p = sp.shortest(a, b).unwrap();
    assert_eq!(p.waypoints, vec![a, b]);
    assert_eq!(p.length_m, a.distance(b));
}

#[test]
fn ends_inside_a_building_or_too_near_a_wall_have_no_path() {
    let w = world(vec![polygon(vec![rect(-10.0, -10.0, 10.0, 10.0)])]);
    let sp = ShortestPaths::new(&w, C);
    let far = Vec2::new(0.0, -40.0);
    assert!(sp.shortest(Vec2::new(0.0, 0.0), far).is_none());
    assert!(sp.shortest(far, Vec2::new(0.0, 0.0)).is_none());
    assert!(sp.shortest(Vec2::new(0.0, 10.13), far).is_none());
    assert!(sp.shortest(far, Vec2::new(10.1, 0.0)).is_none());
    assert!(sp.shortest(Vec2::new(f64::NAN, 0.0), far).is_none());
    assert!(sp.shortest(far, Vec2::new(f64::INFINITY, 0.0)).is_none());
    // Just outside the clearance, next to the wall: a path, hugging the wall.
    let near = Vec2::new(0.0, 10.15);
    let p = sp.shortest(near, far).unwrap();
    assert!(p.length_m > 50.0, "{p:?}");
    agree(
        &w,
        C,
        &[near, far, Vec2::new(10.15, 9.0), Vec2::new(30.0, 30.0)],
    );
}

#[test]
fn u_shaped_building_inside_and_out() {
    let w = world(vec![polygon(vec![u_shape(0.0, 0.0, 40.0, 30.0, 5.0)])]);
    let inside = Vec2::new(20.0, 8.0);
    let below = Vec2::new(20.0, -10.0);
    let sp = ShortestPaths::new(&w, C);
    let p = sp.shortest(inside, below).unwrap();
    // Out through the mouth and round an outer corner.
    assert!(p.length_m > 2.0 * 22.0 + 30.0, "{p:?}");
    let (some, none) = agree(
        &w,
        C,
        &[
            inside,
            below,
            Vec2::new(2.5, 50.0),
            Vec2::new(45.0, 15.0),
            Vec2::new(6.0, 28.0),
            Vec2::new(-3.0, 31.0),
        ],
    );
    assert_eq!(none, 0);
    assert!(some > 20);
}

#[test]
fn enclosed_courtyard_is_unreachable() {
    let outer = rect(0.0, 0.0, 60.0, 60.0);
    let hole = rect(15.0, 15.0, 45.0, 45.0);
    let w = world(vec![
        polygon(vec![outer, hole]),
        polygon(vec![rect(80.0, 0.0, 90.0, 20.0)]),
    ]);
    let sp = ShortestPaths::new(&w, C);
    let yard = Vec2::new(30.0, 30.0);
    let out = Vec2::new(-20.0, 30.0);
    assert!(sp.shortest(out, yard).is_none());
    assert!(sp.shortest(yard, out).is_none());
    // Within the courtyard, around nothing: straight.
    let p = sp.shortest(yard, Vec2::new(40.0, 20.0)).unwrap();
    assert_eq!(p.waypoints.len(), 2);
    let (_, none) = agree(
        &w,
        C,
        &[
            yard,
            out,
            Vec2::new(20.0, 40.0),
            Vec2::new(100.0, 10.0),
            Vec2::new(85.0, 30.0),
        ],
    );
    assert!(none >= 12);
}

#[test]
fn free_standing_walls_and_a_gap_just_too_narrow() {
    // Two walls 0.25 m apart end to end: a gap narrower than twice the clearance.
    let w = world(vec![
        MapGeometry::LineString(vec![Vec2::new(-30.0, 0.0), Vec2::new(-0.125, 0.0)]),
        MapGeometry::LineString(vec![Vec2::new(0.125, 0.0), Vec2::new(30.0, 0.0)]),
        MapGeometry::LineString(vec![
            Vec2::new(-5.0, 10.0),
            Vec2::new(0.0, 12.0),
            Vec2::new(5.0, 10.0),
        ]),
    ]);
    let sp = ShortestPaths::new(&w, C);
    let (a, b) = (Vec2::new(0.0, -5.0), Vec2::new(0.0, 5.0));
    let p = sp.shortest(a, b).unwrap();
    assert!(p.length_m > 60.0, "through the gap? {p:?}");
    // With a clearance that fits, straight through.
    let sp = ShortestPaths::new(&w, 0.1);
    assert_eq!(sp.shortest(a, b).unwrap().waypoints.len(), 2);
    agree(
        &w,
        C,
        &[
            a,
            b,
            Vec2::new(0.0, 20.0),
            Vec2::new(-8.0, 11.0),
            Vec2::new(31.0, 1.0),
        ],
    );
}

/// A deterministic stream of numbers in [0, 1) (64-bit LCG, top bits).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A random building in the 30 m cell at `(cx, cy)`: rectangle, U, L, ring or a free wall,
/// turned by a random angle, within 14 m of the cell centre.
fn random_feature(rng: &mut Lcg, cx: f64, cy: f64) -> MapGeometry {
    let kind = (rng.next() * 5.0) as usize;
    let (w, h) = (rng.range(4.0, 18.0), rng.range(4.0, 18.0));
    let rings: Vec<Vec<Vec2>> = match kind {
        0 => vec![rect(-w / 2.0, -h / 2.0, w / 2.0, h / 2.0)],
        1 => vec![u_shape(
            -w / 2.0,
            -h / 2.0,
            w / 2.0,
            h / 2.0,
            rng.range(0.5, w / 3.0),
        )],
        2 => {
            let (a, b) = (rng.range(1.0, w - 1.0), rng.range(1.0, h - 1.0));
            vec![vec![
                Vec2::new(-w / 2.0, -h / 2.0),
                Vec2::new(w / 2.0, -h / 2.0),
                Vec2::new(w / 2.0, -h / 2.0 + b),
                Vec2::new(-w / 2.0 + a, -h / 2.0 + b),
                Vec2::new(-w / 2.0 + a, h / 2.0),
                Vec2::new(-w / 2.0, h / 2.0),
            ]]
        }
        3 => {
            let t = rng.range(1.0, 3.0);
            vec![
                rect(-w / 2.0 - t, -h / 2.0 - t, w / 2.0 + t, h / 2.0 + t),
                rect(-w / 2.0, -h / 2.0, w / 2.0, h / 2.0),
            ]
        }
        _ => vec![vec![
            Vec2::new(-w / 2.0, 0.0),
            Vec2::new(0.0, rng.range(-3.0, 3.0)),
            Vec2::new(w / 2.0, 0.0),
        ]],
    };
    let turn = rng.range(0.0, std::f64::consts::PI);
    let (s, c) = turn.sin_cos();
    let place = |v: Vec2| Vec2::new(cx + c * v.east - s * v.north, cy + s * v.east + c * v.north);
    let rings: Vec<Vec<Vec2>> = rings
        .into_iter()
        .map(|r| r.into_iter().map(place).collect())
        .collect();
    if kind == 4 {
        MapGeometry::LineString(rings.into_iter().next().unwrap())
    } else {
        polygon(rings)
    }
}

#[test]
fn random_small_maps_agree_with_the_reference() {
    let mut rng = Lcg(20240611);
    let mut totals = (0, 0);
    for map in 0..12 {
        let mut geoms = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                if rng.next() < 0.8 {
                    geoms.push(random_feature(&mut rng, 30.0 * i as f64, 30.0 * j as f64));
                }
            }
        }
        if geoms.is_empty() {
            continue;
        }
        let w = world(geoms);
        let points: Vec<Vec2> = (0..7)
            .map(|_| Vec2::new(rng.range(-20.0, 80.0), rng.range(-20.0, 80.0)))
            .collect();
        let clearance = if map % 3 == 2 { 1.0 } else { C };
        let (some, none) = agree(&w, clearance, &points);
        totals = (totals.0 + some, totals.1 + none);
    }
    assert!(totals.0 > 200, "{totals:?}");
}

#[test]
fn a_generated_city_agrees_with_the_reference() {
    let city = mavguide_gen::generate_city(&mavguide_gen::Preset::ThesisEnv2.params(), 1).unwrap();
    let [w, s, e, n] = city.area;
    let world = World::build(city.features, &BuildOptions::default())
        .unwrap()
        .0;
    let fast = ShortestPaths::new(&world, C);
    // Perimeter starts to the opposite side, and one into the three-sided courtyard.
    let mut points = vec![
        Vec2::new(w, s),
        Vec2::new(e, n),
        Vec2::new((w + e) / 2.0, s),
        Vec2::new((w + e) / 2.0, n),
        Vec2::new(w, (s + n) / 2.0),
        Vec2::new(e, (s + n) / 2.0),
    ];
    points.retain(|&p| fast.is_free(p));
    let (some, _) = agree(&world, C, &points);
    assert!(some >= 20, "{some}");
}

#[test]
fn odd_clearances_do_not_panic() {
    let w = world(vec![
        polygon(vec![rect(-10.0, -10.0, 10.0, 10.0)]),
        MapGeometry::LineString(vec![Vec2::new(30.0, -5.0), Vec2::new(30.0, 5.0)]),
    ]);
    let (a, b) = (Vec2::new(0.0, -40.0), Vec2::new(0.0, 40.0));
    for c in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        // Taken as 0: round the corners themselves, 2 x sqrt(10^2 + 30^2) + 20.
        let sp = ShortestPaths::new(&w, c);
        assert_eq!(sp.clearance_m(), 0.0);
        let p = sp.shortest(a, b).unwrap();
        let around = 2.0 * (100.0_f64 + 900.0).sqrt() + 20.0;
        assert!((p.length_m - around).abs() < 1e-6, "{c}: {p:?}");
    }
    // A clearance wider than the map: ends on it are too close, ends far out go round the
    // whole blob.
    let sp = ShortestPaths::new(&w, 1000.0);
    assert!(sp.shortest(a, b).is_none());
    let (far_a, far_b) = (Vec2::new(-3000.0, 0.0), Vec2::new(3000.0, 0.0));
    let p = sp.shortest(far_a, far_b).unwrap();
    assert!(p.length_m > 6000.0 && p.waypoints.len() > 2, "{p:?}");
    agree(&w, 1000.0, &[a, far_a, far_b, Vec2::new(0.0, 2500.0)]);
    // The same point twice, and a clearance that leaves the gap to the free wall open.
    let sp = ShortestPaths::new(&w, 9.0);
    assert_eq!(sp.shortest(a, a).unwrap().length_m, 0.0);
    agree(&w, 9.0, &[a, b, Vec2::new(50.0, 0.0), Vec2::new(20.0, 0.0)]);
}
