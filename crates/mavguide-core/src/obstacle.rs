//! Obstacles: wall segments with the Voronoi vector direction at each end (thesis section 3.2).

use crate::units::{Heading, Vec2};

/// Index of an obstacle in its map, stable for the map's lifetime (the m-files' row of `Obstacles`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct ObstacleId(pub u32);

/// One wall segment, as a row of the m-files' `Obstacles` matrix: both endpoints and the Voronoi
/// vector direction at each (the bisector of the free-space angle there, pointing away from the
/// building's interior; `ret_obs.m`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle {
    /// First endpoint (`obs(1:2)`).
    pub a: Vec2,
    /// Second endpoint (`obs(3:4)`).
    pub b: Vec2,
    /// Voronoi vector heading at `a` (`obs(5)`).
    pub voronoi_a: Heading,
    /// Voronoi vector heading at `b` (`obs(6)`).
    pub voronoi_b: Heading,
}

/// What kind of corner an endpoint is, judged by the free-space angle there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corner {
    /// Free-space angle below the inside-corner bound (Table A.2.1: 120 deg).
    Inside,
    /// Free-space angle above the outside-corner bound (Table A.2.1: 240 deg).
    Outside,
    /// Neither: a gentle bend.
    Neither,
}

/// Which end of an obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The first endpoint, `a`.
    A,
    /// The second endpoint, `b`.
    B,
}

impl Obstacle {
    /// Heading of the wall from `a` to `b` (`theta2` in the m-files).
    pub fn heading_ab(&self) -> Heading {
        Heading::bearing(self.a, self.b)
    }

    /// Heading of the wall from `b` to `a` (`theta1` in the m-files).
    pub fn heading_ba(&self) -> Heading {
        Heading::bearing(self.b, self.a)
    }

    /// Length, metres.
    pub fn length(&self) -> f64 {
        self.a.distance(self.b)
    }

    /// The endpoint `end`.
    pub fn point(&self, end: End) -> Vec2 {
        match end {
            End::A => self.a,
            End::B => self.b,
        }
    }

    /// The Voronoi heading at `end`.
    pub fn voronoi(&self, end: End) -> Heading {
        match end {
            End::A => self.voronoi_a,
            End::B => self.voronoi_b,
        }
    }

    /// Cosine of the angle between the wall, leaving `end`, and the Voronoi vector at `end`:
    /// `cos(theta2 - obs(5))` at `a`, `cos(theta1 - obs(6))` at `b`. The free-space angle at the
    /// corner is twice that angle.
    pub fn corner_cosine(&self, end: End) -> f64 {
        let along = match end {
            End::A => self.heading_ab(),
            End::B => self.heading_ba(),
        };
        libm::cos(along.radians() - self.voronoi(end).radians())
    }

    /// Classifies the corner at `end` with the free-space angle bounds `inside_max_rad` and
    /// `outside_min_rad` (Table A.2.1; the m-files test `cos > 0.5` and `cos < -0.5`).
    pub fn corner(&self, end: End, inside_max_rad: f64, outside_min_rad: f64) -> Corner {
        let c = self.corner_cosine(end);
        if c > libm::cos(inside_max_rad / 2.0) {
            Corner::Inside
        } else if c < libm::cos(outside_min_rad / 2.0) {
            Corner::Outside
        } else {
            Corner::Neither
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    fn wall(vb_deg: f64) -> Obstacle {
        // A wall running north from (0,0) to (0,10); free space to the east.
        Obstacle {
            a: Vec2::new(0.0, 0.0),
            b: Vec2::new(0.0, 10.0),
            voronoi_a: Heading::from_degrees(135.0),
            voronoi_b: Heading::from_degrees(vb_deg),
        }
    }

    #[test]
    fn classifies_inside_outside_and_straight_corners() {
        let (lo, hi) = (2.0 * PI / 3.0, 4.0 * PI / 3.0);
        // Voronoi at b pointing back south-east at 45 deg from the wall: 90 deg free space.
        assert_eq!(wall(135.0).corner(End::B, lo, hi), Corner::Inside);
        // Pointing north-east: 270 deg of free space, an outside corner.
        assert_eq!(wall(45.0).corner(End::B, lo, hi), Corner::Outside);
        // Pointing east: a straight continuation, 180 deg.
        assert_eq!(wall(90.0).corner(End::B, lo, hi), Corner::Neither);
        // a: wall leaves a northwards, Voronoi at 135 deg = 270 deg of free space.
        assert_eq!(wall(90.0).corner(End::A, lo, hi), Corner::Outside);
    }
}
