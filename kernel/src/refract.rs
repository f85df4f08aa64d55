//! Refraction by Snell's law, `sin θ_t = sin θ_i / η` with `η = n_beyond / n_before`.
//!
//! Owns the geometry of crossing a smooth interface; the energy bookkeeping (Fresnel, the
//! `1/η²` radiance scaling) belongs to the callers.

use crate::fresnel::clamp_eta;
use crate::math;
use glam::Vec3;

/// `cos θ_t` of the transmitted ray for a ray arriving with `cos θ_i = cos_i` at an interface
/// of relative index `η`, or `None` on total internal reflection.
///
/// - `cos_i`: its absolute value is used, clamped to `1`; the result is non-negative.
/// - `η`: clamped by [`crate::fresnel::clamp_eta`]. At exactly the critical angle the result is
///   `Some(0.0)`; beyond it, `None`. `η = 1` returns `cos_i` unchanged (bit for bit).
///
/// Computed as `√(η² − 1 + cos_i²)/η`, which is exact at `η = 1`. Never panics; NaN in gives
/// `Some(NaN)`.
#[inline]
pub fn refract_cos(cos_i: f32, eta: f32) -> Option<f32> {
    let eta = clamp_eta(eta);
    let c = math::clamp(cos_i.abs(), 0.0, 1.0);
    if eta == 1.0 {
        return Some(c);
    }
    let k2 = (eta - 1.0) * (eta + 1.0) + c * c;
    if k2 < 0.0 {
        return None;
    }
    Some(math::clamp(math::sqrt(k2) / eta, 0.0, 1.0))
}

/// The propagation direction after crossing the interface, or `None` on total internal
/// reflection.
///
/// - `dir`: unit propagation direction of the arriving light.
/// - `normal`: unit surface normal, on either side: it is flipped to face the arriving light.
/// - `η = n_beyond / n_before` (beyond = the side `dir` goes into).
///
/// Returns `dir/η + (cos_i/η − cos_t)·n̂` with `n̂` facing the light: in the plane of `dir` and
/// the normal, tangential component scaled by `1/η` (Snell), unit if the inputs are. The map is
/// reversible: `refract(t, normal, 1/η) = dir`. Never panics; non-unit inputs give a finite but
/// meaningless direction; NaN in gives NaN components.
#[inline]
pub fn refract(dir: Vec3, normal: Vec3, eta: f32) -> Option<Vec3> {
    let mut n = normal;
    let mut cos_i = -dir.dot(n);
    if cos_i < 0.0 {
        n = -n;
        cos_i = -cos_i;
    }
    let cos_t = refract_cos(cos_i, eta)?;
    let inv_eta = 1.0 / clamp_eta(eta);
    Some(dir * inv_eta + n * (cos_i * inv_eta - cos_t))
}
