//! Exit profiles of orders ≥ 3: the table the default multiple-scattering term reads
//! (`tables/profiles.tbl`, kind 3 of `tables/FORMAT.md`, baked by `baker bake-profiles` from the
//! simulator's physics), and its lookup.
//!
//! Axes `(g, s = √(1 − α), η, θi in degrees, r in mean free paths)`; per node ten channels:
//! `ln E − 3 ln α` — `E` the exit flux per unit area of orders ≥ 3 at distance `r` from the
//! entry point, per unit power *entering* the medium (the entry Fresnel transmission is divided
//! out), 1/mfp², the node values chosen so that the interpolant carries each radial cell's
//! energy (`α³` divided out: orders ≥ 3 scale like it at low albedo); `b₁ … b₅` — `⟨cos kθs⟩` of that energy over
//! the azimuth `θs` from the beam's horizontal direction, so the azimuthal density is
//! `(1 + 2 Σ b_k cos kθs)/2π`; `⟨μo⟩, ⟨μo²⟩` — moments of the cosine of the exit direction
//! outside; `⟨u_r⟩, ⟨u_x⟩` — moments of its horizontal part `h` (`|h| = sin θo`) along the
//! direction away from the entry point and along the beam's horizontal direction (the light
//! leaving orders ≥ 3 is tilted away from the entry point). Ten channels in all (table format
//! version 3).
//!
//! Lookup, with fractions linear in each axis's own value (not in the node map's coordinate):
//! `ln E` is interpolated linearly over `s` and `r` (it is close to linear in both in the far
//! field, where `E` decays like `e^{−σtr r}` with `σtr ∝ s`), then `E` itself linearly over `g`,
//! `η` and `θi` (an average of fluxes, not of their logarithms, which would be biased low);
//! the moments are averaged with the flux as weight. Outside the `g`, `s`, `η`, `θi` axes the
//! edge is used and the lookup is flagged not validated. Beyond the last `r` node `ln E`
//! continues along the slope of the last cell (never rising) and the moments hold their edge
//! values.
//!
//! This module never panics and never allocates.

use crate::math;
use crate::table::{Axis, Kind, Table, TableError};

/// Channels per node.
pub const CHANNELS: usize = 10;
/// Azimuthal harmonics per node.
pub const HARMONICS: usize = 5;

/// A validated profile table.
#[derive(Clone, Copy, Debug)]
pub struct ProfileTable<'a> {
    table: Table<'a>,
}

/// The `(g, α, η)` of one material channel located in a [`ProfileTable`]: the eight corners
/// of its cell and their weights, computed once when a material is prepared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelProfile {
    /// Flat `(g, s, η)` node of each corner (bit 0: upper `g`, bit 1: upper `s`, bit 2: upper
    /// `η`), before the `θi` and `r` axes.
    corner: [u32; 8],
    /// Weight of each `(g, η)` pair (index: upper `g` + 2 × upper `η`).
    pair: [f32; 4],
    /// Fraction between the two `s` nodes.
    s_frac: f32,
    /// `3 ln α` of the channel, added back to the stored `ln E − 3 ln α`.
    ln_albedo3: f32,
    /// `(g, α, η)` inside the table's axes.
    pub validated: bool,
}

impl ChannelProfile {
    /// A profile that is zero everywhere (no table).
    pub const ZERO: Self = Self {
        corner: [0; 8],
        pair: [0.0; 4],
        s_frac: 0.0,
        ln_albedo3: f32::NEG_INFINITY,
        validated: false,
    };
}

/// The interpolated profile at one `(θi, r)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExitProfile {
    /// Exit flux per unit area of orders ≥ 3 averaged over the azimuth, per unit power entering,
    /// 1/mfp²; finite, `≥ 0`.
    pub flux: f32,
    /// `⟨cos kθs⟩`, `k = 1 … 5`.
    pub b: [f32; HARMONICS],
    /// `⟨μo⟩`, `⟨μo²⟩` of the exit direction outside.
    pub mu: [f32; 2],
    /// `⟨u_r⟩`, `⟨u_x⟩`: the mean of the exit direction's horizontal part along `r̂` (away from
    /// the entry point) and along `x̂` (the beam's horizontal direction), over the annulus.
    pub horizontal: [f32; 2],
}

impl ExitProfile {
    /// No light.
    pub const ZERO: Self = Self {
        flux: 0.0,
        b: [0.0; HARMONICS],
        mu: [0.0; 2],
        horizontal: [0.0; 2],
    };

    /// `(a, c)` of the mean horizontal exit vector `a r̂ + c x̂` at a point of the annulus,
    /// assumed the same all round it and solved from the annulus means
    /// `⟨u_r⟩ = a + c b₁`, `⟨u_x⟩ = a b₁ + c` (`r̂ · x̂ = cos θs`, whose mean is `b₁`). Where
    /// `1 − b₁² < 0.1` (nearly every exit on one side) the system is ill-conditioned and the
    /// tilt is taken as radial, `(⟨u_r⟩, 0)`. Finite for finite moments.
    #[inline]
    pub fn tilt(&self) -> (f32, f32) {
        let [u_r, u_x] = self.horizontal;
        let b1 = self.b[0];
        let det = 1.0 - b1 * b1;
        if det < 0.1 {
            return (u_r, 0.0);
        }
        ((u_r - b1 * u_x) / det, (u_x - b1 * u_r) / det)
    }

    /// The azimuthal factor `max(0, 1 + 2 Σ b_k cos kθs)` (mean 1 over the circle) at
    /// `cos θs` (clamped to `[−1, 1]`, NaN → 1).
    #[inline]
    pub fn azimuth(&self, cos_theta_s: f32) -> f32 {
        let c1 = if cos_theta_s.is_nan() {
            1.0
        } else {
            math::clamp(cos_theta_s, -1.0, 1.0)
        };
        // cos kθ by the Chebyshev recurrence.
        let (mut prev, mut cur, mut sum) = (1.0, c1, 0.0);
        for b in self.b {
            sum += b * cur;
            (prev, cur) = (cur, 2.0 * c1 * cur - prev);
        }
        (1.0 + 2.0 * sum).max(0.0)
    }
}

const fn check_shape(t: &Table<'_>) -> Result<(), TableError> {
    let h = t.header();
    if let Err(e) = h.expect(Kind::Profile, 5, CHANNELS as u8) {
        return Err(e);
    }
    let a = &h.axes;
    if !(a[0].lo > -1.0 && a[0].hi < 1.0) {
        return Err(TableError::BadAxis(0));
    }
    if !(a[1].lo >= 0.0 && a[1].hi < 1.0) {
        return Err(TableError::BadAxis(1));
    }
    if a[2].lo <= 0.0 {
        return Err(TableError::BadAxis(2));
    }
    if !(a[3].lo >= 0.0 && a[3].hi < 90.0) {
        return Err(TableError::BadAxis(3));
    }
    if a[4].lo != 0.0 || a[4].count < 2 {
        return Err(TableError::BadAxis(4));
    }
    Ok(())
}

/// `(i, f)`: the cell of `x` on `a` and the fraction linear in `x` within it; clamped at the
/// edges (NaN → the first node).
fn locate_linear(a: &Axis, x: f32) -> (usize, f32) {
    let (i, _) = a.locate(x);
    if a.count < 2 {
        return (0, 0.0);
    }
    let (x0, x1) = (a.node(i as u32), a.node(i as u32 + 1));
    let f = if x.is_nan() || x1 <= x0 {
        0.0
    } else {
        math::clamp((x - x0) / (x1 - x0), 0.0, 1.0)
    };
    (i, f)
}

crate::table::typed_table!(
    ProfileTable,
    check_shape,
    "five axes `(g ∈ (−1, 1), s ∈ [0, 1), η > 0, θi ∈ [0°, 90°), r from 0)`, ten channels."
);

impl<'a> ProfileTable<'a> {
    /// Locates one material channel: `g`, `α` (as `s = √(1 − α)`), `η`. Outside the axes the
    /// edge is used and `validated` is `false`; NaN inputs use the first node, not validated;
    /// `α = 0` gives zero flux. Never panics.
    pub fn prepare(&self, g: f32, albedo: f32, eta: f32) -> ChannelProfile {
        let h = self.table.header();
        let a = if albedo.is_nan() {
            0.0
        } else {
            math::clamp(albedo, 0.0, 1.0)
        };
        let s = math::sqrt_clamped(1.0 - a);
        let coords = [g, s, eta];
        let mut validated = !albedo.is_nan();
        let mut loc = [(0usize, 0.0f32); 3];
        for (k, (&x, l)) in coords.iter().zip(loc.iter_mut()).enumerate() {
            let ax = &h.axes[k];
            validated &= x >= ax.lo && x <= ax.hi;
            *l = locate_linear(ax, x);
        }
        let counts = [h.axes[1].count, h.axes[2].count, h.axes[3].count];
        let mut corner = [0u32; 8];
        for (c, out) in corner.iter_mut().enumerate() {
            let mut idx = [0u32; 3];
            for k in 0..3 {
                let hi = c >> k & 1 == 1;
                idx[k] = loc[k].0 as u32 + u32::from(h.axes[k].count > 1 && hi);
            }
            *out = ((idx[0] * counts[0] + idx[1]) * counts[1] + idx[2]) * counts[2];
        }
        let (fg, fe) = (loc[0].1, loc[2].1);
        ChannelProfile {
            corner,
            pair: [
                (1.0 - fg) * (1.0 - fe),
                fg * (1.0 - fe),
                (1.0 - fg) * fe,
                fg * fe,
            ],
            s_frac: loc[1].1,
            ln_albedo3: if a > 0.0 {
                3.0 * math::ln(a)
            } else {
                f32::NEG_INFINITY
            },
            validated,
        }
    }

    /// The stored channels at `(g, η)` pair `p` of `ch`, interpolated linearly over its two
    /// `s` nodes, at `θi` node `it` and `r` node `ir`.
    #[inline]
    fn pair_at(&self, ch: &ChannelProfile, p: usize, it: usize, ir: usize) -> [f32; CHANNELS] {
        self.pair_run(ch, p, it, ir)
    }

    /// `(pair_at(…, ir), pair_at(…, ir + 1))`, bit for bit: the two `r` nodes are adjacent in
    /// the payload, so each corner is one run of both.
    #[inline]
    fn pair_rows(
        &self,
        ch: &ChannelProfile,
        p: usize,
        it: usize,
        ir: usize,
    ) -> ([f32; CHANNELS], [f32; CHANNELS]) {
        let both: [f32; 2 * CHANNELS] = self.pair_run(ch, p, it, ir);
        (
            core::array::from_fn(|c| both[c]),
            core::array::from_fn(|c| both[CHANNELS + c]),
        )
    }

    /// The `N` stored values from `r` node `ir` on (`N / CHANNELS` consecutive nodes) at pair
    /// `p`, `θi` node `it`, interpolated linearly over the pair's two `s` nodes.
    #[inline]
    fn pair_run<const N: usize>(
        &self,
        ch: &ChannelProfile,
        p: usize,
        it: usize,
        ir: usize,
    ) -> [f32; N] {
        let nr = self.table.header().axes[4].count as usize;
        let mut v = [0.0f32; N];
        // Corners of pair p: bit 1 (upper s) off and on.
        let lo = (p & 1) | (p & 2) << 1;
        for (corner, w) in [(lo, 1.0 - ch.s_frac), (lo | 2, ch.s_frac)] {
            if w == 0.0 {
                continue;
            }
            // `corner < 8` always; the mask lets the compiler see it (no bounds check).
            let node = (ch.corner[corner & 7] as usize + it) * nr + ir;
            let stored: [f32; N] = self.table.stored_run(node * CHANNELS);
            for (a, x) in v.iter_mut().zip(stored) {
                *a += w * x;
            }
        }
        v
    }

    /// The stored channels of `ch` at `θi` node `it` and `r` node `ir`, interpolated over
    /// its `(g, s, η)` corners as the lookup does (`ln E` over `s`, then the flux over `g`, `η`),
    /// with `ln E` returned as the logarithm of that flux (still without `α³`); zeros beyond the
    /// axes. What a single-node table cut from this one stores (`baker bake-scene`). Never
    /// panics.
    pub fn node_values(&self, ch: &ChannelProfile, it: u32, ir: u32) -> [f32; CHANNELS] {
        let a = &self.table.header().axes;
        if it >= a[3].count || ir >= a[4].count {
            return [0.0; CHANNELS];
        }
        let mut acc = Mix::default();
        for p in 0..4 {
            if ch.pair[p] > 0.0 {
                let v = self.pair_at(ch, p, it as usize, ir as usize);
                acc.add(ch.pair[p], math::exp(v[0]), &v);
            }
        }
        let (flux, m) = acc.finish();
        let ln = if flux > 0.0 { math::ln(flux) } else { -60.0 };
        let mut out = [ln; CHANNELS];
        out[1..].copy_from_slice(&m);
        out
    }

    /// The profile of `ch` at incidence `theta_i_deg` (degrees from the normal, clamped to the
    /// axis; NaN → 0°) and distance `r` from the entry point in mean free paths (`|r|` is
    /// used; NaN or infinite → zero flux). Never panics.
    pub fn at(&self, ch: &ChannelProfile, theta_i_deg: f32, r: f32) -> ExitProfile {
        let h = self.table.header();
        let r = r.abs();
        if !r.is_finite() || ch.ln_albedo3 == f32::NEG_INFINITY {
            return ExitProfile::ZERO;
        }
        let theta = if theta_i_deg.is_nan() {
            0.0
        } else {
            theta_i_deg
        };
        let (it, ft) = h.axes[3].locate(theta);
        let step_t = usize::from(h.axes[3].count > 1);
        let ra = &h.axes[4];
        let last = ra.count as usize - 1;
        let r_last = ra.node(last as u32);
        let (ir, fr) = locate_linear(ra, r.min(r_last));
        let beyond = r > r_last;
        let dr = r_last - ra.node(last as u32 - 1);
        let mut acc = Mix::default();
        for p in 0..4 {
            for (t, wt) in [(it, 1.0 - ft), (it + step_t, ft)] {
                let w = ch.pair[p] * wt;
                if w == 0.0 {
                    continue;
                }
                let v = if beyond {
                    // The last cell's slope of ln E, moments held.
                    let (prev, mut v) = self.pair_rows(ch, p, t, last - 1);
                    let slope = if dr > 0.0 {
                        ((v[0] - prev[0]) / dr).min(0.0)
                    } else {
                        0.0
                    };
                    v[0] += slope * (r - r_last);
                    v
                } else {
                    let (a, b) = self.pair_rows(ch, p, t, ir);
                    core::array::from_fn(|c| a[c] + fr * (b[c] - a[c]))
                };
                acc.add(w, math::exp_fast(v[0] + ch.ln_albedo3), &v);
            }
        }
        let (flux, m) = acc.finish();
        ExitProfile {
            flux: if flux.is_finite() { flux } else { 0.0 },
            b: core::array::from_fn(|k| m[k]),
            mu: [m[HARMONICS], m[HARMONICS + 1]],
            horizontal: [m[HARMONICS + 2], m[HARMONICS + 3]],
        }
    }
}

/// Fluxes averaged with weights, and their moments averaged with the flux as weight.
#[derive(Default)]
struct Mix {
    flux: f32,
    moments: [f32; CHANNELS - 1],
    weights: f32,
    plain: [f32; CHANNELS - 1],
}

impl Mix {
    #[inline]
    fn add(&mut self, w: f32, flux: f32, v: &[f32; CHANNELS]) {
        let wf = w * flux;
        self.flux += wf;
        self.weights += w;
        for k in 0..CHANNELS - 1 {
            self.moments[k] += wf * v[k + 1];
            self.plain[k] += w * v[k + 1];
        }
    }

    /// `(flux, moments in channel order)`; where every flux is zero the moments are plain
    /// averages.
    fn finish(&self) -> (f32, [f32; CHANNELS - 1]) {
        let m: [f32; CHANNELS - 1] = if self.flux > 0.0 {
            core::array::from_fn(|k| self.moments[k] / self.flux)
        } else if self.weights > 0.0 {
            core::array::from_fn(|k| self.plain[k] / self.weights)
        } else {
            [0.0; CHANNELS - 1]
        };
        (self.flux, m)
    }
}

#[cfg(feature = "default-tables")]
static DEFAULT_BYTES: &[u8] =
    include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/profiles.tbl"));

/// The embedded default profiles, `tables/profiles.tbl`; header and shape checked when the
/// kernel compiles, checksum and payload by the test suite.
#[cfg(feature = "default-tables")]
const DEFAULT: ProfileTable<'static> = match ProfileTable::try_from_trusted_bytes(DEFAULT_BYTES) {
    Ok(t) => t,
    Err(_) => panic!("tables/profiles.tbl has an invalid header: rerun `baker bake-profiles`"),
};

/// The embedded default profile table (`tables/profiles.tbl`; its provenance says how it was
/// made). Free: no parsing at run time.
#[cfg(feature = "default-tables")]
pub fn default_profiles() -> ProfileTable<'static> {
    DEFAULT
}
