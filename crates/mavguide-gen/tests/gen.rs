//! Generated cities: determinism, the thesis's statistics, streets, margins, the courtyard.

use mavguide_core::geometry::ray_segment_hit;
use mavguide_core::Heading;
use mavguide_gen::{generate, generate_city, GenError, Preset, Shape, Side};
use mavguide_maps::write::to_geojson_local;
use mavguide_maps::{parse_geojson, MapOptions};
use mavguide_world::narrowest_passage;
use mavguide_world::{BuildOptions, World};

/// (obstacles, min, mean, max) from the thesis, section 5.1.
fn thesis_targets(p: Preset) -> (f64, f64, f64, f64) {
    match p {
        Preset::ThesisEnv1 => (222.0, 2.8, 13.5, 26.7),
        Preset::ThesisEnv2 => (229.0, 1.9, 15.1, 42.4),
        Preset::HarvardLike => (1283.0, 2.0, 27.0, 90.0),
    }
}

fn build(features: Vec<mavguide_world::MapFeature>) -> World {
    let (world, warnings) = World::build(features, &BuildOptions::default()).expect("valid map");
    assert!(warnings.is_empty(), "warnings: {warnings:?}");
    world
}

fn within(x: f64, target: f64, what: &str) {
    assert!(
        (x - target).abs() <= 0.1 * target,
        "{what}: {x:.3} is not within 10 % of {target}"
    );
}

#[test]
fn same_seed_same_city_and_bytes_different_seed_different_city() {
    for preset in Preset::ALL {
        let p = preset.params();
        let a = generate_city(&p, 7).unwrap();
        let b = generate_city(&p, 7).unwrap();
        assert_eq!(a, b);
        let ga = to_geojson_local(
            &a.features,
            Some(&mavguide_maps::write::MapInfo::generated(a.seed, a.area)),
        );
        let gb = to_geojson_local(
            &b.features,
            Some(&mavguide_maps::write::MapInfo::generated(b.seed, b.area)),
        );
        assert_eq!(ga.as_bytes(), gb.as_bytes());
        let c = generate(&p, 8).unwrap();
        assert_ne!(a.features, c, "{preset}: seeds 7 and 8 gave the same city");
    }
}

#[test]
fn presets_match_the_thesis_statistics() {
    for preset in Preset::ALL {
        let (n, min, mean, max) = thesis_targets(preset);
        for seed in 1..=3 {
            let s = build(generate(&preset.params(), seed).unwrap()).stats();
            let what = |m: &str| format!("{preset} seed {seed} {m}");
            within(s.obstacles as f64, n, &what("obstacles"));
            within(s.min_segment_m, min, &what("min segment"));
            within(s.mean_segment_m, mean, &what("mean segment"));
            within(s.max_segment_m, max, &what("max segment"));
        }
    }
}

#[test]
fn streets_are_at_least_the_street_width_measured() {
    for preset in Preset::ALL {
        let p = preset.params();
        for seed in 1..=3 {
            let world = build(generate(&p, seed).unwrap());
            let r = narrowest_passage(&world).expect("several buildings");
            assert!(
                r.narrowest_m >= p.street_width_m,
                "{preset} seed {seed}: {r:?}"
            );
            assert!(r.between.0 < r.between.1);
            assert!((r.at.0.distance(r.at.1) - r.narrowest_m).abs() < 1e-9);
        }
    }
}

#[test]
fn a_clear_border_inside_the_area() {
    for preset in Preset::ALL {
        let p = preset.params();
        let city = generate_city(&p, 1).unwrap();
        let [w, s, e, n] = city.area;
        let city_area = city.area;
        assert_eq!((e - w, n - s), p.area_m);
        let b = build(city.features).bounds();
        let border = (b.min.east - w)
            .min(b.min.north - s)
            .min(e - b.max.east)
            .min(n - b.max.north);
        assert!(border >= 15.0, "{preset}: border {border:.2} m");
        // The city spreads over the area: no more than a block of empty space at any edge.
        assert!(
            border <= p.margin_m + p.block_size_m.1,
            "{preset}: {border}"
        );
        // The written map declares the area, and reading it back gives it.
        let info = mavguide_maps::write::MapInfo::generated(1, city_area);
        let text = to_geojson_local(&generate_city(&p, 1).unwrap().features, Some(&info));
        let read = mavguide_maps::parse_geojson(&text, &Default::default()).unwrap();
        let a = read.area.expect("declared area");
        assert_eq!(
            [a.min.east, a.min.north, a.max.east, a.max.north],
            [w, s, e, n]
        );
    }
}

#[test]
fn env2_has_a_three_sided_courtyard_open_to_the_east() {
    let p = Preset::ThesisEnv2.params();
    for seed in 1..=3 {
        let city = generate_city(&p, seed).unwrap();
        let (feature, courtyard, mouth) = city
            .buildings
            .iter()
            .find_map(|b| match b.shape {
                Shape::U {
                    open: Side::East,
                    courtyard,
                    mouth_m,
                    ..
                } if courtyard.east < 200.0 && courtyard.north < 200.0 => {
                    Some((b.feature, courtyard, mouth_m))
                }
                _ => None,
            })
            .expect("a U open to the east in the lower left");
        assert!(mouth >= p.street_width_m, "mouth {mouth} m");
        let world = build(city.features);
        assert_eq!(
            world.contains(courtyard),
            None,
            "the courtyard is free space"
        );
        // The first wall met looking west, south and north is the U's; looking east (through
        // the mouth) no wall of the U is met.
        let first_hit = |deg: f64| {
            let psi = Heading::from_degrees(deg);
            world
                .candidates_within(courtyard, 400.0)
                .filter_map(|(id, o)| {
                    ray_segment_hit(o.a, o.b, courtyard, psi)
                        .map(|t| (t, world.obstacle_feature(id)))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
        };
        for deg in [-90.0, 180.0, 0.0] {
            let (t, f) = first_hit(deg).expect("a wall");
            assert_eq!(f, feature, "seed {seed}: heading {deg}");
            assert!(t >= p.street_width_m / 2.0, "a roomy courtyard: {t} m");
        }
        let psi = Heading::from_degrees(90.0);
        assert!(world
            .candidates_within(courtyard, 400.0)
            .filter(|(id, _)| world.obstacle_feature(*id) == feature)
            .all(|(_, o)| ray_segment_hit(o.a, o.b, courtyard, psi).is_none()));
    }
}

#[test]
fn presets_have_the_expected_building_shapes() {
    let city = generate_city(&Preset::HarvardLike.params(), 1).unwrap();
    let has = |f: fn(&Shape) -> bool| city.buildings.iter().any(|b| f(&b.shape));
    assert!(has(|s| matches!(s, Shape::Ring)));
    assert!(has(|s| matches!(s, Shape::L)));
    assert!(has(|s| matches!(s, Shape::U { .. })));
    assert!(has(|s| matches!(s, Shape::Rectangle)));
    assert!(city.buildings.iter().any(|b| b.rotation_deg != 0.0));
    let world = build(city.features);
    assert!(world.stats().holes > 0);
}

#[test]
fn geojson_round_trip_of_a_generated_city() {
    let city = generate_city(&Preset::ThesisEnv2.params(), 3).unwrap();
    let text = to_geojson_local(
        &city.features,
        Some(&mavguide_maps::write::MapInfo::generated(
            city.seed, city.area,
        )),
    );
    let loaded = parse_geojson(&text, &MapOptions::default()).unwrap();
    assert!(loaded.warnings.is_empty());
    let direct = build(city.features).stats();
    let read = loaded.world.stats();
    assert_eq!(read.obstacles, direct.obstacles);
    assert_eq!(read.holes, direct.holes);
    assert!((read.mean_segment_m - direct.mean_segment_m).abs() < 1e-3);
    assert!((read.min_segment_m - direct.min_segment_m).abs() < 2e-3);
}

#[test]
fn harvard_like_is_quick() {
    let t = std::time::Instant::now();
    let world = build(generate(&Preset::HarvardLike.params(), 1).unwrap());
    narrowest_passage(&world).unwrap();
    assert!(t.elapsed().as_secs_f64() < 5.0, "{:?}", t.elapsed());
}

#[test]
fn preset_names_and_bad_parameters() {
    for p in Preset::ALL {
        assert_eq!(p.name().parse::<Preset>().unwrap(), p);
        assert_eq!(p.to_string(), p.name());
    }
    assert_eq!("THESIS-ENV2".parse::<Preset>().unwrap(), Preset::ThesisEnv2);
    assert!(matches!(
        "paris".parse::<Preset>(),
        Err(GenError::UnknownPreset(_))
    ));
    let mut p = Preset::ThesisEnv1.params();
    p.segment_length_m = (10.0, 5.0, 20.0);
    assert!(matches!(generate(&p, 1), Err(GenError::InvalidParams(_))));
    let mut p = Preset::ThesisEnv1.params();
    p.area_m = (50.0, 50.0);
    assert!(matches!(generate(&p, 1), Err(GenError::InvalidParams(_))));
    let mut p = Preset::ThesisEnv1.params();
    p.street_width_m = f64::NAN;
    assert!(generate(&p, 1).is_err());
}

#[test]
fn custom_wide_streets_are_respected() {
    let mut p = Preset::ThesisEnv1.params();
    p.street_width_m = 30.0;
    p.obstacles = 150;
    let world = build(generate(&p, 5).unwrap());
    assert!(narrowest_passage(&world).unwrap().narrowest_m >= 30.0);
    assert_eq!(world.stats().obstacles, 150);
}

#[test]
fn a_scaled_city_keeps_its_density() {
    let p = Preset::ThesisEnv1.params();
    let big = p.clone().scaled_to(4 * p.obstacles);
    assert_eq!(big.obstacles, 4 * p.obstacles);
    assert_eq!(big.area_m, (2.0 * p.area_m.0, 2.0 * p.area_m.1));
    assert_eq!(big.origin_m, p.origin_m);
    let city = generate_city(&big, 1).unwrap();
    let walls = build(city.features).stats().obstacles as f64;
    within(walls, 4.0 * p.obstacles as f64, "walls of the scaled city");
}
