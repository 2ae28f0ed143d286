//! The sensors, answered from a [`World`]'s spatial index:
//!
//! * [`RangeSensors`]: the thesis's two range-limited rays of section 3.2, one along the
//!   heading (the direct path), one along the line of sight to the target, each reporting the
//!   closest wall segment it meets (an idealised sensor: a real one reports distances, not
//!   segments).
//! * [`ScanSensor`]: a fan of rays over a field of view, each reporting the distance to the
//!   first wall it meets, as a scanning lidar does (see `docs/enhanced-guidance.md` for the
//!   real sensor its defaults stand for).
//!
//! Queries never scan every obstacle: the index yields the walls near the aircraft, and each
//! is tested only against the rays that can meet it. Both are tested hit for hit against a
//! brute-force scan of every wall (`tests/parity.rs`). [`Sensors`] is either, as a flight uses
//! it: it owns the scan's buffer, so sensing allocates nothing per step.
#![deny(missing_docs)]

mod scan;

pub use mavguide_core::{RaySensorSpec, ScanGeometry};
pub use scan::{brute_force_scan, ScanSensor};

use mavguide_core::{
    closest_on_ray, Detection, Heading, Observation, ObstacleId, Scan, Sensing, SensorKind, Vec2,
};
use mavguide_world::{NearbyWalls, World};

/// The scan a flight carries unless told otherwise: a small forward-looking scanning lidar
/// (the class of LightWare's SF45/B, 59 g: 50 m range, 5,000 returns a second over up to
/// 320 deg), set to a 240 deg field of view (120 deg either side of the nose) and 49 rays 5 deg apart, which at one scan
/// per 10 ms step is 4,900 returns a second, and derated to 30 m for dark walls met at grazing
/// angles. `docs/enhanced-guidance.md` says why these numbers.
pub const DEFAULT_SCAN: ScanGeometry = ScanGeometry {
    fov: mavguide_core::Angle::from_radians(240.0 * core::f64::consts::PI / 180.0),
    rays: 49,
    range_m: 30.0,
};

/// Which sensor a flight carries, and its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SensorConfig {
    /// The thesis's two rays.
    Rays(RaySensorSpec),
    /// A range scan.
    Scan(ScanGeometry),
}

impl Default for SensorConfig {
    /// The thesis's two rays.
    fn default() -> Self {
        SensorConfig::Rays(RaySensorSpec::default())
    }
}

impl SensorConfig {
    /// Which kind it is.
    pub fn kind(&self) -> SensorKind {
        match self {
            SensorConfig::Rays(_) => SensorKind::Rays,
            SensorConfig::Scan(_) => SensorKind::Scan,
        }
    }

    /// How far it sees, metres.
    pub fn range_m(&self) -> f64 {
        match self {
            SensorConfig::Rays(r) => r.range_m,
            SensorConfig::Scan(s) => s.range_m,
        }
    }
}

/// The thesis's two sensors over one world.
#[derive(Clone, Copy, Debug)]
pub struct RangeSensors<'w> {
    world: &'w World,
    spec: RaySensorSpec,
}

impl<'w> RangeSensors<'w> {
    /// Sensors over `world`.
    pub fn new(world: &'w World, spec: RaySensorSpec) -> Self {
        Self { world, spec }
    }

    /// The settings in use.
    pub fn spec(&self) -> RaySensorSpec {
        self.spec
    }

    /// One step's sensing from `position` with `heading`, the target being at `target`.
    ///
    /// Both rays start at `position`, so the walls in range and their distances are found once:
    /// sorted by (distance, id), each ray's detection is the first of them the ray meets, the
    /// wall [`closest_on_ray`] picks (the least distance, ties to the lowest id), with the
    /// fewest ray tests.
    pub fn observe(&self, position: Vec2, heading: Heading, target: Vec2) -> Observation {
        let candidates = self
            .world
            .candidates_within(position, self.spec.range_m)
            .map(|(id, o)| (id, o.a, o.b));
        self.observe_among(candidates, position, heading, target)
    }

    /// [`Self::observe`] (the same observation) with the walls near the aircraft kept in
    /// `nearby` between steps, so that the index is walked only every few steps.
    pub fn observe_near(
        &self,
        nearby: &mut NearbyWalls,
        position: Vec2,
        heading: Heading,
        target: Vec2,
    ) -> Observation {
        let candidates = self.world.walls_near(nearby, position, self.spec.range_m);
        self.observe_among(candidates, position, heading, target)
    }

    /// The observation, `candidates` (id and ends) being the walls whose box meets the
    /// range's square.
    fn observe_among(
        &self,
        candidates: impl Iterator<Item = (ObstacleId, Vec2, Vec2)>,
        position: Vec2,
        heading: Heading,
        target: Vec2,
    ) -> Observation {
        let los_bearing = Heading::bearing(position, target);
        let mut near = [(0.0, 0u32); NEAR_MAX];
        let Some(n) = self.in_range(candidates, position, &mut near) else {
            return Observation {
                line_of_sight: self.closest_along(position, los_bearing),
                direct_path: self.closest_along(position, heading),
            };
        };
        let near = &mut near[..n];
        near.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        Observation {
            line_of_sight: self.first_met(near, position, los_bearing),
            direct_path: self.first_met(near, position, heading),
        }
    }

    /// The walls the sensor model puts within range of `position`, as (distance, id), written
    /// to `near`; their number, or `None` when there are more than `near` holds.
    fn in_range(
        &self,
        candidates: impl Iterator<Item = (ObstacleId, Vec2, Vec2)>,
        position: Vec2,
        near: &mut [(f64, u32); NEAR_MAX],
    ) -> Option<usize> {
        let RaySensorSpec { range_m, model } = self.spec;
        let mut n = 0;
        for (id, a, b) in candidates {
            let d = model.segment_distance(a, b, position);
            // NaN distances are never detected, as in `closest_on_ray`.
            if d.partial_cmp(&range_m) != Some(core::cmp::Ordering::Less) {
                continue;
            }
            *near.get_mut(n)? = (d, id.0);
            n += 1;
        }
        Some(n)
    }

    /// The first wall of `near` (sorted by distance, then id) the ray along `bearing` meets.
    fn first_met(
        &self,
        near: &[(f64, u32)],
        position: Vec2,
        bearing: Heading,
    ) -> Option<Detection> {
        if near.is_empty() {
            return None;
        }
        let ray = self.spec.model.ray(position, bearing);
        near.iter().find_map(|&(distance_m, id)| {
            let id = ObstacleId(id);
            let obstacle = *self.world.obstacle(id);
            ray.hits(&obstacle).then_some(Detection {
                id,
                obstacle,
                distance_m,
            })
        })
    }

    /// The closest obstacle the ray from `position` along `bearing` meets within range.
    pub fn closest_along(&self, position: Vec2, bearing: Heading) -> Option<Detection> {
        let RaySensorSpec { range_m, model } = self.spec;
        closest_on_ray(
            self.world.candidates_within(position, range_m),
            position,
            bearing,
            range_m,
            model,
        )
    }
}

/// The most walls in range [`RangeSensors::observe`] sorts on the stack; with more (a very
/// dense map), it asks each ray of every candidate, as [`RangeSensors::closest_along`] does.
const NEAR_MAX: usize = 32;

/// A flight's sensor, ready to be asked every step.
#[derive(Clone, Debug)]
pub enum Sensors<'w> {
    /// The thesis's two rays, with the walls around the aircraft kept between steps.
    Rays(RangeSensors<'w>, Box<NearbyWalls>),
    /// A scan, with the buffer its returns are written to and the walls around the aircraft
    /// kept between steps.
    Scan(ScanSensor<'w>, Vec<f64>, Box<NearbyWalls>),
}

impl<'w> Sensors<'w> {
    /// The sensor `config` over `world`. A scan's geometry must be valid
    /// ([`ScanGeometry::is_valid`]); an invalid one is clamped to one ray.
    pub fn new(world: &'w World, config: &SensorConfig) -> Self {
        match config {
            SensorConfig::Rays(spec) => Sensors::Rays(
                RangeSensors::new(world, *spec),
                Box::new(NearbyWalls::for_flight()),
            ),
            SensorConfig::Scan(geometry) => {
                let sensor = ScanSensor::new(world, *geometry);
                let rays = sensor.geometry().rays as usize;
                Sensors::Scan(
                    sensor,
                    vec![f64::INFINITY; rays],
                    Box::new(NearbyWalls::for_flight()),
                )
            }
        }
    }

    /// Makes this sensor the one [`Sensors::new`] gives for `config`, keeping its buffers (and,
    /// for the same scan, its rays' tables): for a flight started again.
    pub fn restart(&mut self, world: &'w World, config: &SensorConfig) {
        match (&mut *self, config) {
            (Sensors::Scan(s, buf, nearby), SensorConfig::Scan(g))
                if s.geometry() == *g && std::ptr::eq(s.world(), world) =>
            {
                buf.fill(f64::INFINITY);
                nearby.clear();
            }
            (Sensors::Rays(r, nearby), SensorConfig::Rays(spec)) => {
                *r = RangeSensors::new(world, *spec);
                nearby.clear();
            }
            _ => *self = Sensors::new(world, config),
        }
    }

    /// One step's sensing from `position` with `heading`, the target being at `target`.
    pub fn sense(&mut self, position: Vec2, heading: Heading, target: Vec2) -> Sensing<'_> {
        match self {
            Sensors::Rays(r, nearby) => {
                Sensing::Rays(r.observe_near(nearby, position, heading, target))
            }
            Sensors::Scan(s, buf, nearby) => {
                s.scan_into_near(nearby, position, heading, buf);
                Sensing::Scan(Scan {
                    geometry: s.geometry(),
                    ranges_m: buf,
                })
            }
        }
    }
}
