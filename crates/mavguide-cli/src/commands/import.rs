//! `mavguide import osm`: OpenStreetMap buildings to a local-frame GeoJSON.

use super::{input, map_options, write_file};
use crate::args::{ImportArgs, ImportWhat, OsmArgs};
use crate::Failure;

pub(super) fn import(a: ImportArgs) -> Result<(), Failure> {
    let ImportWhat::Osm(o) = a.what;
    osm(o)
}

fn osm(a: OsmArgs) -> Result<(), Failure> {
    let opts = map_options(&a.map_args)?;
    let (map, report) = mavguide_maps::load_osm(&a.input, &opts).map_err(input)?;
    if !a.quiet {
        super::print_warnings(&a.input, &map.warnings);
    }
    let mavguide_maps::Frame::Wgs84 {
        origin_lat_deg,
        origin_lon_deg,
    } = map.frame
    else {
        return Err(Failure::Other(
            "an OpenStreetMap map came back without its origin".into(),
        ));
    };
    let features: Vec<mavguide_world::MapFeature> = map
        .world
        .footprints()
        .map(|(index, rings)| mavguide_world::MapFeature {
            index,
            part: 0,
            geometry: mavguide_world::MapGeometry::Polygon(rings.to_vec()),
        })
        .collect();
    let mut props = serde_json::Map::new();
    props.insert(
        "source".into(),
        format!(
            "{} (c) OpenStreetMap contributors, ODbL 1.0",
            a.input
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        )
        .into(),
    );
    props.insert(
        "origin_lat_lon".into(),
        serde_json::json!([origin_lat_deg, origin_lon_deg]),
    );
    if let Some(b) = map.area {
        props.insert(
            "area".into(),
            serde_json::json!([b.min.east, b.min.north, b.max.east, b.max.north]),
        );
    }
    props.insert(
        "osm_sources".into(),
        serde_json::to_value(&report.block_sources).expect("json"),
    );
    let text = mavguide_maps::write::to_geojson_local(&features, Some(props));
    write_file(&a.output, text.as_bytes())?;
    let s = map.world.stats();
    eprintln!(
        "wrote {}: {} buildings found, {} kept, merged into {} blocks ({} wall segments, {} courtyards); origin lat {:.6}, lon {:.6}",
        a.output.display(),
        report.buildings_found,
        report.buildings_kept,
        report.blocks_after_merge,
        s.obstacles,
        s.holes,
        origin_lat_deg,
        origin_lon_deg
    );
    Ok(())
}
