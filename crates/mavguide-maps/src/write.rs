//! Writing maps as GeoJSON in the local frame.
//!
//! [`to_geojson_local`] writes a `FeatureCollection` with the top-level foreign member
//! `"frame": "local"`, so coordinates are `[east_m, north_m]` and [`parse_geojson`](crate::parse_geojson)
//! reads them back unprojected. One `Feature` per [`MapFeature`] part, in the given order:
//! buildings as `Polygon`s (every ring closed by repeating its first point, outer rings
//! counter-clockwise and holes clockwise as RFC 7946 recommends), free-standing walls as
//! `LineString`s. Each feature's `properties` are `{"feature": index, "part": part}` of the
//! source part. Coordinates are rounded to the millimetre. The output is deterministic: the same
//! input gives the same bytes (keys in a fixed order, one feature per line).

use mavguide_core::Vec2;
use mavguide_world::{MapFeature, MapGeometry};
use serde_json::{Map, Value};

/// Writes `features` as a local-frame GeoJSON `FeatureCollection` (see the module docs).
///
/// `properties`, if given, is written as the collection's top-level `"mavguide"` foreign
/// member (e.g. a generated city's `"area": [west, south, east, north]` and seed); its keys come
/// out sorted.
pub fn to_geojson_local(features: &[MapFeature], properties: Option<Map<String, Value>>) -> String {
    let mut out = String::from("{\"type\":\"FeatureCollection\",\"frame\":\"local\"");
    if let Some(props) = properties {
        out.push_str(",\"mavguide\":");
        out.push_str(&Value::Object(props).to_string());
    }
    out.push_str(",\"features\":[");
    for (i, f) in features.iter().enumerate() {
        out.push_str(if i == 0 { "\n" } else { ",\n" });
        let geometry = match &f.geometry {
            MapGeometry::Polygon(rings) => {
                let rings: Vec<Value> = rings
                    .iter()
                    .enumerate()
                    .map(|(r, ring)| ring_coords(ring, r == 0))
                    .collect();
                json_obj([
                    ("type", Value::from("Polygon")),
                    ("coordinates", Value::Array(rings)),
                ])
            }
            MapGeometry::LineString(pts) => json_obj([
                ("type", Value::from("LineString")),
                (
                    "coordinates",
                    Value::Array(pts.iter().map(|&p| position(p)).collect()),
                ),
            ]),
        };
        let feature = json_obj([
            ("type", Value::from("Feature")),
            (
                "properties",
                json_obj([
                    ("feature", Value::from(f.index)),
                    ("part", Value::from(f.part)),
                ]),
            ),
            ("geometry", geometry),
        ]);
        out.push_str(&feature.to_string());
    }
    out.push_str("\n]}\n");
    out
}

fn json_obj<const N: usize>(entries: [(&str, Value); N]) -> Value {
    Value::Object(
        entries
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
    )
}

/// Rounds to the millimetre, without negative zero.
fn mm(x: f64) -> f64 {
    let r = (x * 1000.0).round() / 1000.0;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

fn position(p: Vec2) -> Value {
    Value::Array(vec![Value::from(mm(p.east)), Value::from(mm(p.north))])
}

/// A ring's coordinates: rounded, closed, counter-clockwise when `outer`, else clockwise.
fn ring_coords(ring: &[Vec2], outer: bool) -> Value {
    let mut pts: Vec<Vec2> = ring
        .iter()
        .map(|p| Vec2::new(mm(p.east), mm(p.north)))
        .collect();
    while pts.len() > 1 && pts.last() == pts.first() {
        pts.pop();
    }
    let n = pts.len();
    let twice_area: f64 = (0..n).map(|k| pts[k].cross(pts[(k + 1) % n])).sum();
    if (twice_area < 0.0) == outer && n > 1 {
        pts[1..].reverse(); // keep the first vertex first
    }
    if let Some(&first) = pts.first() {
        pts.push(first);
    }
    Value::Array(pts.into_iter().map(position).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{parse_geojson, MapOptions};

    fn sample() -> Vec<MapFeature> {
        let sq = |x: f64, y: f64, s: f64| {
            vec![
                Vec2::new(x, y),
                Vec2::new(x, y + s), // clockwise on purpose
                Vec2::new(x + s, y + s),
                Vec2::new(x + s, y),
            ]
        };
        vec![
            MapFeature {
                index: 0,
                part: 0,
                geometry: MapGeometry::Polygon(vec![sq(0.0, 0.0, 30.0), sq(10.0, 10.0, 10.0)]),
            },
            MapFeature {
                index: 1,
                part: 0,
                geometry: MapGeometry::Polygon(vec![sq(50.123_456_7, -20.0, 12.0)]),
            },
            MapFeature {
                index: 2,
                part: 0,
                geometry: MapGeometry::LineString(vec![
                    Vec2::new(-40.0, 0.0),
                    Vec2::new(-40.0, 25.5),
                    Vec2::new(-30.0, 40.0),
                ]),
            },
        ]
    }

    #[test]
    fn round_trip_gives_the_same_obstacles() {
        let features = sample();
        let mut props = Map::new();
        props.insert(
            "area".into(),
            serde_json::json!([-50.0, -50.0, 100.0, 100.0]),
        );
        let text = to_geojson_local(&features, Some(props));
        let loaded = parse_geojson(&text, &MapOptions::default()).unwrap();
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let (direct, _) =
            mavguide_world::World::build(features, &Default::default()).expect("valid sample");
        assert_eq!(loaded.world.obstacles().len(), direct.obstacles().len());
        // Same walls (as unordered point pairs, mm precision) and same statistics.
        let key = |o: &mavguide_core::Obstacle| {
            let mut e = [
                (
                    (o.a.east * 1000.0).round() as i64,
                    (o.a.north * 1000.0).round() as i64,
                ),
                (
                    (o.b.east * 1000.0).round() as i64,
                    (o.b.north * 1000.0).round() as i64,
                ),
            ];
            e.sort();
            e
        };
        let mut a: Vec<_> = loaded.world.obstacles().iter().map(key).collect();
        let mut b: Vec<_> = direct.obstacles().iter().map(key).collect();
        a.sort();
        b.sort();
        assert_eq!(a, b);
        let (sa, sb) = (loaded.world.stats(), direct.stats());
        assert_eq!(sa.holes, sb.holes);
        assert_eq!(sa.walls, sb.walls);
        assert!((sa.mean_segment_m - sb.mean_segment_m).abs() < 1e-3);
    }

    #[test]
    fn output_is_deterministic_closed_and_oriented() {
        let text = to_geojson_local(&sample(), None);
        assert_eq!(text, to_geojson_local(&sample(), None));
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["frame"], "local");
        let rings = v["features"][0]["geometry"]["coordinates"]
            .as_array()
            .unwrap();
        for (r, ring) in rings.iter().enumerate() {
            let pts = ring.as_array().unwrap();
            assert_eq!(pts.first(), pts.last(), "ring {r} is closed");
            let p: Vec<(f64, f64)> = pts
                .iter()
                .map(|q| (q[0].as_f64().unwrap(), q[1].as_f64().unwrap()))
                .collect();
            let area: f64 = p
                .windows(2)
                .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
                .sum();
            assert_eq!(area > 0.0, r == 0, "outer ccw, holes cw");
        }
        // Rounded to mm.
        assert_eq!(v["features"][1]["geometry"]["coordinates"][0][0][0], 50.123);
        assert_eq!(v["features"][2]["geometry"]["type"], "LineString");
    }
}
