//! The kernel's BSSRDF model (`translucent::bssrdf`, module docs) evaluated in f64 without
//! tables: the second-collision density and lobe from the quadrature of [`crate::density`] at
//! every point of the refracted outgoing ray, and a dense deterministic quadrature along the
//! ray. It is what the kernel's f32, table-interpolated, few-sample evaluation is measured
//! against in the robustness tests; it is far too slow for anything else (about `nodes ×
//! intervals` exponentials per channel).

use crate::correlation::f64_extrapolate;
use crate::density::second_collisions;
use crate::optics64 as o;
use glam::DVec3;
use std::f64::consts::PI;

/// One channel of a material, in the kernel's units (`σt` per scene unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel64 {
    /// Extinction coefficient, 1/scene-unit, `> 0`.
    pub sigma_t: f64,
    /// Single-scattering albedo in `[0, 1]`.
    pub albedo: f64,
    /// Henyey–Greenstein mean cosine in `(−1, 1)`.
    pub g: f64,
    /// `n_inside / n_outside`, `> 0`.
    pub eta: f64,
}

/// The geometry of one evaluation (the kernel's `Geometry` conventions), f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry64 {
    /// Entry point.
    pub xi: DVec3,
    /// Incident propagation direction (into the surface).
    pub wi: DVec3,
    /// Exit point.
    pub xo: DVec3,
    /// Outgoing propagation direction (out of the surface).
    pub wo: DVec3,
    /// Outward normal.
    pub n: DVec3,
}

impl Geometry64 {
    /// The kernel's f32 geometry, exactly, in f64.
    pub fn from_f32(g: &translucent::Geometry) -> Self {
        let d = |v: glam::Vec3| DVec3::new(v.x.into(), v.y.into(), v.z.into());
        Self {
            xi: d(g.xi),
            wi: d(g.wi),
            xo: d(g.xo),
            wo: d(g.wo),
            n: d(g.n),
        }
    }
}

/// Quadrature resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// Midpoint nodes along the ray (sinh map around the closest approach to the incident ray).
    pub nodes: usize,
    /// Simpson intervals of the second-collision quadrature at each node.
    pub intervals: usize,
    /// The density per volume is taken at `max(ρ, rho_reg)` (mean free paths): the kernel's
    /// regularisation `translucent::bssrdf::RHO_REG`, or 0 for the unregularised model.
    pub rho_reg: f64,
}

impl Resolution {
    /// Converged to ~1e−5 relative on the robustness tests' rays (they check it by doubling).
    pub const FINE: Self = Self {
        nodes: 3000,
        intervals: 256,
        rho_reg: translucent::bssrdf::RHO_REG as f64,
    };
}

/// `S₂` of the model, 1/(scene-unit²·sr): zero where the kernel documents zero (directions in
/// the wrong hemisphere or zero, total internal reflection).
pub fn double(m: &Channel64, geo: &Geometry64, res: Resolution) -> f64 {
    let n = geo.n.normalize_or_zero();
    let wi = geo.wi.normalize_or_zero();
    let wo = geo.wo.normalize_or_zero();
    if n == DVec3::ZERO || wi == DVec3::ZERO || wo == DVec3::ZERO {
        return 0.0;
    }
    let (cos_i, cos_o) = (-wi.dot(n), wo.dot(n));
    if !(cos_i > 0.0 && cos_o > 0.0) {
        return 0.0;
    }
    let (Some(ri), Some(down)) = (o::refract(wi, n, m.eta), o::refract(-wo, n, m.eta)) else {
        return 0.0;
    };
    let (ri, down) = (ri.normalize(), down.normalize());
    let fresnel = (1.0 - o::fresnel_dielectric(cos_i, m.eta))
        * (1.0 - o::fresnel_dielectric(cos_o, m.eta))
        / (m.eta * m.eta);
    let d = (geo.xo - geo.xi) * m.sigma_t;
    let integral = line_integral(m.g, d, ri, down, res);
    m.sigma_t * m.sigma_t * m.albedo * m.albedo * fresnel * integral
}

/// Orders ≥ 3 from `S₂` with the extrapolation `(a, b, p)` in f64: `σt² f(S₂/σt²)`.
pub fn multiple(m: &Channel64, s2: f64, abp: (f64, f64, f64)) -> f64 {
    let s = m.sigma_t * m.sigma_t;
    s * f64_extrapolate(s2 / s, abp.0, abp.1, abp.2)
}

/// `∫₀^∞ c₃(P(s)) p_P(−down) e^{−s} ds`, `P(s) = d + s·down` relative to the entry point.
fn line_integral(g: f64, d: DVec3, ri: DVec3, down: DVec3, res: Resolution) -> f64 {
    let up = -down;
    let map = crate::exact::RayMap::new(d, ri, down);
    let du = (map.u_hi - map.u_lo) / res.nodes as f64;
    let mut total = 0.0;
    for k in 0..res.nodes {
        let u = map.u_lo + du * (k as f64 + 0.5);
        let s = map.s(u);
        if s < 0.0 {
            continue;
        }
        let p = d + down * s;
        let z = p.dot(ri);
        let radial = p - ri * z;
        let rho = radial.length();
        let q = second_collisions(g, rho.max(1e-12), z, res.intervals);
        let c3 = q.d2d / (2.0 * PI * rho.max(res.rho_reg).max(1e-300));
        if c3.is_nan() || c3 <= 0.0 {
            continue;
        }
        let rho_hat = if rho > 0.0 { radial / rho } else { DVec3::ZERO };
        let mvec = (rho_hat * q.mean_dir[0] + ri * q.mean_dir[1]) * g;
        let m2 = mvec.length_squared();
        let den = 1.0 + m2 - 2.0 * mvec.dot(up);
        let phase = (1.0 - m2) / (4.0 * PI * den * den.sqrt());
        total += c3 * phase * (-s).exp() * map.jacobian(u) * du;
    }
    total
}
