//! Writes a preset's city as local-frame GeoJSON: `gen_geojson PRESET SEED > city.geojson`.
use mavguide_gen::{generate_city, Preset};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset: Preset = args.get(1).map_or("thesis-env2", |s| s).parse().unwrap();
    let seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse()).unwrap();
    let city = generate_city(&preset.params(), seed).unwrap();
    print!(
        "{}",
        mavguide_maps::write::to_geojson_local(
            &city.features,
            Some(&mavguide_maps::write::MapInfo::generated(
                city.seed, city.area
            ))
        )
    );
}
