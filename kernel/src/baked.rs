//! # Baked materials: the BSSRDF of one material looked up instead of integrated
//!
//! [`Prepared::evaluate`] integrates double scattering at every call (the nested quadrature,
//! 88 four-lane integrand evaluations per channel at the default 8 samples) and looks the
//! profile of orders ≥ 3 up in a table over `(g, α, η)`: tens of microseconds per RGB
//! evaluation. A renderer that shades one material many times can instead bake it once: the
//! evaluation's orders ≥ 2 (double + multiple, whatever [`Options`] the bake is given) divided
//! by the two Fresnel transmissions, at every node of a fixed five-dimensional grid over the
//! geometry, in mean free paths of the material's densest channel, as 16-bit codes of their
//! base-2 logarithms in a caller's buffer ([`bake`]; [`Grid::len`] of them), then fitted to the same evaluation
//! at the centres of the grid's cells ([`bake_centres`], [`fit`]). [`Baked::evaluate`] then
//! interpolates the logarithms multilinearly and puts the Fresnel transmissions of the query
//! back: within twice the cost of an `f32` dipole (`baker bench-kernel`, docs/speed.md), about
//! a hundred times less than the evaluation it was baked from.
//!
//! ## The grid
//! Five axes, their node counts the bake's [`Grid`] ([`Grid::nodes`]): [`Grid::Compact`], the
//! default, 8 × 8 × 9 × 24 × 24 (2025 KiB of codes), or [`Grid::Fine`], 1.5 times as many
//! along each, 12 × 12 × 13 × 36 × 36 (14 610 KiB): about seven times the memory and the bake
//! time for median pointwise errors about half as large (the worst not always lower), each
//! lookup slower in its larger table (docs/baked.md, "Grids"). The buffer holds, for each *angle node* `(θi, θo, θs)`
//! ([`Grid::angle_nodes`], `θs` fastest), [`Grid::node_len`] values: per distance node a row
//! of [`Grid::row_len`], the exit azimuths and the first of them once more, three channels
//! each (fastest), so that the two azimuths of a cell are six neighbouring values and the
//! channels share every read.
//! - `θi`, the incidence angle (outside): nodes uniform in `√(1 − cos θi)`, from normal to
//!   grazing (the grazing node is baked at `cos θ = 10⁻³`);
//! - `θo`, the exit angle (outside): the same axis;
//! - `θs ∈ [0, π]`, the angle on the surface between the offset `xo − xi` and the incident
//!   light's horizontal direction: nodes uniform in `sin(θs/2)` (the BSSRDF is even in `θs`,
//!   mirror symmetry about the plane of incidence);
//! - `r`, the distance on the surface in mean free paths of the densest channel (`σt r` for
//!   the largest `σt`; all channels on one axis): nodes from 0 to the bake's
//!   `r_max`, uniform in `log₂(1 + r/R0)` ([`R0`] such mean free paths) — or rather in a
//!   stand-in for it that costs a few bit operations and multiply-adds (its exponent plus a
//!   quadratic in its mantissa, within 0.008 of it, exactly invertible);
//! - `φo ∈ [−π, π)`, the azimuth of the exit direction from the incident light's horizontal
//!   direction, on the side of the offset (mirrored with it): nodes at the centres of equal
//!   cells, periodic, so that no node lies in the plane of incidence, where
//!   double scattering is singular for `θs` = 0 or π.
//!
//! The nodes at `θs` = 0 and π hold the average over their `(θs, φo)` cell (3 × 4
//! Gauss–Legendre points, the cell mirrored across the plane of incidence) rather than a point
//! value, so that the table keeps the energy near that singular point; every other node is the
//! evaluation at the node.
//!
//! The stored value at a node is `V = S/(T_in T_out A)` for the material with its
//! extinction divided by the largest channel's (`σt = 1` there), `A` the shape below, as the code
//! `round((log₂ V − LOG_FLOOR) · LOG_STEPS)` ([`encode_log`]: 1024 codes per octave, relative
//! steps of 6.8e−4, 64 octaves from 2⁻⁴⁸; below the floor, zero included, the floor). The
//! lookup interpolates the codes — the logarithm, so that a value falling by a factor between
//! two nodes falls geometrically — with fractions linear in `√(1 − cos θ)`, `sin(θs/2)` and
//! `φo` and, along the distance, linear in `r` itself (not in its axis's coordinate: an
//! exponential decay is then exact), and its value is `σ² · T_in T_out A · 2^ℓ`, `σ` the
//! query's largest `σt` and `A` the shape at the query.
//!
//! ## The shape
//! Double scattering is singular where the refracted incident ray and the refracted exit ray
//! (followed back into the medium) meet — it grows like the logarithm of their distance `m` —
//! and, far from the entry point, it is peaked where either ray runs along the offset (the
//! light's path from one ray to the other is then shortest: a Laplace estimate of the integral
//! over the two scattering depths gives `1/((1 − μa)(1 − μb))`, `μ` the rays' cosines with the
//! offset). Neither is a product of functions of the five axes, so a multilinear interpolant
//! of the logarithm smears them over its cells. The bake divides every value by a closed form
//! of both, `A = (1 + K ln(1 + L/m)) / ((1 − μa)(1 − μb))` (`μ` scaled by `d/(d + RC)`, so
//! that near the entry point, where no direction of the offset is preferred, the far factor
//! tends to 1; [`SHAPE_RC`], [`SHAPE_L`]; a few dozen flops, no table, the same function at
//! the bake and at the lookup), and the lookup multiplies it back at the query: the table holds
//! the smoother remainder. The singular factor's strength `K` grows with the phase function's
//! `g` near the entry point ([`singular_strength`], [`SHAPE_G_RANGE`]): there a
//! forward-scattering material's light also turns from one ray into the other in one nearly
//! straight step, a second logarithm of strength `~1/(1 − g)` against the isotropic one
//! (docs/baked.md, "Where the error lives"), so [`Baked::new`] takes `g` too (a file records
//! it). Where the rays come closest deep below the surface the isotropic part fades with the
//! light's extra path through that point (`(1 + x/8)^{−8}`, [`SHAPE_FADE_SPAN`]): there double
//! scattering's singular part is weak against the rest of orders ≥ 2, and a full-strength
//! factor left the lookup up to 2.5 times too bright beside the singular line (docs/baked.md,
//! "The singular line"). Measured by `baker baked-accuracy` on 18 materials (docs/baked.md):
//! the shape makes the lookup's pointwise median errors up to 45 % lower than without it
//! (double scattering alone: up to 67 %, a quarter higher for two back-scattering materials),
//! its worst errors up to two thirds lower; the strength's growth with `g` the forward
//! materials' weighted errors 15–35 % lower again; the fade the worst errors of orders ≥ 2 of
//! three materials halved (the double-only bake's worst cases at `η` ≥ 1.4 higher); its cost
//! about a tenth of the lookup in batches (`baker bench-kernel`).
//!
//! A geometric interpolant lies below the arithmetic one between nodes, and the BSSRDF's lobes
//! are peaked: point values at the nodes alone would lose 1–5 % of the energy of orders ≥ 2
//! (`baker baked-accuracy`, docs/baked.md). So the codes are not the nodes' values but a fit:
//! the least-squares solution ([`fit`]) that keeps them near the nodes' values and makes the
//! interpolant at each cell's centre (the mean of its 32 corners' codes) near the evaluation
//! there, the centres weighted [`FIT_WEIGHT`] against the nodes.
//!
//! ## Files
//! A baked table and what it was baked from travel as one file of [`Grid::file_len`] bytes
//! ([`write_file`]; `baker bake-material` writes one), which [`read_file`] validates
//! completely, [`Baked::from_file`] validates and looks up in place (no copy: a file embedded
//! with `include_bytes!` serves as it is) and [`read_codes`] unpacks into a caller's buffer of
//! [`Grid::len`] codes (an `OwnedBaked::from_file` does both, feature `alloc`). The header
//! names the grid; a table of a grid or encoding this kernel does not have is refused
//! ([`BakedError::Grid`]), never misread.
//! Little-endian, no alignment needed:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `TRNBAKED` |
//! | 8 | 4 | version (4; version 1, without the shape, 2, whose shape did not grow with `g`, and 3, whose singular factor did not fade below the surface, are refused) |
//! | 12 | 4 | header length (96) |
//! | 16 | 4 | codes' length in bytes (2 [`Grid::len`]) |
//! | 20 | 2 + 2 | the grid's `θi` and `θo` nodes ([`Grid::nodes`], `u16`) |
//! | 24 | 8 | FNV-1a 64 of the whole file with these 8 bytes read as zero |
//! | 32 | 2 × 4 | its `θs`, distance and azimuth nodes, [`LOG_STEPS`] (`u16`) |
//! | 40 | 4 | [`LOG_FLOOR`] (`i32`) |
//! | 44 | 4 | [`R0`] (`f32`) |
//! | 48 | 4 | `r_max` (`f32`, mean free paths of the densest channel, finite, > 0) |
//! | 52 | 12 | `σt` per channel (3 × `f32`, per scene unit, finite, > 0) |
//! | 64 | 12 | albedo per channel (3 × `f32` in `[0, 1]`) |
//! | 76 | 4 | `g` (`f32` in `[−1, 1]`) |
//! | 80 | 4 | `η` (`f32`, finite, > 0) |
//! | 84 | 4 | the bake's [`Options::samples`] (`u32`) |
//! | 88 | 8 | reserved, zero |
//! | 96 | 2 [`Grid::len`] | the codes ([`encode_log`]), `u16` each, in the buffer's order |
//!
//! ## Domain and edges
//! Beyond `r_max` the value is 0: [`default_r_max`] puts it where a diffusion profile of the
//! farthest-reaching channel has fallen by `e⁻¹⁶`, from 16 to 10⁴ mean free paths of the
//! densest channel. Exit points off the plane through `xi` are projected onto it (the distance
//! and azimuths on the surface; [`Prepared::evaluate`] takes the height into account). Where the light does not
//! cross the surface (directions not into / out of it, total internal reflection, a zero or
//! non-finite normal, direction or point) the value is 0, as in [`Prepared::evaluate`]. The
//! table depends on `α`, `g`, `η`, the options of its bake and the ratios of the channels'
//! `σt`, not on their scale: one table serves the material at any density (all three `σt`
//! multiplied by one factor). Looked up with other ratios than it was baked with, it gives
//! the baked material's values at the query's largest `σt`: [`Baked::new`] cannot tell.
//!
//! Accuracy is the grid's: `baker baked-accuracy` measures the lookup against the
//! evaluation it was baked from, against the exact double scattering and its energy against
//! the simulator's (docs/baked.md): for 18 materials the energy of orders ≥ 2 0.995–1.011 of
//! the source, pointwise errors of 0.6–1.8 % in median and up to 6–29 % at worst within half a
//! mean free path of the entry point, most for strongly forward scattering.

use crate::bssrdf::{Geometry, Options, Prepared, unit_or_zero};
use crate::fresnel::{clamp_eta, fresnel_dielectric};
use crate::math;
use glam::{BVec4A, Vec3, Vec4};

/// A baked table's grid: how many nodes lie along each of its five axes (module docs, "The
/// grid"). Chosen per bake: the finer grid costs about seven times the memory and the bake
/// time for median pointwise errors about half as large, and each lookup in its larger table
/// costs more (docs/baked.md, "Grids"). Every buffer's length follows from the grid ([`Grid::len`]
/// and the rest), and a table's length names its grid ([`Grid::of_len`]), so [`Baked::new`]
/// and [`fit`] take it from their buffers; a file records it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Grid {
    /// 8 `θi` × 8 `θo` × 9 `θs` × 24 distances × 24 exit azimuths: 2025 KiB of codes.
    #[default]
    Compact,
    /// 12 `θi` × 12 `θo` × 13 `θs` × 36 distances × 36 exit azimuths: 14 610 KiB of codes.
    Fine,
}

impl Grid {
    /// Every grid, the default first.
    pub const ALL: [Grid; 2] = [Grid::Compact, Grid::Fine];

    /// Its name: `"compact"`, `"fine"`.
    pub const fn name(self) -> &'static str {
        match self {
            Grid::Compact => "compact",
            Grid::Fine => "fine",
        }
    }

    /// Nodes along the incidence angle, the exit angle, the offset's angle `θs` with the plane
    /// of incidence (`[0, π]`), the distance and the exit azimuth (periodic over `[−π, π)`).
    pub const fn nodes(self) -> [usize; 5] {
        match self {
            Grid::Compact => [8, 8, 9, 24, 24],
            Grid::Fine => [12, 12, 13, 36, 36],
        }
    }

    /// The angle nodes `(θi, θo, θs)`.
    pub const fn angle_nodes(self) -> usize {
        let [i, o, s, _, _] = self.nodes();
        i * o * s
    }

    /// Values per distance node at one angle node: the exit azimuths and the first of them
    /// again (so that the two azimuths of every cell lie side by side), three channels each
    /// (fastest).
    pub const fn row_len(self) -> usize {
        3 * (self.nodes()[4] + 1)
    }

    /// Values at one angle node, a row of [`Grid::row_len`] per distance node: what [`bake`]
    /// fills per node.
    pub const fn node_len(self) -> usize {
        self.nodes()[3] * self.row_len()
    }

    /// The codes of a baked table ([`encode_log`]).
    // A grid is never empty: an `is_empty` would always say false.
    #[allow(clippy::len_without_is_empty)]
    pub const fn len(self) -> usize {
        self.angle_nodes() * self.node_len()
    }

    /// The angle cells (between neighbouring angle nodes).
    pub const fn angle_cells(self) -> usize {
        let [i, o, s, _, _] = self.nodes();
        (i - 1) * (o - 1) * (s - 1)
    }

    /// Codes per angle cell of [`bake_centres`]: distance cells × azimuth cells × three
    /// channels.
    pub const fn centre_node_len(self) -> usize {
        let [_, _, _, r, phi] = self.nodes();
        (r - 1) * phi * 3
    }

    /// Codes of the whole table's cell centres ([`bake_centres`]): one per cell and channel.
    pub const fn centre_len(self) -> usize {
        self.angle_cells() * self.centre_node_len()
    }

    /// `f32` values of [`fit`]'s scratch: four tables and one value per cell and channel
    /// (19 MB for [`Grid::Compact`], 142 MB for [`Grid::Fine`]).
    pub const fn fit_scratch_len(self) -> usize {
        4 * self.len() + self.centre_len()
    }

    /// Bytes of a whole baked-table file: the header and the [`Grid::len`] codes as
    /// little-endian `u16`.
    pub const fn file_len(self) -> usize {
        FILE_HEADER_LEN + 2 * self.len()
    }

    /// The grid of a table of `len` codes, if one has that length.
    pub const fn of_len(len: usize) -> Option<Grid> {
        if len == Grid::Compact.len() {
            Some(Grid::Compact)
        } else if len == Grid::Fine.len() {
            Some(Grid::Fine)
        } else {
            None
        }
    }
}

/// A grid's node counts, lengths and offsets as constants, so that the bake, the fit and the
/// lookup are compiled once per grid with constant strides (`with_layout!`).
trait Layout {
    const GRID: Grid;
    const THETA_I_NODES: usize = Self::GRID.nodes()[0];
    const THETA_O_NODES: usize = Self::GRID.nodes()[1];
    const SIDE_NODES: usize = Self::GRID.nodes()[2];
    const R_NODES: usize = Self::GRID.nodes()[3];
    const PHI_NODES: usize = Self::GRID.nodes()[4];
    const ANGLE_NODES: usize = Self::GRID.angle_nodes();
    const ROW_LEN: usize = Self::GRID.row_len();
    const NODE_LEN: usize = Self::GRID.node_len();
    const LEN: usize = Self::GRID.len();
    const ANGLE_CELLS: usize = Self::GRID.angle_cells();
    const CENTRE_NODE_LEN: usize = Self::GRID.centre_node_len();
    /// Buffer offsets between neighbouring angle nodes along `θs`, `θo` and `θi`.
    const STEP_S: usize = Self::NODE_LEN;
    const STEP_O: usize = Self::SIDE_NODES * Self::NODE_LEN;
    const STEP_I: usize = Self::THETA_O_NODES * Self::SIDE_NODES * Self::NODE_LEN;
    /// The eight angle corners' offsets from the first, in the order of their weights.
    const CORNER_OFFSETS: [usize; 8] = [
        0,
        Self::STEP_S,
        Self::STEP_O,
        Self::STEP_O + Self::STEP_S,
        Self::STEP_I,
        Self::STEP_I + Self::STEP_S,
        Self::STEP_I + Self::STEP_O,
        Self::STEP_I + Self::STEP_O + Self::STEP_S,
    ];
    /// The values one query can read: from its first angle corner to the end of its last.
    const BLOCK: usize = Self::STEP_I + Self::STEP_O + Self::STEP_S + Self::NODE_LEN;
    /// The offsets of a cell's 32 corners from its lower one: the eight angle corners, each
    /// with the two azimuths of the two distance rows.
    const CELL_CORNERS: [usize; 32] = {
        let mut out = [0; 32];
        let mut k = 0;
        while k < 32 {
            let d = [0, 3, Self::ROW_LEN, Self::ROW_LEN + 3];
            out[k] = Self::CORNER_OFFSETS[k / 4] + d[k % 4];
            k += 1;
        }
        out
    };
}

/// [`Grid::Compact`]'s [`Layout`].
struct CompactLayout;
impl Layout for CompactLayout {
    const GRID: Grid = Grid::Compact;
}

/// [`Grid::Fine`]'s [`Layout`].
struct FineLayout;
impl Layout for FineLayout {
    const GRID: Grid = Grid::Fine;
}

/// `$body` with the type `$l` the [`Layout`] of `$grid`: one branch, each grid its own code.
macro_rules! with_layout {
    ($grid:expr, $l:ident => $body:expr) => {
        match $grid {
            Grid::Compact => {
                type $l = CompactLayout;
                $body
            }
            Grid::Fine => {
                type $l = FineLayout;
                $body
            }
        }
    };
}

/// The distance axis's scale in mean free paths (of the densest channel): uniform in (a cheap
/// stand-in for) `log₂(1 + r/R0)`.
pub const R0: f32 = 0.05;

/// The values one cell of `(r, φo)` reads per distance row: two azimuths, three channels.
const PAIR: usize = 6;

/// The cosine the grazing angular node is baked at.
const GRAZING_COS: f32 = 1e-3;

/// The distance scale of the shape's far factor (module docs, "The shape"), mean free paths
/// of the densest channel.
pub const SHAPE_RC: f32 = 0.25;
/// The miss distance of the two refracted rays below which the shape's singular factor rises
/// (module docs, "The shape"), mean free paths of the densest channel.
pub const SHAPE_L: f32 = 0.03;
/// The largest of each of the far factor's two terms `1/(1 − μ)` ([`shape`]).
const SHAPE_CAP: f32 = 16.0;
/// The span, times `1/sin γ` for rays at an angle `γ`, along which the refracted rays pass
/// near each other and over which the shape's singular factor does not fade (module docs,
/// "The shape"), mean free paths of the densest channel.
pub const SHAPE_FADE_SPAN: f32 = 0.6;
/// The largest excess path that [`shape`]'s fade attenuates by, mean free paths (so that
/// `u⁸` stays below 3·10⁸; the fade there is 5·10⁻⁹, nothing beside 1).
const SHAPE_EXCESS_MAX: f32 = 80.0;
/// How fast the singular factor's strength grows with `g` ([`singular_strength`]).
pub const SHAPE_G_GROWTH: f32 = 0.5;
/// The `g` beyond which the singular factor's strength grows no more ([`singular_strength`]):
/// the most forward-scattering material it was measured on (docs/baked.md).
pub const SHAPE_G_MAX: f32 = 0.95;
/// The distance over which the singular factor's growth with `g` fades (module docs, "The
/// shape"), mean free paths of the densest channel.
pub const SHAPE_G_RANGE: f32 = 0.3;

/// The strength `K₀` of the shape's singular factor (module docs, "The shape") at the entry
/// point for the phase function's `g`: `1 + SHAPE_G_GROWTH · g/(1 − g)` with `g` clamped to
/// `[0, SHAPE_G_MAX]` (so 1 for isotropic and back-scattering materials, 10.5 from `g` = 0.95
/// on). Near the meeting of the refracted rays a forward-scattering material's double
/// scattering rises more steeply than the isotropic logarithm (the light scattered nearly
/// along one ray into the other), by a factor growing like `1/(1 − g)` (module docs, "The
/// shape"). NaN gives 1. Never panics.
#[inline]
pub fn singular_strength(g: f32) -> f32 {
    let g = if g > 0.0 { g.min(SHAPE_G_MAX) } else { 0.0 };
    1.0 + SHAPE_G_GROWTH * g / (1.0 - g)
}

/// The shape of double scattering that the bake divides out of every stored value and the
/// lookup puts back at the query (module docs, "The shape"): with `a` and `b` the refracted
/// incident ray from the entry point and the refracted exit ray followed back from the exit
/// point into the medium, `w` the offset on the surface in mean free paths of the densest
/// channel (`d = |w|`), `μa = a·w/(d + SHAPE_RC)` and `μb = −b·w/(d + SHAPE_RC)`,
/// `(1 + K ln(1 + SHAPE_L/m)) / ((1 − μa)(1 − μb))` where `m` is the distance between the two
/// half-lines (at least 10⁻⁶; the logarithm is [`octave_log2`]'s stand-in times `ln 2`), each
/// `1 − μ` within `[1/SHAPE_CAP, 2]`, `K = F + (K₀ − 1) R²/(R² + d²)` with `K₀ = strength`
/// ([`singular_strength`] of the material's `g`, in `[1, 10.5]`) and `R` = [`SHAPE_G_RANGE`]:
/// the growth with `g` confined to the entry point's neighbourhood, where double scattering
/// carries orders ≥ 2 (farther, multiple scattering, which has no singular factor, does).
/// `F = (1 + x/8)^{−8}` (`e^{−x}` near 0, with a slower tail, and no exponential to
/// evaluate: `1/u⁸` folds into the shape's one division), `x = t + s − d − SHAPE_FADE_SPAN /
/// sin γ` clamped to `[0, SHAPE_EXCESS_MAX]`, fades the isotropic part where the rays come
/// closest below the surface (`t`, `s` the closest points' parameters along `a` and `b`, `γ`
/// the rays' angle; `F` = 1 where an end of either half-line is closest or the rays are
/// parallel): light through that point travels `x` farther than the offset, and its singular
/// part is that much weaker against the rest of orders ≥ 2. `n`
/// is the unit normal, `wh` and `h` the incident and exit directions' components along the
/// surface (unit directions: their lengths are the sines of `θi`, `θo`), `inv_eta` = 1/η,
/// light crossing both ways (`|wh|, |h| ≤ η`).
/// Finite and within `[1/4, SHAPE_CAP² (1 + K₀ ln(1 + 10⁶ SHAPE_L))]` for finite inputs
/// (`F ≤ 1`).
/// [`shape4`] is the same in four lanes.
#[inline]
fn shape(n: Vec3, wh: Vec3, h: Vec3, w: Vec3, d: f32, inv_eta: f32, strength: f32) -> f32 {
    let k = inv_eta / (d + SHAPE_RC);
    let far = |mu: f32| math::clamp(1.0 - mu, 1.0 / SHAPE_CAP, 2.0);
    let (fa, fb) = (far(wh.dot(w) * k), far(h.dot(w) * k));
    // The refracted rays, into the medium: horizontal parts scaled by 1/η (Snell).
    let e2 = inv_eta * inv_eta;
    let a = wh * inv_eta - n * math::sqrt_clamped(1.0 - wh.dot(wh) * e2);
    let b = -(h * inv_eta) - n * math::sqrt_clamped(1.0 - h.dot(h) * e2);
    // The squared distance between the half-lines `t a` and `w + s b` (t, s ≥ 0; a, b unit):
    // the nearer of each half-line's closest point to the other's origin (`|w|² − p²` for
    // `p = a·w > 0`, `|w|² − q²` for `q = b·w < 0`) and, where the closest points of the two
    // lines have non-negative parameters (`(p a·b − q)/det`, `(p − q a·b)/det`), theirs,
    // `(w·(a × b))²/det` with `det = 1 − (a·b)² = |a × b|²`.
    let (ab, p, q) = (a.dot(b), a.dot(w), b.dot(w));
    let ww = w.dot(w);
    let (tp, sq) = (p.max(0.0), (-q).max(0.0));
    let ends = (ww - tp * tp).min(ww - sq * sq);
    let det = 1.0 - ab * ab;
    let wc = w.dot(a.cross(b));
    let lines = wc * wc / det;
    let inner = det > 1e-6 && p * ab - q >= 0.0 && p - q * ab >= 0.0;
    let m2 = if inner { ends.min(lines) } else { ends };
    let m2 = if m2 > 1e-12 { m2 } else { 1e-12 };
    // Where the rays come closest below the surface (not at an end of either), the light
    // through the closest points travels `t + s = (p − q)/(1 − a·b)` against the offset `d`;
    // the singular factor fades by that excess's attenuation, less a span of
    // `SHAPE_FADE_SPAN / sin γ` (the rays' angle `γ`, `sin² γ = det`) along which they pass
    // near each other.
    let excess = if inner && lines < ends {
        (p - q) / (1.0 - ab) - d - SHAPE_FADE_SPAN / math::sqrt(det)
    } else {
        0.0
    };
    // F = 1/u⁸, u = 1 + x/8 (x the excess clamped to [0, SHAPE_EXCESS_MAX]).
    let u = 1.0 + math::clamp(excess, 0.0, SHAPE_EXCESS_MAX) * 0.125;
    let u2 = u * u;
    let u8 = (u2 * u2) * (u2 * u2);
    let ln = core::f32::consts::LN_2 * octave_log2(1.0 + SHAPE_L / math::sqrt(m2));
    // (1 + K ln)/(fa fb) with K = F + (K₀ − 1) R²/qd, qd = R² + d², F = 1/u⁸, over one
    // division (the distance capped so that qd stays finite).
    let r2 = SHAPE_G_RANGE * SHAPE_G_RANGE;
    let dc = d.min(1e6);
    let qd = r2 + dc * dc;
    ((u8 + ln) * qd + (strength - 1.0) * r2 * (ln * u8)) / ((u8 * qd) * (fa * fb))
}

/// [`shape`] of four queries, a lane each: the same operations in the same order (so the same
/// values, kept so by the test `the_batch_is_the_single_query_bit_for_bit`), the branches as
/// selections and `math::clamp` / `math::sqrt_clamped` as `max`/`min` (the same for the
/// non-NaN values of the lanes used, as in [`Baked::cells4`]'s angle axes).
#[inline]
fn shape4(
    n: Lanes3,
    wh: Lanes3,
    h: Lanes3,
    w: Lanes3,
    d: Vec4,
    inv_eta: f32,
    strength: f32,
) -> Vec4 {
    let ie = Vec4::splat(inv_eta);
    let k = ie / (d + Vec4::splat(SHAPE_RC));
    let far = |mu: Vec4| {
        (Vec4::ONE - mu)
            .max(Vec4::splat(1.0 / SHAPE_CAP))
            .min(Vec4::splat(2.0))
    };
    let (fa, fb) = (far(wh.dot(w) * k), far(h.dot(w) * k));
    let e2 = Vec4::splat(inv_eta * inv_eta);
    let cos_in = |hz: Lanes3| (Vec4::ONE - hz.dot(hz) * e2).max(Vec4::ZERO).sqrt();
    let a = wh.scale(ie).sub(n.scale(cos_in(wh)));
    let b = h.scale(ie).neg().sub(n.scale(cos_in(h)));
    let (ab, p, q) = (a.dot(b), a.dot(w), b.dot(w));
    let ww = w.dot(w);
    let (tp, sq) = (p.max(Vec4::ZERO), (-q).max(Vec4::ZERO));
    let ends = (ww - tp * tp).min(ww - sq * sq);
    let det = Vec4::ONE - ab * ab;
    let wc = w.dot(a.cross(b));
    let lines = wc * wc / det;
    let inner = det.cmpgt(Vec4::splat(1e-6))
        & (p * ab - q).cmpge(Vec4::ZERO)
        & (p - q * ab).cmpge(Vec4::ZERO);
    let m2 = Vec4::select(inner, ends.min(lines), ends);
    let m2 = Vec4::select(m2.cmpgt(Vec4::splat(1e-12)), m2, Vec4::splat(1e-12));
    let excess = Vec4::select(
        inner & lines.cmplt(ends),
        (p - q) / (Vec4::ONE - ab) - d - Vec4::splat(SHAPE_FADE_SPAN) / det.sqrt(),
        Vec4::ZERO,
    );
    let u =
        Vec4::ONE + excess.max(Vec4::ZERO).min(Vec4::splat(SHAPE_EXCESS_MAX)) * Vec4::splat(0.125);
    let u2 = u * u;
    let u8 = (u2 * u2) * (u2 * u2);
    let x = (Vec4::ONE + Vec4::splat(SHAPE_L) / m2.sqrt()).to_array();
    let l = Vec4::from_array(x.map(octave_log2));
    let ln = Vec4::splat(core::f32::consts::LN_2) * l;
    let r2 = SHAPE_G_RANGE * SHAPE_G_RANGE;
    let dc = d.min(Vec4::splat(1e6));
    let qd = Vec4::splat(r2) + dc * dc;
    ((u8 + ln) * qd + Vec4::splat((strength - 1.0) * r2) * (ln * u8)) / ((u8 * qd) * (fa * fb))
}

/// [`shape`] at a bake's geometry (normal `+z`, entry at the origin, mean free paths).
fn shape_at(geo: &Geometry, eta: f32, strength: f32) -> f32 {
    let flat = |v: Vec3| Vec3::new(v.x, v.y, 0.0);
    let w = flat(geo.xo);
    shape(
        Vec3::Z,
        flat(geo.wi),
        flat(geo.wo),
        w,
        w.length(),
        1.0 / eta,
        strength,
    )
}

/// Why a baked table was refused ([`Baked::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BakedError {
    /// The buffer does not hold a grid's [`Grid::len`] values.
    Length {
        /// Values given.
        got: usize,
    },
    /// The cell centres given to [`fit`] are not the table's grid's [`Grid::centre_len`]
    /// values.
    Centres {
        /// Values given.
        got: usize,
        /// Values the table's grid has.
        want: usize,
    },
    /// [`fit`]'s scratch holds fewer than the table's grid's [`Grid::fit_scratch_len`] values.
    Scratch {
        /// Values given.
        got: usize,
        /// Values the table's grid needs.
        want: usize,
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
    /// `g` is not within `[−1, 1]` (NaN included).
    G(f32),
    /// A file ([`read_file`], [`write_file`]) is not its grid's [`Grid::file_len`] bytes.
    FileLength {
        /// Bytes given.
        got: usize,
    },
    /// The bytes do not start with [`FILE_MAGIC`]: not a baked-table file.
    Magic,
    /// A file of another version than [`FILE_VERSION`].
    Version(u32),
    /// The file's grid, code encoding or distance axis is not this kernel's (a table baked by
    /// another version of it, whose codes would be read at the wrong places).
    Grid,
    /// The file's reserved bytes are not zero.
    Reserved,
    /// The file's checksum does not match its bytes.
    Checksum {
        /// The checksum the file holds.
        stored: u64,
        /// The checksum of its bytes.
        computed: u64,
    },
    /// The file's albedo is not within `[0, 1]` or its `g` not within `[−1, 1]`.
    Material,
}

impl core::fmt::Display for BakedError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Length { got } => write!(
                f,
                "a baked table holds {} (compact grid) or {} (fine grid) values, not {got}",
                Grid::Compact.len(),
                Grid::Fine.len()
            ),
            Self::Centres { got, want } => {
                write!(f, "the table's grid has {want} cell centres, not {got}")
            }
            Self::Scratch { got, want } => {
                write!(f, "the fit needs {want} scratch values, not {got}")
            }
            Self::RMax(r) => write!(f, "r_max is {r}: it must be finite and positive"),
            Self::SigmaT { channel, value } => write!(
                f,
                "sigma_t of channel {channel} is {value}: it must be finite and positive"
            ),
            Self::Eta(e) => write!(f, "eta is {e}: it must be finite and positive"),
            Self::G(g) => write!(f, "g is {g}: it must be within [-1, 1]"),
            Self::FileLength { got } => write!(
                f,
                "a baked-table file is {} (compact grid) or {} (fine grid) bytes, not {got}",
                Grid::Compact.file_len(),
                Grid::Fine.file_len()
            ),
            Self::Magic => write!(f, "not a baked-table file (no TRNBAKED magic)"),
            Self::Version(v) => write!(
                f,
                "baked-table file version {v}: this kernel reads version {FILE_VERSION}"
            ),
            Self::Grid => write!(
                f,
                "the file's grid or code encoding is not this kernel's (baked by another version): bake it again"
            ),
            Self::Reserved => write!(f, "the file's reserved bytes are not zero"),
            Self::Checksum { stored, computed } => write!(
                f,
                "checksum mismatch: the file holds {stored:#018x}, its bytes give {computed:#018x}"
            ),
            Self::Material => write!(
                f,
                "the file's albedo is not within [0, 1] or its g not within [-1, 1]"
            ),
        }
    }
}

impl core::error::Error for BakedError {}

/// The curvature of [`octave_log2`]'s mantissa term, the one that keeps it closest to `log₂`
/// (within 0.008).
const OCTAVE_C: f32 = 0.345;

/// A monotone, continuous stand-in for `log₂ v` for `v ≥ 1` that costs a few bit and
/// multiply-add operations (the distance axis's map at every lookup): the exponent of `v` plus
/// `m + c m (1 − m)` of its mantissa fraction `m ∈ [0, 1)` ([`OCTAVE_C`]; within 0.008 of
/// `log₂ v`). Exactly inverted by [`octave_exp2`] (to rounding). +inf and NaN give 128 or more.
#[inline]
fn octave_log2(v: f32) -> f32 {
    let bits = v.to_bits();
    let e = (bits >> 23) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000) - 1.0;
    e as f32 + m * (1.0 + OCTAVE_C * (1.0 - m))
}

/// The `v ≥ 1` with [`octave_log2`]`(v) = u` for `0 ≤ u < 128` (the bake's nodes).
fn octave_exp2(u: f32) -> f32 {
    // Truncation is the floor for u ≥ 0; NaN gives 0.
    let e = (u as i32).clamp(0, 127);
    let f = u - e as f32;
    // m + c m (1 − m) = f, the root in [0, 1].
    let b = 1.0 + OCTAVE_C;
    let m = 2.0 * f / (b + math::sqrt_clamped(b * b - 4.0 * OCTAVE_C * f));
    f32::from_bits(((e + 127) as u32) << 23) * (1.0 + m)
}

/// The distance axis, nodes uniform in [`octave_log2`]`(1 + r/R0)` from 0 to `r_max`.
#[derive(Clone, Copy, Debug)]
struct RAxis {
    scale: f32,
    /// Nodes in use (the grid's), at most [`MAX_R_NODES`].
    n: usize,
    nodes: [f32; MAX_R_NODES],
    inv: [f32; MAX_R_NODES],
}

/// The most distance nodes of any grid.
const MAX_R_NODES: usize = {
    let (a, b) = (Grid::Compact.nodes()[3], Grid::Fine.nodes()[3]);
    if a > b { a } else { b }
};

impl RAxis {
    /// The axis of `n` nodes (`2 ≤ n ≤ MAX_R_NODES`, a grid's) out to `r_max`.
    fn new(r_max: f32, n: usize) -> Self {
        let n = n.clamp(2, MAX_R_NODES);
        let scale = (n - 1) as f32 / octave_log2(1.0 + r_max / R0);
        let nodes: [f32; MAX_R_NODES] = core::array::from_fn(|k| {
            if k < n {
                R0 * (octave_exp2(k as f32 / scale) - 1.0)
            } else {
                f32::NAN
            }
        });
        let inv = core::array::from_fn(|k| match (nodes.get(k), nodes.get(k + 1)) {
            (Some(&lo), Some(&hi)) if hi > lo => 1.0 / (hi - lo),
            _ => 0.0,
        });
        Self {
            scale,
            n,
            nodes,
            inv,
        }
    }

    /// The cell of distance `d` (axis coordinate `tr`) and the fraction within it linear in
    /// the distance.
    #[inline]
    fn split(&self, tr: f32, d: f32) -> (usize, f32) {
        let (i, _) = locate(tr, self.n);
        let (lo, inv) = match (self.nodes.get(i), self.inv.get(i)) {
            (Some(&lo), Some(&inv)) => (lo, inv),
            _ => (0.0, 0.0),
        };
        (i, ((d - lo) * inv).clamp(0.0, 1.0))
    }

    /// The distance of node `k`, mean free paths (NaN past the last node).
    fn node(&self, k: usize) -> f32 {
        self.nodes.get(k).copied().unwrap_or(f32::NAN)
    }

    /// The axis coordinate of distance `x` (mean free paths; node `k` at `k`): beyond the last
    /// node for `x` beyond `r_max`, +inf or NaN.
    #[inline]
    fn at(&self, x: f32) -> f32 {
        octave_log2(1.0 + x * (1.0 / R0)) * self.scale
    }
}

/// The cosine of node `k` of an `n`-node angle axis uniform in `√(1 − cos θ)`.
fn angle_node_cos(k: usize, n: usize) -> f32 {
    let a = k as f32 / (n - 1) as f32;
    (1.0 - a * a).max(GRAZING_COS)
}

/// `(cos θi, cos θo)` of angle node `a`, its `θs` and the range `[θs₀, θs₁]` of its `θs` cell
/// (radians, half-way to the neighbouring nodes on the `sin(θs/2)` axis, within `[0, π]`).
fn angle_node<L: Layout>(a: usize) -> (f32, f32, f32, f32, f32) {
    let is = a % L::SIDE_NODES;
    let io = (a / L::SIDE_NODES) % L::THETA_O_NODES;
    let ii = a / (L::SIDE_NODES * L::THETA_O_NODES);
    let step = 1.0 / (L::SIDE_NODES - 1) as f32;
    let edge = |h: f32| 2.0 * math::asin(math::clamp(h, 0.0, 1.0));
    (
        angle_node_cos(ii, L::THETA_I_NODES),
        angle_node_cos(io, L::THETA_O_NODES),
        edge(is as f32 * step),
        edge((is as f32 - 0.5) * step),
        edge((is as f32 + 0.5) * step),
    )
}

/// Whether angle node `a` lies at `θs` = 0 or π.
fn is_end<L: Layout>(a: usize) -> bool {
    let is = a % L::SIDE_NODES;
    is == 0 || is == L::SIDE_NODES - 1
}

/// The exit azimuth of node `k`: the centre of cell `k` of `[−π, π)`.
fn phi_node<L: Layout>(k: usize) -> f32 {
    -core::f32::consts::PI + core::f32::consts::TAU * (k as f32 + 0.5) / L::PHI_NODES as f32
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

/// A distance beyond which the material's light is negligible, in mean free paths of its
/// densest channel (the largest `σt`): the largest over the channels of `16/σtr` in that
/// channel's mean free paths, `σtr = √(3(1 − α)(1 − αg))` (a diffusion profile falls by `e⁻¹⁶`
/// there), converted to the densest channel's, clamped to `[16, 10⁴]`. Never panics.
pub fn default_r_max(p: &Prepared<'_>) -> f32 {
    let unit = p.densest_unit();
    let (ratio, _, g, albedo) = unit.constants();
    let far = albedo
        .iter()
        .zip(ratio)
        .map(|(&a, k)| 16.0 / (math::sqrt_clamped(3.0 * (1.0 - a) * (1.0 - a * g)) * k))
        .fold(0.0f32, f32::max);
    // Also NaN or infinite (a channel without absorption).
    if far < 1.0e4 { far.max(16.0) } else { 1.0e4 }
}

/// What [`bake`] and [`bake_centres`] evaluate with: `p` at unit extinction of its densest
/// channel, its `η`, the shape's [`singular_strength`] for its `g` and the distance axis;
/// `None` for an `r_max` not finite and positive.
fn bake_setup<'a>(
    p: &Prepared<'a>,
    grid: Grid,
    r_max: f32,
) -> Option<(Prepared<'a>, f32, f32, RAxis)> {
    if !(r_max.is_finite() && r_max > 0.0) {
        return None;
    }
    let (_, eta, g, _) = p.constants();
    let strength = singular_strength(g);
    Some((
        p.densest_unit(),
        eta,
        strength,
        RAxis::new(r_max, grid.nodes()[3]),
    ))
}

/// Bakes angle nodes `first, first + 1, …` of `p` with `opts` on `grid` into `out`,
/// [`Grid::node_len`] values per node (as many whole nodes as `out` holds, up to the last of
/// [`Grid::angle_nodes`]); returns how many nodes it filled. A whole table is
/// `bake(p, opts, grid, r_max, 0, &mut [0; grid.len()])`; in pieces, the same values (a
/// renderer's threads each take a range). `r_max` is in mean free paths of `p`'s densest
/// channel ([`default_r_max`]). Each node costs distances × azimuths evaluations of `p` (with its extinction divided by the largest; the
/// channels share one double-scattering integral where their `σt` are equal, else each has
/// its own), those at `θs` = 0 and π 24 times as many (module docs). The codes are the nodes'
/// values ([`encode_log`]); a table to look up is these fitted to the cells' centres
/// ([`bake_centres`], [`fit`]). `r_max` not finite and positive fills nothing. Never panics.
pub fn bake(
    p: &Prepared<'_>,
    opts: &Options,
    grid: Grid,
    r_max: f32,
    first: usize,
    out: &mut [u16],
) -> usize {
    with_layout!(grid, L => bake_nodes::<L>(p, opts, r_max, first, out))
}

/// [`bake`] on the grid of `L`.
fn bake_nodes<L: Layout>(
    p: &Prepared<'_>,
    opts: &Options,
    r_max: f32,
    first: usize,
    out: &mut [u16],
) -> usize {
    let Some((unit, eta, strength, axis)) = bake_setup(p, L::GRID, r_max) else {
        return 0;
    };
    let mut filled = 0;
    for (k, node) in out.chunks_exact_mut(L::NODE_LEN).enumerate() {
        let a = first.saturating_add(k);
        if a >= L::ANGLE_NODES {
            break;
        }
        let (ci, co, theta_node, s0, s1) = angle_node::<L>(a);
        let t = transmissions(ci, co, eta);
        let half_phi = core::f32::consts::PI / L::PHI_NODES as f32;
        for ir in 0..L::R_NODES {
            let r = axis.node(ir);
            for ip in 0..L::PHI_NODES {
                let phi = phi_node::<L>(ip);
                let sum = if is_end::<L>(a) {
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
                                let w = 0.125 * ws * wp / shape_at(&geo, eta, strength);
                                for (acc, v) in sum.iter_mut().zip(e) {
                                    *acc += w * v;
                                }
                            }
                        }
                    }
                    sum
                } else {
                    let geo = geometry(ci, co, r, theta_node, phi);
                    let a = shape_at(&geo, eta, strength);
                    unit.evaluate(&geo, opts).orders_ge2().map(|v| v / a)
                };
                for (c, s) in sum.iter().enumerate() {
                    let v = encode_log(if t > 0.0 { s / t } else { 0.0 });
                    // The first azimuth also at the end of its row.
                    let again = if ip == 0 { Some(L::PHI_NODES) } else { None };
                    for k in core::iter::once(ip).chain(again) {
                        if let Some(o) = node.get_mut(ir * L::ROW_LEN + 3 * k + c) {
                            *o = v;
                        }
                    }
                }
            }
        }
        filled += 1;
    }
    filled
}

/// Bakes the values at the centres of the cells of angle cells `first, first + 1, …` (angle
/// cell `(θi, θo, θs)` from node `(i, o, s)` to `(i + 1, o + 1, s + 1)`, `θs` fastest) as
/// [`bake`] does its nodes: [`Grid::centre_node_len`] codes per angle cell, the distance cell `k`
/// (from node `k` to `k + 1`) slower than the azimuth cell `k` (from node `k` to `k + 1`, the
/// last to the first), three channels interleaved, as many whole angle cells as `out` holds;
/// returns how many it filled. The centre is where the lookup's fractions are all ½: half-way
/// along the angle axes' and the azimuth's coordinates, and at the mean of the two distances.
/// One evaluation per cell. `r_max` not finite and positive fills nothing. Never panics.
pub fn bake_centres(
    p: &Prepared<'_>,
    opts: &Options,
    grid: Grid,
    r_max: f32,
    first: usize,
    out: &mut [u16],
) -> usize {
    with_layout!(grid, L => bake_cell_centres::<L>(p, opts, r_max, first, out))
}

/// [`bake_centres`] on the grid of `L`.
fn bake_cell_centres<L: Layout>(
    p: &Prepared<'_>,
    opts: &Options,
    r_max: f32,
    first: usize,
    out: &mut [u16],
) -> usize {
    let Some((unit, eta, strength, axis)) = bake_setup(p, L::GRID, r_max) else {
        return 0;
    };
    let mut filled = 0;
    let half = |k: usize, n: usize| (k as f32 + 0.5) / (n - 1) as f32;
    for (k, cell) in out.chunks_exact_mut(L::CENTRE_NODE_LEN).enumerate() {
        let a = first.saturating_add(k);
        if a >= L::ANGLE_CELLS {
            break;
        }
        let (ii, io, is) = angle_cell::<L>(a);
        let (ti, to) = (half(ii, L::THETA_I_NODES), half(io, L::THETA_O_NODES));
        let (ci, co) = (1.0 - ti * ti, 1.0 - to * to);
        let theta_s = 2.0 * math::asin(math::clamp(half(is, L::SIDE_NODES), 0.0, 1.0));
        let t = transmissions(ci, co, eta);
        for ir in 0..L::R_NODES - 1 {
            let r = 0.5 * (axis.node(ir) + axis.node(ir + 1));
            for ip in 0..L::PHI_NODES {
                let phi = phi_node::<L>(ip) + core::f32::consts::PI / L::PHI_NODES as f32;
                let geo = geometry(ci, co, r, theta_s, phi);
                let a = shape_at(&geo, eta, strength);
                let e = unit.evaluate(&geo, opts).orders_ge2().map(|v| v / a);
                for (c, s) in e.iter().enumerate() {
                    if let Some(o) = cell.get_mut((ir * L::PHI_NODES + ip) * 3 + c) {
                        *o = encode_log(if t > 0.0 { s / t } else { 0.0 });
                    }
                }
            }
        }
        filled += 1;
    }
    filled
}

/// The weight of the cell centres against the nodes in [`fit`]'s least squares.
pub const FIT_WEIGHT: f32 = 2.0;
/// Conjugate-gradient iterations of [`fit`].
pub const FIT_ITERATIONS: usize = 24;

/// The `(θi, θo, θs)` node indices of angle cell `a`'s lower corner.
fn angle_cell<L: Layout>(a: usize) -> (usize, usize, usize) {
    let is = a % (L::SIDE_NODES - 1);
    let io = (a / (L::SIDE_NODES - 1)) % (L::THETA_O_NODES - 1);
    let ii = a / ((L::SIDE_NODES - 1) * (L::THETA_O_NODES - 1));
    (ii, io, is)
}

/// The first value of value `k` of angle cell `a` ([`bake_centres`]'s order) in a table: its
/// lower corner, to which [`CELL_CORNERS`] add the 32 corners.
fn cell_first<L: Layout>(a: usize, k: usize) -> usize {
    let (ii, io, is) = angle_cell::<L>(a);
    let (c, ip, ir) = (k % 3, (k / 3) % L::PHI_NODES, k / (3 * L::PHI_NODES));
    ((ii * L::THETA_O_NODES + io) * L::SIDE_NODES + is) * L::NODE_LEN + ir * L::ROW_LEN + 3 * ip + c
}

/// Every row's repeated azimuth set to its first (before the cells are read).
fn repeat_first_azimuth<L: Layout>(x: &mut [f32]) {
    for row in x.chunks_exact_mut(L::ROW_LEN) {
        let (head, tail) = row.split_at_mut(3 * L::PHI_NODES);
        tail.copy_from_slice(head.get(..3).unwrap_or(&[0.0; 3]));
    }
}

/// The sums of every cell's 32 corners, per channel, over 32: the log interpolant at the cells'
/// centres, `out` in [`bake_centres`]'s order. `x` has its repeated azimuths set.
fn cell_means<L: Layout>(x: &[f32], out: &mut [f32]) {
    for (a, cells) in out.chunks_exact_mut(L::CENTRE_NODE_LEN).enumerate() {
        for (k, v) in cells.iter_mut().enumerate() {
            let first = cell_first::<L>(a, k);
            let sum: f32 = L::CELL_CORNERS
                .iter()
                .map(|&off| x.get(first + off).copied().unwrap_or(0.0))
                .sum();
            *v = sum * (1.0 / 32.0);
        }
    }
}

/// The transpose of [`cell_means`]: each cell's value over 32 added to its corners, the
/// repeated azimuths folded into their first.
fn spread<L: Layout>(cells: &[f32], out: &mut [f32]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for (a, cells) in cells.chunks_exact(L::CENTRE_NODE_LEN).enumerate() {
        for (k, v) in cells.iter().enumerate() {
            let first = cell_first::<L>(a, k);
            for off in L::CELL_CORNERS {
                if let Some(o) = out.get_mut(first + off) {
                    *o += v * (1.0 / 32.0);
                }
            }
        }
    }
    for row in out.chunks_exact_mut(L::ROW_LEN) {
        let (head, tail) = row.split_at_mut(3 * L::PHI_NODES);
        for (h, t) in head.iter_mut().zip(tail.iter_mut()) {
            *h += *t;
            *t = 0.0;
        }
    }
}

/// `Σ aᵢ bᵢ` in double precision.
fn dot(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| f64::from(x) * f64::from(y))
        .sum()
}

/// Fits a whole table's codes (from [`bake`]) to its nodes and to its cells' centres (from
/// [`bake_centres`]): the codes `ℓ` minimising `Σ_nodes (ℓ − node)² + w Σ_cells (ℓ̄ − centre)²`
/// (`ℓ̄` the mean of a cell's 32 corners, the log interpolant at its centre; `w` =
/// [`FIT_WEIGHT`]), by [`FIT_ITERATIONS`] conjugate-gradient steps, rounded back to codes.
/// The lookup between nodes then follows the source at the centres too, not only at the
/// nodes (module docs). The grid is the one whose [`Grid::len`] `values` has, `centres` its
/// [`Grid::centre_len`] codes; `scratch` holds at least its [`Grid::fit_scratch_len`] values
/// (its contents are overwritten). Refuses buffers of other lengths; never panics.
pub fn fit(values: &mut [u16], centres: &[u16], scratch: &mut [f32]) -> Result<(), BakedError> {
    let Some(grid) = Grid::of_len(values.len()) else {
        return Err(BakedError::Length { got: values.len() });
    };
    if centres.len() != grid.centre_len() {
        return Err(BakedError::Centres {
            got: centres.len(),
            want: grid.centre_len(),
        });
    }
    let Some(scratch) = scratch.get_mut(..grid.fit_scratch_len()) else {
        return Err(BakedError::Scratch {
            got: scratch.len(),
            want: grid.fit_scratch_len(),
        });
    };
    with_layout!(grid, L => fit_in::<L>(values, centres, scratch));
    Ok(())
}

/// [`fit`] on the grid of `L`, the lengths checked.
fn fit_in<L: Layout>(values: &mut [u16], centres: &[u16], scratch: &mut [f32]) {
    let (x, rest) = scratch.split_at_mut(L::LEN);
    let (r, rest) = rest.split_at_mut(L::LEN);
    let (p, rest) = rest.split_at_mut(L::LEN);
    let (hp, cells) = rest.split_at_mut(L::LEN);
    let w = FIT_WEIGHT;
    for (x, &q) in x.iter_mut().zip(values.iter()) {
        *x = f32::from(q);
    }
    // r = b − H x₀ with x₀ the nodes: w Aᵀ(centres − A x₀).
    cell_means::<L>(x, cells);
    for (m, &q) in cells.iter_mut().zip(centres) {
        *m = f32::from(q) - *m;
    }
    spread::<L>(cells, r);
    r.iter_mut().for_each(|v| *v *= w);
    p.copy_from_slice(r);
    let mut rr = dot(r, r);
    for _ in 0..FIT_ITERATIONS {
        if rr.is_nan() || rr <= 0.0 {
            break;
        }
        // H p = p + w AᵀA p.
        repeat_first_azimuth::<L>(p);
        cell_means::<L>(p, cells);
        spread::<L>(cells, hp);
        for (row_h, row_p) in hp
            .chunks_exact_mut(L::ROW_LEN)
            .zip(p.chunks_exact(L::ROW_LEN))
        {
            for (k, (h, &v)) in row_h.iter_mut().zip(row_p).enumerate() {
                *h = if k < 3 * L::PHI_NODES {
                    v + w * *h
                } else {
                    0.0
                };
            }
        }
        let php = dot(p, hp);
        if php.is_nan() || php <= 0.0 {
            break;
        }
        let alpha = (rr / php) as f32;
        for ((x, r), (&p, &h)) in x.iter_mut().zip(r.iter_mut()).zip(p.iter().zip(hp.iter())) {
            *x += alpha * p;
            *r -= alpha * h;
        }
        let rr_next = dot(r, r);
        let beta = (rr_next / rr) as f32;
        rr = rr_next;
        for (p, &r) in p.iter_mut().zip(r.iter()) {
            *p = r + beta * *p;
        }
    }
    repeat_first_azimuth::<L>(x);
    for (q, &v) in values.iter_mut().zip(x.iter()) {
        *q = if v >= 65535.0 {
            65535
        } else if v > 0.0 {
            (v + 0.5) as u16
        } else {
            0
        };
    }
}

/// A baked material ([`bake`]): its table borrowed, the extinction and `η` it is evaluated
/// with.
#[derive(Clone, Copy, Debug)]
pub struct Baked<'a> {
    values: Codes<'a>,
    grid: Grid,
    sigma_t: [f32; 3],
    sigma_ref: f32,
    eta: f32,
    /// The shape's [`singular_strength`] for the material's `g`.
    strength: f32,
    r_max: f32,
    axis: RAxis,
}

/// Where a table's codes are: a buffer of them ([`Baked::new`]) or a file's bytes, read as
/// little-endian `u16` in place ([`Baked::from_file`]).
#[derive(Clone, Copy, Debug)]
enum Codes<'a> {
    Words(&'a [u16]),
    Bytes(&'a [u8]),
}

/// Codes per octave of the stored values' logarithm.
pub const LOG_STEPS: f32 = 1024.0;
/// `log₂` of the value of code 0.
pub const LOG_FLOOR: f32 = -48.0;

/// The code of a value: `(log₂ v − LOG_FLOOR) · LOG_STEPS` rounded, clamped to `[0, 65535]`
/// (0 and values below `2^LOG_FLOOR` give 0; +inf and values above `2^(LOG_FLOOR + 64)` the
/// largest code); NaN gives 0. Never panics.
pub fn encode_log(v: f32) -> u16 {
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    let q = (math::ln(v) * core::f32::consts::LOG2_E - LOG_FLOOR) * LOG_STEPS + 0.5;
    if q >= 65535.0 {
        65535
    } else if q > 0.0 {
        q as u16
    } else {
        0
    }
}

/// The value of a code, `2^(q/LOG_STEPS + LOG_FLOOR)` (to `math::exp_fast`'s relative 3e−7):
/// [`encode_log`]'s inverse on its codes. Never panics.
pub fn decode_log(q: u16) -> f32 {
    math::exp_fast(code_exponent(f32::from(q)))
}

/// The natural exponent of a code's value, `(q/LOG_STEPS + LOG_FLOOR) ln 2`: one expression for
/// [`decode_log`]'s scalar and the lookup's lanes.
#[inline]
fn code_exponent<T>(q: T) -> T
where
    T: core::ops::Mul<f32, Output = T> + core::ops::Add<f32, Output = T>,
{
    (q * (1.0 / LOG_STEPS) + LOG_FLOOR) * core::f32::consts::LN_2
}

/// The first eight bytes of a baked-table file ([`write_file`], [`read_file`]).
pub const FILE_MAGIC: [u8; 8] = *b"TRNBAKED";
/// The file version this kernel writes and reads.
pub const FILE_VERSION: u32 = 4;
/// Bytes of a file's header, before its codes.
pub const FILE_HEADER_LEN: usize = 96;
/// Where the file's checksum sits (as in the kernel's table format: FNV-1a 64 of the whole
/// file with these eight bytes read as zero).
const FILE_CHECKSUM_AT: usize = 24;
/// Where the reserved bytes start (zero up to the codes).
const FILE_RESERVED_AT: usize = 88;
/// Where the header's fields sit (module docs, "Files"): `R0`, `r_max`, the three `σt`, the
/// three albedos, `g`, `η` (`f32` each, the channels 4 bytes apart) and the samples (`u32`).
const FILE_R0_AT: usize = 44;
const FILE_R_MAX_AT: usize = 48;
const FILE_SIGMA_T_AT: usize = 52;
const FILE_ALBEDO_AT: usize = 64;
const FILE_G_AT: usize = 76;
const FILE_ETA_AT: usize = 80;
const FILE_SAMPLES_AT: usize = 84;

/// What a baked-table file records besides its codes: its grid, the material and bake options
/// it was baked from, and its `r_max`. [`Baked::new`] takes `r_max`, `material.sigma_t` and
/// `material.eta` (or `σt` times one factor, a density scale); `albedo`, `g` and `samples`
/// say what the table is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FileInfo {
    /// The table's grid (its codes are [`Grid::len`] of it).
    pub grid: Grid,
    /// The material baked (its `σt` per scene unit, as given to the bake's [`Prepared`]).
    pub material: crate::bssrdf::Material,
    /// The bake's `r_max`, in mean free paths of the densest channel.
    pub r_max: f32,
    /// The bake's [`Options::samples`].
    pub samples: u32,
}

/// The header's `f32` fields: `(offset, value)`.
fn info_floats(info: &FileInfo) -> [(usize, f32); 10] {
    let m = &info.material;
    [
        (FILE_R_MAX_AT, info.r_max),
        (FILE_SIGMA_T_AT, m.sigma_t[0]),
        (FILE_SIGMA_T_AT + 4, m.sigma_t[1]),
        (FILE_SIGMA_T_AT + 8, m.sigma_t[2]),
        (FILE_ALBEDO_AT, m.albedo[0]),
        (FILE_ALBEDO_AT + 4, m.albedo[1]),
        (FILE_ALBEDO_AT + 8, m.albedo[2]),
        (FILE_G_AT, m.g),
        (FILE_ETA_AT, m.eta),
        (FILE_R0_AT, R0),
    ]
}

/// The grid and encoding fields of a file of `grid`: `(offset, u16 value)`.
const fn file_grid(grid: Grid) -> [(usize, u16); 6] {
    let [i, o, s, r, phi] = grid.nodes();
    [
        (20, i as u16),
        (22, o as u16),
        (32, s as u16),
        (34, r as u16),
        (36, phi as u16),
        (38, LOG_STEPS as u16),
    ]
}

/// The `u32` fields fixed by the format for `grid`: `(offset, value)` (the log floor as two's
/// complement).
const fn file_fixed(grid: Grid) -> [(usize, u32); 4] {
    [
        (8, FILE_VERSION),
        (12, FILE_HEADER_LEN as u32),
        (16, (2 * grid.len()) as u32),
        (40, LOG_FLOOR as i32 as u32),
    ]
}

/// What [`Baked::new`] checks besides the length: `r_max`, every `σt` and `η` finite and
/// positive, `g` within `[−1, 1]`.
fn check_constants(r_max: f32, sigma_t: [f32; 3], g: f32, eta: f32) -> Result<(), BakedError> {
    if !(r_max.is_finite() && r_max > 0.0) {
        return Err(BakedError::RMax(r_max));
    }
    for (channel, &value) in sigma_t.iter().enumerate() {
        if !(value.is_finite() && value > 0.0) {
            return Err(BakedError::SigmaT { channel, value });
        }
    }
    if !(-1.0..=1.0).contains(&g) {
        return Err(BakedError::G(g));
    }
    if !(eta.is_finite() && eta > 0.0) {
        return Err(BakedError::Eta(eta));
    }
    Ok(())
}

/// Checks a file's material and `r_max` as [`Baked::new`] would, and its albedo and `g`.
fn check_info(info: &FileInfo) -> Result<(), BakedError> {
    let m = &info.material;
    let albedo_ok = m.albedo.iter().all(|a| (0.0..=1.0).contains(a));
    if !(albedo_ok && (-1.0..=1.0).contains(&m.g)) {
        return Err(BakedError::Material);
    }
    check_constants(info.r_max, m.sigma_t, m.g, m.eta)
}

/// The little-endian bytes `N` at `at`, zeros where `b` is too short (never, once its length
/// is checked).
fn bytes_at<const N: usize>(b: &[u8], at: usize) -> [u8; N] {
    b.get(at..at + N)
        .and_then(|s| s.first_chunk::<N>())
        .copied()
        .unwrap_or([0; N])
}

/// Writes `bytes` at `at` in `out` (nothing where `out` is too short: never, once checked).
fn put(out: &mut [u8], at: usize, bytes: &[u8]) {
    if let Some(d) = out.get_mut(at..at + bytes.len()) {
        d.copy_from_slice(bytes);
    }
}

/// Writes a baked table and what it was baked from as one file of its grid's
/// [`Grid::file_len`] bytes into `out` (little-endian; the layout in the module docs, "Files"),
/// checksum included. Refuses values that are not `info.grid`'s [`Grid::len`] codes, an `out`
/// that is not its [`Grid::file_len`] bytes and an `info` that [`read_file`] would refuse.
/// Never panics, never allocates.
pub fn write_file(values: &[u16], info: &FileInfo, out: &mut [u8]) -> Result<(), BakedError> {
    let grid = info.grid;
    if values.len() != grid.len() {
        return Err(BakedError::Length { got: values.len() });
    }
    if out.len() != grid.file_len() {
        return Err(BakedError::FileLength { got: out.len() });
    }
    check_info(info)?;
    out.fill(0);
    put(out, 0, &FILE_MAGIC);
    for (at, v) in file_fixed(grid) {
        put(out, at, &v.to_le_bytes());
    }
    for (at, v) in file_grid(grid) {
        put(out, at, &v.to_le_bytes());
    }
    for (at, v) in info_floats(info) {
        put(out, at, &v.to_le_bytes());
    }
    put(out, FILE_SAMPLES_AT, &info.samples.to_le_bytes());
    if let Some(codes) = out.get_mut(FILE_HEADER_LEN..) {
        for (pair, &q) in codes.chunks_exact_mut(2).zip(values) {
            pair.copy_from_slice(&q.to_le_bytes());
        }
    }
    let sum = crate::table::checksum(out);
    put(out, FILE_CHECKSUM_AT, &sum.to_le_bytes());
    Ok(())
}

/// Validates a baked-table file completely — magic, version, grid and encoding (one of this
/// kernel's [`Grid`]s: a table baked by a version with another grid is refused, not misread),
/// length, reserved bytes, checksum, material and `r_max` — and returns what it records. The codes themselves
/// need no check (every code is a value). Never panics, never allocates.
pub fn read_file(bytes: &[u8]) -> Result<FileInfo, BakedError> {
    if bytes.get(..8) != Some(&FILE_MAGIC[..]) {
        return Err(if bytes.len() < 8 {
            BakedError::FileLength { got: bytes.len() }
        } else {
            BakedError::Magic
        });
    }
    if bytes.len() < 12 {
        return Err(BakedError::FileLength { got: bytes.len() });
    }
    let u32_at = |at| u32::from_le_bytes(bytes_at(bytes, at));
    let version = u32_at(8);
    if version != FILE_VERSION {
        return Err(BakedError::Version(version));
    }
    if bytes.len() < FILE_HEADER_LEN {
        return Err(BakedError::FileLength { got: bytes.len() });
    }
    let grid = Grid::ALL.into_iter().find(|&g| {
        file_grid(g)
            .iter()
            .all(|&(at, v)| u16::from_le_bytes(bytes_at(bytes, at)) == v)
    });
    let Some(grid) = grid else {
        return Err(BakedError::Grid);
    };
    if bytes.len() != grid.file_len() {
        return Err(BakedError::FileLength { got: bytes.len() });
    }
    let fixed = file_fixed(grid).iter().all(|&(at, v)| u32_at(at) == v);
    let f32_at = |at| f32::from_le_bytes(bytes_at(bytes, at));
    if !(fixed && f32_at(FILE_R0_AT) == R0) {
        return Err(BakedError::Grid);
    }
    if bytes_at::<8>(bytes, FILE_RESERVED_AT) != [0; 8] {
        return Err(BakedError::Reserved);
    }
    let stored = u64::from_le_bytes(bytes_at(bytes, FILE_CHECKSUM_AT));
    let computed = crate::table::checksum(bytes);
    if stored != computed {
        return Err(BakedError::Checksum { stored, computed });
    }
    let info = FileInfo {
        grid,
        material: crate::bssrdf::Material {
            sigma_t: core::array::from_fn(|c| f32_at(FILE_SIGMA_T_AT + 4 * c)),
            albedo: core::array::from_fn(|c| f32_at(FILE_ALBEDO_AT + 4 * c)),
            g: f32_at(FILE_G_AT),
            eta: f32_at(FILE_ETA_AT),
        },
        r_max: f32_at(FILE_R_MAX_AT),
        samples: u32_at(FILE_SAMPLES_AT),
    };
    check_info(&info)?;
    Ok(info)
}

/// [`read_file`], then the file's codes into `out` (its grid's [`Grid::len`] of them: a
/// caller who does not know the grid reads it first with [`read_file`]): what [`Baked::new`]
/// looks up, with the returned [`FileInfo`]'s `r_max`, `σt` and `η`. Refuses an `out` of
/// another length. Never panics, never allocates.
pub fn read_codes(bytes: &[u8], out: &mut [u16]) -> Result<FileInfo, BakedError> {
    let info = read_file(bytes)?;
    copy_codes(bytes, &info, out)?;
    Ok(info)
}

/// The codes of a file that [`read_file`] has validated (as `info`) into `out`, without
/// validating it again; refuses an `out` of another length than its grid's.
pub(crate) fn copy_codes(bytes: &[u8], info: &FileInfo, out: &mut [u16]) -> Result<(), BakedError> {
    if out.len() != info.grid.len() {
        return Err(BakedError::Length { got: out.len() });
    }
    if let Some(codes) = bytes.get(FILE_HEADER_LEN..) {
        for (q, pair) in out.iter_mut().zip(codes.chunks_exact(2)) {
            *q = u16::from_le_bytes(bytes_at(pair, 0));
        }
    }
    Ok(())
}

/// The interpolated value of `cell` in a buffer of codes ([`Baked::new`]).
#[inline(always)]
fn read_words<L: Layout>(v: &[u16], cell: &Cell) -> [f32; 3] {
    // Every read lies within the block (the cells' construction; checked once, so that the
    // reads need no check of their own).
    if cell.row + L::ROW_LEN + PAIR > L::NODE_LEN {
        return [0.0; 3];
    }
    match v.get(cell.base..cell.base + L::BLOCK) {
        Some(block) => Baked::interpolate::<L>(cell, |at| match block.get(at..at + PAIR) {
            Some(&[a, b, c, d, e, f]) => [a, b, c, d, e, f],
            _ => [0; PAIR],
        }),
        None => [0.0; 3],
    }
}

/// The interpolated value of `cell` in a file's codes, little-endian bytes
/// ([`Baked::from_file`]).
#[inline(always)]
fn read_bytes<L: Layout>(v: &[u8], cell: &Cell) -> [f32; 3] {
    if cell.row + L::ROW_LEN + PAIR > L::NODE_LEN {
        return [0.0; 3];
    }
    let block = v.get(2 * cell.base..2 * (cell.base + L::BLOCK));
    match block {
        Some(block) => Baked::interpolate::<L>(cell, |at| match block.get(2 * at..2 * at + 12) {
            Some(&[a0, a1, b0, b1, c0, c1, d0, d1, e0, e1, f0, f1]) => [
                u16::from_le_bytes([a0, a1]),
                u16::from_le_bytes([b0, b1]),
                u16::from_le_bytes([c0, c1]),
                u16::from_le_bytes([d0, d1]),
                u16::from_le_bytes([e0, e1]),
                u16::from_le_bytes([f0, f1]),
            ],
            _ => [0; PAIR],
        }),
        None => [0.0; 3],
    }
}

/// `v` normalised: as it is where its squared length is within 10⁻⁶ of 1 (a unit vector to
/// single precision, what a renderer passes), one square root and one division where it is a
/// normal number, else [`unit_or_zero`] (which scales first; zero for zero or non-finite
/// vectors).
#[inline]
fn unit(v: Vec3) -> Vec3 {
    let l2 = v.length_squared();
    if (l2 - 1.0).abs() <= 1e-6 {
        v
    } else if l2 > 1e-30 && l2 < 1e30 {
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
    /// A baked table with the extinction `σt` per channel (per scene unit) and the `g` and `η`
    /// it was baked with (the Fresnel transmissions put back at each query, the shape's
    /// [`singular_strength`] taken from `g`), `r_max` the bake's. The `σt` may be the bake's
    /// times any one factor (a density scale: module docs); only the largest is read at a
    /// query. Checks the length (every code is a value) and the constants
    /// ([`BakedError::RMax`], [`BakedError::SigmaT`], [`BakedError::G`], [`BakedError::Eta`]).
    /// Never panics.
    pub fn new(
        values: &'a [u16],
        r_max: f32,
        sigma_t: [f32; 3],
        g: f32,
        eta: f32,
    ) -> Result<Self, BakedError> {
        let Some(grid) = Grid::of_len(values.len()) else {
            return Err(BakedError::Length { got: values.len() });
        };
        Self::over(Codes::Words(values), grid, r_max, sigma_t, g, eta)
    }

    /// The table over `values` (of the right length), its constants checked.
    fn over(
        values: Codes<'a>,
        grid: Grid,
        r_max: f32,
        sigma_t: [f32; 3],
        g: f32,
        eta: f32,
    ) -> Result<Self, BakedError> {
        check_constants(r_max, sigma_t, g, eta)?;
        Ok(Self {
            values,
            grid,
            sigma_t,
            sigma_ref: sigma_t.iter().fold(0.0, |a, &s| a.max(s)),
            eta: clamp_eta(eta),
            strength: singular_strength(g),
            r_max,
            axis: RAxis::new(r_max, grid.nodes()[3]),
        })
    }

    /// [`Baked::new`] for values already checked by it (an owned table, `crate::owned`):
    /// nothing is scanned again.
    #[cfg(feature = "alloc")]
    pub(crate) fn checked(b: &Baked<'_>, values: &'a [u16]) -> Self {
        Self {
            values: Codes::Words(values),
            ..*b
        }
    }

    /// A baked-table file's bytes looked up in place — no copy, no alignment needed, so a file
    /// embedded with `include_bytes!` or mapped from disk serves as it is — after
    /// [`read_file`] has validated them completely; evaluated with the `r_max`, `σt` and `η`
    /// the file records, which it also returns. The same values as [`Baked::new`] over the
    /// file's codes ([`read_codes`]), bit for bit. Never panics.
    pub fn from_file(bytes: &'a [u8]) -> Result<(Self, FileInfo), BakedError> {
        let info = read_file(bytes)?;
        let codes = Codes::Bytes(bytes.get(FILE_HEADER_LEN..).unwrap_or(&[]));
        let m = &info.material;
        let baked = Self::over(codes, info.grid, info.r_max, m.sigma_t, m.g, m.eta)?;
        Ok((baked, info))
    }

    /// The extinction per channel and `η` the table is evaluated with.
    pub fn medium(&self) -> ([f32; 3], f32) {
        (self.sigma_t, self.eta)
    }

    /// The table's grid.
    pub fn grid(&self) -> Grid {
        self.grid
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
        // One branch per call on where the codes are; each path its own code.
        with_layout!(self.grid, L => match self.values {
            Codes::Words(v) => self.evaluate_with::<L>(geo, |c| read_words::<L>(v, c)),
            Codes::Bytes(v) => self.evaluate_with::<L>(geo, |c| read_bytes::<L>(v, c)),
        })
    }

    /// [`Baked::evaluate`] with the codes read by `read`.
    #[inline(always)]
    fn evaluate_with<L: Layout>(
        &self,
        geo: &Geometry,
        read: impl Fn(&Cell) -> [f32; 3],
    ) -> [f32; 3] {
        match self.cell::<L>(geo) {
            Some(c) => read(&c),
            None => [0.0; 3],
        }
    }

    /// The table cell of one query and its weights; `None` where the value is 0.
    #[inline]
    fn cell<L: Layout>(&self, geo: &Geometry) -> Option<Cell> {
        if !(geo.xi.is_finite() && geo.xo.is_finite()) {
            return None;
        }
        let (n, wi, wo) = (unit(geo.n), unit(geo.wi), unit(geo.wo));
        let (cos_i, cos_o) = (-wi.dot(n), wo.dot(n));
        if !(cos_i > 0.0 && cos_o > 0.0) {
            return None;
        }
        let t = transmissions(cos_i, cos_o, self.eta);
        // Also NaN: nothing crosses.
        if t.is_nan() || t <= 0.0 {
            return None;
        }
        let delta = geo.xo - geo.xi;
        let dh = delta - n * delta.dot(n);
        let r = dh.length();
        let wh = wi + n * cos_i;
        let lw = wh.length();
        // The incident light's horizontal direction (of length `lx`, not normalised: the
        // azimuth's atan2 does not need it); under normal incidence the offset's, and at r = 0
        // too any direction on the surface.
        let (x, lx) = if lw > 1e-6 {
            (wh, lw)
        } else if r > 0.0 {
            (dh, r)
        } else {
            (n.any_orthonormal_vector(), 1.0)
        };
        let y = n.cross(x);
        let (cos_s, side) = if r > 0.0 {
            (
                dh.dot(x) / (r * lx),
                if dh.dot(y) < 0.0 { -1.0 } else { 1.0 },
            )
        } else {
            (1.0, 1.0)
        };
        let h = wo - n * cos_o;
        let phi = math::atan2_fast(side * h.dot(y), h.dot(x));
        // The distance in mean free paths of the densest channel; beyond r_max (or NaN): 0.
        let d = r * self.sigma_ref;
        let tr = self.axis.at(d);
        if tr.is_nan() || tr > (L::R_NODES - 1) as f32 {
            return None;
        }
        let a = shape(
            n,
            wh,
            h,
            dh * self.sigma_ref,
            d,
            1.0 / self.eta,
            self.strength,
        );
        Some(Cell::new::<L>(
            [
                math::sqrt_clamped(1.0 - cos_i),
                math::sqrt_clamped(1.0 - cos_o),
                math::sqrt_clamped(0.5 * (1.0 - cos_s)),
            ],
            phi,
            self.axis.split(tr, d),
            self.sigma_ref * self.sigma_ref * t * a,
        ))
    }

    /// The cells of four queries at once, the steps of [`Baked::cell`] in four lanes, for the
    /// queries on its common path (unit vectors, light crossing both ways, an offset and an
    /// incident direction off the normal, within `r_max`: the same operations in the same
    /// order, so the same values); `None` for a query off it, which [`Baked::cell`] takes.
    #[inline]
    fn cells4<L: Layout>(&self, geos: &[Geometry; 4]) -> [Option<Cell>; 4] {
        let lanes = |f: &dyn Fn(&Geometry) -> Vec3| {
            let v = geos.each_ref().map(f);
            Lanes3 {
                x: Vec4::new(v[0].x, v[1].x, v[2].x, v[3].x),
                y: Vec4::new(v[0].y, v[1].y, v[2].y, v[3].y),
                z: Vec4::new(v[0].z, v[1].z, v[2].z, v[3].z),
            }
        };
        let (n, wi, wo) = (lanes(&|g| g.n), lanes(&|g| g.wi), lanes(&|g| g.wo));
        let delta = lanes(&|g| g.xo - g.xi);
        let near_one = |l: Lanes3| (l.dot(l) - Vec4::ONE).abs().cmple(Vec4::splat(1e-6));
        let mut ok = near_one(n) & near_one(wi) & near_one(wo);
        let (cos_i, cos_o) = (-wi.dot(n), wo.dot(n));
        ok &= cos_i.cmpgt(Vec4::ZERO) & cos_o.cmpgt(Vec4::ZERO);
        let (ti, ki) = self.transmission4(cos_i);
        let (to, ko) = self.transmission4(cos_o);
        let t = ti * to;
        ok &= ki & ko & t.cmpgt(Vec4::ZERO);
        let dh = delta.sub(n.scale(delta.dot(n)));
        let r = dh.dot(dh).sqrt();
        let wh = wi.add(n.scale(cos_i));
        let lw = wh.dot(wh).sqrt();
        ok &= lw.cmpgt(Vec4::splat(1e-6)) & r.cmpgt(Vec4::ZERO);
        let y = n.cross(wh);
        let cos_s = dh.dot(wh) / (r * lw);
        let side = Vec4::select(dh.dot(y).cmplt(Vec4::ZERO), -Vec4::ONE, Vec4::ONE);
        let h = wo.sub(n.scale(cos_o));
        let (py, px) = (side * h.dot(y), h.dot(wh));
        let d = r * self.sigma_ref;
        let w = dh.scale(Vec4::splat(self.sigma_ref));
        let scale = Vec4::splat(self.sigma_ref * self.sigma_ref)
            * t
            * shape4(n, wh, h, w, d, 1.0 / self.eta, self.strength);
        let a = (Vec4::ONE - cos_i).max(Vec4::ZERO).sqrt();
        let b = (Vec4::ONE - cos_o).max(Vec4::ZERO).sqrt();
        let c = (Vec4::splat(0.5) * (Vec4::ONE - cos_s))
            .max(Vec4::ZERO)
            .sqrt();
        let ok = ok.bitmask();
        let lanes = [d, px, py, a, b, c, scale].map(|v| v.to_array());
        let mut cells = [None; 4];
        for (k, cell) in cells.iter_mut().enumerate() {
            let lane = lanes.map(|l| l.get(k).copied().unwrap_or(f32::NAN));
            let [d, px, py, a, b, c, scale] = lane;
            let tr = self.axis.at(d);
            // Not NaN, within r_max, and an exit direction off the normal (atan2's (0, 0)).
            if ok >> k & 1 == 1 && tr <= (L::R_NODES - 1) as f32 && (px != 0.0 || py != 0.0) {
                *cell = Some(Cell::new::<L>(
                    [a, b, c],
                    math::atan2_fast(py, px),
                    self.axis.split(tr, d),
                    scale,
                ));
            }
        }
        cells
    }

    /// `1 − F(cos)` of [`fresnel_dielectric`] in four lanes, the same operations (kept so by the
    /// test `the_batch_is_the_single_query_bit_for_bit`), and where it is on its common path (no
    /// total internal reflection).
    #[inline]
    fn transmission4(&self, cos: Vec4) -> (Vec4, BVec4A) {
        let eta = self.eta;
        if eta == 1.0 {
            return (Vec4::ONE, BVec4A::splat(true));
        }
        let c = cos.min(Vec4::ONE);
        let e2m1 = (eta - 1.0) * (eta + 1.0);
        let k2 = Vec4::splat(e2m1) + c * c;
        let k = k2.max(Vec4::ZERO).sqrt();
        let eta2 = eta * eta;
        let ds = c + k;
        let dp = Vec4::splat(eta2) * c + k;
        let rs = Vec4::splat(-e2m1) / (ds * ds);
        let rp = Vec4::splat(e2m1) * (c * c * Vec4::splat(eta2 + 1.0) - Vec4::ONE) / (dp * dp);
        let f = (Vec4::splat(0.5) * (rs * rs + rp * rp)).clamp(Vec4::ZERO, Vec4::ONE);
        (Vec4::ONE - f, k2.cmpgt(Vec4::ZERO))
    }

    /// The interpolated value of a cell whose six neighbouring codes at offset `at` from its
    /// first angle corner's are `codes(at)`: eight angle corners × two distance rows × two
    /// azimuths, three channels.
    #[inline(always)]
    fn interpolate<L: Layout>(cell: &Cell, codes: impl Fn(usize) -> [u16; PAIR]) -> [f32; 3] {
        let row = cell.row;
        // Two azimuths × three channels as two lane sets: (R₀, G₀, B₀, R₁) and (G₁, B₁, 0, 0).
        let pair = |at: usize| {
            let [a, b, c, d, e, f] = codes(at);
            (
                Vec4::new(f32::from(a), f32::from(b), f32::from(c), f32::from(d)),
                Vec4::new(f32::from(e), f32::from(f), 0.0, 0.0),
            )
        };
        // The corners weighted and summed, lane by lane.
        let (mut lo0, mut hi0, mut lo1, mut hi1) = (Vec4::ZERO, Vec4::ZERO, Vec4::ZERO, Vec4::ZERO);
        for (&off, &w) in L::CORNER_OFFSETS.iter().zip(&cell.weights) {
            let (l0, h0) = pair(off + row);
            let (l1, h1) = pair(off + row + L::ROW_LEN);
            lo0 += w * l0;
            hi0 += w * h0;
            lo1 += w * l1;
            hi1 += w * h1;
        }
        // The two rows by their weights, then the two azimuths by theirs.
        let (fr, fp) = (cell.fr, cell.fp);
        let lo = (1.0 - fr) * lo0 + fr * lo1;
        let hi = (1.0 - fr) * hi0 + fr * hi1;
        // The three channels' codes in three lanes, decoded together (`code_exponent` through
        // `math::exp4`: an interpolated code lies within `[0, 65535]`, its exponent within
        // `[−33.3, 11.1]`).
        let q = Vec4::new(
            (1.0 - fp) * lo.x + fp * lo.w,
            (1.0 - fp) * lo.y + fp * hi.x,
            (1.0 - fp) * lo.z + fp * hi.y,
            0.0,
        );
        let y = cell.scale * math::exp4(code_exponent(q));
        let y = Vec4::select(y.is_finite_mask() & y.cmpgt(Vec4::ZERO), y, Vec4::ZERO);
        [y.x, y.y, y.z]
    }

    /// [`Baked::evaluate`] at every geometry of `geos`, into `out` (as many as the shorter of
    /// the two; returns that count): the same values, four queries' set-up at a time. Never
    /// panics.
    pub fn evaluate_many(&self, geos: &[Geometry], out: &mut [[f32; 3]]) -> usize {
        // One branch per batch on where the codes are; each path its own loop.
        with_layout!(self.grid, L => match self.values {
            Codes::Words(v) => self.evaluate_many_with::<L>(geos, out, |c| read_words::<L>(v, c)),
            Codes::Bytes(v) => self.evaluate_many_with::<L>(geos, out, |c| read_bytes::<L>(v, c)),
        })
    }

    /// [`Baked::evaluate_many`] with the codes read by `read`.
    #[inline(always)]
    fn evaluate_many_with<L: Layout>(
        &self,
        geos: &[Geometry],
        out: &mut [[f32; 3]],
        read: impl Fn(&Cell) -> [f32; 3] + Copy,
    ) -> usize {
        let n = geos.len().min(out.len());
        // Groups of four by index (a zip of two `chunks_exact` kept its divisions by the chunk
        // size, and their panic paths, out of line once the loop had two instances).
        for k in (0..n - n % 4).step_by(4) {
            let (Some(g4), Some(o4)) = (
                geos.get(k..k + 4)
                    .and_then(|g| <&[Geometry; 4]>::try_from(g).ok()),
                out.get_mut(k..k + 4),
            ) else {
                continue;
            };
            for ((cell, g), o) in self.cells4::<L>(g4).iter().zip(g4).zip(o4) {
                *o = match cell {
                    Some(c) => read(c),
                    None => self.evaluate_with::<L>(g, read),
                };
            }
        }
        // The queries after the last group of four.
        for (g, o) in geos.iter().zip(out.iter_mut()).skip(n - n % 4) {
            *o = self.evaluate_with::<L>(g, read);
        }
        n
    }
}

/// Three-vectors of four queries, a lane each: the operations of `glam::Vec3` that
/// [`Baked::cell`] uses, in the same order.
#[derive(Clone, Copy)]
struct Lanes3 {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl Lanes3 {
    #[inline]
    fn neg(self) -> Self {
        Self {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
    #[inline]
    fn dot(self, o: Self) -> Vec4 {
        (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
    }
    #[inline]
    fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline]
    fn scale(self, s: Vec4) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    #[inline]
    fn cross(self, o: Self) -> Self {
        Self {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }
}

/// One query's table cell: its first angle corner's node and distance-azimuth row, the
/// corners' and the cell's weights, and the factor the interpolated value is multiplied by.
#[derive(Clone, Copy, Debug)]
struct Cell {
    base: usize,
    row: usize,
    weights: [f32; 8],
    fr: f32,
    fp: f32,
    scale: f32,
}

impl Cell {
    /// From the three angle axes' coordinates in `[0, 1]` (`√(1 − cos θi)`, `√(1 − cos θo)`,
    /// `sin(θs/2)`), the exit azimuth, the distance axis's coordinate and the value's factor.
    #[inline]
    fn new<L: Layout>(angles: [f32; 3], phi: f32, (ir, fr): (usize, f32), scale: f32) -> Self {
        let (ii, fi) = locate(angles[0] * (L::THETA_I_NODES - 1) as f32, L::THETA_I_NODES);
        let (io, fo) = locate(angles[1] * (L::THETA_O_NODES - 1) as f32, L::THETA_O_NODES);
        let (is, fs) = locate(angles[2] * (L::SIDE_NODES - 1) as f32, L::SIDE_NODES);
        // The azimuth's cell (nodes at the cells' centres, periodic).
        let tp =
            (phi + core::f32::consts::PI) * (L::PHI_NODES as f32 / core::f32::consts::TAU) - 0.5;
        let tp = if tp >= 0.0 {
            tp
        } else {
            tp + L::PHI_NODES as f32
        };
        let tp = if tp > 0.0 { tp } else { 0.0 };
        let ip = (tp as usize).min(L::PHI_NODES - 1);
        let fp = (tp - ip as f32).clamp(0.0, 1.0);
        let (wi0, wi1) = (1.0 - fi, fi);
        let (wo0, wo1) = (1.0 - fo, fo);
        let (ws0, ws1) = (1.0 - fs, fs);
        Self {
            base: ((ii * L::THETA_O_NODES + io) * L::SIDE_NODES + is) * L::NODE_LEN,
            row: ir * L::ROW_LEN + 3 * ip,
            weights: [
                wi0 * wo0 * ws0,
                wi0 * wo0 * ws1,
                wi0 * wo1 * ws0,
                wi0 * wo1 * ws1,
                wi1 * wo0 * ws0,
                wi1 * wo0 * ws1,
                wi1 * wo1 * ws0,
                wi1 * wo1 * ws1,
            ],
            fr,
            fp,
            scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Material, default_coefficients, default_density, default_profiles};

    /// Most tests run on the default grid; its counts and lengths under their old names.
    const G: Grid = Grid::Compact;
    type L = CompactLayout;
    const THETA_I_NODES: usize = G.nodes()[0];
    const THETA_O_NODES: usize = G.nodes()[1];
    const SIDE_NODES: usize = G.nodes()[2];
    const R_NODES: usize = G.nodes()[3];
    const PHI_NODES: usize = G.nodes()[4];
    const ANGLE_NODES: usize = G.angle_nodes();
    const ROW_LEN: usize = G.row_len();
    const NODE_LEN: usize = G.node_len();
    const LEN: usize = G.len();
    const ANGLE_CELLS: usize = G.angle_cells();
    const CENTRE_NODE_LEN: usize = G.centre_node_len();
    const CENTRE_LEN: usize = G.centre_len();
    const FIT_SCRATCH_LEN: usize = G.fit_scratch_len();
    const FILE_LEN: usize = G.file_len();

    fn prepared(albedo: f32, g: f32, eta: f32) -> Prepared<'static> {
        prepared_with([1.0; 3], albedo, g, eta)
    }

    fn prepared_with(sigma_t: [f32; 3], albedo: f32, g: f32, eta: f32) -> Prepared<'static> {
        Prepared::new(
            &Material {
                sigma_t,
                albedo: [albedo, 0.8 * albedo, 0.5 * albedo],
                g,
                eta,
            },
            &default_density(),
            &default_coefficients(),
            &default_profiles(),
        )
    }

    /// A table of `grid` with the angle nodes `nodes` baked (the rest zeros).
    fn partly_baked(
        p: &Prepared<'_>,
        grid: Grid,
        r_max: f32,
        nodes: &[usize],
    ) -> std::vec::Vec<u16> {
        let (len, node_len) = (grid.len(), grid.node_len());
        let mut v = std::vec![0u16; len];
        for &a in nodes {
            let n = bake(
                p,
                &Options::default(),
                grid,
                r_max,
                a,
                &mut v[a * node_len..][..node_len],
            );
            assert_eq!(n, 1);
        }
        v
    }

    extern crate std;

    /// The shape ([`shape`]) and the rays' miss distance for light entering at `θi` in the
    /// `xz` plane and leaving at `θo`, azimuth `φo`, at `x` mean free paths in the direction
    /// `θs` (radians), in double precision and from the angles, not from the lookup's vectors:
    /// `μ` from the sines, the half-lines' distance by a ternary search (it is convex); `k` the
    /// singular factor's strength at the entry point ([`singular_strength`]).
    fn shape_reference(ti: f32, to: f32, ts: f32, po: f32, x: f32, eta: f32, k: f32) -> (f64, f64) {
        let [ti, to, ts, po, x, eta, k] = [ti, to, ts, po, x, eta, k].map(f64::from);
        let (si, so) = (ti.sin() / eta, to.sin() / eta);
        let rc = f64::from(SHAPE_RC);
        let far = |mu: f64| 1.0 / (1.0 - mu).clamp(1.0 / f64::from(SHAPE_CAP), 2.0);
        let f = far(si * x * ts.cos() / (x + rc)) * far(so * x * (po - ts).cos() / (x + rc));
        let a = [si, 0.0, -(1.0 - si * si).sqrt()];
        let b = [-so * po.cos(), -so * po.sin(), -(1.0 - so * so).sqrt()];
        let w = [x * ts.cos(), x * ts.sin(), 0.0];
        let dist = |s: f64| {
            let p: [f64; 3] = core::array::from_fn(|k| w[k] + s * b[k]);
            let t = (0..3).map(|k| p[k] * a[k]).sum::<f64>().max(0.0);
            (0..3)
                .map(|k| (p[k] - t * a[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        // Nearly parallel rays come closest far below the surface.
        let (mut lo, mut hi) = (0.0, 1e7);
        for _ in 0..400 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if dist(m1) < dist(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        let s = 0.5 * (lo + hi);
        let m = dist(s);
        // The fade: the path through the closest points beyond the offset and the span
        // `SHAPE_FADE_SPAN / sin γ` (at an end of either half-line the path is at most the
        // offset, parallel rays have an infinite span: no fade).
        let t = (0..3)
            .map(|k| (w[k] + s * b[k]) * a[k])
            .sum::<f64>()
            .max(0.0);
        let cross = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        let sin_g = cross.iter().map(|c| c * c).sum::<f64>().sqrt();
        let excess = t + s - x - f64::from(SHAPE_FADE_SPAN) / sin_g;
        let fade = (1.0 + excess.clamp(0.0, f64::from(SHAPE_EXCESS_MAX)) / 8.0).powi(-8);
        let l = f64::from(octave_log2(1.0 + SHAPE_L / m.max(1e-6) as f32));
        let r2 = f64::from(SHAPE_G_RANGE).powi(2);
        let k = 1.0 + (k - 1.0) * r2 / (r2 + x * x);
        let singular =
            1.0 + fade * core::f64::consts::LN_2 * l + (k - 1.0) * core::f64::consts::LN_2 * l;
        (f * singular, m)
    }

    #[test]
    fn the_singular_strength_at_its_edges() {
        // 1 for isotropic and back-scattering materials and for NaN; growing with g; held
        // from SHAPE_G_MAX on (g = 1 too: no division by zero).
        for g in [-1.0, -0.3, 0.0, -0.0, f32::NAN, f32::NEG_INFINITY] {
            assert_eq!(singular_strength(g), 1.0, "{g}");
        }
        let top = 1.0 + SHAPE_G_GROWTH * SHAPE_G_MAX / (1.0 - SHAPE_G_MAX);
        for g in [SHAPE_G_MAX, 0.99, 1.0, f32::INFINITY] {
            assert_eq!(singular_strength(g), top, "{g}");
        }
        assert!((top - 10.5).abs() < 1e-4, "{top}");
        assert!((singular_strength(0.9) - 5.5).abs() < 1e-5);
        let mut last = 1.0;
        for k in 1..=95 {
            let s = singular_strength(k as f32 / 100.0);
            assert!(s > last && s.is_finite(), "{k}: {s}");
            last = s;
        }
    }

    #[test]
    fn the_singular_factor_fades_where_the_rays_meet_deep_below_the_surface() {
        // A camera along the normal beside the singular line of a beam at 60°, η = 1.3: the
        // exit ray followed back passes 0.005 mean free paths from the refracted beam at a
        // depth growing with the distance x along the line; the shape against its f64
        // reference (the closest points by search) and, since the fade is (1 + x/8)^{−8} with x the
        // path beyond the offset and the span, the singular factor's share against the far
        // factor alone.
        let (eta, ti) = (1.3f32, 60f32.to_radians());
        let st = ti.sin() / eta;
        let span = f64::from(SHAPE_FADE_SPAN) / f64::from(st);
        let wh = Vec3::new(ti.sin(), 0.0, 0.0);
        for x in [0.05f32, 0.3, 1.0, 3.0, 10.0, 300.0] {
            let w = Vec3::new(x, 0.005, 0.0);
            let got = shape(Vec3::Z, wh, Vec3::ZERO, w, w.length(), 1.0 / eta, 1.0);
            let ts = (0.005 / x).atan();
            let (want, m) = shape_reference(ti, 0.0, ts, 0.0, w.length(), eta, 1.0);
            assert!(
                (f64::from(got) / want - 1.0).abs() < 1e-4,
                "{x}: {got} {want}"
            );
            assert!((m - 0.005).abs() < 1e-6, "{x}: miss {m}");
            // The far factor (the exit ray along the normal: only the beam's term) and the
            // excess by hand: the rays come closest `x / tan θt` below the exit point,
            // `x / sin θt` along the beam.
            let d = f64::from(w.length());
            let mu =
                f64::from(ti.sin()) * f64::from(x) / (f64::from(eta) * (d + f64::from(SHAPE_RC)));
            let fa = (1.0 - mu).clamp(1.0 / f64::from(SHAPE_CAP), 2.0);
            let (st64, x64) = (f64::from(st), f64::from(x));
            let ct = (1.0 - st64 * st64).sqrt();
            let excess = (x64 * (1.0 + ct) / st64 - d - span).max(0.0);
            let ln = core::f64::consts::LN_2 * f64::from(octave_log2(1.0 + SHAPE_L / 0.005));
            let singular = f64::from(got) * fa - 1.0;
            let expect = (1.0 + excess.min(f64::from(SHAPE_EXCESS_MAX)) / 8.0).powi(-8) * ln;
            assert!(
                (singular - expect).abs() <= 1e-3 * (expect + 1e-3),
                "{x}: {singular} {expect}"
            );
        }
    }

    #[test]
    fn the_shape_is_finite_and_bounded_at_its_edges() {
        // The singular factor's strength: isotropic, forward, and the largest.
        for g in [0.0, 0.8, 1.0] {
            shape_bounded_at_its_edges(singular_strength(g));
        }
    }

    fn shape_bounded_at_its_edges(strength: f32) {
        // The singular factor at the rays' least distance for a strength k, and the bound on
        // the shape (k is at most the strength, at the entry point).
        let ln_top = core::f32::consts::LN_2 * octave_log2(1.0 + SHAPE_L / 1e-6);
        let singular_top = 1.0 + strength * ln_top;
        let top = SHAPE_CAP * SHAPE_CAP * singular_top * (1.0 + 1e-6);
        let n = Vec3::Z;
        let mut state = 11u32;
        let mut u = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        for k in 0..4000 {
            // Relative indices below and above 1; sines up to η (light crossing both ways),
            // distances from 0 to beyond the largest r_max; every fourth at r = 0 or with an
            // incident or exit direction along the normal.
            let eta: f32 = [0.7, 1.0, 1.33, 2.0][k % 4];
            let (ai, ao, az) = (6.3 * u(), 6.3 * u(), 6.3 * u());
            let (si, so) = (eta.min(1.0) * u(), eta.min(1.0) * u());
            let d = [0.0, 1e-3, 1.0, 2e4][k / 4 % 4] * u();
            let wh = Vec3::new(ai.cos(), ai.sin(), 0.0) * if k % 16 == 5 { 0.0 } else { si };
            let h = Vec3::new(ao.cos(), ao.sin(), 0.0) * if k % 16 == 9 { 0.0 } else { so };
            let w = Vec3::new(az.cos(), az.sin(), 0.0) * d;
            let a = shape(n, wh, h, w, d, 1.0 / eta, strength);
            assert!(a.is_finite() && (0.25..=top).contains(&a), "{a} at {k}");
        }
        // Grazing both ways along the offset, η = 1: both far terms at their cap, and the two
        // rays on one line along the surface (distance 0): the largest shape at that offset,
        // where the strength's growth with g has faded.
        let g = shape(n, Vec3::X, Vec3::X, Vec3::X * 1e4, 1e4, 1.0, strength);
        let r2 = SHAPE_G_RANGE * SHAPE_G_RANGE;
        let k_far = 1.0 + (strength - 1.0) * r2 / (r2 + 1e8);
        let g_top = SHAPE_CAP * SHAPE_CAP * (1.0 + k_far * ln_top);
        assert!((g / g_top - 1.0).abs() < 1e-5, "{g} {g_top}");
        // At r = 0 the rays meet at their origins: the singular factor at its largest, the far
        // factor 1.
        let z = shape(
            n,
            Vec3::X * 0.5,
            Vec3::Y * 0.5,
            Vec3::ZERO,
            0.0,
            1.0 / 1.3,
            strength,
        );
        assert!((z / singular_top - 1.0).abs() <= 1e-6, "{z} {singular_top}");
        // Far from the rays and the offset across the light: the factor near 1.
        let q = shape(
            n,
            Vec3::X * 0.3,
            Vec3::X * 0.3,
            Vec3::Y * 8.0,
            8.0,
            1.0 / 1.3,
            strength,
        );
        assert!((q - 1.0).abs() < 0.02, "{q}");
    }

    #[test]
    fn bake_in_pieces_is_one_bake() {
        let p = prepared(0.9, 0.3, 1.3);
        let mut whole = std::vec![0u16; 3 * NODE_LEN];
        assert_eq!(bake(&p, &Options::default(), G, 30.0, 57, &mut whole), 3);
        let mut parts = std::vec![0u16; 3 * NODE_LEN];
        let (a, b) = parts.split_at_mut(NODE_LEN);
        assert_eq!(bake(&p, &Options::default(), G, 30.0, 57, a), 1);
        assert_eq!(bake(&p, &Options::default(), G, 30.0, 58, b), 2);
        assert_eq!(whole, parts);
        assert!(whole.iter().any(|&b| b != 0));
        // Nothing past the last node, nothing for a bad r_max, whole nodes only.
        assert_eq!(
            bake(&p, &Options::default(), G, 30.0, ANGLE_NODES, &mut whole),
            0
        );
        assert_eq!(
            bake(&p, &Options::default(), G, 30.0, usize::MAX, &mut whole),
            0
        );
        for r in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert_eq!(bake(&p, &Options::default(), G, r, 0, &mut whole), 0);
        }
        assert_eq!(
            bake(
                &p,
                &Options::default(),
                G,
                30.0,
                0,
                &mut whole[..NODE_LEN - 1]
            ),
            0
        );
    }

    /// At a node's own geometry the lookup of an unfitted table is the evaluation it was baked
    /// from, to the codes' rounding (relative 2^(1/2048) − 1 = 3.4e−4), `math::exp4`'s and the
    /// single-precision rounding of the axes.
    #[test]
    fn the_lookup_is_its_source_at_the_nodes() {
        // Baked at unit extinction and looked up at a density scale of it; baked and looked
        // up with channels of different extinction.
        // g = 0.9: the shape's singular factor at 5.5 times its isotropic strength.
        let cases = [
            (1.3f32, [1.0f32; 3], 1.0f32, 0.3f32),
            (1.0, [1.0; 3], 2.5, 0.9),
            (1.3, [0.4, 1.0, 2.5], 1.0, -0.3),
        ];
        for ((eta, baked_sigma, scale, g), grid) in
            cases.into_iter().zip(Grid::ALL.into_iter().cycle())
        {
            let p = prepared_with(baked_sigma, 0.95, g, eta);
            let r_max = default_r_max(&p);
            let [_, theta_o_nodes, side_nodes, r_nodes, phi_nodes] = grid.nodes();
            // θi node 1, θs node 1 (interior), θo nodes 0 and 1.
            let nodes = [
                theta_o_nodes * side_nodes + 1,
                (theta_o_nodes + 1) * side_nodes + 1,
            ];
            let table = partly_baked(&p, grid, r_max, &nodes);
            let sigma = baked_sigma.map(|s| s * scale);
            let top = sigma.iter().fold(0.0f32, |a, &s| a.max(s));
            let b = Baked::new(&table, r_max, sigma, g, eta).unwrap();
            assert_eq!(b.grid(), grid);
            let axis = RAxis::new(r_max, r_nodes);
            let source = prepared_with(sigma, 0.95, g, eta);
            for &a in &nodes {
                let (ci, co, theta_s, _, _) = with_layout!(grid, M => angle_node::<M>(a));
                for ir in [3, 10, r_nodes - 4] {
                    for ip in [0, 7, phi_nodes - 1] {
                        let phi = with_layout!(grid, M => phi_node::<M>(ip));
                        let geo = geometry(ci, co, axis.node(ir) / top, theta_s, phi);
                        let want = source.evaluate(&geo, &Options::default()).orders_ge2();
                        let got = b.evaluate(&geo);
                        // Values below the codes' floor (2⁻⁴⁸ in V) are the floor.
                        let t = transmissions(ci, co, eta);
                        let floor = top * top * t * (LOG_FLOOR + 1.0).exp2();
                        for c in 0..3 {
                            let err = (got[c] - want[c]).abs();
                            assert!(
                                err <= 1e-3 * want[c] + floor,
                                "{grid:?} node {a} r {ir} φ {ip} channel {c}: {got:?} {want:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_constant_table_gives_its_closed_form_everywhere() {
        for grid in Grid::ALL {
            constant_table_gives_its_closed_form_everywhere(grid);
        }
    }

    fn constant_table_gives_its_closed_form_everywhere(grid: Grid) {
        let table = std::vec![encode_log(1.0); grid.len()];
        let (sigma, eta, g) = ([0.5f32, 1.0, 2.0], 1.4f32, 0.8f32);
        let b = Baked::new(&table, 50.0, sigma, g, eta).unwrap();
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
            // Distances in mean free paths of the densest channel.
            let x = r * 2.0;
            let (a, m) = shape_reference(ti, to, ts, po, x, eta, singular_strength(g));
            // The shape's f32 miss distance is off by rounding of the offset's size.
            let tol = (1e-4 + 1e-6 * f64::from(x + 1.0) / m) as f32;
            for c in 0..3 {
                let want = if x <= 50.0 { 4.0 * t * a as f32 } else { 0.0 };
                assert!(
                    (got[c] - want).abs() <= tol * want + 1e-30,
                    "{grid:?}: {got:?} against {want} (r {r}, channel {c})"
                );
            }
        }
    }

    /// The batch's four-lane set-up gives the single query's values bit for bit, on its common
    /// path and off it (queries mixed with edges in every lane position), for 3 to 4003
    /// queries (a remainder after the groups of four too).
    #[test]
    fn the_batch_is_the_single_query_bit_for_bit() {
        for grid in Grid::ALL {
            batch_is_the_single_query_bit_for_bit(grid);
        }
    }

    fn batch_is_the_single_query_bit_for_bit(grid: Grid) {
        let p = prepared_with([0.5, 1.0, 2.0], 0.95, 0.3, 1.3);
        // A few baked nodes among values that vary with the index, so that every cell differs.
        let mut table = partly_baked(&p, grid, 40.0, &[0, 100, 300]);
        for (k, v) in table.iter_mut().enumerate() {
            if *v == 0 {
                *v = encode_log(1.0 + (k % 977) as f32 / 97.0);
            }
        }
        for eta in [1.3f32, 1.0, 0.75] {
            let b = Baked::new(&table, 40.0, [0.5, 1.0, 2.0], 0.3, eta).unwrap();
            let mut state = 11u32;
            let mut u = || {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (state >> 8) as f32 / (1u32 << 24) as f32
            };
            let geos: std::vec::Vec<Geometry> = (0..4003)
                .map(|k| {
                    let (ti, to) = (1.57 * u(), 1.57 * u());
                    let (ts, po, r) = (6.3 * u(), 6.3 * u(), 25.0 * u() * u());
                    let g = Geometry {
                        xi: Vec3::new(0.5, 1.0, 0.0),
                        wi: Vec3::new(ti.sin() * ts.cos(), ti.sin() * ts.sin(), -ti.cos()),
                        xo: Vec3::new(0.5 + r * po.cos(), 1.0 + r * po.sin(), 0.0),
                        wo: Vec3::new(to.sin() * po.sin(), to.sin() * po.cos(), to.cos()),
                        n: Vec3::Z,
                    };
                    match k % 11 {
                        3 => Geometry { wi: -Vec3::Z, ..g },
                        5 => Geometry { wo: Vec3::Z, ..g },
                        7 => Geometry { xo: g.xi, ..g },
                        8 => Geometry {
                            wi: g.wi * 2.0,
                            ..g
                        },
                        9 => Geometry {
                            xo: Vec3::new(f32::NAN, 0.0, 0.0),
                            ..g
                        },
                        10 => Geometry {
                            xo: Vec3::new(200.0, 0.0, 0.0),
                            ..g
                        },
                        _ => g,
                    }
                })
                .collect();
            for len in [3, 4, 9, 4003] {
                let mut out = std::vec![[f32::NAN; 3]; len];
                assert_eq!(b.evaluate_many(&geos[..len], &mut out), len);
                for (g, o) in geos.iter().zip(&out) {
                    let want = b.evaluate(g);
                    assert_eq!(
                        o.map(f32::to_bits),
                        want.map(f32::to_bits),
                        "{grid:?} η {eta}: {g:?}"
                    );
                }
            }
            // Many of them are not zero (a fifth even for η < 1, total internal reflection):
            // the common path is exercised.
            let mut out = std::vec![[0.0f32; 3]; geos.len()];
            b.evaluate_many(&geos, &mut out);
            // The same table looked up in a file's bytes, in place and at an odd address:
            // the same bits, one query and a batch.
            let info = FileInfo {
                grid,
                material: Material {
                    sigma_t: [0.5, 1.0, 2.0],
                    albedo: [0.95, 0.76, 0.475],
                    g: 0.3,
                    eta,
                },
                r_max: 40.0,
                samples: 8,
            };
            let mut file = std::vec![0u8; grid.file_len() + 1];
            write_file(&table, &info, &mut file[1..]).unwrap();
            let (from_file, read) = Baked::from_file(&file[1..]).unwrap();
            assert_eq!(read, info);
            let mut again = std::vec![[f32::NAN; 3]; geos.len()];
            assert_eq!(from_file.evaluate_many(&geos, &mut again), geos.len());
            for ((g, o), a) in geos.iter().zip(&out).zip(&again) {
                assert_eq!(
                    a.map(f32::to_bits),
                    o.map(f32::to_bits),
                    "{grid:?} η {eta}: {g:?}"
                );
                let one = from_file.evaluate(g).map(f32::to_bits);
                assert_eq!(one, o.map(f32::to_bits), "{grid:?} η {eta}: {g:?}");
            }
            let nonzero = out.iter().filter(|o| o[0] > 0.0).count();
            assert!(nonzero > geos.len() / 5, "{grid:?} η {eta}: {nonzero}");
        }
    }

    #[test]
    fn codes_are_logarithms_with_a_floor_and_a_ceiling() {
        for v in [1.0f32, 3.7e-9, 0.5, 1234.5, 6.0e4] {
            let back = decode_log(encode_log(v));
            assert!((back / v - 1.0).abs() < 3.5e-4, "{v}: {back}");
        }
        assert_eq!(encode_log(1.0), 48 * 1024);
        // Zero, negative, NaN and values below 2⁻⁴⁸: code 0; +inf and above 2¹⁶: the largest.
        for v in [0.0f32, -1.0, -0.0, f32::NAN, f32::NEG_INFINITY, 1e-20] {
            assert_eq!(encode_log(v), 0, "{v}");
        }
        for v in [f32::INFINITY, 1e6, 65536.0] {
            assert_eq!(encode_log(v), u16::MAX, "{v}");
        }
        assert!((decode_log(0) / LOG_FLOOR.exp2() - 1.0).abs() < 1e-6);
        // Monotone.
        let codes: std::vec::Vec<u16> = (0..2000)
            .map(|k| encode_log(1e-14 * 1.03f32.powi(k)))
            .collect();
        assert!(codes.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn centres_bake_in_pieces_at_the_cells_centres() {
        let p = prepared(0.9, 0.3, 1.3);
        let opts = Options::default();
        let mut whole = std::vec![0u16; 2 * CENTRE_NODE_LEN];
        assert_eq!(bake_centres(&p, &opts, G, 30.0, 100, &mut whole), 2);
        let mut parts = std::vec![0u16; 2 * CENTRE_NODE_LEN];
        let (a, b) = parts.split_at_mut(CENTRE_NODE_LEN);
        assert_eq!(bake_centres(&p, &opts, G, 30.0, 100, a), 1);
        assert_eq!(bake_centres(&p, &opts, G, 30.0, 101, b), 1);
        assert_eq!(whole, parts);
        assert_eq!(bake_centres(&p, &opts, G, 30.0, ANGLE_CELLS, &mut whole), 0);
        for r in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert_eq!(bake_centres(&p, &opts, G, r, 0, &mut whole), 0);
        }
        // Angle cell 100, distance cell 5, azimuth cell 3: the evaluation half-way along every
        // axis's coordinate.
        let (ii, io, is) = (100 / 56, (100 / 8) % 7, 100 % 8);
        let half = |k: usize, n: usize| (k as f32 + 0.5) / (n - 1) as f32;
        let (ti, to, ts) = (
            half(ii, THETA_I_NODES),
            half(io, THETA_O_NODES),
            half(is, SIDE_NODES),
        );
        let (ci, co) = (1.0 - ti * ti, 1.0 - to * to);
        let axis = RAxis::new(30.0, R_NODES);
        let r = 0.5 * (axis.node(5) + axis.node(6));
        let phi = 0.5 * (phi_node::<L>(3) + phi_node::<L>(4));
        let geo = geometry(ci, co, r, 2.0 * ts.asin(), phi);
        let want = p.evaluate(&geo, &opts).orders_ge2();
        let t = transmissions(ci, co, 1.3) * shape_at(&geo, 1.3, singular_strength(0.3));
        for c in 0..3 {
            let got = decode_log(whole[(5 * PHI_NODES + 3) * 3 + c]) * t;
            assert!((got / want[c] - 1.0).abs() < 1e-3, "{c}: {got} {}", want[c]);
        }
    }

    #[test]
    fn the_fit_keeps_a_consistent_table_and_follows_its_centres() {
        let mut scratch = std::vec![0.0f32; FIT_SCRATCH_LEN];
        let mut table = std::vec![0u16; LEN];
        let centres = std::vec![0u16; CENTRE_LEN];
        assert_eq!(
            fit(&mut table[1..], &centres, &mut scratch),
            Err(BakedError::Length { got: LEN - 1 })
        );
        assert_eq!(
            fit(&mut table, &centres[1..], &mut scratch),
            Err(BakedError::Centres {
                got: CENTRE_LEN - 1,
                want: CENTRE_LEN
            })
        );
        assert_eq!(
            fit(&mut table, &centres, &mut scratch[1..]),
            Err(BakedError::Scratch {
                got: FIT_SCRATCH_LEN - 1,
                want: FIT_SCRATCH_LEN
            })
        );
        // Codes varying along every axis, the repeated azimuth the first.
        for (k, v) in table.iter_mut().enumerate() {
            let (row, at) = (k / ROW_LEN, k % ROW_LEN);
            let ip = (at / 3) % PHI_NODES;
            *v = (30_000 + (row % 977) * 7 + ip * 13 + (k / NODE_LEN) * 3) as u16;
        }
        // Centres that are the cells' own means: the nodes are the least-squares solution.
        let mut x: std::vec::Vec<f32> = table.iter().map(|&q| f32::from(q)).collect();
        repeat_first_azimuth::<L>(&mut x);
        let mut means = std::vec![0.0f32; CENTRE_LEN];
        cell_means::<L>(&x, &mut means);
        let exact: std::vec::Vec<u16> = means.iter().map(|&m| (m + 0.5) as u16).collect();
        let mut fitted = table.clone();
        fit(&mut fitted, &exact, &mut scratch).unwrap();
        let moved = table
            .iter()
            .zip(&fitted)
            .map(|(&a, &b)| a.abs_diff(b))
            .max();
        assert!(moved <= Some(1), "{moved:?}");
        // Centres an octave above: the cells' means move most of the way there, the nodes
        // less, and the repeated azimuths stay their first.
        let high: std::vec::Vec<u16> = exact.iter().map(|&q| q + 1024).collect();
        let mut fitted = table.clone();
        fit(&mut fitted, &high, &mut scratch).unwrap();
        let mut y: std::vec::Vec<f32> = fitted.iter().map(|&q| f32::from(q)).collect();
        repeat_first_azimuth::<L>(&mut y);
        assert_eq!(
            y,
            fitted
                .iter()
                .map(|&q| f32::from(q))
                .collect::<std::vec::Vec<_>>()
        );
        let mut after = std::vec![0.0f32; CENTRE_LEN];
        cell_means::<L>(&y, &mut after);
        let rise: f32 =
            after.iter().zip(&means).map(|(a, b)| a - b).sum::<f32>() / CENTRE_LEN as f32;
        assert!(rise > 400.0 && rise < 1024.0, "{rise}");
        let node_rise = fitted
            .iter()
            .zip(&table)
            .map(|(&a, &b)| f32::from(a) - f32::from(b));
        assert!(node_rise.clone().all(|d| (0.0..=1024.0).contains(&d)));
    }

    #[test]
    fn new_refuses_what_it_cannot_evaluate() {
        let mut table = std::vec![0u16; LEN];
        assert!(Baked::new(&table, 20.0, [1.0; 3], 0.0, 1.3).is_ok());
        assert_eq!(
            Baked::new(&table[1..], 20.0, [1.0; 3], 0.0, 1.3).unwrap_err(),
            BakedError::Length { got: LEN - 1 }
        );
        for r in [0.0, -2.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                Baked::new(&table, r, [1.0; 3], 0.0, 1.3),
                Err(BakedError::RMax(_))
            ));
        }
        for s in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                Baked::new(&table, 20.0, [1.0, s, 1.0], 0.0, 1.3),
                Err(BakedError::SigmaT { channel: 1, .. })
            ));
        }
        for e in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                Baked::new(&table, 20.0, [1.0; 3], 0.0, e),
                Err(BakedError::Eta(_))
            ));
        }
        for g in [-1.0001, 1.0001, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                Baked::new(&table, 20.0, [1.0; 3], g, 1.3),
                Err(BakedError::G(_))
            ));
        }
        for g in [-1.0, 1.0] {
            assert!(Baked::new(&table, 20.0, [1.0; 3], g, 1.3).is_ok());
        }
        // Every code is a value: the largest too.
        table[12345] = u16::MAX;
        assert!(Baked::new(&table, 20.0, [1.0; 3], 0.0, 1.3).is_ok());
        // Every error says what is wrong.
        assert!(std::format!("{}", BakedError::Length { got: 3 }).contains("not 3"));
    }

    #[test]
    fn edges_give_zeros_or_finite_values() {
        let table = std::vec![encode_log(2.0); LEN];
        let b = Baked::new(&table, 20.0, [1.0; 3], 0.0, 1.3).unwrap();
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

    /// The distance axis's map: within 0.008 of log₂, increasing, inverted by its inverse,
    /// and beyond every node for +inf and NaN.
    #[test]
    fn the_distance_axis_is_a_cheap_invertible_logarithm() {
        let mut last = -1.0f32;
        for k in 0..=20_000 {
            let v = 1.0 + 1e-3 * k as f32 * k as f32;
            let u = octave_log2(v);
            assert!((u - v.log2()).abs() < 8e-3, "{v}: {u} against {}", v.log2());
            assert!(u > last || v == 1.0, "not increasing at {v}");
            last = u;
            let back = octave_exp2(u);
            assert!((back - v).abs() <= 4e-6 * v, "{v} → {u} → {back}");
        }
        assert_eq!(octave_log2(1.0), 0.0);
        assert!(octave_log2(f32::INFINITY) >= 128.0 && octave_log2(f32::NAN) >= 128.0);
        let axis = RAxis::new(300.0, R_NODES);
        assert!(axis.at(0.0) == 0.0 && (axis.at(300.0) - (R_NODES - 1) as f32).abs() < 1e-4);
        for k in 0..R_NODES {
            assert!((axis.at(axis.node(k)) - k as f32).abs() < 1e-4, "node {k}");
        }
        assert!(axis.at(f32::INFINITY) > (R_NODES - 1) as f32);
        assert!(axis.at(f32::NAN).is_nan() || axis.at(f32::NAN) > (R_NODES - 1) as f32);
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
        // In mean free paths of the densest channel: the first channel's 16/σtr, four times
        // as many of the third's.
        let p = prepared_with([1.0, 1.0, 4.0], 0.99, 0.5, 1.3);
        assert!((default_r_max(&p) - 4.0 * want).abs() < 4e-3 * want);
    }

    fn file_info() -> FileInfo {
        FileInfo {
            grid: G,
            material: Material {
                sigma_t: [0.5, 0.8, 3.6],
                albedo: [0.99, 0.9, 0.7],
                g: 0.7,
                eta: 1.3,
            },
            r_max: 160.0,
            samples: 8,
        }
    }

    /// Codes that differ everywhere (a multiplicative hash of the index), all 16 bits used.
    fn varied_codes() -> std::vec::Vec<u16> {
        (0..LEN)
            .map(|i| ((i as u32).wrapping_mul(2_654_435_761) >> 16) as u16)
            .collect()
    }

    /// A valid file of `codes` and `info`.
    fn file_of(codes: &[u16], info: &FileInfo) -> std::vec::Vec<u8> {
        let mut bytes = std::vec![0u8; info.grid.file_len()];
        write_file(codes, info, &mut bytes).unwrap();
        bytes
    }

    /// `bytes` with its checksum written again (to reach the checks after it).
    fn resealed(mut bytes: std::vec::Vec<u8>) -> std::vec::Vec<u8> {
        let sum = crate::table::checksum(&bytes);
        bytes[FILE_CHECKSUM_AT..FILE_CHECKSUM_AT + 8].copy_from_slice(&sum.to_le_bytes());
        bytes
    }

    #[test]
    fn a_file_gives_back_its_codes_and_what_it_was_baked_from() {
        let (codes, info) = (varied_codes(), file_info());
        let bytes = file_of(&codes, &info);
        assert_eq!(&bytes[..8], b"TRNBAKED");
        assert_eq!(read_file(&bytes), Ok(info));
        let mut back = std::vec![0u16; LEN];
        assert_eq!(read_codes(&bytes, &mut back), Ok(info));
        assert_eq!(back, codes);
        // Little-endian codes after the header, whatever the target.
        assert_eq!(
            u16::from_le_bytes([bytes[FILE_HEADER_LEN + 2], bytes[FILE_HEADER_LEN + 3]]),
            codes[1]
        );
        // The same bytes from the same inputs, and the edges of the material's domain pass.
        assert_eq!(file_of(&codes, &info), bytes);
        let mut edge = info;
        edge.material.albedo = [0.0, 1.0, 1.0];
        edge.material.g = -1.0;
        assert_eq!(read_file(&file_of(&codes, &edge)), Ok(edge));
    }

    /// Every grid's lengths follow from its nodes, a length names its grid, and the lookup
    /// and the files take the grid from their lengths and headers.
    #[test]
    fn every_grid_has_its_lengths_and_a_length_names_its_grid() {
        assert_eq!(Grid::default(), Grid::ALL[0]);
        assert_eq!(Grid::ALL.map(Grid::name), ["compact", "fine"]);
        // The sizes the docs give: 2025 KiB and 14 610 KiB of codes.
        assert_eq!(Grid::Compact.len() * 2 / 1024, 2025);
        assert_eq!(Grid::Fine.len() * 2 / 1024, 14_610);
        assert_eq!(Grid::of_len(0), None);
        for grid in Grid::ALL {
            let [i, o, s, r, phi] = grid.nodes();
            assert!(r <= MAX_R_NODES);
            assert_eq!(grid.len(), i * o * s * r * 3 * (phi + 1));
            assert_eq!(grid.len(), grid.angle_nodes() * grid.node_len());
            assert_eq!(grid.node_len(), r * grid.row_len());
            assert_eq!(
                grid.centre_len(),
                (i - 1) * (o - 1) * (s - 1) * (r - 1) * phi * 3
            );
            assert_eq!(grid.fit_scratch_len(), 4 * grid.len() + grid.centre_len());
            assert_eq!(grid.file_len(), FILE_HEADER_LEN + 2 * grid.len());
            assert_eq!(Grid::of_len(grid.len()), Some(grid));
            assert_eq!(Grid::of_len(grid.len() - 1), None);
            let table = std::vec![encode_log(1.0); grid.len()];
            let b = Baked::new(&table, 30.0, [1.0; 3], 0.0, 1.3).unwrap();
            assert_eq!(b.grid(), grid);
            assert_eq!(
                Baked::new(&table[1..], 30.0, [1.0; 3], 0.0, 1.3).unwrap_err(),
                BakedError::Length {
                    got: grid.len() - 1
                }
            );
            // A file of the grid: its codes back, and its length is the grid's.
            let info = FileInfo {
                grid,
                ..file_info()
            };
            let codes: std::vec::Vec<u16> = (0..grid.len()).map(|k| (k % 65_521) as u16).collect();
            let bytes = file_of(&codes, &info);
            assert_eq!(bytes.len(), grid.file_len());
            let mut back = std::vec![0u16; grid.len()];
            assert_eq!(read_codes(&bytes, &mut back), Ok(info));
            assert_eq!(back, codes);
            let (b, read) = Baked::from_file(&bytes).unwrap();
            assert_eq!((b.grid(), read), (grid, info));
            // The other grid's codes, buffer or file length: refused with what it got.
            for other in Grid::ALL.into_iter().filter(|&g| g != grid) {
                let mut out = std::vec![0u8; grid.file_len()];
                let mut wrong = std::vec![0u16; other.len()];
                assert_eq!(
                    write_file(&wrong, &info, &mut out),
                    Err(BakedError::Length { got: other.len() })
                );
                assert_eq!(
                    read_codes(&bytes, &mut wrong),
                    Err(BakedError::Length { got: other.len() })
                );
                let mut cut = bytes.clone();
                cut.resize(other.file_len(), 0);
                assert_eq!(
                    read_file(&cut),
                    Err(BakedError::FileLength {
                        got: other.file_len()
                    })
                );
            }
        }
    }

    #[cfg(feature = "alloc")]
    #[test]
    fn an_owned_table_loads_from_a_file() {
        let (codes, info) = (varied_codes(), file_info());
        let bytes = file_of(&codes, &info);
        let (owned, read) = crate::owned::OwnedBaked::from_file(&bytes).unwrap();
        assert_eq!(read, info);
        assert_eq!(
            owned.get().medium(),
            (info.material.sigma_t, info.material.eta)
        );
        assert_eq!(owned.get().r_max(), info.r_max);
        assert_eq!(
            crate::owned::OwnedBaked::from_file(&bytes[..100]).unwrap_err(),
            BakedError::FileLength { got: 100 }
        );
        // The codes are the file's: the same values as the table looked up in its bytes.
        let (in_place, _) = Baked::from_file(&bytes).unwrap();
        let geo = Geometry {
            xi: Vec3::ZERO,
            wi: Vec3::new(0.3, 0.0, -1.0).normalize(),
            xo: Vec3::new(0.4, 0.2, 0.0),
            wo: Vec3::new(0.2, -0.1, 1.0).normalize(),
            n: Vec3::Z,
        };
        assert!(owned.evaluate(&geo)[0] > 0.0);
        assert_eq!(owned.evaluate(&geo), in_place.evaluate(&geo));
        // One code changed: the checksum refuses the file (validated once, still completely).
        let mut damaged = bytes.clone();
        let last = damaged.len() - 1;
        damaged[last] ^= 1;
        assert!(matches!(
            crate::owned::OwnedBaked::from_file(&damaged).unwrap_err(),
            BakedError::Checksum { .. }
        ));
    }

    #[test]
    fn a_file_is_refused_for_every_fault_with_its_reason() {
        let (codes, info) = (varied_codes(), file_info());
        let good = file_of(&codes, &info);
        // Length: empty, short, truncated, one byte too many.
        for n in [0, 7, 11, FILE_HEADER_LEN, FILE_LEN - 1] {
            assert_eq!(
                read_file(&good[..n]),
                Err(BakedError::FileLength { got: n })
            );
        }
        let mut long = good.clone();
        long.push(0);
        assert_eq!(
            read_file(&long),
            Err(BakedError::FileLength { got: FILE_LEN + 1 })
        );
        // Magic and version, before the length.
        let mut b = good.clone();
        b[0] = b'X';
        assert_eq!(read_file(&b), Err(BakedError::Magic));
        assert_eq!(read_file(&[0u8; 64]), Err(BakedError::Magic));
        // Version 1's codes held the values without the shape (stop 33), version 2's with a
        // shape whose singular factor did not grow with g (stop 34), version 3's with one that
        // did not fade below the surface (stop 36): refused, as is any other version.
        for v in [1u32, 2, 3, 5, u32::MAX] {
            let mut b = good.clone();
            b[8..12].copy_from_slice(&v.to_le_bytes());
            assert_eq!(read_file(&b[..100]), Err(BakedError::Version(v)));
        }
        // Another grid or encoding (each field), checked before the checksum.
        for at in [12, 16, 20, 22, 32, 34, 36, 38, 40, 44] {
            let mut b = good.clone();
            b[at] ^= 1;
            assert_eq!(read_file(&b), Err(BakedError::Grid), "field at {at}");
        }
        let mut b = good.clone();
        b[FILE_RESERVED_AT + 3] = 1;
        assert_eq!(read_file(&b), Err(BakedError::Reserved));
        // A flipped bit in a code, in the header's values, in the checksum itself.
        for at in [
            FILE_LEN - 1,
            FILE_HEADER_LEN + LEN,
            50,
            85,
            FILE_CHECKSUM_AT,
        ] {
            let mut b = good.clone();
            b[at] ^= 0x10;
            assert!(
                matches!(read_file(&b), Err(BakedError::Checksum { .. })),
                "byte {at}"
            );
        }
        // Values that a bake cannot have written, with a valid checksum.
        let bad_f32 = |at: usize, v: f32| {
            let mut b = good.clone();
            b[at..at + 4].copy_from_slice(&v.to_le_bytes());
            read_file(&resealed(b))
        };
        assert!(matches!(bad_f32(48, f32::NAN), Err(BakedError::RMax(_))));
        assert!(matches!(bad_f32(48, 0.0), Err(BakedError::RMax(_))));
        assert!(matches!(
            bad_f32(56, -1.0),
            Err(BakedError::SigmaT { channel: 1, .. })
        ));
        assert!(matches!(
            bad_f32(80, f32::INFINITY),
            Err(BakedError::Eta(_))
        ));
        assert_eq!(bad_f32(64, 1.5), Err(BakedError::Material));
        assert_eq!(bad_f32(72, f32::NAN), Err(BakedError::Material));
        assert_eq!(bad_f32(76, 1.01), Err(BakedError::Material));
        // read_codes: the file's faults first, then the buffer's length.
        let mut out = std::vec![0u16; LEN - 1];
        assert_eq!(
            read_codes(&good, &mut out),
            Err(BakedError::Length { got: LEN - 1 })
        );
        assert_eq!(read_codes(&good[1..], &mut out), Err(BakedError::Magic));
        assert_eq!(
            Baked::from_file(&good[..FILE_LEN - 2]).unwrap_err(),
            BakedError::FileLength { got: FILE_LEN - 2 }
        );
        assert!(Baked::from_file(&good).is_ok());
        // write_file refuses what read_file would.
        let mut out = std::vec![0u8; FILE_LEN];
        assert_eq!(
            write_file(&codes[1..], &info, &mut out),
            Err(BakedError::Length { got: LEN - 1 })
        );
        assert_eq!(
            write_file(&codes, &info, &mut out[1..]),
            Err(BakedError::FileLength { got: FILE_LEN - 1 })
        );
        let mut bad = info;
        bad.material.g = f32::NAN;
        assert_eq!(
            write_file(&codes, &bad, &mut out),
            Err(BakedError::Material)
        );
        let mut bad = info;
        bad.r_max = f32::INFINITY;
        assert!(matches!(
            write_file(&codes, &bad, &mut out),
            Err(BakedError::RMax(_))
        ));
        // Every error says what is wrong.
        for (e, says) in [
            (BakedError::Magic, "TRNBAKED"),
            (BakedError::Version(7), "version 7"),
            (BakedError::Grid, "bake it again"),
            (BakedError::FileLength { got: 5 }, "not 5"),
        ] {
            assert!(std::format!("{e}").contains(says), "{e}");
        }
    }
}
