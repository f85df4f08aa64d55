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
//! exponential (`t + ℓ = z + ρx`). It is integrated by Gauss–Legendre nodes in each of these
//! strategies ([`inner_counts`]`(n, g)` per strategy, [`partial_counts`]`(n)` on the range of
//! partial reflection below), combined by the balance heuristic (each
//! strategy weighted by its share times its nodes): a peaked density (`1/(1 +
//! |x − c|/w)²`, inverted without transcendental functions) around the peak of the second
//! phase function (the arrival direction that scatters straight into `up`), one around the
//! first one's peak (forward or backward along the axis) — forward and backward versions
//! weighted by how forward `g` is, so nothing jumps where `g` changes sign — the exponential
//! `e^{−ρx}`, and a stand-in for the uniform density in `ψ`; every density truncated to the
//! range it integrates, in closed forms without cancellation. The reflected flights' range is
//! split where they cross the critical angle (one point per lane, a root of a quadratic in `x`):
//! total reflection before it (`R = 1`, no Fresnel term), partial beyond, each part with its own
//! rule, so that no rule straddles the reflectance's square-root kink — the kink inside one rule
//! was the largest error left at 8 points (up to 30 % of the reflected part; with `R ≡ 1` in
//! kernel and reference alike the reflected part was within 0.3 %). Outer integral: `n` points
//! along the ray, separately around `a` and `a*`: Gauss–Legendre in one map, `s = c + h sinh u`
//! around the ray's closest approach `c` to the axis (which flattens the `1/ρ` peak; where the
//! closest point of the axis' line lies behind the entry point, the closest approach to the
//! entry point itself, since the first collisions lie on a half-line — for the mirror axis,
//! which points out of the medium, that is the usual case), `u` uniform over `s ∈ [0, s_end]`, where `s_end` is where the shortest path through `P(s)`
//! (`|P(s)|` in, `s` out) has lost `e^{−8}` against the exit point's ([`EnvelopeMap`]). That
//! range follows the light: it reaches far along rays that run back toward the entry point, and
//! a closest approach beyond it (whose peak the attenuation has removed) moves to its end. It
//! replaced two strategies combined by the balance heuristic (`⌈n/2⌉` nodes in `e^{−s}`,
//! `⌊n/2⌋` in the sinh map over `[0, c + 20]`), whose outer error at 8 points reached 19 %
//! where this map's stays within 4 % (the same 1000 geometries, both with an exact inner
//! integral).
//!
//! Four points of the outer integral are integrated at once, one per lane of a [`Vec4`]
//! (SSE2 on x86_64, NEON on aarch64, plain `f32` elsewhere): every lane runs the same IEEE
//! arithmetic whatever the target, so results are the same on every target (the four-lane
//! Henyey–Greenstein and Fresnel give the scalar functions' bits; the exponential and the
//! logarithm are this module's own, tested against libm).
//!
//! Measured against `baker::exact` by `baker double-accuracy` (the closing note and
//! `docs/double-scattering.md` quote it). Never panics, never allocates; finite for every input the BSSRDF passes.

use crate::bssrdf::{RHO_REG, closest_approach};
use crate::math::{self, clamp4};
use glam::{Vec3, Vec4};

/// Most Gauss–Legendre nodes per strategy of the inner integral ([`inner_counts`]).
pub const INNER_NODES: u32 = 5;

/// Gauss–Legendre nodes of the inner integral's strategies — the exponential, the second phase
/// function's peak (forward and backward alike), the first one's forward peak, its backward
/// peak, uniform in ψ — for `n` outer points and asymmetry `g`: `[5, 3, 3, 5, 5]` below 16
/// (5 each where `g ≥ 0.7`), 5 each from 16. Since the outer rule's envelope map (stop 27) the
/// inner rule's error dominates at every `n`; the exponential, the uniform and the backward
/// first-peak strategy are the ones whose extra nodes measured best per cost (stop 27, before
/// the critical-angle split: `baker double-accuracy`, 8 samples, median / worst on its 200
/// geometries: 3 each 0.6 % / 8.5 %, `[5, 3, 3, 3, 5]` 0.4 % / 6.3 %, these 0.4 % / 5.7 %, 5
/// each 0.2 % / 5.9 % at 1.4× the cost of 3 each; the backward strategies run only for
/// `g < 0.2`). For strongly forward scattering the two forward peaks are narrow and need the
/// fifth node too (stop 29: the `g ≥ 0.7` class's worst at 8 samples 2.4 / 4.3 / 3.4 % →
/// 2.0 / 2.5 / 2.2 % on the 200 and the two sets of 1000, and the milk-like material's R₂ from
/// 0.985 to 1.002 of exact; 4 nodes, without one at the peak's centre, made the worst case
/// worse). At 16 samples `[5, 4, 4, 4, 5]` reached 9.9 % on 1000 other geometries where 5 each
/// stays within 5.4 %.
///
/// The count steps at `g = 0.7`, so the value does too, by the difference between two rules'
/// quadrature errors (`baker double-accuracy` prints it beside the rest).
pub fn inner_counts(n: u32, g: f32) -> [u32; 5] {
    match n {
        0..16 if g < FORWARD_PEAK_G => [5, 3, 3, 5, 5],
        _ => [5; 5],
    }
}

/// The `g` from which the forward peak strategies get 5 nodes below 16 outer points
/// ([`inner_counts`]).
pub const FORWARD_PEAK_G: f32 = 0.7;

/// Gauss–Legendre nodes per strategy (as [`inner_counts`]) on the reflected flights' range of
/// partial reflection, beyond the critical angle's kink (module docs): `[4, 2, 2, 4, 4]` below
/// 16 outer points, `[5, 3, 3, 5, 5]` from 16. Where the reflectance is small the range
/// weighs less: one node fewer per strategy than [`inner_counts`] changed `baker
/// double-accuracy`'s worst case at 8 points by at most 0.11 % (3.37 / 4.88 / 4.96 % against
/// 3.26 / 4.90 / 4.94 % on its 200 and two sets of 1000), and at 16 points `[5, 3, 3, 5, 5]`
/// measured the same as 5 each (1.1 / 2.5 / 1.5 %).
pub fn partial_counts(n: u32) -> [u32; 5] {
    match n {
        0..16 => [4, 2, 2, 4, 4],
        _ => [5, 3, 3, 5, 5],
    }
}

/// Most Gauss–Legendre nodes per strategy of the outer integral (`Options::samples` above
/// twice this uses this many in each).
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
/// call: they were a fifth of this model's time): one lane of [`decay4`] (the tests' scalar
/// view of it).
#[cfg(test)]
fn decay(x: f32) -> f32 {
    decay4(Vec4::splat(x)).x
}

/// The `n` nodes and weights on `[0, 1]` (`n` clamped to `1 ..= 16`).
pub(crate) fn gauss_legendre(n: u32) -> &'static [(f32, f32)] {
    let n = n.clamp(1, MAX_OUTER_NODES) as usize;
    let start = n * (n - 1) / 2;
    GAUSS_LEGENDRE.get(start..start + n).unwrap_or(&[])
}

/// Four lanes of the density `1/(2w (1 + |x − c|/w)²)` (a peak of width `w` at `c` with `1/x²`
/// tails, whose CDF inverts without transcendental functions), each truncated to its own
/// `[lo, hi]` (`hi` may be `∞`).
///
/// Everything is computed relative to `lo` without cancellation: with `y = (x − c)/w` the
/// CDF is `½ + G(y)`, `G(y) = ½ y/(1 + |y|)`, and a range far from a wide peak (the second phase
/// function's peak placed far beyond the range, `c ~ 1e4`, `w ~ 1e7`) has a mass of order
/// `1e−8` that `G(y₁) − G(y₀)` would lose to rounding, and nodes `c + w·y` that would land
/// anywhere in it.
#[derive(Clone, Copy)]
struct Peak4 {
    c: Vec4,
    w: Vec4,
    inv_w: Vec4,
    lo: Vec4,
    /// `y` at `lo`.
    y0: Vec4,
    /// The mass on `[lo, hi]`.
    mass: Vec4,
    /// `1/(2w)` over the mass (0 if none).
    k: Vec4,
}

impl Peak4 {
    /// The same density times `f` (for the balance heuristic's mixture).
    fn scaled(&self, f: f32) -> Self {
        Self {
            k: self.k * f,
            ..*self
        }
    }

    fn new(c: Vec4, w: Vec4, lo: Vec4, hi: Vec4) -> Self {
        let inv_w = w.recip();
        let y0 = (lo - c) * inv_w;
        let y1 = (hi - c) * inv_w;
        let d = (hi - lo) * inv_w;
        // G(y₁) − G(y₀) = ½ (y₁ − y₀ − [2 y₀ y₁ if they straddle 0]) / ((1 + |y₀|)(1 + |y₁|));
        // beyond a finite hi the mass left is ½ − G(y₀) = ½ / (1 + |y₀|) or 1 − that.
        let straddle = y0.cmplt(Vec4::ZERO) & y1.cmpgt(Vec4::ZERO);
        let extra = Vec4::select(straddle, -2.0 * y0 * y1, Vec4::ZERO);
        let finite = 0.5 * (d + extra) / ((Vec4::ONE + y0.abs()) * (Vec4::ONE + y1.abs()));
        let t = 0.5 / (Vec4::ONE + y0.abs());
        let infinite = Vec4::select(y0.cmplt(Vec4::ZERO), Vec4::ONE - t, t);
        let mass = Vec4::select(hi.is_finite_mask(), finite, infinite);
        let mass = Vec4::select(mass.cmpgt(Vec4::ZERO), mass, Vec4::ZERO);
        Self {
            c,
            w,
            inv_w,
            lo,
            y0,
            mass,
            k: Vec4::select(mass.cmpgt(Vec4::ZERO), 0.5 * inv_w / mass, Vec4::ZERO),
        }
    }

    /// The node at `u ∈ (0, 1)` of the inverse CDF: on the side of the peak where `lo` lies
    /// the distance from `lo` in closed form (no cancellation), past the peak `c + w·y`.
    fn sample(&self, u: f32) -> Vec4 {
        let m = u * self.mass;
        let a = Vec4::ONE + self.y0.abs();
        let two_m_a = 2.0 * m * a;
        let above = self.y0.cmpge(Vec4::ZERO);
        // y₀ ≥ 0: Δ = 2m a²/(1 − 2m a); y₀ < 0 while y stays ≤ 0: Δ = 2m a²/(1 + 2m a).
        let delta = 2.0 * m * a * a / Vec4::select(above, Vec4::ONE - two_m_a, Vec4::ONE + two_m_a);
        // Past the peak (y₀ < 0, target G = G(y₀) + m ≥ 0): y = 2G/(1 − 2G).
        let g = 0.5 * self.y0 / a + m;
        let crossed = !above & g.cmpge(Vec4::ZERO);
        let y = 2.0 * g / (Vec4::ONE - 2.0 * g);
        Vec4::select(crossed, self.c + self.w * y, self.lo + self.w * delta)
    }

    fn pdf(&self, x: Vec4) -> Vec4 {
        let q = Vec4::ONE + (x - self.c).abs() * self.inv_w;
        self.k / (q * q)
    }
}

/// The inner rule: Gauss–Legendre nodes per strategy ([`inner_counts`]; `partial`: those of
/// the reflected flights' range of partial reflection, [`partial_counts`]) and the exponential
/// strategy's `−ln(1 − u)` of its nodes (its inverse CDF on an unbounded range; the first
/// `counts[0]` or `partial[0]` entries are used).
struct InnerRule {
    counts: [u32; 5],
    partial: [u32; 5],
    exps: [f32; INNER_NODES as usize],
    exps_partial: [f32; INNER_NODES as usize],
}

/// `−ln(1 − u)` of the four and five Gauss–Legendre nodes `u` on `[0, 1]` (the exponential
/// strategy's nodes at every sample count; `libm::log1pf`'s bits, tested), so that no
/// logarithm is taken per evaluation.
const EXP_NODES_4: [f32; 4] = [
    f32::from_bits(0x3d93_5fbe),
    f32::from_bits(0x3ecd_0d41),
    f32::from_bits(0x3f8d_e7b8),
    f32::from_bits(0x402a_b6d7),
];
const EXP_NODES_5: [f32; 5] = [
    f32::from_bits(0x3d44_cbe8),
    f32::from_bits(0x3e86_53f2),
    f32::from_bits(0x3f31_7218),
    f32::from_bits(0x3fbb_b17c),
    f32::from_bits(0x4043_cf3b),
];

/// `−ln(1 − u)` of the `n` Gauss–Legendre nodes (`n` clamped to `1 ..= INNER_NODES`), padded
/// with zeros.
fn exp_nodes(n: u32) -> [f32; INNER_NODES as usize] {
    match n {
        4 => core::array::from_fn(|k| EXP_NODES_4.get(k).copied().unwrap_or(0.0)),
        5 => EXP_NODES_5,
        _ => {
            let nodes = gauss_legendre(n.min(INNER_NODES));
            core::array::from_fn(|k| nodes.get(k).map_or(0.0, |&(u, _)| -math::ln_1p(-u)))
        }
    }
}

impl InnerRule {
    fn new(counts: [u32; 5], partial: [u32; 5]) -> Self {
        let counts = counts.map(|c| c.min(INNER_NODES));
        let partial = partial.map(|c| c.min(INNER_NODES));
        Self {
            counts,
            partial,
            exps: exp_nodes(counts[0]),
            exps_partial: exp_nodes(partial[0]),
        }
    }
}

/// [`decay`] of four lanes, for `x ≥ −88` (what the model passes: `t + ℓ ≥ 0` up to
/// rounding), 0 beyond 87: [`math::exp4`] of `−x`.
#[inline]
fn decay4(x: Vec4) -> Vec4 {
    Vec4::select(x.cmpgt(Vec4::splat(87.0)), Vec4::ZERO, math::exp4(-x))
}

/// `ln x` of four lanes for normal positive `x` (what the model passes: `(0, 1]` above
/// `e^{−87}`): `x = m·2^k` with `m ∈ [√½, √2)` and `ln m = 2 atanh((m − 1)/(m + 1))` by its
/// series to the 9th power (`|s| ≤ 0.172`); relative error below 3e−7 against libm (tested).
#[inline]
fn ln4(x: Vec4) -> Vec4 {
    let bits = x.to_array().map(f32::to_bits);
    // The exponent and the mantissa in [1, 2), then moved into [√½, √2).
    let k = Vec4::from_array(bits.map(|b| ((b >> 23) & 0xff) as f32 - 127.0));
    let m = Vec4::from_array(bits.map(|b| f32::from_bits((b & 0x007f_ffff) | 0x3f80_0000)));
    let big = m.cmpgt(Vec4::splat(core::f32::consts::SQRT_2));
    let m = Vec4::select(big, 0.5 * m, m);
    let k = Vec4::select(big, k + Vec4::ONE, k);
    let s = (m - Vec4::ONE) / (m + Vec4::ONE);
    let s2 = s * s;
    let p = Vec4::ONE + s2 * ((1.0 / 3.0) + s2 * (0.2 + s2 * ((1.0 / 7.0) + s2 * (1.0 / 9.0))));
    k * core::f32::consts::LN_2 + 2.0 * s * p
}

/// The two parts of [`henyey_greenstein4`]: its numerator `(1 − g²)/(4π)` and the four
/// `(1 + g² − 2gμ)^{3/2}` (so that a caller can fold the division into another).
#[inline]
fn henyey_greenstein4_parts(mu: Vec4, g: f32) -> (f32, Vec4) {
    let g = crate::phase::clamp_g(g);
    let mu = clamp4(mu, -1.0, 1.0);
    let den = if g >= 0.0 {
        let a = 1.0 - g;
        Vec4::splat(a * a) + (2.0 * g) * (Vec4::ONE - mu)
    } else {
        let a = 1.0 + g;
        Vec4::splat(a * a) - (2.0 * g) * (Vec4::ONE + mu)
    };
    (
        (1.0 - g) * (1.0 + g) * (1.0 / (4.0 * core::f32::consts::PI)),
        den * den.sqrt(),
    )
}

/// [`crate::phase::henyey_greenstein`] of four cosines with one `g`, the same arithmetic lane
/// by lane (the tests' check of [`henyey_greenstein4_parts`]).
#[cfg(test)]
fn henyey_greenstein4(mu: Vec4, g: f32) -> Vec4 {
    let (k, den) = henyey_greenstein4_parts(mu, g);
    Vec4::splat(k) / den
}

/// [`crate::fresnel::fresnel_dielectric`] of four cosines with one `η`, the same arithmetic
/// lane by lane.
#[inline]
fn fresnel4(cos_i: Vec4, eta: f32) -> Vec4 {
    let eta = crate::fresnel::clamp_eta(eta);
    if eta == 1.0 {
        return Vec4::ZERO;
    }
    let c = clamp4(cos_i.abs(), 0.0, 1.0);
    let e2m1 = (eta - 1.0) * (eta + 1.0);
    let k2 = Vec4::splat(e2m1) + c * c;
    let total = k2.cmple(Vec4::ZERO);
    let k = Vec4::select(total, Vec4::ZERO, k2).sqrt();
    let eta2 = eta * eta;
    let ds = c + k;
    let dp = eta2 * c + k;
    let rs = Vec4::splat(-e2m1) / (ds * ds);
    let rp = e2m1 * (c * c * (eta2 + 1.0) - Vec4::ONE) / (dp * dp);
    let f = clamp4(0.5 * (rs * rs + rp * rp), 0.0, 1.0);
    Vec4::select(total, Vec4::ONE, f)
}

/// Four points `P` (one per lane), structure of arrays.
#[derive(Clone, Copy)]
struct Points {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl Points {
    fn dot(&self, v: Vec3) -> Vec4 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }
}

/// The share of the forward (`g > 0`) peak strategies of the inner rule, `1 −` it the backward
/// ones' (`g < 0`): 1 from `g = 0.2`, 0 from `−0.2`, linear between, so that both run near
/// `g = 0` and nothing jumps where the sign of `g` changes.
fn forward_share(g: f32) -> f32 {
    0.5 + 0.5 * math::clamp(g / 0.2, -1.0, 1.0)
}

/// The inner rule's five peaked strategies — the second phase function's forward and backward
/// peaks, the first one's forward and backward peaks, the uniform stand-in — as (share, nodes)
/// for the forward share `forward` ([`forward_share`]) and a rule's `counts` (as
/// [`inner_counts`]; `counts[0]` is the exponential strategy's, always active); a strategy
/// whose share is 0 has 0 nodes (inactive).
fn peak_strategies(forward: f32, counts: [u32; 5]) -> [(f32, u32); 5] {
    let [_, n_second, n_first, n_first_back, n_uniform] = counts;
    [
        (forward, n_second),
        (1.0 - forward, n_second),
        (forward, n_first),
        (1.0 - forward, n_first_back),
        (1.0, n_uniform),
    ]
    .map(|(c, n)| (c, if c > 0.0 { n } else { 0 }))
}

/// `I(P) = (1/ρ) ∫ e^{−t−ℓ} p(−sin ψ) p(û·up) [R(|û·n|)] dψ` around `axis` (`mirror`: the
/// normal and `η` of the reflected flights) at four points `P` at once (one per [`Vec4`]
/// lane), integrated in `x = tan(π/4 + ψ/2) ∈ [x₀, ∞)`, where `sin ψ = (x² − 1)/(x² + 1)`,
/// `cos ψ = 2x/(x² + 1)`, `dψ = 2 dx/(1 + x²)` and `t + ℓ = z + ρx`: no trigonometric
/// function per node. A lane whose value is not finite gives 0.
fn inner(
    p: Points,
    axis: Vec3,
    up: Vec3,
    g: f32,
    mirror: Option<(Vec3, f32)>,
    rule: &InnerRule,
) -> Vec4 {
    let z = p.dot(axis);
    let radial = Points {
        x: p.x - z * axis.x,
        y: p.y - z * axis.y,
        z: p.z - z * axis.z,
    };
    let rho_true = (radial.x * radial.x + radial.y * radial.y + radial.z * radial.z).sqrt();
    let rho = rho_true.max(Vec4::splat(RHO_REG));
    // The unit radial direction (0 on the axis) enters only through its dot products.
    let inv_rho_true = Vec4::select(rho_true.cmpgt(Vec4::ZERO), rho_true.recip(), Vec4::ZERO);
    let radial_dot = |v: Vec3| radial.dot(v) * inv_rho_true;
    // ψ₀ = −atan(z/ρ) (the first collision at the entry point), x₀ = tan(π/4 + ψ₀/2) without
    // cancellation (both forms computed, one selected).
    let len = (z * z + rho * rho).sqrt();
    let x0 = Vec4::select(z.cmpgt(Vec4::ZERO), rho / (len + z), (len - z) / rho);
    let (ca, cb) = (radial_dot(up), axis.dot(up));
    let gw = (1.0 - g.abs()).max(0.02);
    // The second phase function peaks where û is the unit projection (cos ψ, sin ψ) ∝ (ca, −cb)
    // of up on the meridian plane for g > 0, and at the opposite direction for g < 0; in x
    // that is cos ψ/(1 − sin ψ), or an end of the range where the peak lies behind the axis.
    let cc = (ca * ca + cb * cb).sqrt();
    let spread = 0.8 * gw + (2.0 * (Vec4::ONE - cc).max(Vec4::ZERO)).sqrt();
    let peak_x = |pc: Vec4, ps: f32| {
        let behind = if ps < 0.0 { 0.0 } else { 1.0e4 };
        Vec4::select(
            pc.cmpgt(Vec4::ZERO),
            pc / (cc - ps).max(Vec4::splat(1e-12)),
            Vec4::splat(behind),
        )
    };
    let forward = forward_share(g);
    let (rn, an) = mirror.map_or((Vec4::ZERO, 0.0), |(n, _)| (radial_dot(n), axis.dot(n)));
    let lam = rho.max(Vec4::splat(0.3));
    let shared = rho.cmpge(Vec4::splat(0.3)).all();
    let g1 = crate::phase::clamp_g(g);
    let (a1, b1, forward1) = {
        let a = 1.0 - g1.abs();
        (a * a, 4.0 * g1.abs(), g1 >= 0.0)
    };
    let k1 = (1.0 - g1) * (1.0 + g1) * (1.0 / (4.0 * core::f32::consts::PI));
    let x_peak2 = [peak_x(ca, -cb), peak_x(-ca, cb)];
    // The integral over [lo, hi] (per lane; hi may be ∞), every strategy truncated to it.
    let range =
        |lo: Vec4, hi: Vec4, reflect: Option<f32>, (counts, exps): ([u32; 5], &[f32])| -> Vec4 {
            let n_exp = counts[0];
            if !hi.cmpgt(lo).any() {
                return Vec4::ZERO;
            }
            let second = |x_peak: Vec4| {
                Peak4::new(x_peak, spread * 0.5 * (Vec4::ONE + x_peak * x_peak), lo, hi)
            };
            let fixed = |w: f32| Peak4::new(Vec4::ZERO, Vec4::splat(w), lo, hi);
            // (density, share of the strategy, its nodes) in [`peak_strategies`]' order; the
            // balance heuristic weighs a strategy by share × nodes.
            let [s0, s1, s2, s3, s4] = peak_strategies(forward, counts);
            let strategies: [(Peak4, f32, u32); 5] = [
                (second(x_peak2[0]), s0.0, s0.1),
                (second(x_peak2[1]), s1.0, s1.1),
                // The first phase function's peak: forward (x = 0) or backward (x → ∞, 1/x²
                // tail).
                (fixed(0.55 * gw), s2.0, s2.1),
                (fixed(2.0 / (1.1 * gw)), s3.0, s3.1),
                // Uniform in ψ is a Cauchy density in x; its 1/(1 + |x|)² stand-in.
                (fixed(1.0), s4.0, s4.1),
            ];
            // Balance heuristic over strategies of shares c and n nodes: node k of strategy j
            // has weight c_j n_j w_k, the density is Σ c_i n_i p_i (the exponential's share is
            // 1): each active density times share × nodes.
            let active = strategies.map(|(_, _, nq)| nq > 0);
            let peaks = strategies.map(|(q, c, nq)| q.scaled(c * nq as f32));
            let big_e = decay4(lam * (hi - lo));
            let one_m_e = Vec4::ONE - big_e;
            let node = Node {
                lo,
                // An empty range keeps no node.
                hi: Vec4::select(hi.cmpgt(lo), hi, Vec4::NEG_INFINITY),
                x0,
                z,
                rho,
                lam,
                shared,
                base: decay4(z + rho * lo),
                lam_exp: Vec4::select(
                    one_m_e.cmpgt(Vec4::ZERO),
                    n_exp as f32 * lam / one_m_e,
                    Vec4::ZERO,
                ),
                ca,
                cb,
                g,
                first: (a1, b1, k1, forward1),
                reflect: reflect.map(|eta| (rn, an, eta)),
                peaks: &peaks,
                active,
            };
            let mut total = Vec4::ZERO;
            let truncated = big_e.cmpgt(Vec4::ZERO).any();
            for (&(u, wk), &e) in gauss_legendre(n_exp).iter().zip(exps).take(n_exp as usize) {
                let x = if truncated {
                    lo - ln4(Vec4::ONE - u * one_m_e) / lam
                } else {
                    lo + e / lam
                };
                total += node.term(x, Vec4::splat(n_exp as f32 * wk));
            }
            for ((q, c, nq), on) in strategies.iter().zip(active) {
                if on {
                    let cn = *c * *nq as f32;
                    // No weight where the lane's truncated density has no mass.
                    let w = Vec4::select(q.k.cmpgt(Vec4::ZERO), Vec4::splat(cn), Vec4::ZERO);
                    for &(u, wk) in gauss_legendre(*nq) {
                        total += node.term(q.sample(u), w * wk);
                    }
                }
            }
            total
        };
    let inf = Vec4::splat(f32::INFINITY);
    let total = match mirror {
        // The reflected flights (û·n < 0) see total reflection where |û·n| < k_c = cos θc,
        // k_c = √(1 − 1/η²), and the Fresnel reflectance's square-root kink at |û·n| = k_c. In
        // x, (û·n + k_c)(1 + x²) = (k_c − a_n) x² + 2 r_n x + (a_n + k_c), whose leading
        // coefficient is negative (the refracted axis lies inside the critical cone, a_n > k_c)
        // and whose roots have opposite signs: total reflection on [x₀, x_c] and partial
        // beyond, x_c the positive root (none: total everywhere). Each part by its own rule.
        Some((_, eta)) if eta > 1.0 => {
            let kc = math::sqrt((1.0 - 1.0 / (eta * eta)).max(0.0));
            let disc = rn * rn + an * an - kc * kc;
            let dq = disc.max(Vec4::ZERO).sqrt();
            let q = -(rn + Vec4::select(rn.cmplt(Vec4::ZERO), -dq, dq));
            let root = (q / (kc - an)).max((an + kc) / q);
            let xc = Vec4::select(
                disc.cmpge(Vec4::ZERO) & root.is_finite_mask(),
                root.max(x0),
                inf,
            );
            range(x0, xc, None, (rule.counts, &rule.exps))
                + range(xc, inf, Some(eta), (rule.partial, &rule.exps_partial))
        }
        _ => range(
            x0,
            inf,
            mirror.map(|(_, eta)| eta),
            (rule.counts, &rule.exps),
        ),
    };
    let v = total / rho;
    Vec4::select(v.is_finite_mask(), v, Vec4::ZERO)
}

/// What one node of the inner rule needs on one range `[lo, hi]` of [`inner`]: the four
/// lanes' geometry, the first phase function's constants `(a, b, k, forward)`, the reflected
/// flights' `(r_n, a_n, η)` where the Fresnel term applies, and the balance heuristic's mixture.
struct Node<'a> {
    lo: Vec4,
    /// `−∞` in a lane whose range is empty.
    hi: Vec4,
    x0: Vec4,
    z: Vec4,
    rho: Vec4,
    lam: Vec4,
    shared: bool,
    /// `e^{−(z + ρ·lo)}`.
    base: Vec4,
    /// The exponential strategy's density factor: nodes × `λ/(1 − e^{−λ(hi − lo)})`.
    lam_exp: Vec4,
    ca: Vec4,
    cb: f32,
    g: f32,
    first: (f32, f32, f32, bool),
    reflect: Option<(Vec4, f32, f32)>,
    peaks: &'a [Peak4; 5],
    active: [bool; 5],
}

impl Node<'_> {
    /// The weighted integrand over the mixture density at `x` (four lanes); 0 in a lane where
    /// `x` lies outside its range, the range is empty, or the value is not finite. With `t + ℓ = z + ρx` and
    /// `sin ψ = (x² − 1)/(x² + 1)`, `cos ψ = 2x/(x² + 1)`.
    #[inline(always)]
    fn term(&self, x: Vec4, weight: Vec4) -> Vec4 {
        #[cfg(test)]
        tests::count_term(self.g);
        let keep = x.cmpge(self.lo) & x.cmple(self.hi) & x.is_finite_mask();
        let x = Vec4::select(keep, x, self.x0);
        let x2 = x * x;
        let inv = (Vec4::ONE + x2).recip();
        let (s, c) = ((x2 - Vec4::ONE) * inv, 2.0 * x * inv);
        // The second phase function's division is folded into the last one (its
        // denominator is at least (1 − |g|)³ > 2e−22, the density's far above underflow).
        let (k2, den2) = henyey_greenstein4_parts(self.ca * c - self.cb * s, self.g);
        // The first phase function at −sin ψ: 1 + g² + 2g sin ψ is (1 − |g|)² + 4|g|·x²/(1 + x²)
        // for g ≥ 0 and (1 − |g|)² + 4|g|/(1 + x²) for g < 0 (no cancellation, no clamp: the
        // argument is a cosine by construction).
        let (a1, b1, k1, forward1) = self.first;
        let d1 = a1 + b1 * if forward1 { x2 * inv } else { inv };
        let e = decay4(self.lam * (x - self.lo));
        // Where every lane has λ = ρ the attenuation e^{−(z + ρx)} is e^{−(z + ρ·lo)} times
        // the exponential strategy's own e^{−λ(x − lo)}: one exponential per node.
        let att = if self.shared {
            self.base * e
        } else {
            decay4(self.z + self.rho * x)
        };
        let mut v = att * (k1 * 2.0 * k2) * inv / (d1 * d1.sqrt());
        if let Some((rn, an, eta)) = self.reflect {
            v *= fresnel4((c * rn - s * an).abs(), 1.0 / eta);
        }
        let mut density = self.lam_exp * e;
        for (q, &on) in self.peaks.iter().zip(&self.active) {
            if on {
                density += q.pdf(x);
            }
        }
        let term = weight * v / (den2 * density);
        Vec4::select(keep & term.is_finite_mask(), term, Vec4::ZERO)
    }
}

/// Most points of the outer integral: two panels of [`MAX_OUTER_NODES`].
const MAX_OUTER: usize = 2 * MAX_OUTER_NODES as usize;

/// How far the outer integral runs: to where the attenuation of the shortest path through
/// `P(s)`, `e^{−(s + |P(s)|)}`, has fallen by `e^{−ENVELOPE}` from its value at `s = 0`.
pub const ENVELOPE: f32 = 8.0;

/// The outer integral's map `s = c + h sinh u`, `u` uniform over `s ∈ [0, s_end]` (module docs).
///
/// `s_end` solves `s + |d + s·down| = |d| + ENVELOPE` (closed form; at least `ENVELOPE/2`):
/// the light reaching `P(s)` has travelled at least `|P(s)|` from the entry point and then `s`
/// to the exit, so beyond `s_end` every path is `e^{−ENVELOPE}` weaker than at the exit point.
/// `c` is the ray's closest approach to the axis and `h` the sinh strategy's width
/// ([`closest_approach`]), or where the axis' closest point lies behind its start (`t < 0`) the
/// closest approach to the start and that miss distance (clamped to `[RHO_REG, 1]`); a closest approach beyond `s_end` moves to `s_end` and the width grows with
/// the distance moved (up to 1), so the map changes continuously with the geometry.
#[derive(Clone, Copy, Debug)]
struct EnvelopeMap {
    centre: f32,
    h: f32,
    u_lo: f32,
    span: f32,
}

impl EnvelopeMap {
    fn new(d: Vec3, axis: Vec3, down: Vec3) -> Self {
        let (r, b) = (d.length(), d.dot(down));
        let k = r + ENVELOPE;
        // b + k ≥ ENVELOPE > 0 (|b| ≤ r).
        let s_end = (k - r) * (k + r) / (2.0 * (b + k).max(ENVELOPE));
        let s_end = if s_end.is_finite() {
            s_end.max(0.5 * ENVELOPE)
        } else {
            0.5 * ENVELOPE
        };
        let (c, h) = closest_approach(d, axis, down);
        // The first collisions lie on the half-line t ≥ 0: where the line's closest point is
        // behind its start, the ray passes closest to the start itself.
        let (c, h) = if (d + down * c).dot(axis) < 0.0 {
            let sp = (-d.dot(down)).max(0.0);
            let m = (d + down * sp).length();
            (sp, math::clamp(m, RHO_REG, 1.0))
        } else {
            (c, h)
        };
        let centre = c.min(s_end);
        let h = (h + (c - s_end).max(0.0)).min(1.0);
        let u_lo = math::asinh(-centre / h);
        let u_hi = math::asinh((s_end - centre) / h);
        Self {
            centre,
            h,
            u_lo,
            span: u_hi - u_lo,
        }
    }

    /// `(s, ds/dy)` at four `y ∈ [0, 1]`: `sinh` and `cosh` from [`decay4`]'s `e^{±u}`
    /// (`|u| ≤ 17` here: `h ≥ RHO_REG` and `s_end` is bounded), whose cancellation near `u = 0`
    /// costs at most a few `1e−7·h` in `s`.
    fn at4(&self, y: Vec4) -> (Vec4, Vec4) {
        let u = self.u_lo + self.span * y;
        let (ep, em) = (decay4(-u), decay4(u));
        let s = (self.centre + (0.5 * self.h) * (ep - em)).max(Vec4::ZERO);
        (s, (0.5 * self.span * self.h) * (ep + em))
    }
}

/// `∫₀^∞ e^{−s} I(P(s)) ds` around one axis (module docs) with `n` points along the ray:
/// Gauss–Legendre in the variable of [`EnvelopeMap`] (one panel up to [`MAX_OUTER_NODES`]
/// points, two panels beyond, at most [`MAX_OUTER`] in all); the points are integrated four
/// at a time (unused lanes at `s = 0` with weight 0).
fn outer(
    d: Vec3,
    axis: Vec3,
    down: Vec3,
    g: f32,
    mirror: Option<(Vec3, f32)>,
    (n, rule): (u32, &InnerRule),
    rotation: Option<f32>,
) -> f32 {
    let up = -down;
    let map = EnvelopeMap::new(d, axis, down);
    let n = n.min(MAX_OUTER as u32);
    let panels: [(u32, f32, f32); 2] = if n <= MAX_OUTER_NODES {
        [(n, 0.0, 1.0), (0, 1.0, 1.0)]
    } else {
        [(n.div_ceil(2), 0.0, 0.5), (n / 2, 0.5, 1.0)]
    };
    // Gauss–Legendre nodes, or with a rotation the stratified points (k + ξ)/count of weight
    // 1/count.
    let offset = crate::bssrdf::stratum_offset(rotation);
    // The map's variable y ∈ [0, 1] and the rule's weight per lane (unused lanes: weight 0).
    let mut ys = [[0.0f32; 4]; MAX_OUTER / 4];
    let mut ws = [[0.0f32; 4]; MAX_OUTER / 4];
    let mut count = 0;
    for (m, lo, hi) in panels {
        if m == 0 {
            continue;
        }
        let stratified = (0..m).map(|k| ((k as f32 + offset) / m as f32, 1.0 / m as f32));
        let fixed = gauss_legendre(m).iter().copied();
        let nodes: &mut dyn Iterator<Item = (f32, f32)> = match rotation {
            Some(_) => &mut { stratified },
            None => &mut { fixed },
        };
        for (x, wk) in nodes {
            if let Some((yv, wv)) = ys
                .get_mut(count / 4)
                .and_then(|l| l.get_mut(count % 4))
                .zip(ws.get_mut(count / 4).and_then(|l| l.get_mut(count % 4)))
            {
                (*yv, *wv) = (lo + (hi - lo) * x, (hi - lo) * wk);
                count += 1;
            }
        }
    }
    let mut total = Vec4::ZERO;
    for (yl, wl) in ys.iter().zip(&ws).take(count.div_ceil(4)) {
        let (s, jac) = map.at4(Vec4::from_array(*yl));
        let w = Vec4::from_array(*wl) * jac * decay4(s);
        let p = Points {
            x: d.x + s * down.x,
            y: d.y + s * down.y,
            z: d.z + s * down.z,
        };
        total += w * inner(p, axis, up, g, mirror, rule);
    }
    total.element_sum()
}

/// `∫₀^∞ e^{−s} [I_a + I_{a*}](P(s)) ds` (module docs) for the exit point `d` relative to the
/// entry point, refracted incident direction `a`, `down` along the outgoing ray into the
/// medium, outward normal `n` (all unit, reduced units); `reflected`: `Some(η)` includes
/// `I_{a*}` (for `η ≠ 1`); `opts.samples` points along the ray ([`outer`]: at most 32 are
/// used; 0 gives 0), at Gauss–Legendre nodes or, with `opts.rotation`, at stratified points.
/// Finite and `≥ 0`.
pub(crate) fn line_integral(
    d: Vec3,
    a: Vec3,
    down: Vec3,
    n: Vec3,
    g: f32,
    reflected: Option<f32>,
    opts: &crate::Options,
) -> f32 {
    let (n_outer, rotation) = (opts.samples, opts.rotation);
    if n_outer == 0 {
        return 0.0;
    }
    // The inner rule depends on the sample count and `g` only: one for both axes.
    let rule = InnerRule::new(inner_counts(n_outer, g), partial_counts(n_outer));
    let mut total = outer(d, a, down, g, None, (n_outer, &rule), rotation);
    if let Some(eta) = reflected {
        let a_star = a - n * (2.0 * a.dot(n));
        total += outer(
            d,
            a_star,
            down,
            g,
            Some((n, eta)),
            (n_outer, &rule),
            rotation,
        );
    }
    if total.is_finite() {
        total.max(0.0)
    } else {
        0.0
    }
}

/// Four-lane integrand evaluations ([`Node::term`] calls) of one [`line_integral`] with `n`
/// outer points, asymmetry `g` and `reflected` as there: what its cost scales with. An upper
/// bound: a range empty in all four lanes (the partial reflection of a lane step wholly within
/// the critical cone) is skipped. `n = 0` gives 0.
pub(crate) fn evaluations(n: u32, g: f32, reflected: Option<f32>) -> u32 {
    let steps = n.min(MAX_OUTER as u32).div_ceil(4);
    let forward = forward_share(g);
    // The exponential strategy's nodes and the active peaked ones', as `inner` runs them.
    let per_range = |c: [u32; 5]| {
        let c = c.map(|k| k.min(INNER_NODES));
        c[0] + peak_strategies(forward, c)
            .iter()
            .map(|&(_, k)| k)
            .sum::<u32>()
    };
    let full = per_range(inner_counts(n, g));
    let mirror = match reflected {
        None => 0,
        Some(eta) if eta > 1.0 => full + per_range(partial_counts(n)),
        Some(_) => full,
    };
    steps * (full + mirror)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fresnel::fresnel_dielectric;
    use crate::phase::henyey_greenstein;
    use core::sync::atomic::{AtomicU32, Ordering};

    /// The bits of the one `g` whose [`Node::term`] calls are counted (no other test uses
    /// them: values a few ulps off round numbers), and the count.
    static COUNTED_G: AtomicU32 = AtomicU32::new(u32::MAX);
    static TERMS: AtomicU32 = AtomicU32::new(0);

    pub(super) fn count_term(g: f32) {
        if g.to_bits() == COUNTED_G.load(Ordering::Relaxed) {
            TERMS.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// [`evaluations`] is the number of [`Node::term`] calls of [`line_integral`], counted, at
    /// every class of `g` (backward, both, forward, strongly forward), without reflection and
    /// with it below and above `η = 1`, sample counts from 0 to beyond the most used: equal,
    /// and at `η > 1` never below it (where the partial reflection's range is empty in all
    /// four lanes of a step it is skipped; this geometry has such steps).
    #[test]
    fn evaluations_count_the_integrand_calls() {
        let ulps = |x: f32, k: u32| f32::from_bits(x.to_bits() + k);
        let d = Vec3::new(0.7, 0.2, 0.0);
        let a = Vec3::new(0.3, 0.0, -1.0).normalize();
        let down = Vec3::new(-0.2, 0.1, -1.0).normalize();
        for g in [ulps(-0.5, 3), ulps(0.05, 3), ulps(0.3, 3), ulps(0.9, 3)] {
            for reflected in [None, Some(ulps(1.0 / 1.3, 3)), Some(ulps(1.3, 3))] {
                for n in [0, 1, 3, 4, 8, 15, 16, 17, 31, 32, 40] {
                    COUNTED_G.store(g.to_bits(), Ordering::Relaxed);
                    TERMS.store(0, Ordering::Relaxed);
                    let opts = crate::Options {
                        samples: n,
                        ..crate::Options::default()
                    };
                    let v = line_integral(d, a, down, Vec3::Z, g, reflected, &opts);
                    let counted = TERMS.load(Ordering::Relaxed);
                    let bound = evaluations(n, g, reflected);
                    assert!(v.is_finite());
                    assert!(
                        counted <= bound,
                        "g {g}, {reflected:?}, n {n}: {counted} > {bound}"
                    );
                    // Only the partial reflection's range (η > 1) can be empty in all lanes.
                    if reflected.is_none_or(|eta| eta < 1.0) {
                        assert_eq!(counted, bound, "g {g}, {reflected:?}, n {n}");
                    }
                }
            }
        }
        COUNTED_G.store(u32::MAX, Ordering::Relaxed);
        // The figures the docs quote: 8 samples, g = 0.3, η = 1.3 with internal reflection.
        assert_eq!(evaluations(8, 0.3, Some(1.3)), 2 * (16 + 16 + 12));
        assert_eq!(evaluations(8, 0.9, Some(1.3)), 2 * (20 + 20 + 12));
        assert_eq!(evaluations(0, 0.3, Some(1.3)), 0);
    }

    /// The four-lane twins give the scalar functions' bits in every lane, over sweeps that
    /// cover their domains and edges (the clamps, total reflection, η = 1); the exponential
    /// against libm.
    #[test]
    fn lanes_match_the_scalar_functions_bit_for_bit() {
        let sweep = |lo: f32, hi: f32, n: usize| {
            (0..n).map(move |k| lo + (hi - lo) * k as f32 / (n - 1) as f32)
        };
        // Four lanes at a time from an iterator (no allocation: the kernel's tests are no_std).
        let check = |xs: &mut dyn Iterator<Item = f32>,
                     scalar: &dyn Fn(f32) -> f32,
                     lanes: &dyn Fn(Vec4) -> Vec4| {
            loop {
                let mut a = [0.0f32; 4];
                let mut n = 0;
                for (slot, x) in a.iter_mut().zip(&mut *xs) {
                    *slot = x;
                    n += 1;
                }
                if n == 0 {
                    break;
                }
                let v = lanes(Vec4::from_array(a)).to_array();
                for (x, y) in a.iter().zip(v).take(n) {
                    assert_eq!(
                        scalar(*x).to_bits(),
                        y.to_bits(),
                        "at {x}: {} vs {y}",
                        scalar(*x)
                    );
                }
            }
        };
        // decay against libm: within 3e−7 relative up to 87, zero beyond.
        let edges = [
            -0.0,
            0.0,
            1e-30,
            86.99999,
            87.0,
            87.00001,
            1e30,
            f32::INFINITY,
        ];
        for x in sweep(-88.0, 87.0, 200_001).chain(edges) {
            let (d, e) = (decay(x), math::exp(-x));
            if x > 87.0 {
                assert_eq!(d, 0.0, "at {x}");
            } else {
                assert!(((d - e) / e).abs() <= 3e-7, "at {x}: {d} vs {e}");
            }
        }
        for g in [
            -1.0, -0.9, -0.3, -1e-7, 0.0, 1e-7, 0.3, 0.9, 0.999, 1.0, 2.0,
        ] {
            let (s, l) = (|m| henyey_greenstein(m, g), |m| henyey_greenstein4(m, g));
            check(&mut sweep(-1.5, 1.5, 3001), &s, &l);
        }
        for eta in [1.0 / 1.5, 1.0 / 1.3, 1.0, 1.0 + 1e-6, 1.3, 1.5, 0.0, 1e5] {
            let (s, l) = (|c| fresnel_dielectric(c, eta), |c| fresnel4(c, eta));
            check(&mut sweep(-1.5, 1.5, 3001), &s, &l);
        }
    }

    /// The four-lane logarithm against libm over `(0, 1]` and beyond, relative.
    #[test]
    fn ln4_matches_libm() {
        let mut x = 1.0e-37f32;
        while x < 4.0 {
            let v = ln4(Vec4::new(x, x * 1.0001, x * 1.37, x * 1.9)).to_array();
            for (k, f) in [1.0f32, 1.0001, 1.37, 1.9].iter().enumerate() {
                let e = math::ln(x * f);
                assert!(
                    (v[k] - e).abs() <= 5e-7 * e.abs() + 1e-12,
                    "at {}: {} vs {e}",
                    x * f,
                    v[k]
                );
            }
            x *= 1.013;
        }
        assert_eq!(ln4(Vec4::ONE).x, 0.0);
    }

    /// The node counts at their edges: the step at `g = 0.7` below 16 outer points only, none
    /// at 16 and beyond, the same for every `g` on either side (also NaN, which the BSSRDF
    /// never passes, and the clamp's ±1), and the partial range one node fewer below 16.
    #[test]
    fn node_counts_step_where_documented() {
        let below = f32::from_bits(FORWARD_PEAK_G.to_bits() - 1);
        for n in [0, 1, 8, 15] {
            for g in [-1.0, -0.5, 0.0, 0.2, below] {
                assert_eq!(inner_counts(n, g), [5, 3, 3, 5, 5], "n {n}, g {g}");
            }
            for g in [FORWARD_PEAK_G, 0.95, 1.0, f32::NAN] {
                assert_eq!(inner_counts(n, g), [5; 5], "n {n}, g {g}");
            }
            assert_eq!(partial_counts(n), [4, 2, 2, 4, 4]);
        }
        for n in [16, 32, u32::MAX] {
            for g in [-1.0, 0.0, below, FORWARD_PEAK_G, 1.0] {
                assert_eq!(inner_counts(n, g), [5; 5], "n {n}, g {g}");
            }
            assert_eq!(partial_counts(n), [5, 3, 3, 5, 5]);
        }
    }

    /// The truncated peak's mass and nodes against its closed form in f64, also where the
    /// range is a sliver of a wide, far peak (where `G(y₁) − G(y₀)` in f32 would be rounding).
    #[test]
    fn truncated_peaks_keep_their_mass_and_nodes() {
        let cdf = |x: f64, c: f64, w: f64| {
            let y = (x - c) / w;
            if y < 0.0 {
                0.5 / (1.0 - y)
            } else {
                1.0 - 0.5 / (1.0 + y)
            }
        };
        let cases: [(f32, f32, f32, f32); 8] = [
            (0.0, 1.0, 0.3, f32::INFINITY),
            (0.0, 0.011, 0.02, 5.0),
            (2.0, 0.5, 0.1, 7.0),
            (2.0, 0.5, 2.5, 3.0),
            (1.0e4, 5.0e7, 10.0, 10.5),
            (1.0e4, 5.0e7, 10.0, f32::INFINITY),
            (3.0, 1.0e-3, 0.5, 2.9),
            (0.5, 2.0, 1.0, 1.0 + 1e-4),
        ];
        for (c, w, lo, hi) in cases {
            let q = Peak4::new(
                Vec4::splat(c),
                Vec4::splat(w),
                Vec4::splat(lo),
                Vec4::splat(hi),
            );
            let (cd, wd) = (f64::from(c), f64::from(w));
            let c0 = cdf(f64::from(lo), cd, wd);
            let mass = if hi.is_finite() {
                // The closed-form difference without cancellation, as the kernel does.
                let (y0, y1) = ((f64::from(lo) - cd) / wd, (f64::from(hi) - cd) / wd);
                let g = |y: f64| 0.5 * y / (1.0 + y.abs());
                g(y1) - g(y0)
            } else {
                1.0 - c0
            };
            let m = f64::from(q.mass.x);
            assert!(
                (m / mass - 1.0).abs() < 1e-5,
                "{c} {w} [{lo}, {hi}]: {m} vs {mass}"
            );
            for &(u, _) in gauss_legendre(5) {
                let x = q.sample(u).x;
                assert!(x >= lo && x <= hi, "{c} {w} [{lo}, {hi}] at {u}: {x}");
                // The node's distance from lo against the f64 inverse of the mass it leaves.
                let y0 = (f64::from(lo) - cd) / wd;
                let target = u as f64 * mass;
                let a = 1.0 + y0.abs();
                let exact = if y0 >= 0.0 {
                    f64::from(lo) + wd * 2.0 * target * a * a / (1.0 - 2.0 * target * a)
                } else if 0.5 * y0 / a + target <= 0.0 {
                    f64::from(lo) + wd * 2.0 * target * a * a / (1.0 + 2.0 * target * a)
                } else {
                    let g = 0.5 * y0 / a + target;
                    cd + wd * 2.0 * g / (1.0 - 2.0 * g)
                };
                // Independently of the closed forms: the CDF's own increment.
                if mass > 1e-3 {
                    let inc = cdf(f64::from(x), cd, wd) - c0;
                    assert!(
                        (inc - target).abs() < 2e-6,
                        "{c} {w} at {u}: {inc} vs {target}"
                    );
                }
                let span = if hi.is_finite() {
                    f64::from(hi - lo)
                } else {
                    1.0 + (exact - f64::from(lo))
                };
                assert!(
                    (f64::from(x) - exact).abs() <= 1e-5 * span + 1e-6 * exact.abs(),
                    "{c} {w} [{lo}, {hi}] at {u}: {x} vs {exact}"
                );
            }
        }
    }

    /// The exponential strategy's constants are the logarithms of its nodes, bit for bit.
    #[test]
    fn exponential_nodes_are_their_logarithms() {
        for (&(u, _), e) in gauss_legendre(5).iter().zip(EXP_NODES_5) {
            assert_eq!((-math::ln_1p(-u)).to_bits(), e.to_bits(), "at {u}");
        }
        for (&(u, _), e) in gauss_legendre(4).iter().zip(EXP_NODES_4) {
            assert_eq!((-math::ln_1p(-u)).to_bits(), e.to_bits(), "at {u}");
        }
        for n in 1..=INNER_NODES {
            let e = exp_nodes(n);
            for (k, &(u, _)) in gauss_legendre(n).iter().enumerate() {
                assert_eq!(e[k].to_bits(), (-math::ln_1p(-u)).to_bits(), "n {n} at {u}");
            }
        }
    }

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
