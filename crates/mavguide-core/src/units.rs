//! Units and frames, written into the types.
//!
//! Positions are east/north metres in a local horizontal frame. Headings are radians, 0 = north,
//! clockwise positive (90 deg = east), kept wrapped to [-pi, pi] as Matlab's `atan2` returns them,
//! which the thesis's m-files rely on (`check_ang.m` wraps only once). Yaw rates are rad/s,
//! positive = clockwise (turning right).

use core::f64::consts::PI;
use core::ops::{Add, Mul, Neg, Sub};

/// A point or displacement in the local frame, metres.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Vec2 {
    /// Metres east of the local origin.
    pub east: f64,
    /// Metres north of the local origin.
    pub north: f64,
}

impl Vec2 {
    /// A point at `east`, `north` metres.
    pub const fn new(east: f64, north: f64) -> Self {
        Self { east, north }
    }

    /// Euclidean length, metres.
    pub fn norm(self) -> f64 {
        libm::sqrt(self.east * self.east + self.north * self.north)
    }

    /// Distance to `other`, metres.
    pub fn distance(self, other: Vec2) -> f64 {
        (other - self).norm()
    }

    /// Dot product.
    pub fn dot(self, other: Vec2) -> f64 {
        self.east * other.east + self.north * other.north
    }

    /// z-component of the cross product in the (east, north) plane: positive when `other` lies
    /// counter-clockwise of `self`.
    pub fn cross(self, other: Vec2) -> f64 {
        self.east * other.north - self.north * other.east
    }

    /// The unit vector pointing along `heading`.
    pub fn from_heading(heading: Heading) -> Self {
        Self::new(libm::sin(heading.0), libm::cos(heading.0))
    }

    /// The point `distance` metres from `self` along `heading`.
    pub fn offset(self, heading: Heading, distance: f64) -> Self {
        self + Vec2::from_heading(heading) * distance
    }

    /// True when both coordinates are finite.
    pub fn is_finite(self) -> bool {
        self.east.is_finite() && self.north.is_finite()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.east + o.east, self.north + o.north)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.east - o.east, self.north - o.north)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.east * k, self.north * k)
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.east, -self.north)
    }
}

/// Wraps an angle to [-pi, pi] (pi stays pi, -pi stays -pi, as Matlab's `atan2` can return both).
pub fn wrap_pi(mut a: f64) -> f64 {
    if !a.is_finite() {
        return a;
    }
    if (-PI..=PI).contains(&a) {
        return a;
    }
    a = libm::remainder(a, 2.0 * PI);
    a
}

/// A signed angle or angle difference, radians. Positive = clockwise.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Default)]
pub struct Angle(f64);

impl Angle {
    /// An angle of `rad` radians, kept as given (not wrapped).
    pub const fn from_radians(rad: f64) -> Self {
        Self(rad)
    }
    /// An angle of `deg` degrees.
    pub fn from_degrees(deg: f64) -> Self {
        Self(deg.to_radians_core())
    }
    /// Radians.
    pub const fn radians(self) -> f64 {
        self.0
    }
    /// Degrees.
    pub fn degrees(self) -> f64 {
        self.0.to_degrees_core()
    }
    /// Magnitude, radians.
    pub fn abs(self) -> f64 {
        libm::fabs(self.0)
    }
}

/// A heading: radians from north, clockwise positive, wrapped to [-pi, pi].
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Default)]
pub struct Heading(f64);

impl Heading {
    /// Due north.
    pub const NORTH: Heading = Heading(0.0);

    /// A heading of `rad` radians from north, clockwise, wrapped to [-pi, pi].
    pub fn from_radians(rad: f64) -> Self {
        Self(wrap_pi(rad))
    }
    /// A heading of `deg` degrees from north, clockwise.
    pub fn from_degrees(deg: f64) -> Self {
        Self::from_radians(deg.to_radians_core())
    }
    /// Radians in [-pi, pi].
    pub const fn radians(self) -> f64 {
        self.0
    }
    /// Degrees in [-180, 180].
    pub fn degrees(self) -> f64 {
        self.0.to_degrees_core()
    }
    /// The bearing from `from` to `to`: `atan2(d_east, d_north)`.
    pub fn bearing(from: Vec2, to: Vec2) -> Self {
        let d = to - from;
        Self(libm::atan2(d.east, d.north))
    }
    /// The heading of the displacement `v` (`atan2(east, north)`).
    pub fn of(v: Vec2) -> Self {
        Self(libm::atan2(v.east, v.north))
    }
    /// The turn from `self` to `to`, wrapped to [-pi, pi]: positive = turn right (clockwise).
    pub fn turn_to(self, to: Heading) -> Angle {
        Angle(wrap_pi(to.0 - self.0))
    }
    /// The unsigned angle between two headings, in [0, pi], computed as the m-files do
    /// (`rel_ang = abs(a - b); if rel_ang > pi, rel_ang = 2*pi - rel_ang`).
    pub fn separation(self, other: Heading) -> f64 {
        let d = libm::fabs(self.0 - other.0);
        if d > PI {
            2.0 * PI - d
        } else {
            d
        }
    }
    /// The reverse heading.
    pub fn reversed(self) -> Self {
        Self::from_radians(self.0 + PI)
    }
    /// This heading turned by `a`.
    pub fn rotated(self, a: Angle) -> Self {
        Self::from_radians(self.0 + a.0)
    }
}

/// A yaw (heading) rate, rad/s, positive = clockwise (turning right).
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Default)]
pub struct YawRate(f64);

impl YawRate {
    /// No turn.
    pub const ZERO: YawRate = YawRate(0.0);
    /// A rate of `rps` rad/s, positive = turning right.
    pub const fn from_rps(rps: f64) -> Self {
        Self(rps)
    }
    /// rad/s, positive = turning right.
    pub const fn rps(self) -> f64 {
        self.0
    }
    /// Degrees per second.
    pub fn deg_per_s(self) -> f64 {
        self.0.to_degrees_core()
    }
    /// Saturated to [-limit, limit].
    pub fn clamped(self, limit_rps: f64) -> Self {
        Self(self.0.clamp(-limit_rps, limit_rps))
    }
}

/// Degree/radian conversions that exist in `core` (the inherent ones are std-only on older
/// toolchains).
trait DegRad {
    fn to_radians_core(self) -> f64;
    fn to_degrees_core(self) -> f64;
}

impl DegRad for f64 {
    fn to_radians_core(self) -> f64 {
        self * (PI / 180.0)
    }
    fn to_degrees_core(self) -> f64 {
        self * (180.0 / PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_at_plus_minus_pi() {
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), -PI);
        assert!((wrap_pi(PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert!((wrap_pi(-PI - 0.1) - (PI - 0.1)).abs() < 1e-12);
        assert!((wrap_pi(7.0 * PI / 2.0) - (-PI / 2.0)).abs() < 1e-12);
        assert!(wrap_pi(f64::NAN).is_nan());
    }

    #[test]
    fn heading_turn_wraps_across_south() {
        let a = Heading::from_degrees(170.0);
        let b = Heading::from_degrees(-170.0);
        assert!((a.turn_to(b).degrees() - 20.0).abs() < 1e-9);
        assert!((b.turn_to(a).degrees() + 20.0).abs() < 1e-9);
        assert!((a.separation(b) - 20f64.to_radians_core()).abs() < 1e-12);
    }

    #[test]
    fn bearing_convention_is_north_zero_clockwise() {
        let o = Vec2::new(0.0, 0.0);
        assert!((Heading::bearing(o, Vec2::new(1.0, 0.0)).degrees() - 90.0).abs() < 1e-12);
        assert!((Heading::bearing(o, Vec2::new(0.0, 1.0)).degrees()).abs() < 1e-12);
        assert!((Heading::bearing(o, Vec2::new(-1.0, -1.0)).degrees() + 135.0).abs() < 1e-12);
        let p = o.offset(Heading::from_degrees(90.0), 2.0);
        assert!((p.east - 2.0).abs() < 1e-12 && p.north.abs() < 1e-12);
    }
}

/// A number for a message: as Rust prints it, unless it is huge or tiny, then in exponent form
/// (`1e300`, not 301 digits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl core::fmt::Display for Num {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let a = libm::fabs(self.0);
        if a.is_finite() && a != 0.0 && !(1e-4..1e9).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[cfg(test)]
mod num_tests {
    use super::Num;
    extern crate std;
    use std::format;

    #[test]
    fn huge_and_tiny_numbers_print_short() {
        assert_eq!(format!("{}", Num(1e300)), "1e300");
        assert_eq!(format!("{}", Num(-2.5e-300)), "-2.5e-300");
        assert_eq!(format!("{}", Num(25.0)), "25");
        assert_eq!(format!("{}", Num(0.5)), "0.5");
        assert_eq!(format!("{}", Num(f64::NAN)), "NaN");
    }
}
