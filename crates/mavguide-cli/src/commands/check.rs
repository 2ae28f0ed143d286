//! `mavguide check`: validate a map, print its statistics.

use super::read_map;
use crate::args::CheckArgs;
use crate::Failure;
use mavguide_maps::Frame;

/// The least turn radius of the default kinematic aircraft, m: 10 m/s at its 2 rad/s limit.
const MIN_TURN_RADIUS_M: f64 = 5.0;

pub(super) fn check(a: CheckArgs) -> Result<(), Failure> {
    let map = read_map(&a.map, &a.map_args)?;
    let s = map.world.stats();
    let passage = mavguide_world::narrowest_passage(&map.world);
    let too_narrow = 2.0 * MIN_TURN_RADIUS_M;
    if let Some(p) = &passage {
        if p.narrowest_m < too_narrow {
            eprintln!(
                "warning: {}: features {} and {} are only {:.2} m apart near ({:.1}, {:.1}), narrower than the aircraft can turn in (2 x {MIN_TURN_RADIUS_M} m)",
                a.map.display(),
                p.between.0,
                p.between.1,
                p.narrowest_m,
                p.at.0.east,
                p.at.0.north
            );
        }
    }
    let passage_json = passage.as_ref().map(|p| {
        serde_json::json!({
            "width_m": p.narrowest_m,
            "between": [p.between.0, p.between.1],
            "at": [[p.at.0.east, p.at.0.north], [p.at.1.east, p.at.1.north]],
            "narrower_than_turn_m": p.narrowest_m < too_narrow,
        })
    });
    let frame = match map.frame {
        Frame::Local => serde_json::json!({"kind": "local"}),
        Frame::Wgs84 {
            origin_lat_deg,
            origin_lon_deg,
        } => {
            serde_json::json!({"kind": "wgs84", "origin_lat_deg": origin_lat_deg, "origin_lon_deg": origin_lon_deg})
        }
    };
    if a.json {
        let v = serde_json::json!({
            "map": a.map.display().to_string(),
            "frame": frame,
            "obstacles": s.obstacles,
            "buildings": s.buildings,
            "walls": s.walls,
            "rings": s.rings,
            "holes": s.holes,
            "segment_length_m": {"min": s.min_segment_m, "mean": s.mean_segment_m, "max": s.max_segment_m},
            "bounds": {"west": s.bounds.min.east, "south": s.bounds.min.north, "east": s.bounds.max.east, "north": s.bounds.max.north},
            "inside_corners": s.inside_corners,
            "outside_corners": s.outside_corners,
            "skipped_geometries": map.skipped_geometries,
            "narrowest_passage": passage_json,
            "area": map.area.map(|b| [b.min.east, b.min.north, b.max.east, b.max.north]),
            "warnings": map.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!("map: {}", a.map.display());
        match map.frame {
            Frame::Local => println!("frame: local (east, north metres)"),
            Frame::Wgs84 {
                origin_lat_deg,
                origin_lon_deg,
            } => println!(
                "frame: WGS84, projected about lat {origin_lat_deg:.6}, lon {origin_lon_deg:.6}"
            ),
        }
        println!(
            "obstacles: {} wall segments ({} buildings, {} free-standing walls, {} courtyards)",
            s.obstacles, s.buildings, s.walls, s.holes
        );
        println!(
            "segment length: min {:.1} m, mean {:.1} m, max {:.1} m",
            s.min_segment_m, s.mean_segment_m, s.max_segment_m
        );
        println!(
            "bounding box: east {:.1} to {:.1} m, north {:.1} to {:.1} m ({:.1} x {:.1} m)",
            s.bounds.min.east,
            s.bounds.max.east,
            s.bounds.min.north,
            s.bounds.max.north,
            s.bounds.max.east - s.bounds.min.east,
            s.bounds.max.north - s.bounds.min.north
        );
        println!(
            "corners: {} inside (< 120 deg free space), {} outside (> 240 deg)",
            s.inside_corners, s.outside_corners
        );
        match &passage {
            Some(p) => println!(
                "narrowest passage between buildings: {:.2} m (features {} and {}, near ({:.1}, {:.1}))",
                p.narrowest_m, p.between.0, p.between.1, p.at.0.east, p.at.0.north
            ),
            None => println!("narrowest passage between buildings: none (fewer than two)"),
        }
        if let Some(b) = map.area {
            println!(
                "declared area: east {:.1} to {:.1} m, north {:.1} to {:.1} m",
                b.min.east, b.max.east, b.min.north, b.max.north
            );
        }
        println!("warnings: {}", map.warnings.len());
    }
    Ok(())
}
