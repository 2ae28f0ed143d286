//! WGS84 geodetic coordinates to a local east/north/up tangent plane.

use mavguide_core::Vec2;

/// WGS84 semi-major axis, metres.
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;

/// Geodetic latitude/longitude (degrees, height 0) to Earth-centred Earth-fixed metres.
pub fn geodetic_to_ecef(lat_deg: f64, lon_deg: f64) -> [f64; 3] {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (lat, lon) = (lat_deg.to_radians(), lon_deg.to_radians());
    let (sl, cl) = lat.sin_cos();
    let n = WGS84_A / (1.0 - e2 * sl * sl).sqrt();
    [n * cl * lon.cos(), n * cl * lon.sin(), n * (1.0 - e2) * sl]
}

/// The point at `lat_deg`, `lon_deg` (height 0) in the east/north plane tangent to the WGS84
/// ellipsoid at the origin (`origin_lat_deg`, `origin_lon_deg`), metres: geodetic -> ECEF ->
/// ENU; the up component is dropped.
pub fn geodetic_to_local(
    lat_deg: f64,
    lon_deg: f64,
    origin_lat_deg: f64,
    origin_lon_deg: f64,
) -> Vec2 {
    let p = geodetic_to_ecef(lat_deg, lon_deg);
    let o = geodetic_to_ecef(origin_lat_deg, origin_lon_deg);
    let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
    let (sl, cl) = origin_lat_deg.to_radians().sin_cos();
    let (so, co) = origin_lon_deg.to_radians().sin_cos();
    let east = -so * d[0] + co * d[1];
    let north = -sl * co * d[0] - sl * so * d[1] + cl * d[2];
    Vec2::new(east, north)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_offsets_match_the_ellipsoid_radii() {
        let (lat, lon) = (42.37_f64, -71.1_f64);
        let e2 = WGS84_F * (2.0 - WGS84_F);
        let s2 = lat.to_radians().sin().powi(2);
        // Meridian radius of curvature and prime-vertical radius at 42.37 deg.
        let m = WGS84_A * (1.0 - e2) / (1.0 - e2 * s2).powf(1.5);
        let n = WGS84_A / (1.0 - e2 * s2).sqrt();
        let dr = 0.001_f64.to_radians();

        let p = geodetic_to_local(lat + 0.001, lon, lat, lon);
        assert!((p.north - m * dr).abs() < 0.01, "{p:?} vs {}", m * dr);
        assert!((p.north - 111.0).abs() < 0.5, "{p:?}");
        assert!(p.east.abs() < 1e-6);

        let p = geodetic_to_local(lat, lon + 0.001, lat, lon);
        let want = n * lat.to_radians().cos() * dr;
        assert!((p.east - want).abs() < 0.01, "{p:?} vs {want}");
        // ~82.4 m on the ellipsoid (a sphere of radius 6371 km would give 82.1 m).
        assert!((p.east - 82.1).abs() < 0.5, "{p:?}");
        // The tangent plane drops below the point by d^2 / 2R: a few mm north here.
        assert!(p.north.abs() < 0.01, "{p:?}");

        let o = geodetic_to_local(lat, lon, lat, lon);
        assert_eq!(o, Vec2::new(0.0, 0.0));
    }
}
