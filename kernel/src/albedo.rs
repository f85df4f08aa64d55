//! The diffuse reflectance of a material at normal incidence, per scattering order — the
//! effective albedo `ρ_eff` renderers use to normalise a radial pdf, to choose a channel, and
//! to invert an artist's surface colour into a single-scattering albedo
//! ([`crate::Material::from_surface_albedo`]).
//!
//! Per unit power arriving along the normal, entry and exit Fresnel included (the specular
//! reflection of the surface excluded), on the half-space of [`crate::bssrdf`], `σt = 1`:
//! - **single** (`R₁`) and **double** (`R₂`) scattering: the plane-parallel integrals, exact up
//!   to their quadrature. With `μ′` the cosine of the flight between the collisions (up is
//!   positive), `μo` that of the exit flight inside, `T` the exit transmission, `R` the internal
//!   reflectance and `P(a, b)` the Henyey–Greenstein phase function integrated over the
//!   azimuth between directions of cosines `a` and `b` (closed form, the complete elliptic
//!   integral `E`), the depths integrate in closed form:
//!   `R₁ = (1 − F) α 2π ∫ p(−μo) T(μo) μo/(1 + μo) dμo`;
//!   `R₂ = (1 − F) α² ∫ dω′ p(−μ′) ∫ dμo T(μo) [P(μ′, μo) G(μ′, μo) + R(μ′) μ′/(1 + μ′) ·
//!   μo/(μo + μ′) · P(−μ′, μo)]` (the second term for `μ′ > 0`: the flights that reflect
//!   internally before the second collision), `G = μo²/((1 + μo)(μo + |μ′|))` going down and
//!   `μo/((1 + μo)(1 + μ′))` going up. The outer integral is taken in the first phase
//!   function's own CDF (so its peak costs nothing), in panels that end where `G` and `R`
//!   change form (`μ′ = 0`, `μ′ = μc`), nodes clustered logarithmically towards those ends; the
//!   inner one in a logarithmic map around `μo = |μ′|`, where `P` peaks.
//! - **multiple** (`R≥3`): the profile table's exit flux integrated over the surface, the same
//!   table and lookup [`crate::Prepared::evaluate`] uses (`∫ E(r) 2πr dr`, in `ln r`).
//!
//! `tests/tests/albedo.rs` measures each against the simulator's analog escapes. Never panics,
//! never allocates; `reflectance` costs about a millisecond (`baker albedo` prints it).

use crate::fresnel::fresnel_dielectric;
use crate::math;
use crate::nested::gauss_legendre as gauss_legendre_nodes;
use crate::phase::{clamp_g, sample_henyey_greenstein};
use crate::profile::ProfileTable;

/// The diffuse reflectance of one channel at normal incidence, per order (module docs), per
/// unit incident power.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reflectance {
    /// Exactly one scattering event (`R₁`; not part of [`crate::Prepared::evaluate`], which
    /// leaves single scattering to the renderer).
    pub single: f32,
    /// Exactly two (`R₂`).
    pub double: f32,
    /// Three or more (`R≥3`), from the profile table.
    pub multiple: f32,
}

impl Reflectance {
    /// All orders: `single + double + multiple`, the effective albedo.
    pub fn total(&self) -> f32 {
        self.single + self.double + self.multiple
    }

    /// Orders ≥ 2: what [`crate::Prepared::evaluate`] integrates to.
    pub fn orders_ge2(&self) -> f32 {
        self.double + self.multiple
    }
}

/// `(1 − g²)/(4π)`.
fn hg_norm(g: f32) -> f32 {
    (1.0 - g) * (1.0 + g) * (1.0 / (4.0 * core::f32::consts::PI))
}

/// The complete elliptic integral of the second kind `E(k)` from `k²` and `k′ = √(1 − k²)`
/// (given apart, so that `k′ → 0` keeps its precision), by the arithmetic–geometric mean.
fn elliptic_e(k2: f32, k_prime: f32) -> f32 {
    let (mut a, mut b) = (1.0f32, k_prime);
    let mut sum = 0.5 * k2;
    let mut pow = 0.5f32;
    for _ in 0..10 {
        let c = 0.5 * (a - b);
        (a, b) = (0.5 * (a + b), math::sqrt(a * b));
        pow *= 2.0;
        sum += pow * c * c;
    }
    core::f32::consts::FRAC_PI_2 / a * (1.0 - sum)
}

/// `P(a, b) = ∫₀^{2π} p(ω_a · ω_b) dφ`: the Henyey–Greenstein phase function between two
/// directions of cosines `a`, `b` (to the same axis), integrated over their azimuthal
/// difference. `4K E(k) / ((A − |B|) √(A + |B|))`, `A − B cos φ = 1 + g² − 2g ω_a·ω_b`,
/// `k² = 2|B|/(A + |B|)`; `A − |B|` is formed without cancellation.
fn phase_azimuthal(a: f32, b: f32, g: f32) -> f32 {
    let (sa, sb) = (
        math::sqrt_clamped(1.0 - a * a),
        math::sqrt_clamped(1.0 - b * b),
    );
    let bb = 2.0 * g.abs() * sa * sb;
    // The closest approach of the two cones: 1 − cos(θa ∓ θb) from the unit vectors'
    // differences, (1 − |g|)² + 2|g|(1 − cos).
    let near = if g >= 0.0 {
        0.5 * ((a - b) * (a - b) + (sa - sb) * (sa - sb))
    } else {
        0.5 * ((a + b) * (a + b) + (sa - sb) * (sa - sb))
    };
    let lo = (1.0 - g.abs()) * (1.0 - g.abs()) + 2.0 * g.abs() * near;
    let hi = lo + 2.0 * bb;
    let k2 = 2.0 * bb / hi;
    let e = elliptic_e(k2, math::sqrt(lo / hi));
    4.0 * hg_norm(g) * e / (lo * math::sqrt(hi))
}

/// `∫₀¹ f(t) dt` by `n` Gauss–Legendre nodes: `⌈n/16⌉` equal panels of at most 16 (the
/// kernel's table of rules stops at 16).
fn composite(n: u32, f: &impl Fn(f32) -> f32) -> f32 {
    let panels = n.div_ceil(16).max(1);
    let rule = gauss_legendre_nodes(n.div_ceil(panels));
    let h = 1.0 / panels as f32;
    let mut total = 0.0;
    for p in 0..panels {
        for &(t, wt) in rule {
            total += h * wt * f((p as f32 + t) * h);
        }
    }
    total
}

/// `∫ f` over `[lo, hi]` with `n` Gauss–Legendre nodes in a logarithmic map from `lo`
/// (`x = lo + w (e^{tL} − 1)`, `L = ln(1 + (hi − lo)/w)`), which resolves a peak of width `w`
/// at `lo`: the integral over the interval between `lo` and `hi` (either may be the larger),
/// nodes clustered at `lo`.
fn log_panel(lo: f32, hi: f32, w: f32, n: u32, f: &impl Fn(f32) -> f32) -> f32 {
    let span = (hi - lo).abs();
    if span == 0.0 || span.is_nan() {
        return 0.0;
    }
    let dir = if hi >= lo { 1.0 } else { -1.0 };
    let l = math::ln_1p(span / w);
    composite(n, &|t| {
        let e = math::exp(t * l);
        f(lo + dir * w * (e - 1.0)) * w * l * e
    })
}

/// The `u` of the first phase function's CDF where the flight cosine `μ′ = −cos θ(u)` is
/// `mu` (bisection on [`sample_henyey_greenstein`], which is monotone in `u`).
fn u_at(g: f32, mu: f32) -> f32 {
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..32 {
        let mid = 0.5 * (lo + hi);
        // μ′ falls as u rises.
        if -sample_henyey_greenstein(g, mid).cos_theta > mu {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `R₁ / ((1 − F) α)` and `R₂ / ((1 − F) α²)` of `(g, η)` (module docs), with `fine` times
/// the nodes in every integral (1 in use; the tests check convergence with 2).
fn single_double(g: f32, eta: f32, fine: u32) -> (f32, f32) {
    let g = clamp_g(g);
    let inv_eta = 1.0 / eta;
    // Exit flights inside with μo below the critical cosine stay inside (T = 0).
    let mu_c = if eta > 1.0 {
        math::sqrt_clamped(1.0 - inv_eta * inv_eta)
    } else {
        0.0
    };
    let t_out = |mu: f32| 1.0 - fresnel_dielectric(mu, inv_eta);
    let width = (1.0 - g.abs()).max(1e-3);
    // Single scattering: one integral over μo (its peak, for g < 0, at μo = 1).
    let single = 2.0
        * core::f32::consts::PI
        * log_panel(1.0, mu_c, width * width, 32 * fine, &|mu| {
            crate::phase::henyey_greenstein(-mu, g) * t_out(mu) * mu / (1.0 + mu)
        });
    // Double scattering: the inner integral over μo for a flight cosine μ′.
    let inner = |mp: f32| -> f32 {
        let m = mp.abs();
        let direct = |mu: f32| {
            let geometry = if mp < 0.0 {
                mu * mu / ((1.0 + mu) * (mu + m))
            } else {
                mu / ((1.0 + mu) * (1.0 + m))
            };
            let mut v = phase_azimuthal(mp, mu, g) * geometry;
            if mp > 0.0 {
                v += fresnel_dielectric(m, inv_eta) * m / (1.0 + m) * mu / (mu + m)
                    * phase_azimuthal(-mp, mu, g);
            }
            t_out(mu) * v
        };
        // P peaks at μo = |μ′| (width ~ (1 − |g|) sin θ) for the direct flights when g and
        // μ′ have the same sign, and for the reflected ones when g < 0; elsewhere it is smooth
        // there and the map is nearly linear.
        let peaked = (g > 0.0 && mp > 0.0) || (g < 0.0 && (mp < 0.0 || eta != 1.0));
        let w = if peaked {
            (width * math::sqrt_clamped(1.0 - m * m)).max(1e-4)
        } else {
            0.5
        };
        if m > mu_c {
            log_panel(m, 1.0, w, 16 * fine, &direct) + log_panel(m, mu_c, w, 16 * fine, &direct)
        } else {
            log_panel(mu_c, 1.0, w, 24 * fine, &direct)
        }
    };
    // Outer: u of the first phase function's CDF, in panels ending where μ′ = 0 (horizontal
    // flights, where the integrand is steepest) and μ′ = μc (where R changes form), nodes
    // clustered logarithmically towards those ends.
    let (u_c, u_0) = (u_at(g, mu_c), u_at(g, 0.0));
    let outer = |u: f32| inner(-sample_henyey_greenstein(g, u).cos_theta);
    let n = 32 * fine;
    let double = log_panel(u_0, 1.0, 1e-4, n, &outer)
        + log_panel(u_0, u_c, 1e-4, n, &outer)
        + log_panel(u_c, 0.0, 1e-4, n, &outer);
    (single, double)
}

/// `R≥3` per unit power *entering*: `∫ E(r) 2πr dr` of the profile table at normal incidence
/// for `(g, α, η)`, in `ln r` over `[10⁻⁴, 10⁴]` mean free paths (a midpoint rule of 256 nodes:
/// within 1.4e−4 of 4096 nodes for the materials of the module's tests; `E` is piecewise
/// smooth in `ln r`).
fn multiple_entering(profiles: &ProfileTable<'_>, g: f32, albedo: f32, eta: f32) -> f32 {
    let ch = profiles.prepare(g, albedo, eta);
    const N: u32 = 256;
    let (lo, hi) = (math::ln(1e-4), math::ln(1e4));
    let h = (hi - lo) / N as f32;
    let mut total = 0.0;
    for k in 0..N {
        let r = math::exp(lo + (k as f32 + 0.5) * h);
        total += profiles.at(&ch, 0.0, r).flux * 2.0 * core::f32::consts::PI * r * r * h;
    }
    total
}

/// What [`reflectance`] computes once per `(g, η)`: single and double scattering scale with
/// `α` and `α²`, so an inversion over `α` integrates them once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Parts {
    g: f32,
    eta: f32,
    entering: f32,
    single: f32,
    double: f32,
}

impl Parts {
    pub(crate) fn new(g: f32, eta: f32) -> Self {
        let (single, double) = single_double(g, eta, 1);
        Self {
            g,
            eta,
            entering: 1.0 - fresnel_dielectric(1.0, eta),
            single,
            double,
        }
    }

    /// `R₂` per unit power entering, for `albedo`.
    pub(crate) fn double_entering(&self, albedo: f32) -> f32 {
        albedo * albedo * self.double
    }

    pub(crate) fn reflectance(&self, albedo: f32, profiles: &ProfileTable<'_>) -> Reflectance {
        Reflectance {
            single: self.entering * albedo * self.single,
            double: self.entering * albedo * albedo * self.double,
            multiple: self.entering * multiple_entering(profiles, self.g, albedo, self.eta),
        }
    }
}

/// The reflectance of one channel `(α, g, η)` at normal incidence (module docs), orders ≥ 3
/// from `profiles`. Domain: `α ∈ [0, 1]`, `g ∈ (−1, 1)`, `η > 0` (clamped like the rest of
/// the kernel; NaN gives NaN fields). Never panics.
pub fn reflectance(albedo: f32, g: f32, eta: f32, profiles: &ProfileTable<'_>) -> Reflectance {
    Parts::new(g, eta).reflectance(albedo, profiles)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Single scattering against its closed form (isotropic, η = 1: `(α/2)(1 − ln 2)` at normal
    /// incidence, NOTES §7), and both integrals converged: doubling every node count moves
    /// them by less than 2e−3 (measured: printed by `-- --nocapture`).
    #[test]
    fn single_is_exact_and_both_converge() {
        let (r1, _) = single_double(0.0, 1.0, 1);
        let exact = 0.5 * (1.0 - core::f64::consts::LN_2);
        assert!(
            (f64::from(r1) / exact - 1.0).abs() < 1e-5,
            "{r1} vs {exact}"
        );
        let mut worst = 0.0f32;
        for g in [-0.9f32, -0.3, 0.0, 0.3, 0.7, 0.9, 0.95] {
            for eta in [0.8f32, 1.0, 1.2, 1.5] {
                let (a1, a2) = single_double(g, eta, 1);
                let (b1, b2) = single_double(g, eta, 2);
                for (a, b) in [(a1, b1), (a2, b2)] {
                    let d = (a / b - 1.0).abs();
                    worst = worst.max(d);
                    assert!(d < 2e-3, "g {g} η {eta}: {a} vs {b}");
                }
            }
        }
        extern crate std;
        std::println!("single and double scattering, doubled nodes: worst change {worst:.1e}");
    }

    /// The azimuthal closed form against a direct sum over the azimuth.
    #[test]
    fn azimuthal_phase_matches_a_direct_sum() {
        for g in [-0.9f32, -0.3, 0.0, 0.5, 0.9, 0.99] {
            for (a, b) in [
                (0.3f32, 0.7f32),
                (-0.5, 0.5),
                (0.9, 0.9),
                (0.2, -0.95),
                (1.0, 0.4),
            ] {
                let n = 20_000;
                let (sa, sb) = (math::sqrt(1.0 - a * a), math::sqrt(1.0 - b * b));
                let mut sum = 0.0f64;
                for k in 0..n {
                    let phi = (k as f32 + 0.5) / n as f32 * core::f32::consts::TAU;
                    let c = a * b + sa * sb * math::sin_cos(phi).1;
                    sum += f64::from(crate::phase::henyey_greenstein(c, g));
                }
                let direct = sum * core::f64::consts::TAU / f64::from(n);
                let closed = f64::from(phase_azimuthal(a, b, g));
                assert!(
                    (closed / direct - 1.0).abs() < 2e-4,
                    "g {g} a {a} b {b}: {closed} vs {direct}"
                );
            }
        }
    }
}
