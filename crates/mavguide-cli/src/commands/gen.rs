//! `mavguide gen city`.

use super::input;
use crate::args::{CityArgs, GenArgs, GenWhat};
use crate::Failure;

pub(super) fn gen(a: GenArgs) -> Result<(), Failure> {
    let GenWhat::City(c) = a.what;
    city(c)
}

fn city(c: CityArgs) -> Result<(), Failure> {
    let preset: mavguide_gen::Preset = c.preset.parse().map_err(input)?;
    let mut params = preset.params();
    if let Some((w, h)) = c.area_size {
        params.area_m = (w, h);
    }
    if let Some(w) = c.street_width {
        params.street_width_m = w;
    }
    if let Some(n) = c.obstacles {
        params.obstacles = n;
    }
    if let Some(s) = c.segments {
        params.segment_length_m = s;
    }
    if let Some(j) = c.jitter {
        params.jitter_m = j;
    }
    let city = mavguide_gen::generate_city(&params, c.seed).map_err(input)?;
    let text = mavguide_maps::write::to_geojson_local(
        &city.features,
        Some(&mavguide_maps::write::MapInfo::generated(
            city.seed, city.area,
        )),
    );
    super::write_file(&c.output, text.as_bytes())?;
    let (world, _) = mavguide_world::World::build(city.features.clone(), &Default::default())
        .map_err(|e| Failure::Other(format!("generated map is invalid: {e}")))?;
    let s = world.stats();
    errln!(
        "wrote {}: {} ({} buildings, {} wall segments, {:.1}/{:.1}/{:.1} m min/mean/max, seed {})",
        c.output.display(),
        preset.name(),
        s.buildings,
        s.obstacles,
        s.min_segment_m,
        s.mean_segment_m,
        s.max_segment_m,
        c.seed
    );
    Ok(())
}
