//! mavguide-fuzz: fuzzing every input surface of mavguide on the stable toolchain.
//!
//! No nightly, no libFuzzer: each [`Target`] is a plain function from bytes to a [`Verdict`],
//! the [`runner`] feeds it the committed seed corpus (`corpus/<target>/`) and then inputs the
//! seeded [`mutate::Mutator`] makes from it, and catches what must never happen: a panic, an
//! input that runs too long, or a target's own check failing (a guidance command that is not
//! finite, a file read back into values the reader promises never to return). The same seed
//! gives the same inputs, so every crash replays. `docs/fuzzing.md` says how to run it and
//! records the long run.
//!
//! This crate touches the file system (the corpus, the crash files) and nothing else does it
//! on the library's behalf: the targets call the readers' in-memory entry points.
#![deny(missing_docs)]

pub mod mutate;
pub mod runner;
pub mod targets;

pub use runner::{fuzz, Budget, Config, Crash, CrashKind, Report};
pub use targets::{Target, Verdict, TARGETS};

use std::path::{Path, PathBuf};

/// The largest input a target is given, bytes: every target's cost is then bounded (the
/// readers are linear or near it), and so is the memory one input may take.
pub const MAX_INPUT: usize = 64 << 10;

/// The committed seed corpus of `target`: `crates/mavguide-fuzz/corpus/<target>/`.
pub fn corpus_dir(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("corpus")
        .join(target)
}

/// Every file of `dir`, in name order (so that runs are deterministic), each cut to
/// [`MAX_INPUT`] bytes.
pub fn read_corpus(dir: &Path) -> std::io::Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_file() {
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut bytes = std::fs::read(&path)?;
            bytes.truncate(MAX_INPUT);
            files.push((name, bytes));
        }
    }
    files.sort();
    Ok(files)
}

/// Writes a crashing input to `dir` (created if missing) as `<target>-<kind>-<hash>`, with
/// the message beside it in `.txt`; returns the input's path. The name depends only on the
/// input, so the same crash found twice is one file.
pub fn save_crash(
    dir: &Path,
    target: &str,
    kind: CrashKind,
    input: &[u8],
    message: &str,
) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{target}-{}-{:016x}", kind.name(), fnv1a(input)));
    std::fs::write(&path, input)?;
    let mut note = path.clone().into_os_string();
    note.push(".txt");
    std::fs::write(note, format!("{message}\n"))?;
    Ok(path)
}

/// FNV-1a, 64 bits: a stable name for an input (not for security).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}
