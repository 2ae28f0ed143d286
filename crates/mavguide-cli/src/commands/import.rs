//! `mavguide import osm`: OpenStreetMap buildings to a local-frame GeoJSON.

use super::outputs::{self, Output};
use super::{input, map_options, write_file};
use crate::args::{ImportArgs, ImportWhat, OsmArgs};
use crate::Failure;

pub(super) fn import(a: ImportArgs) -> Result<(), Failure> {
    let ImportWhat::Osm(o) = a.what;
    osm(o)
}

fn osm(a: OsmArgs) -> Result<(), Failure> {
    let ext = a
        .input
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if matches!(ext.as_deref(), Some("geojson") | Some("json")) {
        return Err(Failure::Input(format!(
            "{}: this is a GeoJSON map; `import osm` reads OpenStreetMap files (.osm, .osm.pbf), and every command reads GeoJSON as it is",
            a.input.display()
        )));
    }
    outputs::check(&[&a.input], &[Output::file("--output", Some(&a.output))])?;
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
    let info = mavguide_maps::write::MapInfo {
        source: Some(format!(
            "{} (c) OpenStreetMap contributors, ODbL 1.0",
            a.input
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        )),
        origin_lat_lon: Some([origin_lat_deg, origin_lon_deg]),
        area: map
            .area
            .map(|b| [b.min.east, b.min.north, b.max.east, b.max.north]),
        osm_sources: Some(report.block_sources.clone()),
        ..Default::default()
    };
    let text = mavguide_maps::write::to_geojson_local(&features, Some(&info));
    write_file(&a.output, text.as_bytes())?;
    let s = map.world.stats();
    errln!(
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
