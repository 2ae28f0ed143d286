use mavguide_core::Vec2;
use mavguide_maps::{load_map, parse_geojson, Frame, GeoJsonError, MapFileError, MapOptions};
use std::path::PathBuf;

fn write(name: &str, text: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const LOCAL: &str = r#"{
  "type": "FeatureCollection",
  "frame": "local",
  "features": [
    { "type": "Feature", "properties": {},
      "geometry": { "type": "Polygon", "coordinates": [
        [[0,0],[30,0],[30,30],[0,30],[0,0]],
        [[10,10],[10,20],[20,20],[20,10],[10,10]] ] } },
    { "type": "Feature", "properties": {},
      "geometry": { "type": "MultiPolygon", "coordinates": [
        [[[50,0],[60,0],[60,10],[50,10]]],
        [[[70,0],[80,0],[80,10],[70,10]]] ] } },
    { "type": "Feature", "properties": {},
      "geometry": { "type": "LineString", "coordinates": [[0,50],[40,50],[40,60]] } },
    { "type": "Feature", "properties": {},
      "geometry": { "type": "Point", "coordinates": [5,5] } },
    { "type": "Feature", "properties": {}, "geometry": null }
  ]
}"#;

#[test]
fn local_frame_file() {
    let path = write("local.geojson", LOCAL);
    let m = load_map(&path, &MapOptions::default()).unwrap();
    assert_eq!(m.frame, Frame::Local);
    assert_eq!(m.skipped_geometries, 1);
    let s = m.world.stats();
    assert_eq!((s.buildings, s.walls, s.rings, s.holes), (3, 1, 4, 1));
    assert_eq!(s.obstacles, 8 + 4 + 4 + 2);
    // Feature indices come from the file.
    let w = &m.world;
    assert_eq!(w.contains(Vec2::new(5.0, 5.0)), Some(0));
    assert_eq!(w.contains(Vec2::new(15.0, 15.0)), None);
    assert_eq!(w.contains(Vec2::new(75.0, 5.0)), Some(1));
    let last = mavguide_core::ObstacleId(s.obstacles as u32 - 1);
    assert_eq!(w.obstacle_feature(last), 2);
    assert_eq!(w.obstacle(last).b, Vec2::new(40.0, 60.0));
    // One warning for the point, one for the null geometry.
    assert_eq!(m.warnings.len(), 2, "{:?}", m.warnings);
    assert!(m.warnings.iter().any(|w| w.feature.is_none()
        && w.message.contains("skipped 1 geometry")
        && w.message.contains("Point")));
    assert!(m.warnings.iter().any(|w| w.feature == Some(4)));
}

#[test]
fn max_segment_is_passed_on() {
    let m = parse_geojson(
        LOCAL,
        &MapOptions {
            origin: None,
            max_segment_m: Some(5.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(m.world.stats().max_segment_m <= 5.0 + 1e-9);
}

#[test]
fn wgs84_file_is_projected_about_its_centre_or_the_origin() {
    let text = r#"{ "type": "FeatureCollection", "features": [
      { "type": "Feature", "properties": {}, "geometry": { "type": "Polygon", "coordinates": [
        [[-71.101, 42.369], [-71.099, 42.369], [-71.099, 42.371], [-71.101, 42.371]] ] } } ] }"#;
    let path = write("wgs.json", text);
    let m = load_map(&path, &MapOptions::default()).unwrap();
    match m.frame {
        Frame::Wgs84 {
            origin_lat_deg,
            origin_lon_deg,
        } => {
            assert!((origin_lat_deg - 42.37).abs() < 1e-9);
            assert!((origin_lon_deg + 71.1).abs() < 1e-9);
        }
        Frame::Local => panic!("expected WGS84"),
    }
    let b = m.world.bounds();
    // 0.002 deg of latitude ~ 222 m, 0.002 deg of longitude ~ 164.7 m at 42.37 N.
    let size = b.max - b.min;
    assert!((size.north - 222.2).abs() < 0.5, "{size:?}");
    assert!((size.east - 164.7).abs() < 0.5, "{size:?}");
    let c = (b.min + b.max) * 0.5;
    assert!(c.east.abs() < 0.1 && c.north.abs() < 0.1, "{c:?}");
    assert_eq!(m.world.contains(Vec2::new(0.0, 0.0)), Some(0));

    // An explicit origin at the south-west corner.
    let m = parse_geojson(
        text,
        &MapOptions {
            origin: Some((42.369, -71.101)),
            max_segment_m: None,
            ..Default::default()
        },
    )
    .unwrap();
    let b = m.world.bounds();
    assert!(b.min.east.abs() < 0.5 && b.min.north.abs() < 0.5, "{b:?}");

    // Out-of-range lon/lat names the feature.
    let bad = text.replace("42.371]", "91.0]");
    let e = parse_geojson(&bad, &MapOptions::default()).unwrap_err();
    assert!(matches!(e, GeoJsonError::Invalid(_)));
    assert!(e.to_string().starts_with("feature 0, ring 0: "), "{e}");
}

#[test]
fn single_feature_and_bare_geometry_are_accepted() {
    let f = r#"{ "type": "Feature", "frame": "local", "properties": null,
        "geometry": { "type": "LineString", "coordinates": [[0,0],[10,0]] } }"#;
    let m = parse_geojson(f, &MapOptions::default()).unwrap();
    assert_eq!((m.frame, m.world.stats().walls), (Frame::Local, 1));
    let g = r#"{ "type": "Polygon", "coordinates": [[[0,0],[0.001,0],[0.001,0.001]]] }"#;
    let m = parse_geojson(g, &MapOptions::default()).unwrap();
    assert_eq!(m.world.stats().buildings, 1);
    assert!(matches!(m.frame, Frame::Wgs84 { .. }));
}

#[test]
fn broken_json_names_file_line_and_column() {
    let path = write(
        "broken.geojson",
        "{\n  \"type\": \"FeatureCollection\",\n  \"features\": [ }\n",
    );
    let e = load_map(&path, &MapOptions::default()).unwrap_err();
    assert!(matches!(e, MapFileError::Parse { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.starts_with(&path.display().to_string()), "{msg}");
    assert!(msg.contains("line 3"), "{msg}");
    assert!(msg.contains("column"), "{msg}");
}

#[test]
fn huge_numbers_are_caught() {
    let text = r#"{ "type": "FeatureCollection", "frame": "local", "features": [
      { "type": "Feature", "properties": {}, "geometry": { "type": "LineString",
        "coordinates": [[0,0],[1e400,0]] } } ] }"#;
    assert!(parse_geojson(text, &MapOptions::default()).is_err());
    let text = text.replace("1e400", "1e300");
    let e = parse_geojson(&text, &MapOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("feature 0: "), "{e}");
}

#[test]
fn unknown_frame_is_an_error_naming_it() {
    let text = LOCAL.replace("\"frame\": \"local\"", "\"frame\": \"utm\"");
    let path = write("utm.geojson", &text);
    let e = load_map(&path, &MapOptions::default()).unwrap_err();
    assert!(matches!(e, MapFileError::Parse { .. }), "{e:?}");
    assert!(e.to_string().contains("\"utm\""), "{e}");
}

#[test]
fn too_few_points_names_the_feature() {
    let text = r#"{ "type": "FeatureCollection", "frame": "local", "features": [
      { "type": "Feature", "properties": {}, "geometry": { "type": "LineString",
        "coordinates": [[0,0],[10,0]] } },
      { "type": "Feature", "properties": {}, "geometry": { "type": "Polygon",
        "coordinates": [[[0,0],[10,0],[0,0]]] } } ] }"#;
    let path = write("few.geojson", text);
    let e = load_map(&path, &MapOptions::default()).unwrap_err();
    assert!(matches!(e, MapFileError::Invalid { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!("{}: feature 1, ring 0: ", path.display())),
        "{msg}"
    );
    assert!(msg.contains("fewer than 3"), "{msg}");
}

#[test]
fn only_points_is_an_empty_map() {
    let text = r#"{ "type": "FeatureCollection", "frame": "local", "features": [
      { "type": "Feature", "properties": {}, "geometry": { "type": "Point", "coordinates": [0,0] } } ] }"#;
    let e = parse_geojson(text, &MapOptions::default()).unwrap_err();
    assert!(e.to_string().contains("empty map"), "{e}");
}

#[test]
fn missing_osm_files_and_unknown_extensions_are_errors() {
    let e = load_map(
        &PathBuf::from("/nonexistent/city.osm.pbf"),
        &MapOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("/nonexistent/city.osm.pbf"), "{e}");
    let e = load_map(&PathBuf::from("city.shp"), &MapOptions::default()).unwrap_err();
    assert!(matches!(e, MapFileError::Unsupported { .. }));
    let e = load_map(
        &PathBuf::from("/nonexistent/city.geojson"),
        &MapOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, MapFileError::Io { .. }));
}

#[test]
fn a_declared_area_is_read_from_the_collection_properties() {
    let text = r#"{"type":"FeatureCollection","frame":"local","mavguide":{"area":[-200.0,-200.0,200.0,200.0]},"features":[
{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10],[0,0]]]}}]}"#;
    let m = mavguide_maps::parse_geojson(text, &Default::default()).unwrap();
    let area = m.area.expect("area");
    assert_eq!((area.min.east, area.max.north), (-200.0, 200.0));
    let bad = text.replace("[-200.0,-200.0,200.0,200.0]", "[5, 0, 1, 2]");
    let e = mavguide_maps::parse_geojson(&bad, &Default::default()).unwrap_err();
    assert!(e.to_string().contains("mavguide.area"), "{e}");
}

/// A local-frame collection of one polygon per ring list (JSON arrays).
fn local_polygons(polygons: &[&str]) -> String {
    let features: Vec<String> = polygons
        .iter()
        .map(|rings| {
            format!(
                r#"{{"type":"Feature","properties":{{}},"geometry":{{"type":"Polygon","coordinates":{rings}}}}}"#
            )
        })
        .collect();
    format!(
        r#"{{"type":"FeatureCollection","frame":"local","features":[{}]}}"#,
        features.join(",")
    )
}

#[test]
fn courtyards_touching_at_a_point_load_as_ogc_allows() {
    // (Verdicts as GEOS's is_valid; see mavguide-world's tests.)
    let shell = "[0,0],[30,0],[30,30],[0,30],[0,0]";
    let text = local_polygons(&[
        "[[[50,0],[60,0],[60,10],[50,10]]]",
        // A courtyard touching the south wall at a point of its edge.
        &format!("[[{shell}],[[15,0],[20,5],[15,10],[10,5],[15,0]]]"),
        // Two courtyards touching each other at a vertex, in a block further east.
        "[[[100,0],[130,0],[130,30],[100,30],[100,0]],[[105,15],[110,10],[115,15],[110,20],[105,15]],[[115,15],[120,10],[125,15],[120,20],[115,15]]]",
    ]);
    let path = write("touching.geojson", &text);
    let m = load_map(&path, &MapOptions::default()).unwrap();
    assert_eq!((m.world.stats().buildings, m.world.stats().holes), (3, 3));
    assert_eq!(m.world.contains(Vec2::new(15.0, 5.0)), None, "courtyard");
    assert_eq!(m.world.contains(Vec2::new(14.0, 0.5)), Some(1));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);

    // A courtyard touching the shell at two points cuts the block in two: rejected, named.
    let text = local_polygons(&[
        "[[[50,0],[60,0],[60,10],[50,10]]]",
        &format!("[[{shell}],[[0,15],[15,5],[30,15],[15,25],[0,15]]]"),
    ]);
    let path = write("cut-in-two.geojson", &text);
    let e = load_map(&path, &MapOptions::default()).unwrap_err();
    assert!(matches!(e, MapFileError::Invalid { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!(
            "{}: feature 1, ring 1: ring 1 and ring 0 touch at 2 points",
            path.display()
        )),
        "{msg}"
    );
    // ... and so does one sharing a piece of wall with it.
    let text = local_polygons(&[&format!(
        "[[{shell}],[[0,10],[10,10],[10,20],[0,20],[0,10]]]"
    )]);
    let e = parse_geojson(&text, &MapOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("feature 0, ring 1: ring 1 and ring 0 share a piece of wall"),
        "{e}"
    );
}

#[test]
fn a_dissolved_wgs84_block_with_courtyards_touching_at_shared_vertices_loads() {
    // As shapely's unary_union writes a perimeter block: the courtyards touch the shell and each
    // other at vertices they share, which the projection keeps identical.
    let text = r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
      "geometry":{"type":"Polygon","coordinates":[
        [[24.9400,60.1650],[24.9410,60.1650],[24.9410,60.1655],[24.9400,60.1655],[24.9400,60.1650]],
        [[24.9400,60.1650],[24.9403,60.1651],[24.9402,60.1652],[24.9400,60.1650]],
        [[24.9405,60.1652],[24.9407,60.1651],[24.9408,60.1653],[24.9405,60.1652]],
        [[24.9405,60.1652],[24.9404,60.1654],[24.9403,60.1653],[24.9405,60.1652]]]}}]}"#;
    let m = parse_geojson(text, &MapOptions::default()).unwrap();
    let s = m.world.stats();
    assert_eq!((s.buildings, s.holes), (1, 3));
    // The shell's corner is the first courtyard's vertex too.
    let corner = m.world.obstacles()[0].a;
    assert!(m.world.obstacles()[4..].iter().any(|o| o.a == corner));
}

/// A WGS84 collection of these features (JSON objects' geometry members).
fn wgs84(geometries: &[&str]) -> String {
    let features: Vec<String> = geometries
        .iter()
        .map(|g| format!(r#"{{"type":"Feature","properties":{{}},"geometry":{g}}}"#))
        .collect();
    format!(
        r#"{{"type":"FeatureCollection","features":[{}]}}"#,
        features.join(",")
    )
}

#[test]
fn maps_crossing_the_antimeridian_are_errors_naming_the_feature() {
    // A building on Taveuni, Fiji, drawn across 180 E (its coordinates jump to -180 W).
    let across = r#"{"type":"Polygon","coordinates":[[[179.9998,-16.8],[-179.9998,-16.8],[-179.9998,-16.7998],[179.9998,-16.7998],[179.9998,-16.8]]]}"#;
    let east = r#"{"type":"Polygon","coordinates":[[[179.9990,-16.8],[179.9995,-16.8],[179.9995,-16.7998],[179.9990,-16.7998],[179.9990,-16.8]]]}"#;
    let west = r#"{"type":"Polygon","coordinates":[[[-179.9995,-16.8],[-179.9990,-16.8],[-179.9990,-16.7998],[-179.9995,-16.7998],[-179.9995,-16.8]]]}"#;
    // The same building split at 180 as RFC 7946 asks: still across it.
    let split = r#"{"type":"MultiPolygon","coordinates":[
        [[[179.9998,-16.8],[180,-16.8],[180,-16.7998],[179.9998,-16.7998],[179.9998,-16.8]]],
        [[[-180,-16.8],[-179.9998,-16.8],[-179.9998,-16.7998],[-180,-16.7998],[-180,-16.8]]]]}"#;
    let wall = r#"{"type":"LineString","coordinates":[[179.9998,-16.79],[-179.9998,-16.79]]}"#;

    let e = parse_geojson(&wgs84(&[east, across]), &MapOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("feature 1, ring 0: ring spans 360.0 degrees of longitude (from -179.9998 to 179.9998): it crosses the antimeridian"),
        "{e}"
    );
    let e = parse_geojson(&wgs84(&[wall]), &MapOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("feature 0: line spans 360.0 degrees"),
        "{e}"
    );
    let e = parse_geojson(&wgs84(&[east, split]), &MapOptions::default()).unwrap_err();
    assert!(
        e.to_string().starts_with(
            "feature 1: its parts span 360.0 degrees of longitude, from -180 (part 1) to 180 (part 0): it crosses the antimeridian"
        ),
        "{e}"
    );
    // Two features on either side: the map crosses it. The file and both features are named.
    let path = write("across.geojson", &wgs84(&[east, west]));
    let e = load_map(&path, &MapOptions::default()).unwrap_err();
    assert!(matches!(e, MapFileError::Invalid { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!(
            "{}: the map spans 360.0 degrees of longitude, from -179.9995 (feature 1) to 179.9995 (feature 0): \
             it crosses the antimeridian (longitude ±180) or is wider than 180 degrees, which is not supported",
            path.display()
        )
    );
    // On one side of it, right up to 180, all is well; an origin does not change the verdict.
    let up_to_180 = r#"{"type":"Polygon","coordinates":[[[179.9998,-16.8],[180,-16.8],[180,-16.7998],[179.9998,-16.7998],[179.9998,-16.8]]]}"#;
    let m = parse_geojson(&wgs84(&[east, up_to_180]), &MapOptions::default()).unwrap();
    assert_eq!(m.world.stats().buildings, 2);
    let e = parse_geojson(
        &wgs84(&[east, west]),
        &MapOptions {
            origin: Some((-16.8, 180.0)),
            ..MapOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("the map spans 360.0 degrees"), "{e}");
}

#[test]
fn longitudes_and_latitudes_out_of_range_are_errors_naming_the_feature() {
    for (lon, lat) in [(180.5, 60.0), (-181.0, 60.0), (25.0, 90.5), (25.0, -91.0)] {
        let g = format!(
            r#"{{"type":"Polygon","coordinates":[[[25.0,60.0],[25.001,60.0],[{lon},{lat}],[25.0,60.0]]]}}"#
        );
        let ok = r#"{"type":"LineString","coordinates":[[25.0,60.01],[25.001,60.01]]}"#;
        let e = parse_geojson(&wgs84(&[ok, &g]), &MapOptions::default()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("feature 1, ring 0: coordinate ["), "{msg}");
        assert!(
            msg.contains("at vertex 2 is not a WGS84 [lon, lat]"),
            "{msg}"
        );
    }
}
