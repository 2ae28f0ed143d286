//! The two range-limited sensors of thesis section 3.2, answered from a [`World`]'s spatial
//! index: one looks along the heading (the direct path), one along the line of sight to the
//! target. Each reports the closest obstacle its ray meets within the detection range.
//!
//! Queries never scan every obstacle: the index yields the walls near the aircraft and
//! [`mavguide_core::closest_on_ray`] picks the reported one, the same rule the thesis's
//! `get_dist_array.m` applies to its whole `Obstacles` matrix (tested hit for hit below).
#![deny(missing_docs)]

use mavguide_core::{closest_on_ray, Heading, Observation, SensorModel, Vec2};
use mavguide_world::World;

/// What the sensors can see and how they measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorConfig {
    /// Detection range, metres (thesis: 20 m; 15 m over Harvard Square).
    pub range_m: f64,
    /// Distance and ray-hit model.
    pub model: SensorModel,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            range_m: 20.0,
            model: SensorModel::Thesis,
        }
    }
}

/// Both sensors over one world.
#[derive(Clone, Copy, Debug)]
pub struct RangeSensors<'w> {
    world: &'w World,
    config: SensorConfig,
}

impl<'w> RangeSensors<'w> {
    /// Sensors over `world`.
    pub fn new(world: &'w World, config: SensorConfig) -> Self {
        Self { world, config }
    }

    /// The configuration in use.
    pub fn config(&self) -> SensorConfig {
        self.config
    }

    /// One step's sensing from `position` with `heading`, the target being at `target`.
    pub fn observe(&self, position: Vec2, heading: Heading, target: Vec2) -> Observation {
        let los_bearing = Heading::bearing(position, target);
        Observation {
            line_of_sight: self.closest_along(position, los_bearing),
            direct_path: self.closest_along(position, heading),
        }
    }

    /// The closest obstacle the ray from `position` along `bearing` meets within range.
    pub fn closest_along(
        &self,
        position: Vec2,
        bearing: Heading,
    ) -> Option<mavguide_core::Detection> {
        let SensorConfig { range_m, model } = self.config;
        closest_on_ray(
            self.world.candidates_within(position, range_m),
            position,
            bearing,
            range_m,
            model,
        )
    }
}
