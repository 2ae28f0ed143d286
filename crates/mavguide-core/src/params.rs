//! The automaton's design parameters: Table A.2.1 of the thesis, plus the constants the m-files
//! hard-code, each under its own name with the thesis's value as default.

use core::f64::consts::PI;

/// Every gain and tolerance of the thesis-mode automaton. Angles in radians, rates in rad/s.
///
/// Table A.2.1's detection range is not here: it is the sensors' ([`crate::RaySensorSpec`]),
/// and the automaton reads it from there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThesisParams {
    /// Heading tolerance for "already parallel to the obstacle in the line of sight" (0.05 rad;
    /// `get_obs.m` tests `1 - |cos| <= 0.00125`, i.e. tol^2/2).
    pub los_parallel_tol_rad: f64,
    /// Heading tolerance for "not pointed toward the target", in STRAIGHT (0.03 rad).
    pub off_target_tol_rad: f64,
    /// Heading tolerance for "pointed toward the target", in TARGET_HOLD (0.02 rad).
    pub on_target_tol_rad: f64,
    /// Heading tolerance for "nearly parallel to the obstacle", MAX_TURN to HOLD_ALONG_OBS (0.7 rad).
    pub nearly_parallel_tol_rad: f64,
    /// Heading tolerance for "parallel to the obstacle", HOLD_ALONG_OBS to STRAIGHT (0.03 rad).
    pub parallel_tol_rad: f64,
    /// Angular tolerance for "two obstacles have the same heading", in HOLD_ALONG_OBS (0.02 rad;
    /// `get_obs2.m` tests `1 - cos < 0.0002`, i.e. tol^2/2).
    pub same_heading_tol_rad: f64,
    /// Turn-rate gain of the proportional turns, (rad/s)/rad (1.2).
    pub turn_gain_per_s: f64,
    /// Turn-rate limit of the proportional turns, rad/s (0.6).
    pub turn_rate_limit_rps: f64,
    /// Turn rate of the sharp turns in MAX_TURN, rad/s (1.25; `maxRc`).
    pub max_turn_rate_rps: f64,
    /// Upper bound on the free-space angle of an inside corner (2.09 rad = 120 deg; the m-files
    /// test `cos > 0.5`).
    pub inside_corner_max_rad: f64,
    /// Lower bound on the free-space angle of an outside corner (4.19 rad = 240 deg; `cos < -0.5`).
    pub outside_corner_min_rad: f64,
    /// Distance from an outside corner to the aimpoint of HEAD_TO_CORNER, along the Voronoi
    /// vector, m (5 m; `L` in `get_hhCommand.m`).
    pub aimpoint_distance_m: f64,
    /// Largest heading change for turning away from an inside corner (3*pi/4 = 135 deg;
    /// `get_turn_dir.m`, section 3.2).
    pub inside_corner_turn_max_rad: f64,
    /// A line-of-sight obstacle whose two endpoints are both more than this off the heading is
    /// behind the aircraft and ignored (2*pi/3; `get_obs.m`).
    pub behind_angle_rad: f64,
    /// With a clear line of sight, the direct path is checked only when the heading is more than
    /// this off the target (0.52 rad; `get_obs.m`, "time-saving measure").
    pub path_check_angle_rad: f64,
    /// ...and only out to this fraction of the detection range (3/4; `get_obs.m`).
    pub path_check_range_frac: f64,
    /// The "corner ahead" test of `get_obs.m` intersects the heading with a line this long from
    /// the corner along its Voronoi vector, m (5 m).
    pub corner_probe_m: f64,
}

impl Default for ThesisParams {
    fn default() -> Self {
        Self {
            los_parallel_tol_rad: 0.05,
            off_target_tol_rad: 0.03,
            on_target_tol_rad: 0.02,
            nearly_parallel_tol_rad: 0.7,
            parallel_tol_rad: 0.03,
            same_heading_tol_rad: 0.02,
            turn_gain_per_s: 1.2,
            turn_rate_limit_rps: 0.6,
            max_turn_rate_rps: 1.25,
            inside_corner_max_rad: 2.0 * PI / 3.0,
            outside_corner_min_rad: 4.0 * PI / 3.0,
            aimpoint_distance_m: 5.0,
            inside_corner_turn_max_rad: 3.0 * PI / 4.0,
            behind_angle_rad: 2.0 * PI / 3.0,
            path_check_angle_rad: 0.52,
            path_check_range_frac: 0.75,
            corner_probe_m: 5.0,
        }
    }
}

impl ThesisParams {
    /// The names of every parameter, as the scenario's `[guidance]` table spells them.
    pub const NAMES: [&'static str; 17] = [
        "los_parallel_tol_rad",
        "off_target_tol_rad",
        "on_target_tol_rad",
        "nearly_parallel_tol_rad",
        "parallel_tol_rad",
        "same_heading_tol_rad",
        "turn_gain_per_s",
        "turn_rate_limit_rps",
        "max_turn_rate_rps",
        "inside_corner_max_rad",
        "outside_corner_min_rad",
        "aimpoint_distance_m",
        "inside_corner_turn_max_rad",
        "behind_angle_rad",
        "path_check_angle_rad",
        "path_check_range_frac",
        "corner_probe_m",
    ];

    /// A mutable reference to the parameter called `name`, or `None` for an unknown name.
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "los_parallel_tol_rad" => &mut self.los_parallel_tol_rad,
            "off_target_tol_rad" => &mut self.off_target_tol_rad,
            "on_target_tol_rad" => &mut self.on_target_tol_rad,
            "nearly_parallel_tol_rad" => &mut self.nearly_parallel_tol_rad,
            "parallel_tol_rad" => &mut self.parallel_tol_rad,
            "same_heading_tol_rad" => &mut self.same_heading_tol_rad,
            "turn_gain_per_s" => &mut self.turn_gain_per_s,
            "turn_rate_limit_rps" => &mut self.turn_rate_limit_rps,
            "max_turn_rate_rps" => &mut self.max_turn_rate_rps,
            "inside_corner_max_rad" => &mut self.inside_corner_max_rad,
            "outside_corner_min_rad" => &mut self.outside_corner_min_rad,
            "aimpoint_distance_m" => &mut self.aimpoint_distance_m,
            "inside_corner_turn_max_rad" => &mut self.inside_corner_turn_max_rad,
            "behind_angle_rad" => &mut self.behind_angle_rad,
            "path_check_angle_rad" => &mut self.path_check_angle_rad,
            "path_check_range_frac" => &mut self.path_check_range_frac,
            "corner_probe_m" => &mut self.corner_probe_m,
            _ => return None,
        })
    }

    /// The m-files' `1 - cos(x) <= tol^2/2` tests, so `los_parallel_tol_rad = 0.05` gives
    /// (to rounding) their 0.00125 and `same_heading_tol_rad = 0.02` their 0.0002.
    pub(crate) fn one_minus_cos_bound(tol_rad: f64) -> f64 {
        tol_rad * tol_rad / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_resolves_and_m_file_thresholds_are_exact() {
        let mut p = ThesisParams::default();
        for n in ThesisParams::NAMES {
            assert!(p.field_mut(n).is_some(), "{n}");
        }
        assert!(p.field_mut("no_such_gain").is_none());
        assert!((ThesisParams::one_minus_cos_bound(0.05) - 0.00125).abs() < 1e-15);
        assert!((ThesisParams::one_minus_cos_bound(0.02) - 0.0002).abs() < 1e-15);
    }
}
