//! Prints the statistics of each preset for a few seeds.
use mavguide_gen::{generate_city, Preset};
use mavguide_world::narrowest_passage;
use mavguide_world::{BuildOptions, World};

fn main() {
    for preset in Preset::ALL {
        for seed in 1..=5 {
            let t = std::time::Instant::now();
            let city = generate_city(&preset.params(), seed).unwrap();
            let n = city.features.len();
            let (world, _) = World::build(city.features, &BuildOptions::default()).unwrap();
            let s = world.stats();
            let p = narrowest_passage(&world).unwrap();
            println!(
                "{preset} seed {seed}: {n} buildings ({} holes), {} obstacles, min {:.2} mean {:.2} max {:.2}, bounds {:.1},{:.1}..{:.1},{:.1}, narrowest {:.2} m, {:?}",
                s.holes, s.obstacles, s.min_segment_m, s.mean_segment_m, s.max_segment_m,
                s.bounds.min.east, s.bounds.min.north, s.bounds.max.east, s.bounds.max.north,
                p.narrowest_m, t.elapsed()
            );
        }
    }
}
