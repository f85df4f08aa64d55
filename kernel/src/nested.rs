//! Double scattering without a table: the exact two-collision integral of the half-space,
//! internal reflection included, by a fixed nested Gauss–Legendre quadrature
//! ([`crate::DoubleModel::Quadrature`]).
//!
//! Reduced units, the frame of [`crate::bssrdf`]: entry at the origin, refracted incident
//! direction `a`, outgoing ray `P(s) = d + s·down` (`up = −down` the direction the light
//! travels along it). The integral is the one the density table and its lobe approximate:
//!
//! `∫₀^∞ e^{−s} [I_a(P(s)) + I_{a*}(P(s))] ds`, `I_a(P) = ∫₀^∞ e^{−t} p(a·û) e^{−ℓ}/ℓ² p(û·up) dt`
//!
//! with `Q = t a` the first collision, `ℓ = |P − Q|`, `û = (P − Q)/ℓ`, `p` Henyey–Greenstein;
//! `I_{a*}` is the same integral around the mirror image `a*` of the incident axis (the flights
//! that reflect once at the surface), weighted by the internal Fresnel reflectance of each
//! flight's own angle `R(|û·n|)` (1 beyond the critical angle). No lobe is fitted: each
//! arrival direction scatters with the material's own `g`, which is what a single lobe per
//! point cannot do for forward scattering, where the arrivals at a point spread along an arc
//! of its meridian plane (issue "double scattering exact to 2 %").
//!
//! Inner integral: `t = z + ρ tan ψ` (`z`, `ρ` the coordinates of `P` along and around the axis)
//! turns `dt/ℓ² = dψ/ρ`, and `x = tan(π/4 + ψ/2) ∈ [x₀, ∞)` makes every factor rational or
//! exponential (`t + ℓ = z + ρx`). It is integrated by [`INNER_NODES`] Gauss–Legendre nodes
//! in each of these strategies, combined by the balance heuristic: a peaked density (`1/(1 +
//! |x − c|/w)²`, inverted without transcendental functions) around the peak of the second
//! phase function (the arrival direction that scatters straight into `up`), one around the
//! first one's peak (forward or backward along the axis) — forward and backward versions
//! weighted by how forward `g` is, so nothing jumps where `g` changes sign — the exponential
//! `e^{−ρx}`, and a stand-in for the uniform density in `ψ`. Outer integral: `n`
//! Gauss–Legendre nodes in each of the two strategies of the table model (`e^{−s}`, and the
//! sinh map around the ray's closest approach to the axis, which flattens the `1/ρ` peak),
//! separately around `a` and `a*`.
//!
//! Measured against `baker::exact` by `baker double-accuracy` (the closing note and the README
//! quote it). Never panics, never allocates; finite for every input the BSSRDF passes.

use crate::bssrdf::{RHO_REG, SinhMap};
use crate::fresnel::fresnel_dielectric;
use crate::math;
use crate::phase::henyey_greenstein;
use glam::Vec3;

/// Gauss–Legendre nodes per strategy of the inner integral.
pub const INNER_NODES: u32 = 3;

/// Most Gauss–Legendre nodes per strategy of the outer integral (`Options::samples` above it
/// uses this many).
pub const MAX_OUTER_NODES: u32 = 16;

pub(crate) const GAUSS_LEGENDRE: [(f32, f32); 136] = [
    // 1
    (5.000000000e-01, 1.000000000e+00),
    // 2
    (2.113248654e-01, 5.000000000e-01),
    (7.886751346e-01, 5.000000000e-01),
    // 3
    (1.127016654e-01, 2.777777778e-01),
    (5.000000000e-01, 4.444444444e-01),
    (8.872983346e-01, 2.777777778e-01),
    // 4
    (6.943184420e-02, 1.739274226e-01),
    (3.300094782e-01, 3.260725774e-01),
    (6.699905218e-01, 3.260725774e-01),
    (9.305681558e-01, 1.739274226e-01),
    // 5
    (4.691007703e-02, 1.184634425e-01),
    (2.307653449e-01, 2.393143352e-01),
    (5.000000000e-01, 2.844444444e-01),
    (7.692346551e-01, 2.393143352e-01),
    (9.530899230e-01, 1.184634425e-01),
    // 6
    (3.376524290e-02, 8.566224619e-02),
    (1.693953068e-01, 1.803807865e-01),
    (3.806904070e-01, 2.339569673e-01),
    (6.193095930e-01, 2.339569673e-01),
    (8.306046932e-01, 1.803807865e-01),
    (9.662347571e-01, 8.566224619e-02),
    // 7
    (2.544604383e-02, 6.474248308e-02),
    (1.292344072e-01, 1.398526957e-01),
    (2.970774243e-01, 1.909150253e-01),
    (5.000000000e-01, 2.089795918e-01),
    (7.029225757e-01, 1.909150253e-01),
    (8.707655928e-01, 1.398526957e-01),
    (9.745539562e-01, 6.474248308e-02),
    // 8
    (1.985507175e-02, 5.061426815e-02),
    (1.016667613e-01, 1.111905172e-01),
    (2.372337950e-01, 1.568533229e-01),
    (4.082826788e-01, 1.813418917e-01),
    (5.917173212e-01, 1.813418917e-01),
    (7.627662050e-01, 1.568533229e-01),
    (8.983332387e-01, 1.111905172e-01),
    (9.801449282e-01, 5.061426815e-02),
    // 9
    (1.591988025e-02, 4.063719418e-02),
    (8.198444634e-02, 9.032408035e-02),
    (1.933142836e-01, 1.303053482e-01),
    (3.378732883e-01, 1.561735385e-01),
    (5.000000000e-01, 1.651196775e-01),
    (6.621267117e-01, 1.561735385e-01),
    (8.066857164e-01, 1.303053482e-01),
    (9.180155537e-01, 9.032408035e-02),
    (9.840801198e-01, 4.063719418e-02),
    // 10
    (1.304673574e-02, 3.333567215e-02),
    (6.746831666e-02, 7.472567458e-02),
    (1.602952159e-01, 1.095431813e-01),
    (2.833023029e-01, 1.346333597e-01),
    (4.255628305e-01, 1.477621124e-01),
    (5.744371695e-01, 1.477621124e-01),
    (7.166976971e-01, 1.346333597e-01),
    (8.397047841e-01, 1.095431813e-01),
    (9.325316833e-01, 7.472567458e-02),
    (9.869532643e-01, 3.333567215e-02),
    // 11
    (1.088567093e-02, 2.783428356e-02),
    (5.646870012e-02, 6.279018473e-02),
    (1.349239972e-01, 9.314510546e-02),
    (2.404519354e-01, 1.165968823e-01),
    (3.652284220e-01, 1.314022723e-01),
    (5.000000000e-01, 1.364625434e-01),
    (6.347715780e-01, 1.314022723e-01),
    (7.595480646e-01, 1.165968823e-01),
    (8.650760028e-01, 9.314510546e-02),
    (9.435312999e-01, 6.279018473e-02),
    (9.891143291e-01, 2.783428356e-02),
    // 12
    (9.219682877e-03, 2.358766819e-02),
    (4.794137181e-02, 5.346966300e-02),
    (1.150486629e-01, 8.003916427e-02),
    (2.063410229e-01, 1.015837134e-01),
    (3.160842505e-01, 1.167462683e-01),
    (4.373832957e-01, 1.245735229e-01),
    (5.626167043e-01, 1.245735229e-01),
    (6.839157495e-01, 1.167462683e-01),
    (7.936589771e-01, 1.015837134e-01),
    (8.849513371e-01, 8.003916427e-02),
    (9.520586282e-01, 5.346966300e-02),
    (9.907803171e-01, 2.358766819e-02),
    // 13
    (7.908472641e-03, 2.024200238e-02),
    (4.120080039e-02, 4.606074992e-02),
    (9.921095463e-02, 6.943675511e-02),
    (1.788253303e-01, 8.907299038e-02),
    (2.757536245e-01, 1.039080238e-01),
    (3.847708420e-01, 1.131415901e-01),
    (5.000000000e-01, 1.162757766e-01),
    (6.152291580e-01, 1.131415901e-01),
    (7.242463755e-01, 1.039080238e-01),
    (8.211746697e-01, 8.907299038e-02),
    (9.007890454e-01, 6.943675511e-02),
    (9.587991996e-01, 4.606074992e-02),
    (9.920915274e-01, 2.024200238e-02),
    // 14
    (6.858095652e-03, 1.755973017e-02),
    (3.578255817e-02, 4.007904358e-02),
    (8.639934247e-02, 6.075928534e-02),
    (1.563535476e-01, 7.860158358e-02),
    (2.423756818e-01, 9.276919874e-02),
    (3.404438155e-01, 1.025992319e-01),
    (4.459725256e-01, 1.076319267e-01),
    (5.540274744e-01, 1.076319267e-01),
    (6.595561845e-01, 1.025992319e-01),
    (7.576243182e-01, 9.276919874e-02),
    (8.436464524e-01, 7.860158358e-02),
    (9.136006575e-01, 6.075928534e-02),
    (9.642174418e-01, 4.007904358e-02),
    (9.931419043e-01, 1.755973017e-02),
    // 15
    (6.003740990e-03, 1.537662100e-02),
    (3.136330380e-02, 3.518302374e-02),
    (7.589670829e-02, 5.357961023e-02),
    (1.377911343e-01, 6.978533896e-02),
    (2.145139137e-01, 8.313460291e-02),
    (3.029243265e-01, 9.308050001e-02),
    (3.994029530e-01, 9.921574266e-02),
    (5.000000000e-01, 1.012891210e-01),
    (6.005970470e-01, 9.921574266e-02),
    (6.970756735e-01, 9.308050001e-02),
    (7.854860863e-01, 8.313460291e-02),
    (8.622088657e-01, 6.978533896e-02),
    (9.241032917e-01, 5.357961023e-02),
    (9.686366962e-01, 3.518302374e-02),
    (9.939962590e-01, 1.537662100e-02),
    // 16
    (5.299532504e-03, 1.357622971e-02),
    (2.771248846e-02, 3.112676197e-02),
    (6.718439881e-02, 4.757925584e-02),
    (1.222977958e-01, 6.231448563e-02),
    (1.910618778e-01, 7.479799441e-02),
    (2.709916112e-01, 8.457825970e-02),
    (3.591982246e-01, 9.130170752e-02),
    (4.524937451e-01, 9.472530523e-02),
    (5.475062549e-01, 9.472530523e-02),
    (6.408017754e-01, 9.130170752e-02),
    (7.290083888e-01, 8.457825970e-02),
    (8.089381222e-01, 7.479799441e-02),
    (8.777022042e-01, 6.231448563e-02),
    (9.328156012e-01, 4.757925584e-02),
    (9.722875115e-01, 3.112676197e-02),
    (9.947004675e-01, 1.357622971e-02),
];

/// `e^{−x}`, and 0 beyond `x = 87` (below 2e−38, where libm's subnormals are not worth its
/// call: they were a fifth of this model's time).
#[inline]
fn decay(x: f32) -> f32 {
    if x > 87.0 { 0.0 } else { math::exp_fast(-x) }
}

/// The `n` nodes and weights on `[0, 1]` (`n` clamped to `1 ..= 16`).
fn gauss_legendre(n: u32) -> &'static [(f32, f32)] {
    let n = n.clamp(1, MAX_OUTER_NODES) as usize;
    let start = n * (n - 1) / 2;
    GAUSS_LEGENDRE.get(start..start + n).unwrap_or(&[])
}

/// The density `1/(2w (1 + |x − c|/w)²)` (a peak of width `w` at `c` with `1/x²` tails, whose
/// CDF inverts without transcendental functions), truncated to `[x₀, ∞)`.
struct Peak {
    c: f32,
    w: f32,
    /// CDF at `x₀`.
    u0: f32,
    inv_w: f32,
    /// `1/(2w)` over the mass left on `[x₀, ∞)` (0 if none).
    k: f32,
}

impl Peak {
    fn cdf(y: f32) -> f32 {
        if y < 0.0 {
            0.5 / (1.0 - y)
        } else {
            1.0 - 0.5 / (1.0 + y)
        }
    }

    fn new(c: f32, w: f32, x0: f32) -> Self {
        let u0 = Self::cdf((x0 - c) / w);
        let mass = 1.0 - u0;
        Self {
            c,
            w,
            u0,
            inv_w: 1.0 / w,
            k: if mass > 0.0 { 0.5 / (w * mass) } else { 0.0 },
        }
    }

    fn sample(&self, u: f32) -> f32 {
        let v = self.u0 + u * (1.0 - self.u0);
        let y = if v < 0.5 {
            1.0 - 0.5 / v
        } else {
            0.5 / (1.0 - v) - 1.0
        };
        self.c + self.w * y
    }

    fn pdf(&self, x: f32) -> f32 {
        let q = 1.0 + (x - self.c).abs() * self.inv_w;
        self.k / (q * q)
    }
}

/// `−ln(1 − u)` of the inner Gauss–Legendre nodes (the exponential strategy's inverse CDF).
fn inner_exponentials() -> [f32; INNER_NODES as usize] {
    let nodes = gauss_legendre(INNER_NODES);
    core::array::from_fn(|k| nodes.get(k).map_or(0.0, |&(u, _)| -math::ln_1p(-u)))
}

/// `I(P) = (1/ρ) ∫ e^{−t−ℓ} p(−sin ψ) p(û·up) [R(|û·n|)] dψ` around `axis` (`mirror`: the
/// normal and `η` of the reflected flights), integrated in `x = tan(π/4 + ψ/2) ∈ [x₀, ∞)`,
/// where `sin ψ = (x² − 1)/(x² + 1)`, `cos ψ = 2x/(x² + 1)`, `dψ = 2 dx/(1 + x²)` and
/// `t + ℓ = z + ρx`: no trigonometric function per node.
fn inner(
    p: Vec3,
    axis: Vec3,
    up: Vec3,
    g: f32,
    mirror: Option<(Vec3, f32)>,
    exps: &[f32; INNER_NODES as usize],
) -> f32 {
    let z = p.dot(axis);
    let radial = p - axis * z;
    let rho_true = radial.length();
    let rho = rho_true.max(RHO_REG);
    let rh = if rho_true > 0.0 {
        radial / rho_true
    } else {
        Vec3::ZERO
    };
    // ψ₀ = −atan(z/ρ) (the first collision at the entry point), x₀ = tan(π/4 + ψ₀/2) without
    // cancellation.
    let len = math::sqrt(z * z + rho * rho);
    let x0 = if z > 0.0 {
        rho / (len + z)
    } else {
        (len - z) / rho
    };
    let (ca, cb) = (rh.dot(up), axis.dot(up));
    let f = |x: f32| -> f32 {
        let x2 = x * x;
        let inv = 1.0 / (1.0 + x2);
        let (s, c) = ((x2 - 1.0) * inv, 2.0 * x * inv);
        let w = decay(z + rho * x);
        let mut v =
            w * henyey_greenstein(-s, g) * henyey_greenstein(ca * c - cb * s, g) * 2.0 * inv;
        if let Some((n, eta)) = mirror {
            let u = rh * c - axis * s;
            v *= fresnel_dielectric(u.dot(n).abs(), 1.0 / eta);
        }
        v
    };
    let gw = (1.0 - g.abs()).max(0.02);
    // The second phase function peaks where û is the unit projection (cos ψ, sin ψ) ∝ (ca, −cb)
    // of up on the meridian plane for g > 0, and at the opposite direction for g < 0; in x
    // that is cos ψ/(1 − sin ψ), or an end of the range where the peak lies behind the axis.
    let cc = math::sqrt(ca * ca + cb * cb);
    let peak_x = |pc: f32, ps: f32| {
        if pc > 0.0 {
            pc / (cc - ps).max(1e-12)
        } else if ps < 0.0 {
            0.0
        } else {
            1.0e4
        }
    };
    let spread = 0.8 * gw + math::sqrt(2.0 * (1.0 - cc).max(0.0));
    let second = |x_peak: f32| Peak::new(x_peak, spread * 0.5 * (1.0 + x_peak * x_peak), x0);
    // Forward (g > 0) and backward (g < 0) strategies, each weighted by how forward the
    // material is; both near g = 0 so that nothing jumps where the sign of g changes.
    let forward = 0.5 + 0.5 * math::clamp(g / 0.2, -1.0, 1.0);
    let strategies: [(Peak, f32); 5] = [
        (second(peak_x(ca, -cb)), forward),
        (second(peak_x(-ca, cb)), 1.0 - forward),
        // The first phase function's peak: forward (x = 0) or backward (x → ∞, 1/x² tail).
        (Peak::new(0.0, 0.55 * gw, x0), forward),
        (Peak::new(0.0, 2.0 / (1.1 * gw), x0), 1.0 - forward),
        // Uniform in ψ is a Cauchy density in x; its 1/(1 + |x|)² stand-in.
        (Peak::new(0.0, 1.0, x0), 1.0),
    ];
    let lam = rho.max(0.3);
    let density = |x: f32| {
        strategies
            .iter()
            .filter(|(_, c)| *c > 0.0)
            .map(|(q, c)| c * q.pdf(x))
            .sum::<f32>()
            + lam * decay(lam * (x - x0))
    };
    let mut total = 0.0;
    let mut add = |x: f32, weight: f32| {
        if x >= x0 && x.is_finite() {
            total += weight * f(x) / density(x);
        }
    };
    // Balance heuristic over strategies of fractional counts c: each node of strategy j has
    // weight c_j w_k, the density is Σ c_i p_i.
    for (&(u, wk), &e) in gauss_legendre(INNER_NODES).iter().zip(exps) {
        add(x0 + e / lam, wk);
        for (q, c) in &strategies {
            if *c > 0.0 {
                add(q.sample(u), c * wk);
            }
        }
    }
    let v = total / rho;
    if v.is_finite() { v } else { 0.0 }
}

/// `∫₀^∞ e^{−s} I(P(s)) ds` around one axis (module docs), `n` nodes per outer strategy.
fn outer(d: Vec3, axis: Vec3, down: Vec3, g: f32, mirror: Option<(Vec3, f32)>, n: u32) -> f32 {
    let up = -down;
    let map = SinhMap::new(d, axis, down);
    let exps = inner_exponentials();
    let term = |s: f32| {
        let att = decay(s);
        inner(d + down * s, axis, up, g, mirror, &exps) * att / (att + map.pdf(s))
    };
    let mut total = 0.0;
    for &(xi, wk) in gauss_legendre(n) {
        total += wk * term(-math::ln_1p(-xi));
        total += wk * term(map.at(xi, 1.0));
    }
    total
}

/// `∫₀^∞ e^{−s} [I_a + I_{a*}](P(s)) ds` (module docs) for the exit point `d` relative to the
/// entry point, refracted incident direction `a`, `down` along the outgoing ray into the
/// medium, outward normal `n` (all unit, reduced units); `reflected`: `Some(η)` includes
/// `I_{a*}` (for `η ≠ 1`); `n_outer` Gauss–Legendre nodes per outer strategy (clamped to
/// `1 ..= 16`; 0 gives 0). Finite and `≥ 0`.
pub(crate) fn line_integral(
    d: Vec3,
    a: Vec3,
    down: Vec3,
    n: Vec3,
    g: f32,
    reflected: Option<f32>,
    n_outer: u32,
) -> f32 {
    if n_outer == 0 {
        return 0.0;
    }
    let mut total = outer(d, a, down, g, None, n_outer);
    if let Some(eta) = reflected {
        let a_star = a - n * (2.0 * a.dot(n));
        total += outer(d, a_star, down, g, Some((n, eta)), n_outer);
    }
    if total.is_finite() {
        total.max(0.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every rule of the table: weights summing to 1, nodes increasing inside `(0, 1)`, and
    /// `∫₀¹ xᵏ dx = 1/(k + 1)` exact (to f32 rounding) up to the rule's degree `2n − 1`.
    #[test]
    fn gauss_legendre_rules_are_exact_to_their_degree() {
        for n in 1..=MAX_OUTER_NODES {
            let rule = gauss_legendre(n);
            assert_eq!(rule.len(), n as usize);
            let sum: f32 = rule.iter().map(|&(_, w)| w).sum();
            assert!((sum - 1.0).abs() < 1e-6, "n {n}: {sum}");
            assert!(rule.windows(2).all(|p| p[0].0 < p[1].0), "n {n}");
            assert!(
                rule.iter().all(|&(x, w)| x > 0.0 && x < 1.0 && w > 0.0),
                "n {n}"
            );
            for k in 0..2 * n as i32 {
                let q: f64 = rule
                    .iter()
                    .map(|&(x, w)| f64::from(w) * f64::from(x).powi(k))
                    .sum();
                let exact = 1.0 / f64::from(k + 1);
                assert!((q - exact).abs() < 2e-6, "n {n}, x^{k}: {q} vs {exact}");
            }
        }
        // Out of range: clamped.
        assert_eq!(gauss_legendre(0).len(), 1);
        assert_eq!(gauss_legendre(1000).len(), MAX_OUTER_NODES as usize);
    }
}
