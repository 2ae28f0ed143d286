//! Errors and warnings from building a [`World`](crate::World).

use std::fmt;

/// Why a map could not be built: which feature, part and ring, and what is wrong.
///
/// Feature, part, ring and vertex/edge indices are all 0-based, as they appear in the source
/// (ring 0 is a polygon's outer ring, rings 1.. its holes; edge `i` runs from vertex `i` to the
/// next distinct vertex).
#[derive(Clone, Debug, PartialEq)]
pub struct MapError {
    /// Index of the offending feature in the source, or `None` for a problem with the map as a
    /// whole (e.g. an empty map).
    pub feature: Option<usize>,
    /// Polygon index within a MultiPolygon, line index within a MultiLineString, else 0.
    pub part: usize,
    /// Ring within the polygon (0 = outer ring), or `None` for lines and whole features.
    pub ring: Option<usize>,
    /// What is wrong, in words.
    pub problem: String,
}

impl MapError {
    pub(crate) fn whole_map(problem: impl Into<String>) -> Self {
        Self {
            feature: None,
            part: 0,
            ring: None,
            problem: problem.into(),
        }
    }
}

impl fmt::Display for MapError {
    /// `feature 3, ring 1: self-intersecting ring (...)`; `, part P` appears only when `P > 0`;
    /// a whole-map problem is printed on its own.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(feature) = self.feature {
            write!(f, "feature {feature}")?;
            if self.part > 0 {
                write!(f, ", part {}", self.part)?;
            }
            if let Some(ring) = self.ring {
                write!(f, ", ring {ring}")?;
            }
            write!(f, ": ")?;
        }
        f.write_str(&self.problem)
    }
}

impl std::error::Error for MapError {}

/// Something suspicious in a map that does not stop it being used (e.g. overlapping buildings).
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// The feature concerned (0-based), if there is one.
    pub feature: Option<usize>,
    /// What is suspicious, in words.
    pub message: String,
}

impl fmt::Display for Warning {
    /// `feature 2: ...`, or just the message when no feature is concerned.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(feature) = self.feature {
            write!(f, "feature {feature}: ")?;
        }
        f.write_str(&self.message)
    }
}
