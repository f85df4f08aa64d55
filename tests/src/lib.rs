//! Workspace-level tests live in `tests/`; this library holds helpers they share.

pub use baker::quadrature::gauss_legendre_8;

use translucent::{Evaluation, Vec3};

/// The unit direction at `theta_deg` from `+z` (`up`) or `−z` and azimuth `phi_deg` from `+x`.
pub fn dir(theta_deg: f32, phi_deg: f32, up: bool) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    let z = if up { t.cos() } else { -t.cos() };
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), z)
}

/// Every value of an evaluation (both orders, all channels) finite and `≥ 0`.
pub fn finite_non_negative(e: &Evaluation) -> bool {
    e.double
        .iter()
        .chain(&e.multiple)
        .all(|x| x.is_finite() && *x >= 0.0)
}

/// The README's Rust code blocks, compiled and run as doctests.
#[doc = include_str!("../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
