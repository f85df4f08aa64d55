//! Exact double scattering at a point: the noise-free reference that the kernel's `double` is
//! measured against (no density table, no lobe fit, internal reflection included).
//!
//! Reduced units (lengths × `σt`), the kernel's conventions (`translucent::bssrdf`): entry at
//! `xi`, refracted incident direction `a` (into the medium), exit at `xo` towards `ωo`, `ω′o`
//! the refracted outgoing propagation direction inside and `P(s) = xo − s ω′o` the points of the
//! refracted outgoing ray. Exactly two scattering events:
//!
//! `S₂ = σt² · T(θi) · α² · T(θo)/η² · ∫₀^∞ e^{−s} [I_a(P(s)) + I_a*(P(s))] ds`,
//!
//! `I_a(P) = ∫₀^∞ e^{−t} p(a·û) · e^{−ℓ}/ℓ² · p(û·ω′o) dt`, with `Q = xi + t a` the first
//! collision, `ℓ = |P − Q|` and `û = (P − Q)/ℓ` the direction of the flight between the two
//! collisions (the half-space is convex: the segment stays inside).
//!
//! `I_a*` is the same integral for the flights that reflect internally at the surface once on
//! their way from `Q` to `P`: by the mirror-image construction they are straight flights from the
//! image `Q* = xi + t a*` of `Q` (`a*` the mirror image of `a` across the surface), of length
//! `|P − Q*|`, arriving along `û* = (P − Q*)/|P − Q*|`, leaving `Q` along the mirror image of `û*`
//! (so the first phase function sees `a·mirror(û*) = a*·û*`), weighted by the internal Fresnel
//! reflectance `R(|û*·n|)` of that very flight (1 beyond the critical angle). A flight reflects
//! at most once: after a reflection it runs away from the surface. For `η = 1`, `R = 0`.
//!
//! Quadrature: in each inner integral `t = z + ρ tan ψ` (`z`, `ρ` the coordinates of `P` along
//! and around the axis), which turns `dt/ℓ² = dψ/ρ` and leaves a smooth integrand in
//! `ψ ∈ [−atan(z/ρ), π/2]`; the outer integral runs on the sinh map of `crate::reference64`
//! centred on the ray's closest approach to the incident axis, which flattens the `1/ρ` peak.
//! Both are globally adaptive Gauss–Kronrod 7/15 ([`crate::quadrature::adaptive`]). The value is
//! infinite on the singular set (the outgoing refracted ray crossing the incident one, NOTES §5);
//! near it the result stays finite and converged as long as the miss distance is above
//! [`MISS_FLOOR`], and on it it is the value at that miss distance.

use crate::optics64 as o;
use crate::quadrature::adaptive;
use crate::reference64::{Channel64, Geometry64};
use glam::DVec3;
use std::f64::consts::FRAC_PI_2;

/// Accuracy requested from the two nested quadratures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance of the outer (ray) integral.
    pub outer: f64,
    /// Relative tolerance of each inner (first-collision) integral.
    pub inner: f64,
    /// Most Gauss–Kronrod panels per integral (caps the cost next to the singular set).
    pub max_panels: usize,
    /// Initial equal panels of the outer and of each inner integral (a feature narrower than
    /// a panel's node spacing can be missed: more is safer and slower).
    pub initial: [usize; 2],
}

impl Tolerance {
    /// Converged to ~1e−7 relative (the tests check it against a tighter run).
    pub const FINE: Self = Self {
        outer: 1e-8,
        inner: 1e-10,
        max_panels: 400,
        initial: [16, 8],
    };
    /// ~1e−5 relative, several times faster: for bin averages and sweeps.
    pub const FAST: Self = Self {
        outer: 1e-6,
        inner: 1e-8,
        max_panels: 200,
        initial: [16, 8],
    };
    /// ~1e−3 relative at single points, ~10× cheaper than [`Self::FAST`]: for averages over
    /// many points whose own quadrature error is larger (bin averages).
    pub const ENERGY: Self = Self {
        outer: 1e-4,
        inner: 1e-6,
        max_panels: 60,
        initial: [4, 2],
    };
}

/// Exact double scattering at one point, 1/(scene-unit²·sr) per unit incident power, entry and
/// exit Fresnel included.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Double {
    /// Flights from the first to the second collision that stay inside.
    pub direct: f64,
    /// Flights that reflect internally at the surface once (zero for `η = 1`).
    pub reflected: f64,
    /// The outer quadrature's error estimate (same units).
    pub error: f64,
}

impl Double {
    /// `direct + reflected`.
    pub fn total(&self) -> f64 {
        self.direct + self.reflected
    }
}

/// Distances from the incident axis below this (mean free paths) count as this: on the singular
/// set the true value is infinite (a logarithmic divergence in the miss distance), and there
/// the reference returns the value of a ray missing the axis by about this much.
pub const MISS_FLOOR: f64 = 1e-9;

/// The sinh map of the outgoing refracted ray `P(s) = d + s·down` (reduced units, relative to the
/// entry point) around its closest approach to the incident axis `t·a`:
/// `s = centre + h sinh u`, `h` the miss distance over the sine of the rays' angle (clamped to
/// `[MISS_FLOOR, 1]`), `u ∈ [u_lo, u_hi]` covering `s ∈ [0, centre + 60]` (beyond, `e^{−s}`
/// leaves less than 1e−26). It flattens the `1/ρ` peak of the integrand at the closest approach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RayMap {
    pub(crate) centre: f64,
    pub(crate) h: f64,
    pub(crate) u_lo: f64,
    pub(crate) u_hi: f64,
}

impl RayMap {
    pub(crate) fn new(d: DVec3, a: DVec3, down: DVec3) -> Self {
        let b = down.dot(a);
        let sin2 = (1.0 - b * b).max(0.0);
        let centre = if sin2 > 1e-12 {
            ((b * d.dot(a) - d.dot(down)) / sin2).max(0.0)
        } else {
            0.0
        };
        let miss = {
            let p = d + down * centre;
            (p - a * p.dot(a)).length()
        };
        let h = (miss / sin2.sqrt().max(1e-9)).clamp(MISS_FLOOR, 1.0);
        Self {
            centre,
            h,
            u_lo: (-centre / h).asinh(),
            u_hi: (60.0 / h).asinh(),
        }
    }

    /// The ray parameter at `u` (may be slightly below 0 at `u_lo` by rounding).
    pub(crate) fn s(&self, u: f64) -> f64 {
        self.centre + self.h * u.sinh()
    }

    /// `ds/du`.
    pub(crate) fn jacobian(&self, u: f64) -> f64 {
        self.h * u.cosh()
    }
}

fn mirror(v: DVec3, n: DVec3) -> DVec3 {
    v - n * (2.0 * v.dot(n))
}

/// `I(P)` for the axis `a` through the entry point; `reflect` adds the Fresnel weight of the
/// mirrored flight (module docs). `up = ω′o`.
fn inner(
    p: DVec3,
    axis: DVec3,
    up: DVec3,
    n: DVec3,
    m: &Channel64,
    reflect: bool,
    tol: Tolerance,
) -> f64 {
    let z = p.dot(axis);
    let radial = p - axis * z;
    let mut rho = radial.length();
    let rho_hat = if rho > 1e-300 {
        radial / rho
    } else {
        o::basis(axis).0
    };
    rho = rho.max(MISS_FLOOR);
    let psi0 = (-z).atan2(rho);
    let inv_eta = 1.0 / m.eta;
    let f = |psi: f64| {
        let (s, c) = psi.sin_cos();
        // t + ℓ = z + ρ (1 + sin ψ)/cos ψ = z + ρ tan(π/4 + ψ/2): no 0/0 at ψ → π/2.
        let path = z + rho * (0.25 * std::f64::consts::PI + 0.5 * psi).tan();
        if !(path.is_finite() && c > 0.0) {
            return 0.0;
        }
        let u = rho_hat * c - axis * s;
        let mut w =
            (-path).exp() * o::henyey_greenstein(-s, m.g) * o::henyey_greenstein(u.dot(up), m.g);
        if reflect {
            w *= o::fresnel_dielectric(u.dot(n), inv_eta);
        }
        w
    };
    adaptive(
        f,
        psi0,
        FRAC_PI_2,
        tol.initial[1],
        tol.inner,
        0.0,
        tol.max_panels,
    )
    .value
        / rho
}

/// Exact `S₂` (module docs); zero where the kernel documents zero (directions in the wrong
/// hemisphere or zero, no refracted outgoing direction).
pub fn double(m: &Channel64, geo: &Geometry64, tol: Tolerance) -> Double {
    let n = geo.n.normalize_or_zero();
    let wi = geo.wi.normalize_or_zero();
    let wo = geo.wo.normalize_or_zero();
    if n == DVec3::ZERO || wi == DVec3::ZERO || wo == DVec3::ZERO {
        return Double::default();
    }
    let (cos_i, cos_o) = (-wi.dot(n), wo.dot(n));
    if !(cos_i > 0.0 && cos_o > 0.0) {
        return Double::default();
    }
    let (Some(a), Some(down)) = (o::refract(wi, n, m.eta), o::refract(-wo, n, m.eta)) else {
        return Double::default();
    };
    let (a, down) = (a.normalize(), down.normalize());
    let (a_star, up) = (mirror(a, n), -down);
    let scale = m.sigma_t
        * m.sigma_t
        * m.albedo
        * m.albedo
        * (1.0 - o::fresnel_dielectric(cos_i, m.eta))
        * (1.0 - o::fresnel_dielectric(cos_o, m.eta))
        / (m.eta * m.eta);
    let d = (geo.xo - geo.xi) * m.sigma_t;
    let map = RayMap::new(d, a, down);
    let reflect = m.eta != 1.0;
    let (mut parts, mut error) = ([0.0f64; 2], 0.0);
    for (k, part) in parts.iter_mut().enumerate() {
        if k == 1 && !reflect {
            continue;
        }
        let axis = if k == 0 { a } else { a_star };
        let f = |u: f64| {
            let s = map.s(u).max(0.0);
            let p = d + down * s;
            (-s).exp() * inner(p, axis, up, n, m, k == 1, tol) * map.jacobian(u)
        };
        let r = adaptive(
            f,
            map.u_lo,
            map.u_hi,
            tol.initial[0],
            tol.outer,
            0.0,
            tol.max_panels,
        );
        *part = r.value;
        error += r.error;
    }
    Double {
        direct: scale * parts[0],
        reflected: scale * parts[1],
        error: scale * error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrong_hemispheres_give_zero() {
        let m = Channel64 {
            sigma_t: 1.0,
            albedo: 0.9,
            g: 0.3,
            eta: 1.3,
        };
        let geo = Geometry64 {
            xi: DVec3::ZERO,
            wi: DVec3::new(0.0, 0.0, 1.0),
            xo: DVec3::new(1.0, 0.0, 0.0),
            wo: DVec3::Z,
            n: DVec3::Z,
        };
        assert_eq!(double(&m, &geo, Tolerance::FAST), Double::default());
    }
}
