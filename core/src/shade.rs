//! The report's semi-gloss shading equation, for one surface point.

use crate::math;

/// The quantities at a surface point that the shading equation needs,
/// all dot products of unit vectors: `m` the outward normal, `v` toward
/// the eye, `l` toward the light.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Geometry {
    /// `m . l`
    pub ml: f32,
    /// `m . v`
    pub mv: f32,
    /// `v . l`
    pub vl: f32,
}

/// Linear brightness `B = k*A + direct` of a point of a sphere with albedo
/// `a`, specular proportion `s` and shininess `n`; `floor` is `k*A`.
///
/// `lit` says the point faces the light and nothing shadows it. Two clamps
/// are no-ops in exact arithmetic and only absorb rounding: `Cgl = R.v` is
/// at most 1 (so `Cgl^n` cannot blow up for a huge `n`), and the mixed
/// reflectance `s*spec + (1-s)*(m.l)` is at most 1 (so `B <= k*A + a`).
pub(crate) fn brightness(g: Geometry, lit: bool, a: f32, s: f32, n: f32, floor: f32) -> f32 {
    if !lit {
        return floor;
    }
    let cgl = 2.0 * g.ml * g.mv - g.vl;
    let spec = if cgl > 0.0 {
        math::powf(math::min(cgl, 1.0), n)
    } else {
        0.0
    };
    let reflectance = math::min(s * spec + (1.0 - s) * g.ml, 1.0);
    floor + a * reflectance
}
