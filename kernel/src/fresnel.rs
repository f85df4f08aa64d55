//! Exact unpolarised Fresnel reflectance of a smooth dielectric interface.
//!
//! Owns reflectance only (transmission is `1 − F`). The textbook form
//! `r_s = (cos_i − η cos_t)/(cos_i + η cos_t)` cancels near `η = 1`; here both amplitudes are
//! rewritten with the difference of squares factored out,
//! `r_s = (1 − η²)/(cos_i + k)²`, `r_p = (η² − 1)(cos_i²(η² + 1) − 1)/(η² cos_i + k)²`,
//! `k = η cos_t = √(η² − 1 + cos_i²)`, so `F` keeps its relative accuracy as `η → 1`.

use crate::math;

/// Smallest relative index used; smaller (positive) `η` is clamped to it.
pub const ETA_MIN: f32 = 1.0e-4;
/// Largest relative index used; larger `η` (and `+inf`) is clamped to it.
pub const ETA_MAX: f32 = 1.0e4;

/// Clamp a relative index of refraction into `[ETA_MIN, ETA_MAX]`. Zero and negative values
/// (not a physical interface) are taken as `ETA_MIN`, i.e. total reflection except at normal
/// incidence; NaN stays NaN.
#[inline]
pub fn clamp_eta(eta: f32) -> f32 {
    if eta.is_nan() {
        eta
    } else {
        math::clamp(eta, ETA_MIN, ETA_MAX)
    }
}

/// Unpolarised reflectance `F = (r_s² + r_p²)/2` of light arriving with `cos_i` (the cosine of
/// the angle between the arriving ray and the normal) at an interface with relative index
/// `η = n_beyond / n_before`.
///
/// - `cos_i`: its absolute value is used, clamped to `1`.
/// - `η`: clamped by [`clamp_eta`]. `η = 1` gives exactly `0`; for `η < 1`, angles beyond the
///   critical angle `sin θ_c = η` give exactly `1` (total internal reflection).
/// - Result in `[0, 1]`; equal for the two sides of a refracted pair,
///   `F(cos_i, η) = F(cos_t, 1/η)`.
///
/// Never panics; NaN in gives NaN. Accuracy: within `1e−5` relative of an `f64` evaluation of
/// the textbook formula wherever `F > 1e−6` (`tests/tests/primitives_vs_f64.rs`).
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let eta = clamp_eta(eta);
    if eta == 1.0 {
        return 0.0;
    }
    let c = math::clamp(cos_i.abs(), 0.0, 1.0);
    let e2m1 = (eta - 1.0) * (eta + 1.0);
    let k2 = e2m1 + c * c;
    if k2 <= 0.0 {
        return 1.0;
    }
    let k = math::sqrt(k2);
    let eta2 = eta * eta;
    let ds = c + k;
    let dp = eta2 * c + k;
    let rs = -e2m1 / (ds * ds);
    let rp = e2m1 * (c * c * (eta2 + 1.0) - 1.0) / (dp * dp);
    math::clamp(0.5 * (rs * rs + rp * rp), 0.0, 1.0)
}
