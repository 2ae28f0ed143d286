//! The example aircraft file is the whole parameter set at its defaults: a user copying it
//! starts from the aircraft mavguide flies, and the file cannot drift from the code.

use mavguide_mav6dof::MavParams;
use std::path::Path;

fn example() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/aircraft/thesis-mav.toml")
}

#[test]
fn the_example_aircraft_file_is_the_default_aircraft() {
    let read = mavguide_io::read_aircraft_params(&example()).expect("the example reads");
    assert_eq!(read, MavParams::default());
}

#[test]
fn the_example_aircraft_file_names_every_parameter() {
    // Every key of the default set, written out, appears in the file: none is left implicit.
    let text = std::fs::read_to_string(example()).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let defaults: toml::Table =
        toml::from_str(&toml::to_string(&MavParams::default()).unwrap()).unwrap();
    for (section, fields) in &defaults {
        let fields = fields.as_table().unwrap();
        let got = table
            .get(section)
            .and_then(|v| v.as_table())
            .unwrap_or_else(|| panic!("[{section}] missing"));
        for key in fields.keys() {
            assert!(got.contains_key(key), "{section}.{key} missing");
        }
    }
}
