//! # Baked materials: the BSSRDF of one material looked up instead of integrated
//!
//! [`Prepared::evaluate`] integrates double scattering at every call (the nested quadrature,
//! 88 four-lane integrand evaluations per channel at the default 8 samples) and looks the
//! profile of orders ≥ 3 up in a table over `(g, α, η)`: tens of microseconds per RGB
//! evaluation. A renderer that shades one material many times can instead bake it once: the
//! evaluation's orders ≥ 2 (double + multiple, whatever [`Options`] the bake is given) divided
//! by the two Fresnel transmissions, at every node of a fixed five-dimensional grid over the
//! geometry, in mean free paths, into a caller's buffer of [`LEN`] f16 values ([`bake`]).
//! [`Baked::evaluate`] then interpolates that grid multilinearly and puts the Fresnel
//! transmissions of the query back: 3–4× the cost of an `f32` dipole (`baker bench-kernel`),
//! about 40× less than the evaluation it was baked from.
//!
//! ## The grid
//! Five axes. The buffer holds, for each *angle node* `(θi, θo, θs)` ([`ANGLE_NODES`] of
//! them, `θs` fastest), [`NODE_LEN`] values: per channel, per distance node, the exit azimuths
//! (fastest), so that the four `(r, φo)` corners of one channel lie within 64 bytes.
//! - `θi`, the incidence angle (outside): [`THETA_I_NODES`] nodes uniform in `√(1 − cos θi)`,
//!   from normal to grazing (the grazing node is baked at `cos θ = 10⁻³`);
//! - `θo`, the exit angle (outside): [`THETA_O_NODES`] nodes, the same axis;
//! - `θs ∈ [0, π]`, the angle on the surface between the offset `xo − xi` and the incident
//!   light's horizontal direction: [`SIDE_NODES`] nodes uniform in `sin(θs/2)` (the BSSRDF is
//!   even in `θs`, mirror symmetry about the plane of incidence);
//! - `r`, the distance on the surface in mean free paths (`σt r`, per channel): [`R_NODES`]
//!   nodes uniform in `ln(1 + r/R0)` ([`R0`] mean free paths) from 0 to the bake's `r_max`;
//! - `φo ∈ [−π, π)`, the azimuth of the exit direction from the incident light's horizontal
//!   direction, on the side of the offset (mirrored with it): [`PHI_NODES`] nodes at the
//!   centres of equal cells, periodic, so that no node lies in the plane of incidence, where
//!   double scattering is singular for `θs` = 0 or π.
//!
//! The nodes at `θs` = 0 and π hold the average over their `(θs, φo)` cell (3 × 4
//! Gauss–Legendre points, the cell mirrored across the plane of incidence) rather than a point
//! value, so that the table keeps the energy near that singular point; every other node is the
//! evaluation at the node.
//!
//! The stored value at a node is `S/(T_in T_out) · (r + R0)²` for the unit-extinction
//! material (`σt = 1`), so that f16 keeps the far tail's energy (`S r²` per unit `ln r`), and
//! the query's value is `σt² · T_in T_out · V/(r + R0)²` with `V` interpolated.
//!
//! ## Domain and edges
//! Beyond `r_max` the value is 0: [`default_r_max`] puts it where a diffusion profile of the
//! least absorbing channel has fallen by `e⁻¹⁶`, from 16 to 10⁴ mean free paths. Exit points
//! off the plane through `xi` are projected onto it (the distance and azimuths on the
//! surface; [`Prepared::evaluate`] takes the height into account). Where the light does not
//! cross the surface (directions not into / out of it, total internal reflection, a zero or
//! non-finite normal, direction or point) the value is 0, as in [`Prepared::evaluate`]. The
//! table depends on `α`, `g`, `η` and the options of its bake, not on `σt`: one table serves
//! the material at any extinction (a density scale).
//!
//! Accuracy is the grid's: `baker baked-accuracy` measures the lookup against the
//! evaluation it was baked from, against the exact double scattering and its energy against
//! the simulator's (docs/baked.md): the energy of orders ≥ 2 within 1.2 % of the source for 18 materials,
//! pointwise errors of several percent in median and tens of percent within half a mean free
//! path of the entry point, most for strongly forward scattering.

use crate::bssrdf::{Geometry, Options, Prepared, unit_or_zero};
use crate::fresnel::{clamp_eta, fresnel_dielectric};
use crate::math;
use crate::table::encode_f16;
use glam::{Vec3, Vec4};

/// Nodes along the incidence angle.
pub const THETA_I_NODES: usize = 8;
/// Nodes along the exit angle.
pub const THETA_O_NODES: usize = 8;
/// Nodes along the offset's angle `θs` with the plane of incidence, `[0, π]`.
pub const SIDE_NODES: usize = 9;
/// Nodes along the exit azimuth, periodic over `[−π, π)`.
pub const PHI_NODES: usize = 16;
/// Nodes along the distance.
pub const R_NODES: usize = 24;
/// The distance axis's scale in mean free paths: uniform in `ln(1 + r/R0)`.
pub const R0: f32 = 0.05;
/// The angle nodes `(θi, θo, θs)`.
pub const ANGLE_NODES: usize = THETA_I_NODES * THETA_O_NODES * SIDE_NODES;
/// Values per channel at one angle node: distance × azimuth.
pub const CHANNEL_STRIDE: usize = R_NODES * PHI_NODES;
/// Values at one angle node: three channels.
pub const NODE_LEN: usize = 3 * CHANNEL_STRIDE;
/// The f16 values of a baked table.
pub const LEN: usize = ANGLE_NODES * NODE_LEN;

/// Buffer offsets between neighbouring angle nodes along `θs`, `θo` and `θi`.
const STEP_S: usize = NODE_LEN;
const STEP_O: usize = SIDE_NODES * NODE_LEN;
const STEP_I: usize = THETA_O_NODES * SIDE_NODES * NODE_LEN;
/// The eight angle corners' offsets from the first, in the order of their weights.
const CORNER_OFFSETS: [usize; 8] = [
    0,
    STEP_S,
    STEP_O,
    STEP_O + STEP_S,
    STEP_I,
    STEP_I + STEP_S,
    STEP_I + STEP_O,
    STEP_I + STEP_O + STEP_S,
];
/// The values one query can read: from its first angle corner to the end of its last.
const BLOCK: usize = STEP_I + STEP_O + STEP_S + NODE_LEN;

/// The cosine the grazing angular node is baked at.
const GRAZING_COS: f32 = 1e-3;

/// Why a baked table was refused ([`Baked::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BakedError {
    /// The buffer does not hold [`LEN`] values.
    Length {
        /// Values given.
        got: usize,
    },
    /// A stored value is negative, infinite or NaN (the first such index).
    Value {
        /// Its index in the buffer.
        index: usize,
    },
    /// `r_max` is not finite and positive.
    RMax(f32),
    /// A channel's `σt` is not finite and positive.
    SigmaT {
        /// The channel.
        channel: usize,
        /// Its value.
        value: f32,
    },
    /// `η` is not finite and positive.
    Eta(f32),
}

impl core::fmt::Display for BakedError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Length { got } => write!(f, "a baked table holds {LEN} values, not {got}"),
            Self::Value { index } => {
                write!(f, "baked value {index} is negative, infinite or NaN")
            }
            Self::RMax(r) => write!(f, "r_max is {r}: it must be finite and positive"),
            Self::SigmaT { channel, value } => write!(
                f,
                "sigma_t of channel {channel} is {value}: it must be finite and positive"
            ),
            Self::Eta(e) => write!(f, "eta is {e}: it must be finite and positive"),
        }
    }
}

impl core::error::Error for BakedError {}

/// The distance axis: `t = ln(1 + r/R0) · scale`, nodes `0 … R_NODES − 1`.
#[derive(Clone, Copy, Debug)]
struct RAxis {
    scale: f32,
}

impl RAxis {
    fn new(r_max: f32) -> Self {
        Self {
            scale: (R_NODES - 1) as f32 / math::ln_1p(r_max / R0),
        }
    }

    /// The distance of node `k`, mean free paths.
    fn node(&self, k: usize) -> f32 {
        R0 * (math::exp(k as f32 / self.scale) - 1.0)
    }
}

/// The cosine of node `k` of an `n`-node angle axis uniform in `√(1 − cos θ)`.
fn angle_node_cos(k: usize, n: usize) -> f32 {
    let a = k as f32 / (n - 1) as f32;
    (1.0 - a * a).max(GRAZING_COS)
}

/// `(cos θi, cos θo)` of angle node `a`, its `θs` and the range `[θs₀, θs₁]` of its `θs` cell
/// (radians, half-way to the neighbouring nodes on the `sin(θs/2)` axis, within `[0, π]`).
fn angle_node(a: usize) -> (f32, f32, f32, f32, f32) {
    let is = a % SIDE_NODES;
    let io = (a / SIDE_NODES) % THETA_O_NODES;
    let ii = a / (SIDE_NODES * THETA_O_NODES);
    let step = 1.0 / (SIDE_NODES - 1) as f32;
    let edge = |h: f32| 2.0 * math::asin(math::clamp(h, 0.0, 1.0));
    (
        angle_node_cos(ii, THETA_I_NODES),
        angle_node_cos(io, THETA_O_NODES),
        edge(is as f32 * step),
        edge((is as f32 - 0.5) * step),
        edge((is as f32 + 0.5) * step),
    )
}

/// Whether angle node `a` lies at `θs` = 0 or π.
fn is_end(a: usize) -> bool {
    let is = a % SIDE_NODES;
    is == 0 || is == SIDE_NODES - 1
}

/// The exit azimuth of node `k`: the centre of cell `k` of `[−π, π)`.
fn phi_node(k: usize) -> f32 {
    -core::f32::consts::PI + core::f32::consts::TAU * (k as f32 + 0.5) / PHI_NODES as f32
}

/// Gauss–Legendre nodes and weights on `[−1, 1]`: three points (the `θs` cells) and four (the
/// `φo` cells).
const GAUSS_3: [(f32, f32); 3] = [
    (-0.774_596_7, 0.555_555_6),
    (0.0, 0.888_888_9),
    (0.774_596_7, 0.555_555_6),
];
const GAUSS_4: [(f32, f32); 4] = [
    (-0.861_136_3, 0.347_854_85),
    (-0.339_981_04, 0.652_145_15),
    (0.339_981_04, 0.652_145_15),
    (0.861_136_3, 0.347_854_85),
];

/// The geometry (in mean free paths, normal `+z`, entry at the origin) for the cosines
/// `(cos θi, cos θo)`, the distance `r` and the azimuths `θs`, `φo`.
fn geometry(ci: f32, co: f32, r: f32, theta_s: f32, phi: f32) -> Geometry {
    let sine = |c: f32| math::sqrt_clamped(1.0 - c * c);
    let (sp, cp) = math::sin_cos(phi);
    let (ss, cs) = math::sin_cos(theta_s);
    let (si, so) = (sine(ci), sine(co));
    Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(si, 0.0, -ci),
        xo: Vec3::new(r * cs, r * ss, 0.0),
        wo: Vec3::new(so * cp, so * sp, co),
        n: Vec3::Z,
    }
}

/// A distance beyond which the material's light is negligible, in mean free paths: `16/σtr`
/// for the least absorbing channel's diffusion coefficient `σtr = √(3(1 − α)(1 − αg))`
/// (a diffusion profile falls by `e⁻¹⁶` there), clamped to `[16, 10⁴]`. Never panics.
pub fn default_r_max(p: &Prepared<'_>) -> f32 {
    let (_, _, g, albedo) = p.constants();
    let least = albedo
        .iter()
        .map(|&a| math::sqrt_clamped(3.0 * (1.0 - a) * (1.0 - a * g)))
        .fold(f32::INFINITY, f32::min);
    if least > 0.0 {
        math::clamp(16.0 / least, 16.0, 1.0e4)
    } else {
        1.0e4
    }
}

/// Bakes angle nodes `first, first + 1, …` of `p` with `opts` into `out`, [`NODE_LEN`] values
/// per node (as many whole nodes as `out` holds, up to the last of [`ANGLE_NODES`]); returns
/// how many nodes it filled. A whole table is `bake(p, opts, r_max, 0, &mut [0; LEN])`; in
/// pieces, the same values (a renderer's threads each take a range). Each node costs
/// [`CHANNEL_STRIDE`] evaluations of `p` (at `σt = 1`, where the channels share one
/// double-scattering integral), those at `θs` = 0 and π 24 times as many (module docs). A value that does not fit f16 becomes +inf, which
/// [`Baked::new`] refuses; `r_max` not finite and positive fills nothing. Never panics.
pub fn bake(p: &Prepared<'_>, opts: &Options, r_max: f32, first: usize, out: &mut [u16]) -> usize {
    if !(r_max.is_finite() && r_max > 0.0) {
        return 0;
    }
    let unit = p.unit_extinction();
    let (_, eta, _, _) = p.constants();
    let axis = RAxis::new(r_max);
    let mut filled = 0;
    for (k, node) in out.chunks_exact_mut(NODE_LEN).enumerate() {
        let a = first.saturating_add(k);
        if a >= ANGLE_NODES {
            break;
        }
        let (ci, co, theta_node, s0, s1) = angle_node(a);
        let t = transmissions(ci, co, eta);
        let half_phi = core::f32::consts::PI / PHI_NODES as f32;
        for ir in 0..R_NODES {
            let r = axis.node(ir);
            let w = (r + R0) * (r + R0);
            for ip in 0..PHI_NODES {
                let phi = phi_node(ip);
                let sum = if is_end(a) {
                    // The average over the node's (θs, φo) cell (3 × 4 Gauss–Legendre points),
                    // the cell extended to its mirror image (−θs with φo, which is θs with −φo)
                    // so that the node keeps the symmetry of the plane of incidence.
                    let mut sum = [0.0f32; 3];
                    for &(xs, ws) in &GAUSS_3 {
                        let theta_s = 0.5 * (s0 + s1) + 0.5 * (s1 - s0) * xs;
                        for &(xp, wp) in &GAUSS_4 {
                            for sign in [1.0, -1.0] {
                                let geo = geometry(ci, co, r, sign * theta_s, phi + half_phi * xp);
                                let e = unit.evaluate(&geo, opts).orders_ge2();
                                for (acc, v) in sum.iter_mut().zip(e) {
                                    *acc += 0.125 * ws * wp * v;
                                }
                            }
                        }
                    }
                    sum
                } else {
                    let geo = geometry(ci, co, r, theta_node, phi);
                    unit.evaluate(&geo, opts).orders_ge2()
                };
                for (c, s) in sum.iter().enumerate() {
                    let v = if t > 0.0 { s / t * w } else { 0.0 };
                    if let Some(o) = node.get_mut(c * CHANNEL_STRIDE + ir * PHI_NODES + ip) {
                        *o = encode_f16(v);
                    }
                }
            }
        }
        filled += 1;
    }
    filled
}

/// A baked material ([`bake`]): its table borrowed, the extinction and `η` it is evaluated
/// with.
#[derive(Clone, Copy, Debug)]
pub struct Baked<'a> {
    values: &'a [u16],
    sigma_t: [f32; 3],
    eta: f32,
    r_max: f32,
    axis: RAxis,
}

/// `2¹¹²`: a non-negative finite f16 whose bits are shifted into f32 position is its value
/// over this.
const F16_SCALE: f32 = 5.192_297e33;

/// A validated (finite, not negative) f16 value over [`F16_SCALE`]: its bits moved into f32
/// position, exact for normal and subnormal f16 alike (`crate::table::decode_f16` without its
/// sign, infinity and scale, which the sum of the corners applies once).
#[inline]
fn scaled_f16(bits: u16) -> f32 {
    f32::from_bits(u32::from(bits) << 13)
}

/// `v` normalised: one square root and one division where its squared length is a normal
/// number, else [`unit_or_zero`] (which scales first; zero for zero or non-finite vectors).
#[inline]
fn unit(v: Vec3) -> Vec3 {
    let l2 = v.length_squared();
    if l2 > 1e-30 && l2 < 1e30 {
        v * (1.0 / math::sqrt(l2))
    } else {
        unit_or_zero(v)
    }
}

/// The two Fresnel transmissions' product `(1 − F(cos_i)) (1 − F(cos_o))` for the relative
/// index `η`: what the bake divides out and the lookup puts back.
#[inline]
fn transmissions(cos_i: f32, cos_o: f32, eta: f32) -> f32 {
    (1.0 - fresnel_dielectric(cos_i, eta)) * (1.0 - fresnel_dielectric(cos_o, eta))
}

/// Clamps `t` to `[0, n − 1]` and splits it into a cell and the fraction within it
/// (`n ≥ 2`; NaN gives cell 0).
#[inline]
fn locate(t: f32, n: usize) -> (usize, f32) {
    let top = (n - 1) as f32;
    let t = if t > 0.0 { t.min(top) } else { 0.0 };
    let i = (t as usize).min(n - 2);
    (i, t - i as f32)
}

impl<'a> Baked<'a> {
    /// A baked table with the extinction `σt` per channel (per scene unit) and the `η` it was
    /// baked with (the Fresnel transmissions put back at each query), `r_max` the bake's.
    /// Checks the length and every value (finite, not negative). Never panics.
    pub fn new(
        values: &'a [u16],
        r_max: f32,
        sigma_t: [f32; 3],
        eta: f32,
    ) -> Result<Self, BakedError> {
        if values.len() != LEN {
            return Err(BakedError::Length { got: values.len() });
        }
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(BakedError::RMax(r_max));
        }
        for (channel, &value) in sigma_t.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(BakedError::SigmaT { channel, value });
            }
        }
        if !(eta.is_finite() && eta > 0.0) {
            return Err(BakedError::Eta(eta));
        }
        // Sign bit clear and exponent below all ones: finite and not negative (−0 refused too).
        if let Some(index) = values.iter().position(|&b| b >= 0x7c00) {
            return Err(BakedError::Value { index });
        }
        Ok(Self {
            values,
            sigma_t,
            eta: clamp_eta(eta),
            r_max,
            axis: RAxis::new(r_max),
        })
    }

    /// [`Baked::new`] for values already checked by it (an owned table, `crate::owned`):
    /// nothing is scanned again.
    #[cfg(feature = "alloc")]
    pub(crate) fn checked(b: &Baked<'_>, values: &'a [u16]) -> Self {
        Self { values, ..*b }
    }

    /// The extinction per channel and `η` the table is evaluated with.
    pub fn medium(&self) -> ([f32; 3], f32) {
        (self.sigma_t, self.eta)
    }

    /// The distance beyond which values are 0, mean free paths.
    pub fn r_max(&self) -> f32 {
        self.r_max
    }

    /// Orders ≥ 2 per channel, 1/(scene-unit²·sr) per unit incident power, as
    /// [`Prepared::evaluate`]'s `orders_ge2` interpolated from the table (module docs for the
    /// domain). Directions need not be unit; the results are finite and non-negative for every
    /// input. Never panics.
    pub fn evaluate(&self, geo: &Geometry) -> [f32; 3] {
        let zero = [0.0; 3];
        if !(geo.xi.is_finite() && geo.xo.is_finite()) {
            return zero;
        }
        let (n, wi, wo) = (unit(geo.n), unit(geo.wi), unit(geo.wo));
        let (cos_i, cos_o) = (-wi.dot(n), wo.dot(n));
        if !(cos_i > 0.0 && cos_o > 0.0) {
            return zero;
        }
        let t = transmissions(cos_i, cos_o, self.eta);
        // Also NaN: nothing crosses.
        if t.is_nan() || t <= 0.0 {
            return zero;
        }
        let delta = geo.xo - geo.xi;
        let dh = delta - n * delta.dot(n);
        let r = dh.length();
        let wh = wi + n * cos_i;
        let lw = wh.length();
        // The incident light's horizontal direction; under normal incidence the offset's, and
        // at r = 0 too any direction on the surface.
        let x = if lw > 1e-6 {
            wh / lw
        } else if r > 0.0 {
            dh / r
        } else {
            n.any_orthonormal_vector()
        };
        let y = n.cross(x);
        let (cos_s, side) = if r > 0.0 {
            (dh.dot(x) / r, if dh.dot(y) < 0.0 { -1.0 } else { 1.0 })
        } else {
            (1.0, 1.0)
        };
        let h = wo - n * cos_o;
        let phi = math::atan2_fast(side * h.dot(y), h.dot(x));
        // The three angle axes' cells, and the azimuth's (nodes at the cells' centres).
        let (ii, fi) = locate(
            math::sqrt_clamped(1.0 - cos_i) * (THETA_I_NODES - 1) as f32,
            THETA_I_NODES,
        );
        let (io, fo) = locate(
            math::sqrt_clamped(1.0 - cos_o) * (THETA_O_NODES - 1) as f32,
            THETA_O_NODES,
        );
        let (is, fs) = locate(
            math::sqrt_clamped(0.5 * (1.0 - cos_s)) * (SIDE_NODES - 1) as f32,
            SIDE_NODES,
        );
        let tp = (phi + core::f32::consts::PI) * (PHI_NODES as f32 / core::f32::consts::TAU) - 0.5;
        let tp = if tp >= 0.0 { tp } else { tp + PHI_NODES as f32 };
        let tp = if tp > 0.0 { tp } else { 0.0 };
        let ip = (tp as usize).min(PHI_NODES - 1);
        let fp = (tp - ip as f32).clamp(0.0, 1.0);
        let ip1 = if ip + 1 == PHI_NODES { 0 } else { ip + 1 };
        // The eight angle corners: offsets from the first one's node, and weights.
        let base = ((ii * THETA_O_NODES + io) * SIDE_NODES + is) * NODE_LEN;
        let Some(block) = self
            .values
            .get(base..)
            .and_then(|v| v.first_chunk::<BLOCK>())
        else {
            return zero;
        };
        let (wi0, wi1) = (1.0 - fi, fi);
        let (wo0, wo1) = (1.0 - fo, fo);
        let (ws0, ws1) = (1.0 - fs, fs);
        let weights = [
            wi0 * wo0 * ws0,
            wi0 * wo0 * ws1,
            wi0 * wo1 * ws0,
            wi0 * wo1 * ws1,
            wi1 * wo0 * ws0,
            wi1 * wo0 * ws1,
            wi1 * wo1 * ws0,
            wi1 * wo1 * ws1,
        ];
        let mut out = zero;
        for (c, o) in out.iter_mut().enumerate() {
            let sigma = self.sigma_t[c];
            let rc = r * sigma;
            let tr = math::ln_1p_fast(rc * (1.0 / R0)) * self.axis.scale;
            // Beyond r_max (or NaN): zero.
            if tr.is_nan() || tr > (R_NODES - 1) as f32 {
                continue;
            }
            let (ir, fr) = locate(tr, R_NODES);
            // The four (r, φo) cells within an angle node and their bilinear weights.
            let row = c * CHANNEL_STRIDE + ir * PHI_NODES;
            let at = [
                row + ip,
                row + ip1,
                row + PHI_NODES + ip,
                row + PHI_NODES + ip1,
            ];
            let wc = Vec4::new(
                (1.0 - fr) * (1.0 - fp),
                (1.0 - fr) * fp,
                fr * (1.0 - fp),
                fr * fp,
            );
            // The corners' four cells weighted by the corner, summed cell by cell (four lanes),
            // then the bilinear weights of the cells. Every index is below `NODE_LEN` (the
            // cells' construction; checked once, so that the reads need no check of their own).
            if at.iter().any(|&a| a >= NODE_LEN) {
                continue;
            }
            let mut acc = Vec4::ZERO;
            for (&off, &w) in CORNER_OFFSETS.iter().zip(&weights) {
                let value = |k: usize| block.get(off + at[k]).map_or(0.0, |&b| scaled_f16(b));
                acc += w * Vec4::new(value(0), value(1), value(2), value(3));
            }
            let v = acc.dot(wc) * F16_SCALE;
            let x = sigma * sigma * t * v / ((rc + R0) * (rc + R0));
            *o = if x.is_finite() && x > 0.0 { x } else { 0.0 };
        }
        out
    }

    /// [`Baked::evaluate`] at every geometry of `geos`, into `out` (as many as the shorter of
    /// the two; returns that count). Never panics.
    pub fn evaluate_many(&self, geos: &[Geometry], out: &mut [[f32; 3]]) -> usize {
        for (g, e) in geos.iter().zip(out.iter_mut()) {
            *e = self.evaluate(g);
        }
        geos.len().min(out.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Material, default_coefficients, default_density, default_profiles};

    fn prepared(albedo: f32, g: f32, eta: f32) -> Prepared<'static> {
        Prepared::new(
            &Material {
                sigma_t: [1.0; 3],
                albedo: [albedo, 0.8 * albedo, 0.5 * albedo],
                g,
                eta,
            },
            &default_density(),
            &default_coefficients(),
            &default_profiles(),
        )
    }

    /// A table of `LEN` values with the angle nodes `nodes` baked (the rest zeros).
    fn partly_baked(p: &Prepared<'_>, r_max: f32, nodes: &[usize]) -> std::vec::Vec<u16> {
        let mut v = std::vec![0u16; LEN];
        for &a in nodes {
            let n = bake(
                p,
                &Options::default(),
                r_max,
                a,
                &mut v[a * NODE_LEN..][..NODE_LEN],
            );
            assert_eq!(n, 1);
        }
        v
    }

    extern crate std;

    #[test]
    fn bake_in_pieces_is_one_bake() {
        let p = prepared(0.9, 0.3, 1.3);
        let mut whole = std::vec![0u16; 3 * NODE_LEN];
        assert_eq!(bake(&p, &Options::default(), 30.0, 57, &mut whole), 3);
        let mut parts = std::vec![0u16; 3 * NODE_LEN];
        let (a, b) = parts.split_at_mut(NODE_LEN);
        assert_eq!(bake(&p, &Options::default(), 30.0, 57, a), 1);
        assert_eq!(bake(&p, &Options::default(), 30.0, 58, b), 2);
        assert_eq!(whole, parts);
        assert!(whole.iter().any(|&b| b != 0));
        // Nothing past the last node, nothing for a bad r_max, whole nodes only.
        assert_eq!(
            bake(&p, &Options::default(), 30.0, ANGLE_NODES, &mut whole),
            0
        );
        assert_eq!(
            bake(&p, &Options::default(), 30.0, usize::MAX, &mut whole),
            0
        );
        for r in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert_eq!(bake(&p, &Options::default(), r, 0, &mut whole), 0);
        }
        assert_eq!(
            bake(&p, &Options::default(), 30.0, 0, &mut whole[..NODE_LEN - 1]),
            0
        );
    }

    /// At a node's own geometry the lookup is the evaluation it was baked from, to f16's
    /// rounding (relative 2⁻¹¹) and the single-precision rounding of the axes.
    #[test]
    fn the_lookup_is_its_source_at_the_nodes() {
        for (eta, sigma) in [(1.3f32, 1.0f32), (1.0, 2.5)] {
            let p = prepared(0.95, 0.3, eta);
            let r_max = default_r_max(&p);
            // θi node 1, θs node 1 (interior), θo nodes 0 and 1.
            let nodes = [
                THETA_O_NODES * SIDE_NODES + 1,
                (THETA_O_NODES + 1) * SIDE_NODES + 1,
            ];
            let table = partly_baked(&p, r_max, &nodes);
            let b = Baked::new(&table, r_max, [sigma; 3], eta).unwrap();
            let axis = RAxis::new(r_max);
            let source = Prepared::new(
                &Material {
                    sigma_t: [sigma; 3],
                    albedo: [0.95, 0.76, 0.475],
                    g: 0.3,
                    eta,
                },
                &default_density(),
                &default_coefficients(),
                &default_profiles(),
            );
            for &a in &nodes {
                let (ci, co, theta_s, _, _) = angle_node(a);
                for ir in [3, 10, 20] {
                    let ip = 7;
                    let geo = geometry(ci, co, axis.node(ir) / sigma, theta_s, phi_node(ip));
                    let want = source.evaluate(&geo, &Options::default()).orders_ge2();
                    let got = b.evaluate(&geo);
                    // f16: relative 2⁻¹¹ for normal values, and below its smallest normal
                    // (6.1e−5 in V) absolute steps of 6e−8 in V, whatever the value.
                    let t =
                        (1.0 - fresnel_dielectric(ci, eta)) * (1.0 - fresnel_dielectric(co, eta));
                    let r = axis.node(ir);
                    let floor = sigma * sigma * t * 6e-8 / ((r + R0) * (r + R0));
                    for c in 0..3 {
                        let err = (got[c] - want[c]).abs();
                        assert!(
                            err <= 2e-3 * want[c] + floor,
                            "node {a} r {ir} channel {c}: {got:?} {want:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_constant_table_gives_its_closed_form_everywhere() {
        let table = std::vec![encode_f16(1.0); LEN];
        let (sigma, eta) = ([0.5f32, 1.0, 2.0], 1.4f32);
        let b = Baked::new(&table, 50.0, sigma, eta).unwrap();
        let mut state = 7u32;
        let mut u = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        for _ in 0..2000 {
            let (ti, to) = (1.55 * u(), 1.55 * u());
            let (ts, po, r) = (6.3 * u(), 6.3 * u(), 30.0 * u());
            let geo = Geometry {
                xi: Vec3::new(1.0, -2.0, 0.0),
                wi: Vec3::new(ti.sin(), 0.0, -ti.cos()),
                xo: Vec3::new(1.0 + r * ts.cos(), -2.0 + r * ts.sin(), 0.0),
                wo: Vec3::new(to.sin() * po.cos(), to.sin() * po.sin(), to.cos()),
                n: Vec3::Z,
            };
            let t = (1.0 - fresnel_dielectric(ti.cos(), eta))
                * (1.0 - fresnel_dielectric(to.cos(), eta));
            let got = b.evaluate(&geo);
            for c in 0..3 {
                let rc = r * sigma[c];
                let want = if rc <= 50.0 {
                    sigma[c] * sigma[c] * t / ((rc + R0) * (rc + R0))
                } else {
                    0.0
                };
                assert!(
                    (got[c] - want).abs() <= 1e-4 * want + 1e-30,
                    "{got:?} against {want} (r {r}, channel {c})"
                );
            }
        }
    }

    #[test]
    fn new_refuses_what_it_cannot_evaluate() {
        let mut table = std::vec![0u16; LEN];
        assert!(Baked::new(&table, 20.0, [1.0; 3], 1.3).is_ok());
        assert_eq!(
            Baked::new(&table[1..], 20.0, [1.0; 3], 1.3).unwrap_err(),
            BakedError::Length { got: LEN - 1 }
        );
        for r in [0.0, -2.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                Baked::new(&table, r, [1.0; 3], 1.3),
                Err(BakedError::RMax(_))
            ));
        }
        for s in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                Baked::new(&table, 20.0, [1.0, s, 1.0], 1.3),
                Err(BakedError::SigmaT { channel: 1, .. })
            ));
        }
        for e in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                Baked::new(&table, 20.0, [1.0; 3], e),
                Err(BakedError::Eta(_))
            ));
        }
        for bits in [0x7c00u16, 0x7e00, 0x8000, 0x8001, 0xfc00] {
            table[12345] = bits;
            assert_eq!(
                Baked::new(&table, 20.0, [1.0; 3], 1.3).unwrap_err(),
                BakedError::Value { index: 12345 }
            );
        }
        // Every error says what is wrong.
        assert!(std::format!("{}", BakedError::Length { got: 3 }).contains("not 3"));
    }

    #[test]
    fn edges_give_zeros_or_finite_values() {
        let table = std::vec![encode_f16(2.0); LEN];
        let b = Baked::new(&table, 20.0, [1.0; 3], 1.3).unwrap();
        let ok = Geometry {
            xi: Vec3::ZERO,
            wi: Vec3::new(0.3, 0.0, -0.95),
            xo: Vec3::new(0.5, 0.2, 0.0),
            wo: Vec3::new(0.1, 0.1, 0.99),
            n: Vec3::Z,
        };
        assert!(b.evaluate(&ok).iter().all(|&v| v > 0.0 && v.is_finite()));
        let zero = [0.0f32; 3];
        let cases = [
            Geometry { wi: -ok.wi, ..ok },
            Geometry { wo: -ok.wo, ..ok },
            Geometry {
                n: Vec3::ZERO,
                ..ok
            },
            Geometry { n: Vec3::NAN, ..ok },
            Geometry {
                wi: Vec3::ZERO,
                ..ok
            },
            Geometry {
                wo: Vec3::new(f32::INFINITY, 0.0, 1.0),
                ..ok
            },
            Geometry {
                xo: Vec3::new(f32::NAN, 0.0, 0.0),
                ..ok
            },
            Geometry {
                xi: Vec3::splat(f32::INFINITY),
                ..ok
            },
            // Beyond r_max.
            Geometry {
                xo: Vec3::new(21.0, 0.0, 0.0),
                ..ok
            },
        ];
        for g in &cases {
            assert_eq!(b.evaluate(g), zero, "{g:?}");
        }
        // r = 0, normal incidence and exit, grazing, unnormalised and tiny or huge vectors,
        // an exit point off the plane (projected): finite and not negative.
        let finite = [
            Geometry {
                xo: Vec3::ZERO,
                ..ok
            },
            Geometry {
                wi: -Vec3::Z,
                wo: Vec3::Z,
                ..ok
            },
            Geometry {
                wi: -Vec3::Z,
                xo: Vec3::ZERO,
                ..ok
            },
            Geometry {
                wi: Vec3::new(1.0, 0.0, -1e-6),
                ..ok
            },
            Geometry {
                wo: Vec3::new(0.0, 1.0, 1e-6),
                ..ok
            },
            Geometry {
                wi: ok.wi * 1e-25,
                wo: ok.wo * 3e25,
                n: Vec3::Z * 1e30,
                ..ok
            },
            Geometry {
                xo: Vec3::new(0.5, 0.2, -3.0),
                ..ok
            },
            Geometry {
                xo: Vec3::new(19.999, 0.0, 0.0),
                ..ok
            },
        ];
        for g in &finite {
            let v = b.evaluate(g);
            assert!(v.iter().all(|&x| x.is_finite() && x >= 0.0), "{g:?}: {v:?}");
        }
        let mut out = [[1.0f32; 3]; 2];
        assert_eq!(b.evaluate_many(&cases[..3], &mut out), 2);
        assert_eq!(out, [zero; 2]);
    }

    #[test]
    fn default_r_max_follows_the_least_absorbing_channel() {
        let r = |a: f32, g: f32| default_r_max(&prepared(a, g, 1.3));
        assert_eq!(r(1.0, 0.3), 1.0e4);
        assert_eq!(r(0.1, 0.0), 16.0);
        // 16/σtr with σtr = √(3 (1 − α)(1 − αg)) of the first (least absorbing) channel.
        let want = 16.0 / (3.0f32 * 0.01 * (1.0 - 0.99 * 0.5)).sqrt();
        assert!((r(0.99, 0.5) - want).abs() < 1e-3 * want);
        assert!(r(0.99, 0.5) > r(0.9, 0.5));
    }
}
