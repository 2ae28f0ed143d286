//! ARCHITECTURE.md stays true: every path it names exists.

use std::path::PathBuf;

#[test]
fn every_path_named_in_architecture_md_exists() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let mut named = 0;
    for piece in text.split('`') {
        let looks_like_path =
            (piece.starts_with("crates/") || piece.starts_with("docs/")) && !piece.contains(' ');
        if looks_like_path {
            named += 1;
            assert!(
                root.join(piece).exists(),
                "ARCHITECTURE.md names {piece}, which does not exist"
            );
        }
    }
    assert!(
        named >= 8,
        "expected the code map to name the crates, found {named} paths"
    );
}
