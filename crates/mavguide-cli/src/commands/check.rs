//! `mavguide check`: validate a map, print its statistics.

use super::read_map;
use crate::args::CheckArgs;
use crate::Failure;
use mavguide_maps::Frame;

/// `n thing` or `n things`.
fn count(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

pub(super) fn check(a: CheckArgs) -> Result<(), Failure> {
    let map = read_map(&a.map, &a.map_args)?;
    let s = map.world.stats();
    let passage = mavguide_world::narrowest_passage(&map.world);
    // The least turn radius of the default aircraft (10 m/s at its 2 rad/s limit: 5 m).
    let turn_radius_m = mavguide_vehicle::KinematicParams::default()
        .turn_capability()
        .min_turn_radius_m();
    let too_narrow = 2.0 * turn_radius_m;
    if let Some(p) = &passage {
        if p.narrowest_m < too_narrow {
            errln!(
                "warning: {}: features {} and {} are only {:.2} m apart near ({:.1}, {:.1}), narrower than the aircraft can turn in (2 x {turn_radius_m} m)",
                a.map.display(),
                p.between.0,
                p.between.1,
                p.narrowest_m,
                p.at.0.east,
                p.at.0.north
            );
        }
    }
    if a.json {
        let report = mavguide_io::CheckReport {
            map: a.map.display().to_string(),
            frame: match map.frame {
                Frame::Local => mavguide_io::CheckFrame::Local,
                Frame::Wgs84 {
                    origin_lat_deg,
                    origin_lon_deg,
                } => mavguide_io::CheckFrame::Wgs84 {
                    origin_lat_deg,
                    origin_lon_deg,
                },
            },
            obstacles: s.obstacles,
            buildings: s.buildings,
            walls: s.walls,
            rings: s.rings,
            holes: s.holes,
            segment_length_m: mavguide_io::SegmentLengths {
                min: s.min_segment_m,
                mean: s.mean_segment_m,
                max: s.max_segment_m,
            },
            bounds: mavguide_io::CheckBounds {
                west: s.bounds.min.east,
                south: s.bounds.min.north,
                east: s.bounds.max.east,
                north: s.bounds.max.north,
            },
            inside_corners: s.inside_corners,
            outside_corners: s.outside_corners,
            skipped_geometries: map.skipped_geometries,
            narrowest_passage: passage.as_ref().map(|p| mavguide_io::NarrowestPassage {
                width_m: p.narrowest_m,
                between: [p.between.0, p.between.1],
                at: [[p.at.0.east, p.at.0.north], [p.at.1.east, p.at.1.north]],
                narrower_than_turn_m: p.narrowest_m < too_narrow,
            }),
            area: map
                .area
                .map(|b| [b.min.east, b.min.north, b.max.east, b.max.north]),
            warnings: map.warnings.iter().map(|w| w.to_string()).collect(),
        };
        outln!("{}", mavguide_io::to_json_pretty(&report));
    } else {
        outln!("map: {}", a.map.display());
        match map.frame {
            Frame::Local => outln!("frame: local (east, north metres)"),
            Frame::Wgs84 {
                origin_lat_deg,
                origin_lon_deg,
            } => outln!(
                "frame: WGS84, projected about lat {origin_lat_deg:.6}, lon {origin_lon_deg:.6}"
            ),
        }
        outln!(
            "obstacles: {} ({}, {}, {})",
            count(s.obstacles, "wall segment"),
            count(s.buildings, "building"),
            count(s.walls, "free-standing wall"),
            count(s.holes, "courtyard")
        );
        outln!(
            "segment length: min {:.1} m, mean {:.1} m, max {:.1} m",
            s.min_segment_m,
            s.mean_segment_m,
            s.max_segment_m
        );
        outln!(
            "bounding box: east {:.1} to {:.1} m, north {:.1} to {:.1} m ({:.1} x {:.1} m)",
            s.bounds.min.east,
            s.bounds.max.east,
            s.bounds.min.north,
            s.bounds.max.north,
            s.bounds.max.east - s.bounds.min.east,
            s.bounds.max.north - s.bounds.min.north
        );
        outln!(
            "corners: {} inside (< 120 deg free space), {} outside (> 240 deg)",
            s.inside_corners,
            s.outside_corners
        );
        match &passage {
            Some(p) => outln!(
                "narrowest passage between buildings: {:.2} m (features {} and {}, near ({:.1}, {:.1}))",
                p.narrowest_m, p.between.0, p.between.1, p.at.0.east, p.at.0.north
            ),
            None => outln!("narrowest passage between buildings: none (fewer than two)"),
        }
        if let Some(b) = map.area {
            outln!(
                "declared area: east {:.1} to {:.1} m, north {:.1} to {:.1} m",
                b.min.east,
                b.max.east,
                b.min.north,
                b.max.north
            );
        }
        outln!("warnings: {}", map.warnings.len());
    }
    Ok(())
}
