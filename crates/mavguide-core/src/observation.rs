//! What the two range sensors of thesis section 3.2 report to the guidance, and the rule that
//! picks the reported obstacle ("if more than one obstacle is detected, only the closest one is
//! processed").

use crate::geometry;
use crate::obstacle::{Obstacle, ObstacleId};
use crate::units::{Heading, Vec2};

/// How distances and ray hits are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SensorModel {
    /// As the m-files: the 5-point distance of `dist_to.m` / `get_dist_array.m` and the ray test
    /// of `get_intersect.m` (the wall's line crossed strictly between its endpoints, ahead).
    #[default]
    Thesis,
    /// Exact point-to-segment distance and exact ray-segment intersection.
    Exact,
}

impl SensorModel {
    /// Distance from `pos` to the wall, metres, as this model measures it.
    pub fn distance(self, obstacle: &Obstacle, pos: Vec2) -> f64 {
        self.segment_distance(obstacle.a, obstacle.b, pos)
    }

    /// Distance from `pos` to the wall from `a` to `b`, metres, as this model measures it.
    pub fn segment_distance(self, a: Vec2, b: Vec2, pos: Vec2) -> f64 {
        match self {
            SensorModel::Thesis => geometry::five_point_distance(a, b, pos),
            SensorModel::Exact => geometry::point_segment_distance(pos, a, b),
        }
    }

    /// The ray from `pos` along `bearing`, ready to be tested against many walls.
    pub fn ray(self, pos: Vec2, bearing: Heading) -> RayTest {
        match self {
            SensorModel::Thesis => RayTest::Thesis(geometry::ThesisRay::new(pos, bearing)),
            SensorModel::Exact => RayTest::Exact {
                pos,
                dir: Vec2::from_heading(bearing),
            },
        }
    }

    /// Whether the ray from `pos` along `bearing` meets the wall, as this model tests it.
    pub fn ray_hits(self, obstacle: &Obstacle, pos: Vec2, bearing: Heading) -> bool {
        match self {
            SensorModel::Thesis => geometry::ray_hits_thesis(obstacle.a, obstacle.b, pos, bearing),
            SensorModel::Exact => {
                geometry::ray_segment_hit(obstacle.a, obstacle.b, pos, bearing).is_some()
            }
        }
    }
}

/// One ray tested against many walls as [`SensorModel::ray_hits`] tests it, with what depends
/// on the ray alone worked out once ([`SensorModel::ray`]).
#[derive(Clone, Copy, Debug)]
pub enum RayTest {
    /// The thesis's test.
    Thesis(geometry::ThesisRay),
    /// The exact test, from `pos` along the unit vector `dir`.
    Exact {
        /// Where the ray starts.
        pos: Vec2,
        /// Its direction.
        dir: Vec2,
    },
}

impl RayTest {
    /// `model.ray_hits(obstacle, pos, bearing)` for the model, position and bearing it was made
    /// with.
    pub fn hits(&self, obstacle: &Obstacle) -> bool {
        match self {
            RayTest::Thesis(ray) => ray.hits(obstacle.a, obstacle.b),
            RayTest::Exact { pos, dir } => {
                geometry::ray_segment_hit_along(obstacle.a, obstacle.b, *pos, *dir).is_some()
            }
        }
    }
}

/// The thesis's two range sensors: how far they see and how they measure (section 3.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaySensorSpec {
    /// Detection range, metres (Table A.2.1: 20 m; 15 m in the Harvard Square runs). The
    /// sensors report walls closer than this, and HOLD_ALONG_OBS leaves its wall when it is
    /// farther than this.
    pub range_m: f64,
    /// Distance and ray-hit model.
    pub model: SensorModel,
}

impl Default for RaySensorSpec {
    /// The thesis's sensors: 20 m, its Matlab's distance and ray tests.
    fn default() -> Self {
        Self {
            range_m: 20.0,
            model: SensorModel::Thesis,
        }
    }
}

/// One obstacle reported by a sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// Which obstacle.
    pub id: ObstacleId,
    /// Its endpoints and Voronoi vectors.
    pub obstacle: Obstacle,
    /// Its distance from the aircraft as the sensor model measures it, metres.
    pub distance_m: f64,
}

/// One step's sensing: the closest obstacle on each ray, within the detection range.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Observation {
    /// Closest obstacle crossing the line of sight to the target (`get_dist_array(..., targdir, Thresh)`).
    pub line_of_sight: Option<Detection>,
    /// Closest obstacle crossing the direct path, along the heading (`get_dist_array(..., psi, Thresh)`).
    pub direct_path: Option<Detection>,
}

/// `get_dist_array.m` followed by `find(dist_array == min(dist_array))(1)`: among `candidates`,
/// the obstacles closer than `range_m` whose wall the ray from `pos` along `bearing` meets, the
/// closest one; ties go to the lowest id, as Matlab's `find(...)(1)` takes the first row.
///
/// `candidates` may be any superset of the obstacles within `range_m` (a spatial index's answer),
/// in any order.
pub fn closest_on_ray<I>(
    candidates: I,
    pos: Vec2,
    bearing: Heading,
    range_m: f64,
    model: SensorModel,
) -> Option<Detection>
where
    I: IntoIterator<Item = (ObstacleId, Obstacle)>,
{
    let mut best: Option<Detection> = None;
    for (id, obstacle) in candidates {
        let d = model.distance(&obstacle, pos);
        // NaN distances are never detected.
        if d.partial_cmp(&range_m) != Some(core::cmp::Ordering::Less) {
            continue;
        }
        let better = match &best {
            None => true,
            Some(b) => d < b.distance_m || (d == b.distance_m && id < b.id),
        };
        if better && model.ray_hits(&obstacle, pos, bearing) {
            best = Some(Detection {
                id,
                obstacle,
                distance_m: d,
            });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall(n: f64, half: f64) -> Obstacle {
        Obstacle {
            a: Vec2::new(-half, n),
            b: Vec2::new(half, n),
            voronoi_a: Heading::from_degrees(-135.0),
            voronoi_b: Heading::from_degrees(135.0),
        }
    }

    #[test]
    fn closest_wins_and_ties_go_to_lowest_id() {
        let c = [
            (ObstacleId(3), wall(12.0, 2.0)),
            (ObstacleId(1), wall(8.0, 2.0)),
            (ObstacleId(0), wall(8.0, 2.0)),
            (ObstacleId(2), wall(30.0, 2.0)),
        ];
        let d = closest_on_ray(
            c,
            Vec2::default(),
            Heading::NORTH,
            20.0,
            SensorModel::Thesis,
        )
        .unwrap();
        assert_eq!(d.id, ObstacleId(0));
        assert!((d.distance_m - 8.0).abs() < 1e-12);
    }

    #[test]
    fn out_of_range_and_off_ray_are_not_detected() {
        let c = [(ObstacleId(0), wall(25.0, 2.0))];
        assert!(
            closest_on_ray(c, Vec2::default(), Heading::NORTH, 20.0, SensorModel::Exact).is_none()
        );
        let c = [(ObstacleId(0), wall(10.0, 2.0))];
        let east = Heading::from_degrees(90.0);
        assert!(closest_on_ray(c, Vec2::default(), east, 20.0, SensorModel::Exact).is_none());
    }
}
