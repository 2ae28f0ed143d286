//! Checks on the files a command will write, made before it writes any: a picture's format
//! from its extension, and no output that is one of the command's inputs or another output
//! (`--trajectory` onto the map, `report -o` onto its own CSV, `import osm x.osm -o x.osm`
//! would destroy what was read).

use crate::Failure;
use std::path::{Path, PathBuf};

/// What an output is, for the checks its kind needs.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// `.svg` or `.png`.
    Picture,
    /// Anything else.
    File,
}

/// One file a command will write: its path and the flag that names it.
pub(crate) struct Output<'a> {
    pub path: &'a Path,
    pub flag: &'static str,
    pub kind: Kind,
}

impl<'a> Output<'a> {
    /// The file `flag` writes, if it was given.
    pub fn file(flag: &'static str, path: Option<&'a Path>) -> Option<Self> {
        path.map(|path| Output {
            path,
            flag,
            kind: Kind::File,
        })
    }

    /// The picture `flag` writes, if it was given.
    pub fn picture(flag: &'static str, path: Option<&'a Path>) -> Option<Self> {
        path.map(|path| Output {
            path,
            flag,
            kind: Kind::Picture,
        })
    }
}

/// Where `p` is on disk, as far as it can be told: the canonical path of the file, or of its
/// directory with its name when it does not exist yet.
fn identity(p: &Path) -> PathBuf {
    if let Ok(c) = std::fs::canonicalize(p) {
        return c;
    }
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (std::fs::canonicalize(parent), p.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => p.to_owned(),
    }
}

/// Refuses (exit 2) an output whose kind its path does not fit, one that is also an input,
/// and two outputs that are one file. `inputs` are the files the command reads; `outputs` the
/// files it writes (`None`: a flag not given).
pub(crate) fn check(inputs: &[&Path], outputs: &[Option<Output<'_>>]) -> Result<(), Failure> {
    let outputs: Vec<&Output<'_>> = outputs.iter().flatten().collect();
    for o in &outputs {
        if o.kind == Kind::Picture && mavguide_plot::Format::from_path(o.path).is_none() {
            return Err(Failure::Input(format!(
                "{}: {}: the picture must be .svg or .png",
                o.flag,
                o.path.display()
            )));
        }
    }
    let ins: Vec<(PathBuf, &Path)> = inputs.iter().map(|p| (identity(p), *p)).collect();
    let mut seen: Vec<(PathBuf, &Output<'_>)> = Vec::new();
    for &o in &outputs {
        let id = identity(o.path);
        if let Some((_, i)) = ins.iter().find(|(x, _)| *x == id) {
            return Err(Failure::Input(format!(
                "{}: {} is also an input ({}); refusing to overwrite it",
                o.flag,
                o.path.display(),
                i.display()
            )));
        }
        if let Some((_, first)) = seen.iter().find(|(x, _)| *x == id) {
            return Err(Failure::Input(format!(
                "{} and {} name the same file ({}); give each its own",
                first.flag,
                o.flag,
                o.path.display()
            )));
        }
        seen.push((id, o));
    }
    Ok(())
}
