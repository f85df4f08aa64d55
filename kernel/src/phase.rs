//! The Henyey–Greenstein phase function: evaluation and sampling by inversion.
//!
//! Owns the phase function and nothing else. Sign convention: `cos_theta` is the cosine of the
//! angle between the propagation direction *before* and *after* the scattering event, so
//! `g > 0` scatters forward (`cos_theta` near `+1` is likely) and `g < 0` backward.
//!
//! Both functions are written so that no step cancels: `1 + g² − 2gμ` is evaluated as
//! `(1 − g)² + 2g(1 − μ)` (or its mirror for `g < 0`), and the sampler returns `1 − μ` and `1 + μ`
//! as products of positive factors. There is therefore no `0/0` at `g = 0` (the textbook
//! inversion `(1 + g² − q²)/(2g)` has one and needs a branch for `|g| < 1e−3`; this one does
//! not), and both stay accurate as `|g| → 1` and `μ → ±1`.

use crate::frame::Frame;
use crate::math;
use glam::Vec3;

/// The largest `|g|` the phase function uses: the largest `f32` below 1. Inputs beyond it
/// (including `±1` and `±inf`) are clamped to `±G_MAX`.
pub const G_MAX: f32 = 1.0 - f32::EPSILON / 2.0;

const INV_FOUR_PI: f32 = 1.0 / (4.0 * core::f32::consts::PI);

/// Clamp `g` into `[−G_MAX, G_MAX]`, keeping NaN.
#[inline]
pub fn clamp_g(g: f32) -> f32 {
    math::clamp(g, -G_MAX, G_MAX)
}

/// `1 + g² − 2gμ`, cancellation-free; at least `(1 − |g|)² > 0` for clamped inputs.
#[inline]
fn hg_denominator(mu: f32, g: f32) -> f32 {
    if g >= 0.0 {
        let a = 1.0 - g;
        a * a + 2.0 * g * (1.0 - mu)
    } else {
        let a = 1.0 + g;
        a * a - 2.0 * g * (1.0 + mu)
    }
}

/// Henyey–Greenstein phase function `p(μ, g) = (1 − g²) / (4π (1 + g² − 2gμ)^{3/2})`, normalised
/// over the sphere (units 1/sr).
///
/// - `cos_theta` = `μ`, the cosine between the propagation directions before and after
///   scattering; clamped to `[−1, 1]`.
/// - `g` is the mean cosine; clamped to `[−G_MAX, G_MAX]` (so `g = ±1` gives a finite, very
///   sharp lobe rather than a delta).
///
/// Never panics; NaN in either argument gives NaN, any other input a finite positive value.
/// Accuracy: within `1e−5` relative of an `f64` evaluation of the same formula over
/// `g ∈ [−0.9999, 0.9999]`, `μ ∈ [−1, 1]` (measured by `tests/tests/primitives_vs_f64.rs`).
#[inline]
pub fn henyey_greenstein(cos_theta: f32, g: f32) -> f32 {
    let g = clamp_g(g);
    let mu = math::clamp(cos_theta, -1.0, 1.0);
    let den = hg_denominator(mu, g);
    (1.0 - g) * (1.0 + g) * INV_FOUR_PI / (den * math::sqrt(den))
}

/// A sampled scattering angle: `cos θ` and `sin θ`, both accurate (`sin θ` is not recomputed
/// from a rounded `cos θ`, so tiny angles of a strongly forward lobe keep their precision).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleSample {
    /// `cos θ ∈ [−1, 1]`.
    pub cos_theta: f32,
    /// `sin θ ∈ [0, 1]`.
    pub sin_theta: f32,
}

/// Sample `μ = cos θ` from the Henyey–Greenstein distribution by inverting its CDF:
/// `u = P(μ' ≤ μ)`, so `u = 0` gives `μ = −1` and `u = 1` gives `μ = +1` exactly.
///
/// The density of the returned `μ` is `2π · henyey_greenstein(μ, g)`.
/// - `g`: clamped to `[−G_MAX, G_MAX]`; `u`: clamped to `[0, 1]`.
/// - Never panics; NaN in either argument gives NaN fields, any other input a finite sample.
///
/// Accuracy: `1 − μ` and `1 + μ` are each computed to a few ulp as products of positive
/// factors, `1 − μ = 2(1−g)²(1−u)(1+gu)/D²`, `1 + μ = 2(1+g)²u(1−g(1−u))/D²`,
/// `D = 1 + g(2u − 1)`.
#[inline]
pub fn sample_henyey_greenstein(g: f32, u: f32) -> AngleSample {
    let g = clamp_g(g);
    let u = math::clamp(u, 0.0, 1.0);
    let v = 1.0 - u;
    // Each of these is a sum of non-negative terms for the sign of g it is used with.
    let (d, one_plus_gu, one_minus_gv) = if g >= 0.0 {
        ((1.0 - g) + 2.0 * g * u, 1.0 + g * u, (1.0 - g) + g * u)
    } else {
        ((1.0 + g) - 2.0 * g * v, (1.0 + g) - g * v, 1.0 - g * v)
    };
    let inv_d2 = 1.0 / (d * d);
    let a = 1.0 - g;
    let b = 1.0 + g;
    let one_minus_mu = 2.0 * a * a * v * one_plus_gu * inv_d2;
    let one_plus_mu = 2.0 * b * b * u * one_minus_gv * inv_d2;
    let cos_theta = if one_minus_mu <= one_plus_mu {
        1.0 - one_minus_mu
    } else {
        one_plus_mu - 1.0
    };
    let sin_theta = math::clamp(math::sqrt(one_minus_mu * one_plus_mu), 0.0, 1.0);
    AngleSample {
        cos_theta: math::clamp(cos_theta, -1.0, 1.0),
        sin_theta,
    }
}

/// Sample a propagation direction after scattering a photon travelling along `dir`:
/// `cos θ` from [`sample_henyey_greenstein`] with `u1`, azimuth `2π·u2`.
///
/// `dir` need not be unit (it is normalised by [`Frame::from_normal`], which falls back to `+z`
/// for a zero or non-finite vector). The result is a unit vector; its density over the sphere
/// is `henyey_greenstein(dir̂ · result, g)`. Never panics.
#[inline]
pub fn sample_henyey_greenstein_direction(dir: Vec3, g: f32, u1: f32, u2: f32) -> Vec3 {
    let s = sample_henyey_greenstein(g, u1);
    let (sin_phi, cos_phi) = math::sin_cos(2.0 * core::f32::consts::PI * math::clamp(u2, 0.0, 1.0));
    Frame::from_normal(dir).to_world(Vec3::new(
        s.sin_theta * cos_phi,
        s.sin_theta * sin_phi,
        s.cos_theta,
    ))
}
