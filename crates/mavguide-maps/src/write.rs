//! Writing maps as GeoJSON in the local frame.
//!
//! [`to_geojson_local`] writes a `FeatureCollection` with the top-level foreign member
//! `"frame": "local"`, so coordinates are `[east_m, north_m]` and [`parse_geojson`](crate::parse_geojson)
//! reads them back unprojected. One `Feature` per [`MapFeature`] part, in the given order:
//! buildings as `Polygon`s (every ring closed by repeating its first point, outer rings
//! counter-clockwise and holes clockwise as RFC 7946 recommends), free-standing walls as
//! `LineString`s. Each feature's `properties` are `{"feature": index, "part": part}` of the
//! source part. Coordinates are rounded to the millimetre. The output is deterministic: the same
//! input gives the same bytes (one feature per line).

use geojson::{Feature, Geometry, GeometryValue, JsonObject, JsonValue, Position};
use mavguide_core::Vec2;
use mavguide_world::{MapFeature, MapGeometry};
use serde::Serialize;

/// What a map file says about itself: the collection's `"mavguide"` member. Every field is
/// optional; those not set are left out.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MapInfo {
    /// The batch area `[west, south, east, north]`, local metres (`batch` uses it as its
    /// default area).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area: Option<[f64; 4]>,
    /// What made the map (e.g. `"mavguide gen city"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub generator: Option<String>,
    /// The WGS84 point the map was projected about, `[lat, lon]` degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub origin_lat_lon: Option<[f64; 2]>,
    /// For maps imported from OpenStreetMap: the ways and relations behind each building, in
    /// feature order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub osm_sources: Option<Vec<Vec<String>>>,
    /// The seed a generated map was made with.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Where the data came from, with its attribution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

impl MapInfo {
    /// A city `mavguide gen city` made with `seed` for the batch area `area`.
    pub fn generated(seed: u64, area: [f64; 4]) -> Self {
        MapInfo {
            area: Some(area),
            generator: Some("mavguide gen city".to_owned()),
            seed: Some(seed),
            ..MapInfo::default()
        }
    }
}

/// Writes `features` as a local-frame GeoJSON `FeatureCollection` (see the module docs), with
/// `info`, if given, as its top-level `"mavguide"` member.
pub fn to_geojson_local(features: &[MapFeature], info: Option<&MapInfo>) -> String {
    let mut out = String::from("{\"type\":\"FeatureCollection\",\"frame\":\"local\"");
    if let Some(info) = info {
        out.push_str(",\"mavguide\":");
        out.push_str(&serde_json::to_string(info).expect("a MapInfo always serialises"));
    }
    out.push_str(",\"features\":[");
    for (i, f) in features.iter().enumerate() {
        out.push_str(if i == 0 { "\n" } else { ",\n" });
        let shape = match &f.geometry {
            MapGeometry::Polygon(rings) => GeometryValue::Polygon {
                coordinates: rings
                    .iter()
                    .enumerate()
                    .map(|(r, ring)| ring_coords(ring, r == 0))
                    .collect(),
            },
            MapGeometry::LineString(pts) => GeometryValue::LineString {
                coordinates: pts.iter().map(|&p| position(p)).collect(),
            },
        };
        let mut properties = JsonObject::new();
        properties.insert("feature".into(), JsonValue::from(f.index));
        properties.insert("part".into(), JsonValue::from(f.part));
        let feature = Feature {
            bbox: None,
            geometry: Some(Geometry::new(shape)),
            id: None,
            properties: Some(properties),
            foreign_members: None,
        };
        out.push_str(&feature.to_string());
    }
    out.push_str("\n]}\n");
    out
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

fn position(p: Vec2) -> Position {
    Position::from([mm(p.east), mm(p.north)])
}

/// A ring's coordinates: rounded, closed, counter-clockwise when `outer`, else clockwise.
fn ring_coords(ring: &[Vec2], outer: bool) -> Vec<Position> {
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
    pts.into_iter().map(position).collect()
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
        let info = MapInfo {
            area: Some([-50.0, -50.0, 100.0, 100.0]),
            ..MapInfo::default()
        };
        let text = to_geojson_local(&features, Some(&info));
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
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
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
