use super::*;
use mavguide_core::geometry::{point_segment_distance, segment_segment_distance};
use mavguide_core::{Corner, End, Heading};
use std::f64::consts::PI;

fn v(e: f64, n: f64) -> Vec2 {
    Vec2::new(e, n)
}

fn poly(index: usize, rings: Vec<Vec<(f64, f64)>>) -> MapFeature {
    MapFeature {
        index,
        part: 0,
        geometry: MapGeometry::Polygon(
            rings
                .into_iter()
                .map(|r| r.into_iter().map(|(e, n)| v(e, n)).collect())
                .collect(),
        ),
    }
}

fn line(index: usize, pts: Vec<(f64, f64)>) -> MapFeature {
    MapFeature {
        index,
        part: 0,
        geometry: MapGeometry::LineString(pts.into_iter().map(|(e, n)| v(e, n)).collect()),
    }
}

fn build(features: Vec<MapFeature>) -> (World, Vec<Warning>) {
    World::build(features, &BuildOptions::default()).expect("valid map")
}

fn build_err(features: Vec<MapFeature>) -> MapError {
    World::build(features, &BuildOptions::default()).expect_err("invalid map")
}

fn square(e0: f64, n0: f64, s: f64) -> Vec<(f64, f64)> {
    vec![(e0, n0), (e0 + s, n0), (e0 + s, n0 + s), (e0, n0 + s)]
}

fn close_deg(h: Heading, deg: f64) -> bool {
    h.separation(Heading::from_degrees(deg)) < 1e-9
}

/// Expected Voronoi heading at a vertex: the direction from `centre` to the vertex (outer
/// ring) or from the vertex to `centre` (hole), for squares.
fn check_square_voronoi(w: &World, range: std::ops::Range<usize>, centre: Vec2, hole: bool) {
    for o in &w.obstacles()[range] {
        for (p, h) in [(o.a, o.voronoi_a), (o.b, o.voronoi_b)] {
            let want = if hole {
                Heading::bearing(p, centre)
            } else {
                Heading::bearing(centre, p)
            };
            assert!(
                h.separation(want) < 1e-9,
                "at {p:?}: {} deg, want {} deg",
                h.degrees(),
                want.degrees()
            );
        }
    }
}

#[test]
fn square_voronoi_is_diagonal_outward_either_orientation() {
    let ccw = square(0.0, 0.0, 10.0);
    let mut cw = ccw.clone();
    cw.reverse();
    for ring in [ccw, cw] {
        let (w, warn) = build(vec![poly(0, vec![ring])]);
        assert!(warn.is_empty());
        assert_eq!(w.obstacles().len(), 4);
        check_square_voronoi(&w, 0..4, v(5.0, 5.0), false);
        // Shared endpoints get the same heading.
        for k in 0..4 {
            let (o, next) = (w.obstacles()[k], w.obstacles()[(k + 1) % 4]);
            assert_eq!(o.b, next.a);
            assert_eq!(o.voronoi_b, next.voronoi_a);
            assert_eq!(
                o.corner(End::A, 2.0 * PI / 3.0, 4.0 * PI / 3.0),
                Corner::Outside
            );
        }
        let s = w.stats();
        assert_eq!((s.outside_corners, s.inside_corners), (4, 0));
    }
    // The south-west corner explicitly.
    let (w, _) = build(vec![poly(0, vec![square(0.0, 0.0, 10.0)])]);
    assert_eq!(w.obstacles()[0].a, v(0.0, 0.0));
    assert!(close_deg(w.obstacles()[0].voronoi_a, -135.0));
}

#[test]
fn closed_and_open_rings_are_the_same() {
    let mut closed = square(0.0, 0.0, 10.0);
    closed.push((0.0, 0.0));
    let (a, _) = build(vec![poly(0, vec![closed])]);
    let (b, _) = build(vec![poly(0, vec![square(0.0, 0.0, 10.0)])]);
    assert_eq!(a.obstacles(), b.obstacles());
}

#[test]
fn hole_voronoi_points_into_courtyard_and_contains_respects_it() {
    let mut hole_cw = square(10.0, 10.0, 10.0);
    hole_cw.reverse();
    for hole in [square(10.0, 10.0, 10.0), hole_cw] {
        let (w, _) = build(vec![poly(7, vec![square(0.0, 0.0, 30.0), hole])]);
        assert_eq!(w.obstacles().len(), 8);
        check_square_voronoi(&w, 0..4, v(15.0, 15.0), false);
        check_square_voronoi(&w, 4..8, v(15.0, 15.0), true);
        let s = w.stats();
        assert_eq!((s.rings, s.holes, s.buildings), (2, 1, 1));
        assert_eq!((s.outside_corners, s.inside_corners), (4, 4));
        assert_eq!(w.contains(v(5.0, 5.0)), Some(7));
        assert_eq!(w.contains(v(15.0, 15.0)), None, "courtyard");
        assert_eq!(w.contains(v(35.0, 5.0)), None, "outside");
        assert_eq!(w.obstacle_feature(ObstacleId(5)), 7);
    }
}

#[test]
fn l_shape_has_one_inside_corner() {
    let l = vec![
        (0.0, 0.0),
        (20.0, 0.0),
        (20.0, 10.0),
        (10.0, 10.0),
        (10.0, 20.0),
        (0.0, 20.0),
    ];
    let mut l_cw = l.clone();
    l_cw.reverse();
    for ring in [l, l_cw] {
        let (w, _) = build(vec![poly(0, vec![ring])]);
        let (lo, hi) = (2.0 * PI / 3.0, 4.0 * PI / 3.0);
        let o = w
            .obstacles()
            .iter()
            .find(|o| o.a == v(10.0, 10.0))
            .expect("edge from the inside corner");
        assert_eq!(o.corner(End::A, lo, hi), Corner::Inside);
        assert!(close_deg(o.voronoi_a, 45.0), "{}", o.voronoi_a.degrees());
        for o in w.obstacles().iter().filter(|o| o.a != v(10.0, 10.0)) {
            assert_eq!(o.corner(End::A, lo, hi), Corner::Outside, "{o:?}");
        }
        let s = w.stats();
        assert_eq!((s.inside_corners, s.outside_corners), (1, 5));
    }
}

#[test]
fn free_standing_wall_voronoi() {
    // East, then a bend north, then straight on north.
    let (w, _) = build(vec![line(
        0,
        vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (10.0, 20.0)],
    )]);
    let o = w.obstacles();
    assert_eq!(o.len(), 3);
    assert!(
        close_deg(o[0].voronoi_a, -90.0),
        "start points west, along the extension"
    );
    // Bend: reflex side is south-east.
    assert!(
        close_deg(o[0].voronoi_b, 135.0),
        "{}",
        o[0].voronoi_b.degrees()
    );
    assert_eq!(o[0].voronoi_b, o[1].voronoi_a);
    // Straight continuation heading north: left normal = west.
    assert!(close_deg(o[1].voronoi_b, -90.0));
    assert!(close_deg(o[2].voronoi_b, 0.0), "end points north");
    let s = w.stats();
    assert_eq!((s.walls, s.buildings, s.rings), (1, 0, 0));
    // Both ends and the bend (270 deg on its reflex side) are outside corners.
    assert_eq!((s.outside_corners, s.inside_corners), (3, 0));
    assert_eq!(w.contains(v(5.0, 5.0)), None);
}

#[test]
fn stats_and_splitting_on_a_known_map() {
    let features = vec![
        poly(0, vec![square(0.0, 0.0, 10.0)]),
        poly(1, vec![square(20.0, 0.0, 30.0), square(30.0, 10.0, 10.0)]),
        line(2, vec![(0.0, 50.0), (25.0, 50.0)]),
    ];
    let (w, warn) = build(features.clone());
    assert!(warn.is_empty());
    let s = w.stats();
    assert_eq!(s.obstacles, 4 + 4 + 4 + 1);
    assert_eq!((s.buildings, s.walls, s.rings, s.holes), (2, 1, 3, 1));
    assert_eq!(s.min_segment_m, 10.0);
    assert_eq!(s.max_segment_m, 30.0);
    assert!((s.mean_segment_m - (40.0 + 120.0 + 40.0 + 25.0) / 13.0).abs() < 1e-12);
    assert_eq!(
        s.bounds,
        Bounds {
            min: v(0.0, 0.0),
            max: v(50.0, 50.0)
        }
    );
    assert_eq!(w.bounds(), s.bounds);
    assert_eq!((s.inside_corners, s.outside_corners), (4, 4 + 4 + 2));

    let (w, _) = World::build(
        features,
        &BuildOptions {
            max_segment_m: Some(7.0),
        },
    )
    .unwrap();
    let s = w.stats();
    // 10 -> 2 parts, 30 -> 5 parts, 25 -> 4 parts.
    assert_eq!(s.obstacles, 4 * 2 + 4 * 5 + 4 * 2 + 4);
    assert!(s.max_segment_m <= 7.0 + 1e-12);
    assert!((s.min_segment_m - 5.0).abs() < 1e-12);
    // Split vertices are straight: neither inside nor outside, so the corner counts stand.
    assert_eq!((s.inside_corners, s.outside_corners), (4, 10));
    assert!(
        close_deg(w.obstacles()[0].voronoi_b, 180.0),
        "mid-wall normal points south"
    );
    // Bad option.
    let e = World::build(
        vec![poly(0, vec![square(0.0, 0.0, 10.0)])],
        &BuildOptions {
            max_segment_m: Some(0.0),
        },
    )
    .unwrap_err();
    assert_eq!(e.feature, None);
}

#[test]
fn validation_errors_name_the_feature() {
    let ok = || poly(0, vec![square(100.0, 100.0, 10.0)]);
    // NaN.
    let e = build_err(vec![
        ok(),
        poly(1, vec![vec![(0.0, 0.0), (f64::NAN, 1.0), (1.0, 1.0)]]),
    ]);
    assert_eq!((e.feature, e.ring), (Some(1), Some(0)));
    assert!(e.problem.contains("non-finite"), "{e}");
    let e = build_err(vec![line(3, vec![(0.0, 0.0), (f64::INFINITY, 1.0)])]);
    assert_eq!(e.feature, Some(3));
    // Fewer than 3 distinct points (the duplicates and the closing point are dropped).
    let e = build_err(vec![
        ok(),
        poly(
            1,
            vec![vec![(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (0.0, 0.0)]],
        ),
    ]);
    assert_eq!(e.feature, Some(1));
    assert!(e.problem.contains("fewer than 3"), "{e}");
    assert!(e.to_string().starts_with("feature 1, ring 0: "), "{e}");
    // Line with one distinct point.
    let e = build_err(vec![line(2, vec![(0.0, 0.0), (0.0, 0.0)])]);
    assert_eq!(e.feature, Some(2));
    assert!(e.problem.contains("fewer than 2"), "{e}");
    // Zero-length edge.
    let e = build_err(vec![
        ok(),
        poly(
            1,
            vec![vec![
                (0.0, 0.0),
                (10.0, 0.0),
                (10.0, 0.0004),
                (10.0, 10.0),
                (0.0, 10.0),
            ]],
        ),
    ]);
    assert_eq!(e.feature, Some(1));
    assert!(e.problem.contains("zero-length edge"), "{e}");
    // Bow-tie.
    let e = build_err(vec![
        ok(),
        ok(),
        poly(
            2,
            vec![vec![(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)]],
        ),
    ]);
    assert_eq!((e.feature, e.ring), (Some(2), Some(0)));
    assert_eq!(
        e.to_string(),
        "feature 2, ring 0: self-intersecting ring (edges 0 and 2 cross at east 5.0, north 5.0)"
    );
    // A spike folding back onto itself.
    let e = build_err(vec![poly(
        0,
        vec![vec![
            (0.0, 0.0),
            (10.0, 0.0),
            (20.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
        ]],
    )]);
    assert!(e.problem.contains("self-intersecting"), "{e}");
    // Collinear "ring".
    let e = build_err(vec![poly(
        0,
        vec![vec![(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)]],
    )]);
    assert_eq!(e.feature, Some(0));
    // A ring touching itself at a vertex.
    let e = build_err(vec![poly(
        4,
        vec![vec![
            (0.0, 0.0),
            (10.0, 0.0),
            (5.0, 5.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (5.0, 5.0),
        ]],
    )]);
    assert_eq!(e.feature, Some(4));
    assert!(e.problem.contains("self-intersecting"), "{e}");
    // Hole outside its outer ring.
    let e = build_err(vec![poly(
        5,
        vec![square(0.0, 0.0, 10.0), square(20.0, 0.0, 5.0)],
    )]);
    assert_eq!((e.feature, e.ring), (Some(5), Some(1)));
    assert!(e.problem.contains("not inside"), "{e}");
    // Hole crossing its outer ring.
    let e = build_err(vec![poly(
        5,
        vec![square(0.0, 0.0, 10.0), square(5.0, 5.0, 10.0)],
    )]);
    assert_eq!((e.feature, e.ring), (Some(5), Some(1)));
    // Multipolygon part is named.
    let mut f = poly(6, vec![vec![(0.0, 0.0), (1.0, 0.0)]]);
    f.part = 2;
    let e = build_err(vec![f]);
    assert_eq!(
        e.to_string(),
        "feature 6, part 2, ring 0: ring has fewer than 3 distinct points (2)"
    );
    // Empty map.
    let e = build_err(vec![]);
    assert_eq!(e.feature, None);
    assert!(e.to_string().contains("empty map"), "{e}");
    // Polygon with no rings.
    let e = build_err(vec![poly(0, vec![])]);
    assert_eq!(e.feature, Some(0));
    // Wall folding back.
    let e = build_err(vec![line(1, vec![(0.0, 0.0), (10.0, 0.0), (5.0, 0.0)])]);
    assert_eq!(e.feature, Some(1));
}

#[test]
fn overlapping_buildings_warn_touching_ones_do_not() {
    let (_, warn) = build(vec![
        poly(0, vec![square(0.0, 0.0, 10.0)]),
        poly(1, vec![square(10.0, 0.0, 10.0)]), // shares a wall with 0
        poly(2, vec![square(15.0, 5.0, 10.0)]), // overlaps 1
        poly(3, vec![square(100.0, 0.0, 10.0)]),
    ]);
    assert_eq!(warn.len(), 1, "{warn:?}");
    assert_eq!(warn[0].feature, Some(1));
    assert!(warn[0].message.contains("feature 1") && warn[0].message.contains("feature 2"));
    assert!(warn[0]
        .to_string()
        .starts_with("feature 1: buildings overlap"));
    // One building wholly inside another also warns.
    let (_, warn) = build(vec![
        poly(0, vec![square(0.0, 0.0, 30.0)]),
        poly(1, vec![square(10.0, 10.0, 5.0)]),
    ]);
    assert_eq!(warn.len(), 1);
    // ... but not inside its courtyard.
    let (_, warn) = build(vec![
        poly(0, vec![square(0.0, 0.0, 30.0), square(5.0, 5.0, 20.0)]),
        poly(1, vec![square(10.0, 10.0, 5.0)]),
    ]);
    assert!(warn.is_empty(), "{warn:?}");
}

/// A small deterministic LCG in [0, 1).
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

fn random_city(rng: &mut Lcg) -> World {
    let mut features = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            let (e, n) = (
                i as f64 * 40.0 + rng.next() * 10.0,
                j as f64 * 40.0 + rng.next() * 10.0,
            );
            let s = 5.0 + rng.next() * 20.0;
            let idx = features.len();
            if (i + j) % 7 == 3 {
                features.push(line(
                    idx,
                    vec![(e, n), (e + s, n + rng.next() * 5.0), (e + s, n + s)],
                ));
            } else {
                features.push(poly(idx, vec![square(e, n, s)]));
            }
        }
    }
    World::build(
        features,
        &BuildOptions {
            max_segment_m: Some(8.0),
        },
    )
    .unwrap()
    .0
}

#[test]
fn spatial_index_agrees_with_brute_force() {
    let mut rng = Lcg(12345);
    let w = random_city(&mut rng);
    let obs = w.obstacles();
    for k in 0..3000 {
        // Anywhere about the city, on wall end points (shared by two walls: a tie at 0), far
        // from every wall.
        let p = match k % 6 {
            0 => obs[k % obs.len()].a,
            1 => obs[k % obs.len()].b,
            2 => v(
                250.0 + 5e4 * (k as f64).cos(),
                250.0 + 5e4 * (k as f64).sin(),
            ),
            _ => v(rng.next() * 560.0 - 40.0, rng.next() * 560.0 - 40.0),
        };
        // nearest_wall: the least distance, the lowest id on ties
        let mut best = (0usize, f64::INFINITY);
        for (i, o) in obs.iter().enumerate() {
            let d = point_segment_distance(p, o.a, o.b);
            if d < best.1 {
                best = (i, d);
            }
        }
        let (id, d) = w.nearest_wall(p).unwrap();
        assert_eq!((id.0 as usize, d), best, "at {p:?}");
        // candidates_within is a superset of the exact-within set, without repeats.
        let r = rng.next() * 60.0;
        let mut cands: Vec<u32> = w.candidates_within(p, r).map(|(id, _)| id.0).collect();
        let n = cands.len();
        cands.sort_unstable();
        cands.dedup();
        assert_eq!(cands.len(), n);
        for (i, o) in obs.iter().enumerate() {
            if point_segment_distance(p, o.a, o.b) <= r {
                assert!(
                    cands.binary_search(&(i as u32)).is_ok(),
                    "missing {i} at {p:?} r {r}"
                );
            }
        }
        for (id, o) in w.candidates_within(p, r) {
            assert_eq!(&o, w.obstacle(id));
        }
        // closest_wall_to_segment
        let q = p + v(rng.next() * 40.0 - 20.0, rng.next() * 40.0 - 20.0);
        let max = rng.next() * 10.0;
        let mut brute: Option<(ObstacleId, f64)> = None;
        for (i, o) in obs.iter().enumerate() {
            let d = segment_segment_distance(p, q, o.a, o.b);
            if d <= max && brute.is_none_or(|(_, bd)| d < bd) {
                brute = Some((ObstacleId(i as u32), d));
            }
        }
        assert_eq!(
            w.closest_wall_to_segment(p, q, max),
            brute,
            "{p:?}-{q:?} within {max}"
        );
    }
}

#[test]
fn many_vertex_ring_validates_quickly() {
    let n = 20_000;
    let ring: Vec<Vec2> = (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            v(1000.0 * t.sin(), 1000.0 * t.cos())
        })
        .collect();
    let start = std::time::Instant::now();
    let (w, _) = World::build(
        vec![MapFeature {
            index: 0,
            part: 0,
            geometry: MapGeometry::Polygon(vec![ring]),
        }],
        &BuildOptions::default(),
    )
    .unwrap();
    assert_eq!(w.obstacles().len(), n);
    assert!(start.elapsed().as_secs_f64() < 20.0);
    // Voronoi vectors of a circle point radially outward.
    let o = w.obstacles()[0];
    assert!(close_deg(o.voronoi_a, 0.0), "{}", o.voronoi_a.degrees());
}

/// The polygons of the OGC validity tests: a 30 m square shell and holes, local metres.
/// Every verdict below was confirmed once, offline, with shapely 2.2.0 (GEOS 3.14.1)
/// `Polygon(shell, holes).is_valid` / `explain_validity` (the reason GEOS gives is in each
/// comment); the tests themselves need no Python.
fn ogc_shell() -> Vec<(f64, f64)> {
    square(0.0, 0.0, 30.0)
}

/// Rings as (east, north) pairs, outer first.
type Rings = Vec<Vec<(f64, f64)>>;

fn ogc_valid() -> Vec<(&'static str, Rings)> {
    let s = ogc_shell;
    vec![
        // Valid Geometry (all of these).
        (
            "hole vertex on a shell vertex",
            vec![s(), vec![(0.0, 0.0), (10.0, 5.0), (5.0, 10.0)]],
        ),
        (
            "hole vertex on a shell edge",
            vec![
                s(),
                vec![(15.0, 0.0), (20.0, 5.0), (15.0, 10.0), (10.0, 5.0)],
            ],
        ),
        (
            "two holes vertex on vertex",
            vec![
                s(),
                vec![(5.0, 15.0), (10.0, 10.0), (15.0, 15.0), (10.0, 20.0)],
                vec![(15.0, 15.0), (20.0, 10.0), (25.0, 15.0), (20.0, 20.0)],
            ],
        ),
        (
            "hole vertex on another hole's edge",
            vec![
                s(),
                square(5.0, 5.0, 10.0),
                vec![(15.0, 10.0), (20.0, 5.0), (20.0, 15.0)],
            ],
        ),
        (
            "a tree of touches: shell-hole-hole, shell-hole",
            vec![
                s(),
                vec![(15.0, 0.0), (20.0, 5.0), (15.0, 10.0), (10.0, 5.0)],
                vec![(15.0, 10.0), (20.0, 15.0), (15.0, 20.0), (10.0, 15.0)],
                vec![(0.0, 25.0), (5.0, 22.0), (5.0, 28.0)],
            ],
        ),
        (
            "two holes and the shell at one corner",
            vec![
                s(),
                vec![(0.0, 0.0), (10.0, 2.0), (10.0, 8.0)],
                vec![(0.0, 0.0), (2.0, 10.0), (8.0, 10.0)],
            ],
        ),
        (
            "three holes at one point",
            vec![
                s(),
                vec![(15.0, 15.0), (25.0, 12.0), (25.0, 18.0)],
                vec![(15.0, 15.0), (10.0, 25.0), (5.0, 20.0)],
                vec![(15.0, 15.0), (5.0, 10.0), (10.0, 5.0)],
            ],
        ),
    ]
}

/// (name, rings, the ring named in the error, words the error must contain).
type Invalid = (&'static str, Rings, usize, &'static str);

fn ogc_invalid() -> Vec<Invalid> {
    let s = ogc_shell;
    vec![
        // Interior is disconnected [30 15]
        (
            "a hole touching the shell at two points",
            vec![
                s(),
                vec![(0.0, 15.0), (15.0, 5.0), (30.0, 15.0), (15.0, 25.0)],
            ],
            1,
            "ring 1 and ring 0 touch at 2 points",
        ),
        // Interior is disconnected [15 20]
        (
            "a hole touching the shell at two shell vertices",
            vec![
                vec![
                    (0.0, 0.0),
                    (30.0, 0.0),
                    (30.0, 30.0),
                    (15.0, 20.0),
                    (0.0, 30.0),
                ],
                vec![(15.0, 20.0), (20.0, 10.0), (30.0, 0.0), (10.0, 10.0)],
            ],
            1,
            "touch at 2 points",
        ),
        // Interior is disconnected [15 15]
        (
            "a chain shell-hole-hole-shell",
            vec![
                s(),
                vec![(0.0, 15.0), (8.0, 10.0), (15.0, 15.0), (8.0, 20.0)],
                vec![(15.0, 15.0), (22.0, 10.0), (30.0, 15.0), (22.0, 20.0)],
            ],
            2,
            "rings 0, 1, 2 touch one another in a closed chain",
        ),
        // Interior is disconnected [15 15]
        (
            "a ring of four holes",
            vec![
                s(),
                square(5.0, 10.0, 5.0),
                square(10.0, 15.0, 5.0),
                square(15.0, 10.0, 5.0),
                square(10.0, 5.0, 5.0),
            ],
            4,
            "rings 1, 2, 3, 4 touch one another in a closed chain",
        ),
        // Self-intersection [0 20]
        (
            "a hole sharing a piece of the shell's wall",
            vec![s(), square(0.0, 10.0, 10.0)],
            1,
            "share a piece of wall",
        ),
        // Self-intersection [15 15]
        (
            "two holes sharing an edge",
            vec![s(), square(5.0, 5.0, 10.0), square(15.0, 5.0, 10.0)],
            2,
            "share a piece of wall",
        ),
        // Self-intersection [15 12]
        (
            "two holes sharing part of an edge",
            vec![
                s(),
                square(5.0, 5.0, 10.0),
                vec![(15.0, 8.0), (25.0, 8.0), (25.0, 12.0), (15.0, 12.0)],
            ],
            2,
            "share a piece of wall",
        ),
        // Self-intersection [5 10]
        (
            "a hole crossing the shell",
            vec![square(0.0, 0.0, 10.0), square(5.0, 5.0, 10.0)],
            1,
            "cross",
        ),
        // Self-intersection [10 15]
        (
            "two holes crossing",
            vec![s(), square(5.0, 5.0, 10.0), square(10.0, 10.0, 10.0)],
            2,
            "cross",
        ),
        // Self-intersection [30 30]
        (
            "a hole crossing the shell through vertices only",
            vec![
                s(),
                vec![(20.0, 20.0), (30.0, 30.0), (35.0, 25.0), (30.0, 20.0)],
            ],
            1,
            "ring 1 and ring 0 cross at east 30.0, north 30.0",
        ),
        // Hole lies outside shell [30 15]
        (
            "a hole outside the shell touching it",
            vec![s(), vec![(30.0, 15.0), (40.0, 10.0), (40.0, 20.0)]],
            1,
            "not inside the outer ring",
        ),
        // Holes are nested [5 5]
        (
            "a hole inside another, touching it",
            vec![
                s(),
                square(5.0, 5.0, 20.0),
                vec![(5.0, 5.0), (15.0, 10.0), (10.0, 15.0)],
            ],
            2,
            "inside another hole (ring 1)",
        ),
        // Holes are nested [10 10]
        (
            "a hole inside another",
            vec![s(), square(5.0, 5.0, 20.0), square(10.0, 10.0, 5.0)],
            2,
            "inside another hole (ring 1)",
        ),
        // Ring Self-intersection [5 5]
        (
            "a shell touching itself",
            vec![vec![
                (0.0, 0.0),
                (10.0, 0.0),
                (5.0, 5.0),
                (10.0, 10.0),
                (0.0, 10.0),
                (5.0, 5.0),
            ]],
            0,
            "self-intersecting ring",
        ),
        // Ring Self-intersection [15 10]
        (
            "a hole touching itself",
            vec![
                s(),
                vec![
                    (10.0, 5.0),
                    (15.0, 10.0),
                    (20.0, 5.0),
                    (20.0, 15.0),
                    (15.0, 10.0),
                    (10.0, 15.0),
                ],
            ],
            1,
            "self-intersecting ring",
        ),
    ]
}

#[test]
fn rings_touching_at_single_points_are_valid_as_in_ogc() {
    for (name, rings) in ogc_valid() {
        // Any ring order and orientation.
        let mut reversed = rings.clone();
        reversed[1..].reverse();
        for r in reversed.iter_mut().step_by(2) {
            r.reverse();
        }
        for rings in [rings.clone(), reversed] {
            let holes = rings.len() - 1;
            let (w, warn) = World::build(vec![poly(0, rings)], &BuildOptions::default())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(warn.is_empty(), "{name}: {warn:?}");
            assert_eq!(w.stats().holes, holes, "{name}");
        }
    }
}

#[test]
fn rings_that_ogc_rejects_stay_rejected() {
    for (name, rings, ring, words) in ogc_invalid() {
        let e = World::build(vec![poly(3, rings)], &BuildOptions::default()).expect_err(name);
        assert_eq!((e.feature, e.ring), (Some(3), Some(ring)), "{name}: {e}");
        assert!(e.problem.contains(words), "{name}: {e}");
    }
}

#[test]
fn a_hole_touching_the_shell_builds_walls_voronoi_corners_and_contains() {
    // A diamond courtyard touching the south wall at (15, 0), a point inside the shell's edge.
    let diamond = vec![(15.0, 0.0), (20.0, 5.0), (15.0, 10.0), (10.0, 5.0)];
    let (w, _) = build(vec![poly(2, vec![square(0.0, 0.0, 30.0), diamond])]);
    let o = w.obstacles();
    assert_eq!(o.len(), 8);
    // The shell's walls are as without the hole: diagonal outward at the corners.
    check_square_voronoi(&w, 0..4, v(15.0, 15.0), false);
    // The courtyard's walls: the touch vertex's Voronoi vector points into the courtyard.
    let touch = o[4..].iter().find(|o| o.a == v(15.0, 0.0)).unwrap();
    assert!(
        close_deg(touch.voronoi_a, 0.0),
        "{}",
        touch.voronoi_a.degrees()
    );
    for o in &o[4..] {
        for (p, h) in [(o.a, o.voronoi_a), (o.b, o.voronoi_b)] {
            assert!(
                h.separation(Heading::bearing(p, v(15.0, 5.0))) < 1e-9,
                "{p:?}"
            );
        }
    }
    // 90 deg of courtyard at each diamond vertex: 4 inside corners; the shell's 4 outside.
    let s = w.stats();
    assert_eq!((s.inside_corners, s.outside_corners), (4, 4));
    // The building is on both sides of the touch point, the courtyard above it.
    assert_eq!(w.contains(v(14.0, 0.5)), Some(2));
    assert_eq!(w.contains(v(16.0, 0.5)), Some(2));
    assert_eq!(w.contains(v(15.0, 1.0)), None);
    assert_eq!(w.contains(v(15.0, 5.0)), None);
    assert_eq!(w.contains(v(15.0, -1.0)), None);
    // Two walls meet at the touch point: the shell's south wall and the courtyard's corner.
    let (id, d) = w.nearest_wall(v(15.0, 0.0)).unwrap();
    assert_eq!((id, d), (ObstacleId(0), 0.0));
    let near: Vec<u32> = w
        .candidates_within(v(15.0, 0.0), 0.1)
        .map(|(id, _)| id.0)
        .collect();
    assert!(
        near.contains(&0) && near.iter().filter(|&&i| i >= 4).count() == 2,
        "{near:?}"
    );
}

#[test]
fn many_touching_holes_validate_quickly() {
    // 10 000 diamond courtyards in 100 columns, each column a chain of diamonds touching
    // vertex to vertex and, at its foot, the south wall (a tree of touches), in a shell of
    // 20 000 vertices. (GEOS agrees: valid; and "Interior is disconnected" once a chain also
    // touches the north wall.)
    let (cols, rows) = (100, 100);
    let size = 10.0;
    let (we, wn) = (cols as f64 * size, rows as f64 * size + 5.0);
    let mut shell = Vec::new();
    for k in 0..5000 {
        shell.push(v(we * k as f64 / 5000.0, 0.0));
    }
    for k in 0..5000 {
        shell.push(v(we, wn * k as f64 / 5000.0));
    }
    for k in 0..5000 {
        shell.push(v(we - we * k as f64 / 5000.0, wn));
    }
    for k in 0..5000 {
        shell.push(v(0.0, wn - wn * k as f64 / 5000.0));
    }
    let mut rings = vec![shell];
    for i in 0..cols {
        for j in 0..rows {
            let (e, n) = (i as f64 * size + size / 2.0, j as f64 * size);
            rings.push(vec![
                v(e, n),
                v(e + 3.0, n + size / 2.0),
                v(e, n + size),
                v(e - 3.0, n + size / 2.0),
            ]);
        }
    }
    let start = std::time::Instant::now();
    let (w, _) = World::build(
        vec![MapFeature {
            index: 0,
            part: 0,
            geometry: MapGeometry::Polygon(rings.clone()),
        }],
        &BuildOptions::default(),
    )
    .unwrap();
    assert_eq!(w.stats().holes, cols * rows);
    assert!(
        start.elapsed().as_secs_f64() < 20.0,
        "{:?}",
        start.elapsed()
    );
    // The same chains reaching the north wall too cut the interior: rejected.
    let last = rings.len() - 1;
    rings[last][2] = v(rings[last][2].east, wn);
    let e = World::build(
        vec![MapFeature {
            index: 0,
            part: 0,
            geometry: MapGeometry::Polygon(rings),
        }],
        &BuildOptions::default(),
    )
    .unwrap_err();
    assert!(e.problem.contains("closed chain"), "{e}");
}

#[test]
fn a_building_with_a_long_row_of_courtyards_is_checked_without_quadratic_work() {
    // Holes in a row inside one long outer ring: every hole's inside test once looked at every
    // other hole on its row (6 x 10^4 holes: 34 s); now each looks at the outer ring's own
    // edges (0.7 s in release, measured on this machine).
    let n = 10_000;
    let sq = |x: f64| {
        vec![
            Vec2::new(x, 1.0),
            Vec2::new(x + 1.0, 1.0),
            Vec2::new(x + 1.0, 2.0),
            Vec2::new(x, 2.0),
        ]
    };
    let w = n as f64 * 2.0 + 2.0;
    let mut rings = vec![vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(w, 0.0),
        Vec2::new(w, 3.0),
        Vec2::new(0.0, 3.0),
    ]];
    rings.extend((0..n).map(|k| sq(1.0 + 2.0 * k as f64)));
    let (world, _) = World::build(
        vec![MapFeature {
            index: 0,
            part: 0,
            geometry: MapGeometry::Polygon(rings),
        }],
        &BuildOptions::default(),
    )
    .unwrap();
    assert_eq!(world.stats().holes, n);
    // A hole inside a hole is still found.
    let mut nested = vec![vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(20.0, 0.0),
        Vec2::new(20.0, 20.0),
        Vec2::new(0.0, 20.0),
    ]];
    nested.push(vec![
        Vec2::new(2.0, 2.0),
        Vec2::new(18.0, 2.0),
        Vec2::new(18.0, 18.0),
        Vec2::new(2.0, 18.0),
    ]);
    nested.push(vec![
        Vec2::new(5.0, 5.0),
        Vec2::new(8.0, 5.0),
        Vec2::new(8.0, 8.0),
        Vec2::new(5.0, 8.0),
    ]);
    let e = World::build(
        vec![MapFeature {
            index: 0,
            part: 0,
            geometry: MapGeometry::Polygon(nested),
        }],
        &BuildOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("hole lies inside another hole"), "{e}");
}

#[test]
fn check_refuses_and_warns_as_build_does() {
    let overlapping = vec![
        poly(0, vec![square(0.0, 0.0, 10.0)]),
        poly(1, vec![square(5.0, 5.0, 10.0)]),
        line(2, vec![(50.0, 0.0), (60.0, 0.0)]),
    ];
    let warnings = World::check(&overlapping, &BuildOptions::default()).unwrap();
    assert_eq!(warnings.len(), 1);
    assert_eq!(warnings, build(overlapping).1);
    let invalid = vec![
        poly(0, vec![square(0.0, 0.0, 10.0)]),
        poly(1, vec![vec![(0.0, 0.0), (10.0, 0.0), (0.0, 0.0)]]),
    ];
    let e = World::check(&invalid, &BuildOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("feature 1, ring 0: "), "{e}");
    assert_eq!(e, build_err(invalid));
    assert!(World::check(&[], &BuildOptions::default()).is_err());
}
