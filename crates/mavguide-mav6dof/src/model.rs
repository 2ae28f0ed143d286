//! A validated parameter set together with the constants derived from it once (chord, aspect
//! ratio, the inertia combinations Γ1…Γ8 of Beard & McLain).

use crate::params::{MavParams, ParamError};

/// A validated [`MavParams`] with its derived constants. Everything that evaluates the model
/// takes a `&Model`.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    params: MavParams,
    /// Reference chord c = S/b, m.
    pub chord_m: f64,
    /// Aspect ratio b²/S.
    pub aspect_ratio: f64,
    /// Γ1 … Γ8 of Beard & McLain (index 0 = Γ1).
    pub gamma: [f64; 8],
}

impl Model {
    /// Validates `params` and derives the constants.
    pub fn new(params: MavParams) -> Result<Self, ParamError> {
        params.validate()?;
        let m = &params.mass;
        let (jx, jy, jz, jxz) = (m.jx_kgm2, m.jy_kgm2, m.jz_kgm2, m.jxz_kgm2);
        let g = jx * jz - jxz * jxz;
        let gamma = [
            jxz * (jx - jy + jz) / g,
            (jz * (jz - jy) + jxz * jxz) / g,
            jz / g,
            jxz / g,
            (jz - jx) / jy,
            jxz / jy,
            ((jx - jy) * jx + jxz * jxz) / g,
            jx / g,
        ];
        Ok(Self {
            chord_m: params.geometry.chord_m(),
            aspect_ratio: params.geometry.aspect_ratio(),
            gamma,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &MavParams {
        &self.params
    }

    /// Weight m·g, N.
    pub fn weight_n(&self) -> f64 {
        self.params.mass.mass_kg * self.params.atmosphere.gravity_mps2
    }

    /// Dynamic pressure times area q̄S at airspeed `v`, N.
    pub fn qbar_s(&self, v: f64) -> f64 {
        0.5 * self.params.atmosphere.density_kg_m3 * v * v * self.params.geometry.area_m2
    }
}
