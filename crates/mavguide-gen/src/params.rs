//! What a generated city looks like: [`CityParams`], and the [`Preset`]s that reproduce the
//! statistics of the thesis's maps (section 5.1).

use std::fmt;
use std::str::FromStr;

use mavguide_core::Vec2;

use crate::GenError;

/// The longest side a generated city may have, metres.
pub const MAX_AREA_SIDE_M: f64 = 100_000.0;

/// Relative weights of the building shapes (need not sum to 1; all must be >= 0, some > 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeMix {
    /// Plain rectangles.
    pub rectangle: f64,
    /// L shapes: a rectangle with one corner cut away.
    pub l_shape: f64,
    /// U shapes: a courtyard enclosed on three sides, open on the fourth (the thesis's loop
    /// trap, Figure 5.2.1).
    pub u_shape: f64,
    /// Rings: a rectangle with a closed inner courtyard (a polygon with a hole).
    pub ring: f64,
}

/// Everything that shapes a generated city. All lengths in metres.
///
/// The city fills the rectangle `origin_m` .. `origin_m + area_m` less a clear border of
/// `margin_m`: that rectangle is the intended batch area (the thesis starts flights every 25 m
/// around its edge), reported in the GeoJSON's top-level `"mavguide"` member as `"area"`; the walls' own bounding box
/// is smaller by at least the margin.
#[derive(Clone, Debug, PartialEq)]
pub struct CityParams {
    /// South-west corner of the area, `[east, north]`.
    pub origin_m: Vec2,
    /// Size of the area: width (east), height (north).
    pub area_m: (f64, f64),
    /// Clear border between the area's edge and any building (at least ~15 m so that perimeter
    /// starts are in free space).
    pub margin_m: f64,
    /// Least free passage between walls of distinct buildings (thesis: 20 m). Streets between
    /// blocks are 1 to 1.5 times this, alleys between buildings of a block 1 to 1.15 times.
    pub street_width_m: f64,
    /// Block size range (side length between streets): min, max.
    pub block_size_m: (f64, f64),
    /// Building footprint side range: min, max. Blocks larger than a building are divided
    /// into lots by alleys.
    pub building_size_m: (f64, f64),
    /// Weights of the building shapes.
    pub shapes: ShapeMix,
    /// Target number of obstacles (wall segments). Buildings are added until their walls add
    /// up to `obstacles x mean segment length`, so some lots may stay empty (squares).
    pub obstacles: usize,
    /// Wall segment lengths: min, mean, max. Every wall is split into pieces in this range;
    /// one piece of exactly the min and one of exactly the max are planted.
    pub segment_length_m: (f64, f64, f64),
    /// Vertex jitter (at most this far), so long walls are not exactly straight and corners are
    /// not perfect right angles. Buildings are inset by it inside their lots, so jitter never
    /// narrows a street below `street_width_m`.
    pub jitter_m: f64,
    /// Buildings are turned by up to this angle either way, degrees (0: axis-aligned).
    pub rotation_deg: f64,
    /// Make the building in the south-west corner a large U open to the east, a courtyard
    /// enclosed on three sides like the lower-left one of the thesis's environment 2.
    pub courtyard_three_sided: bool,
}

/// The shipped parameter sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preset {
    /// Test environment 1 (Figure 5.1.1): 400 x 400 m, 222 obstacles of 2.8 to 26.7 m, mean
    /// 13.5 m. Area centred on the origin, as in the thesis's figure.
    ThesisEnv1,
    /// Test environment 2 (Figure 5.1.3): 400 x 400 m, 229 obstacles of 1.9 to 42.4 m, mean
    /// 15.1 m, with a three-sided courtyard in the lower left (Figure 5.2.1). Area from the
    /// origin north-east.
    ThesisEnv2,
    /// Like the thesis's Harvard Square model: 1600 x 1200 m, 1283 obstacles of 2 to 90 m,
    /// mean about 27 m, buildings turned a little. Area from the origin north-east.
    HarvardLike,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 3] = [Preset::ThesisEnv1, Preset::ThesisEnv2, Preset::HarvardLike];

    /// The preset's name: `thesis-env1`, `thesis-env2`, `harvard-like`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::ThesisEnv1 => "thesis-env1",
            Preset::ThesisEnv2 => "thesis-env2",
            Preset::HarvardLike => "harvard-like",
        }
    }

    /// The preset's parameters.
    pub fn params(self) -> CityParams {
        match self {
            Preset::ThesisEnv1 => CityParams {
                origin_m: Vec2::new(-200.0, -200.0),
                area_m: (400.0, 400.0),
                margin_m: 20.0,
                street_width_m: 20.0,
                block_size_m: (55.0, 110.0),
                building_size_m: (28.0, 80.0),
                shapes: ShapeMix {
                    rectangle: 0.55,
                    l_shape: 0.3,
                    u_shape: 0.1,
                    ring: 0.05,
                },
                obstacles: 222,
                segment_length_m: (2.8, 13.5, 26.7),
                jitter_m: 1.0,
                rotation_deg: 0.0,
                courtyard_three_sided: false,
            },
            Preset::ThesisEnv2 => CityParams {
                origin_m: Vec2::new(0.0, 0.0),
                area_m: (400.0, 400.0),
                margin_m: 20.0,
                street_width_m: 20.0,
                block_size_m: (60.0, 130.0),
                building_size_m: (30.0, 100.0),
                shapes: ShapeMix {
                    rectangle: 0.4,
                    l_shape: 0.3,
                    u_shape: 0.2,
                    ring: 0.1,
                },
                obstacles: 229,
                segment_length_m: (1.9, 15.1, 42.4),
                jitter_m: 1.0,
                rotation_deg: 0.0,
                courtyard_three_sided: true,
            },
            Preset::HarvardLike => CityParams {
                origin_m: Vec2::new(0.0, 0.0),
                area_m: (1600.0, 1200.0),
                margin_m: 20.0,
                street_width_m: 20.0,
                block_size_m: (90.0, 220.0),
                building_size_m: (35.0, 140.0),
                shapes: ShapeMix {
                    rectangle: 0.5,
                    l_shape: 0.25,
                    u_shape: 0.12,
                    ring: 0.13,
                },
                obstacles: 1283,
                segment_length_m: (2.0, 27.0, 90.0),
                jitter_m: 1.5,
                rotation_deg: 8.0,
                courtyard_three_sided: false,
            },
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = GenError;

    /// `thesis-env1`, `thesis-env2` or `harvard-like` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                GenError::UnknownPreset(format!(
                    "unknown city preset {s:?} (expected one of: {})",
                    Preset::ALL.map(Preset::name).join(", ")
                ))
            })
    }
}

/// The shortest wall any generated shape has (arms, cut-outs), metres.
pub(crate) const MIN_ARM_M: f64 = 8.0;

impl CityParams {
    /// The same city at the same density, its area grown (or shrunk) to hold about `walls`
    /// wall segments: the benches' cities of 10^3 to 10^6 walls.
    pub fn scaled_to(mut self, walls: usize) -> CityParams {
        let k = (walls as f64 / self.obstacles as f64).sqrt();
        self.area_m = (self.area_m.0 * k, self.area_m.1 * k);
        self.obstacles = walls;
        self
    }

    /// The area as `[west, south, east, north]`.
    pub fn area_bounds(&self) -> [f64; 4] {
        [
            self.origin_m.east,
            self.origin_m.north,
            self.origin_m.east + self.area_m.0,
            self.origin_m.north + self.area_m.1,
        ]
    }

    /// Checks the parameters make sense together (and that the area is at most
    /// [`MAX_AREA_SIDE_M`] a side, the obstacles at most a million).
    pub fn validate(&self) -> Result<(), GenError> {
        let bad = |m: String| Err(GenError::InvalidParams(m));
        let nums = [
            self.origin_m.east,
            self.origin_m.north,
            self.area_m.0,
            self.area_m.1,
            self.margin_m,
            self.street_width_m,
            self.block_size_m.0,
            self.block_size_m.1,
            self.building_size_m.0,
            self.building_size_m.1,
            self.shapes.rectangle,
            self.shapes.l_shape,
            self.shapes.u_shape,
            self.shapes.ring,
            self.segment_length_m.0,
            self.segment_length_m.1,
            self.segment_length_m.2,
            self.jitter_m,
            self.rotation_deg,
        ];
        if nums.iter().any(|x| !x.is_finite()) {
            return bad("every parameter must be a finite number".into());
        }
        if self.street_width_m <= 0.0 || self.margin_m < 0.0 || self.jitter_m < 0.0 {
            return bad(
                "street width must be positive, margin and jitter must not be negative".into(),
            );
        }
        let (smin, smean, smax) = self.segment_length_m;
        if !(smin > 0.0 && smin < smean && smean < smax && smax >= 2.0 * smin) {
            return bad(format!(
                "segment lengths need 0 < min < mean < max and max >= 2 min (got {smin}, {smean}, {smax})"
            ));
        }
        let (bmin, bmax) = self.building_size_m;
        if bmin < 2.0 * MIN_ARM_M || bmax < bmin {
            return bad(format!(
                "building sizes need {} <= min <= max (got {bmin}, {bmax})",
                2.0 * MIN_ARM_M
            ));
        }
        if bmax < smax + 2.5 * smin {
            return bad(format!(
                "the largest building ({bmax} m) must be longer than the longest segment plus two short ones ({} m)",
                smax + 2.5 * smin
            ));
        }
        let (kmin, kmax) = self.block_size_m;
        if kmin < bmin + 2.0 * self.jitter_m || kmax < kmin {
            return bad(format!(
                "block sizes need building min + 2 jitter <= min <= max (got {kmin}, {kmax})"
            ));
        }
        if kmax < smax + 2.5 * smin + 2.0 * self.jitter_m {
            return bad("the largest block must hold a wall as long as the longest segment".into());
        }
        if self.jitter_m > MIN_ARM_M / 4.0 {
            return bad(format!("jitter must be at most {} m", MIN_ARM_M / 4.0));
        }
        let inner = (
            self.area_m.0 - 2.0 * self.margin_m,
            self.area_m.1 - 2.0 * self.margin_m,
        );
        if inner.0 < kmax || inner.1 < kmax {
            return bad(format!(
                "the area less its margins ({:.0} x {:.0} m) must hold the largest block ({kmax} m)",
                inner.0, inner.1
            ));
        }
        if !(0.0..45.0).contains(&self.rotation_deg) {
            return bad("rotation must be within [0, 45) degrees".into());
        }
        let w = self.shapes;
        if [w.rectangle, w.l_shape, w.u_shape, w.ring]
            .iter()
            .any(|&x| x < 0.0)
            || w.rectangle + w.l_shape + w.u_shape + w.ring <= 0.0
        {
            return bad("shape weights must be >= 0 and not all 0".into());
        }
        if self.area_m.0 > MAX_AREA_SIDE_M || self.area_m.1 > MAX_AREA_SIDE_M {
            return bad(format!(
                "the area is {} x {} m; at most {MAX_AREA_SIDE_M} m a side",
                mavguide_core::Num(self.area_m.0),
                mavguide_core::Num(self.area_m.1)
            ));
        }
        if self.obstacles == 0 || self.obstacles > 1_000_000 {
            return bad("the obstacle count must be within 1 ..= 1,000,000".into());
        }
        Ok(())
    }
}
