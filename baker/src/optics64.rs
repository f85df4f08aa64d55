//! `f64` reference optics: the textbook formulas, written plainly.
//!
//! These are deliberately independent of the kernel's `f32` rewrites: the simulator uses them,
//! so the reference does not inherit a kernel bug, and the accuracy sweeps compare the kernel
//! against them.

use glam::DVec3;
use std::f64::consts::PI;

/// Henyey–Greenstein `(1 − g²) / (4π (1 + g² − 2gμ)^{3/2})`, 1/sr.
pub fn henyey_greenstein(mu: f64, g: f64) -> f64 {
    (1.0 - g * g)
        / (4.0 * PI * {
            let den = 1.0 + g * g - 2.0 * g * mu;
            den * den.sqrt()
        })
}

/// Inverse CDF of the HG distribution of `μ`: `u = P(μ' ≤ μ)`.
///
/// Textbook inversion `(1 + g² − ((1 − g²)/(1 + g(2u − 1)))²)/(2g)`; for `|g| < 1e−5` its
/// first-order expansion `s + 1.5g(1 − s²)`, `s = 2u − 1` (error `O(g²) < 1e−10`).
pub fn sample_henyey_greenstein(g: f64, u: f64) -> f64 {
    let s = 2.0 * u - 1.0;
    let mu = if g.abs() < 1e-5 {
        s + 1.5 * g * (1.0 - s * s)
    } else {
        let q = (1.0 - g * g) / (1.0 + g * s);
        (1.0 + g * g - q * q) / (2.0 * g)
    };
    mu.clamp(-1.0, 1.0)
}

/// CDF of `μ` under HG: `P(μ' ≤ μ)` in closed form.
pub fn henyey_greenstein_cdf(mu: f64, g: f64) -> f64 {
    if g.abs() < 1e-9 {
        return 0.5 * (mu + 1.0);
    }
    (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 + g * g - 2.0 * g * mu).sqrt() - 1.0 / (1.0 + g))
}

/// Unpolarised Fresnel reflectance, `η = n_beyond / n_before`, textbook form.
pub fn fresnel_dielectric(cos_i: f64, eta: f64) -> f64 {
    if eta == 1.0 {
        return 0.0;
    }
    let c = cos_i.abs().min(1.0);
    let Some(ct) = refract_cos(c, eta) else {
        return 1.0;
    };
    let rs = (c - eta * ct) / (c + eta * ct);
    let rp = (eta * c - ct) / (eta * c + ct);
    0.5 * (rs * rs + rp * rp)
}

/// `cos θ_t` by Snell's law, `None` on total internal reflection.
///
/// `1 − sin²θ_t` is formed as `((η − 1)(η + 1) + cos²θ_i)/η²` rather than `1 − (1 − cos²)/η²`:
/// the latter loses all digits of a grazing `cos θ_i < 1e−8` even in `f64`.
pub fn refract_cos(cos_i: f64, eta: f64) -> Option<f64> {
    let c = cos_i.abs().min(1.0);
    let k2 = (eta - 1.0) * (eta + 1.0) + c * c;
    if k2 < 0.0 {
        None
    } else {
        Some(k2.sqrt() / eta)
    }
}

/// Refracted propagation direction; `normal` is flipped to face the arriving light.
pub fn refract(dir: DVec3, normal: DVec3, eta: f64) -> Option<DVec3> {
    let mut n = normal;
    let mut cos_i = -dir.dot(n);
    if cos_i < 0.0 {
        n = -n;
        cos_i = -cos_i;
    }
    let cos_t = refract_cos(cos_i, eta)?;
    Some(dir / eta + n * (cos_i / eta - cos_t))
}

/// An orthonormal basis `(t, b)` completing the unit vector `n` (Duff et al. 2017).
pub fn basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        DVec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}
