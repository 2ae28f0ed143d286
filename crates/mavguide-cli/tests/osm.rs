//! OpenStreetMap through the binary: `import osm` on the shipped Helsinki extract, OSM files
//! read directly by `check` and `run`, and a corrupt file.

mod common;
use common::*;

use serde_json::Value;

fn extract() -> std::path::PathBuf {
    examples().join("osm/helsinki-centre.osm.pbf")
}

#[test]
fn import_osm_merges_the_extract_into_blocks_with_attribution() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("helsinki.geojson");
    let o = ok(&[
        "import",
        "osm",
        extract().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("232 buildings found, 218 kept, merged into 62 blocks"),
        "{stderr}"
    );
    assert!(
        stderr.contains("enclosed courtyard"),
        "unreachable courtyards are reported: {stderr}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("OpenStreetMap contributors"));
    let v: Value = json(&["check", out.to_str().unwrap(), "--json"]);
    assert_eq!(v["buildings"], 62);
    assert!(v["holes"].as_u64().unwrap() >= 100, "{v:#}");
}

#[test]
fn check_and_run_read_osm_files_directly() {
    let v = json(&["check", extract().to_str().unwrap(), "--json"]);
    assert_eq!(v["buildings"], 62);
    assert_eq!(v["frame"]["kind"], "wgs84");
    // A bbox keeps fewer blocks.
    let v = json(&[
        "check",
        extract().to_str().unwrap(),
        "--bbox",
        "24.944,60.166,24.948,60.169",
        "--json",
    ]);
    let n = v["buildings"].as_u64().unwrap();
    assert!(n > 0 && n < 62, "{n}");
    // A bbox wider than the data (the whole world) keeps it all, projected about the data.
    let whole = json(&["check", extract().to_str().unwrap(), "--json"]);
    let v = json(&[
        "check",
        extract().to_str().unwrap(),
        "--bbox",
        "-180,-90,180,90",
        "--json",
    ]);
    assert_eq!(v["buildings"], 62);
    assert_eq!(v["holes"], whole["holes"]);
    assert_eq!(v["frame"], whole["frame"]);
    assert_eq!(v["bounds"], whole["bounds"]);
    // A short flight over the real city, in its local frame about the extract's centre.
    let v = json(&[
        "run",
        "--map",
        extract().to_str().unwrap(),
        "--start",
        "-381,0",
        "--heading",
        "90",
        "--target",
        "-300,0",
        "--range",
        "15",
        "--json",
    ]);
    assert!(v["outcome"].is_string());
}

#[test]
fn a_truncated_osm_file_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(extract()).unwrap();
    let cut = dir.path().join("cut.osm.pbf");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = mavguide(&["check", cut.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cut.osm.pbf") && !stderr.contains("panicked"),
        "{stderr}"
    );
    let bad = dir.path().join("bad.osm");
    std::fs::write(&bad, "<osm><node id=\"1\" lat=\"x\"").unwrap();
    let out = mavguide(&["check", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
}
