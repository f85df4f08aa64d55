//! Lookup of the second-collision density tables (NOTES §4–§5 of the design notes).
//!
//! Frame: cylindrical `(ρ, z)` around the refracted incident ray `R`, which starts at the entry
//! point and runs along `+z` (`z` is the distance along `R`, negative behind the entry point;
//! `ρ ≥ 0` is the distance from `R`). Infinite medium, lengths in mean free paths, before albedo:
//! a unit-power beam travelling along `R` has its first collision at `t ~ e^{−t}` and scatters
//! by Henyey–Greenstein `g`; the table holds, for that `g`,
//! - `d₂(ρ, z)`: density of second collisions per unit `ρ` and unit `z` (azimuth integrated),
//!   `∫₀^∞∫ d₂ dz dρ = 1`. The density per unit volume is `d₂ / (2πρ)`, which diverges like
//!   `1/ρ` at the axis while `d₂` stays finite, which is why `d₂` is stored.
//! - `m = (m_ρ, m_z)`: the mean propagation direction *after* the second scatter, on the unit
//!   vectors `ρ̂` (away from `R`) and `ẑ` (along `R`). For Henyey–Greenstein it is `g` times the
//!   mean arrival direction. The lobe leaving the point is modelled as HG with direction
//!   `m/|m|` and anisotropy `g_P = |m|` (the paper's eq. 3: matched mean cosine).
//!
//! Interpolation: bilinear in the table's own node coordinates within a `g` slice, linear in `g`
//! between the two neighbouring slices (a table with one `g` node uses it for every `g`). `d₂` is
//! stored as `d₂ · e^{√(ρ² + z²)}` ([`Encoding::ExpRadial`]): what is interpolated is that
//! slowly varying part, and the exponential is applied exactly at the query point. Beyond the
//! table's `ρ` or `z` range the stored part and `m` are held at their edge values while the
//! exponential keeps decaying: continuous, non-negative, `e^{−distance}` decay, no garbage.
//!
//! This module never panics and never allocates.

use crate::math;
use crate::phase::G_MAX;
use crate::table::{Encoding, Kind, Locator, Table, TableError};

/// The density and lobe at one point (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondScatter {
    /// `d₂`: second collisions per unit `ρ` and `z`, `≥ 0`, finite.
    pub d2: f32,
    /// Mean direction after the second scatter `(m_ρ, m_z)`, `|m| < 1`.
    pub lobe: [f32; 2],
    /// HG anisotropy of the lobe, `|m|` (clamped below 1).
    pub g_p: f32,
    /// Unit mean arrival direction `(ρ̂, ẑ)` components, interpolated between the `g` slices as
    /// `m/g` of each (so it stays defined where the interpolated `m` vanishes, between slices of
    /// opposite sign); `[0, 0]` where unknown (a slice at `g = 0` has no direction).
    pub arrival: [f32; 2],
}

impl SecondScatter {
    /// No collisions here.
    pub const ZERO: Self = Self {
        d2: 0.0,
        lobe: [0.0, 0.0],
        g_p: 0.0,
        arrival: [0.0, 0.0],
    };

    /// Density per unit volume `d₂ / (2πρ)` at distance `rho` from the axis; `ρ` below `1e−20`
    /// is taken as `1e−20` so the result stays finite (it diverges like `1/ρ`). NaN `rho` gives 0.
    pub fn per_volume(&self, rho: f32) -> f32 {
        let rho = math::clamp(rho.abs(), 1.0e-20, f32::MAX);
        if rho.is_nan() {
            return 0.0;
        }
        self.d2 / (core::f32::consts::TAU * rho)
    }
}

/// A validated density table (one or several `g` slices).
#[derive(Clone, Copy, Debug)]
pub struct DensityTable<'a> {
    table: Table<'a>,
}

const fn check_shape(table: &Table<'_>) -> Result<(), TableError> {
    let h = table.header();
    if let Err(e) = h.expect(Kind::Density, 3, 3) {
        return Err(e);
    }
    let g = &h.axes[0];
    if !(g.lo > -1.0 && g.hi < 1.0) {
        return Err(TableError::BadAxis(0));
    }
    if h.axes[1].lo < 0.0 || h.axes[1].count < 2 {
        return Err(TableError::BadAxis(1));
    }
    if h.axes[2].count < 2 {
        return Err(TableError::BadAxis(2));
    }
    if !matches!(h.channels[1].encoding, Encoding::Linear)
        || !matches!(h.channels[2].encoding, Encoding::Linear)
    {
        return Err(TableError::BadChannel(1));
    }
    Ok(())
}

crate::table::typed_table!(
    DensityTable,
    check_shape,
    "axes `(g, ρ, z)` with `−1 < g < 1`, `ρ ≥ 0`, at least two `ρ` and `z` nodes; channels `(d₂, m_ρ, m_z)` with linear lobe channels."
);

impl<'a> DensityTable<'a> {
    /// `(lowest, highest)` `g` of the slices.
    pub fn g_range(&self) -> (f32, f32) {
        let a = &self.table.header().axes[0];
        (a.lo, a.hi)
    }

    /// Prepares the lookup for one `g`: the two slices and their weight. `g` outside the table's
    /// range uses the nearest slice (the caller can compare with [`DensityTable::g_range`]);
    /// NaN uses the first slice. Never panics.
    pub fn slice(&self, g: f32) -> DensitySlice<'a> {
        let h = self.table.header();
        let (i, w) = h.axes[0].locate(g);
        let per_slice = (h.axes[1].count * h.axes[2].count) as usize;
        let hi = if h.axes[0].count > 1 { i + 1 } else { i };
        // 1/g of each slice for the arrival direction; a slice at |g| < 1e−3 has none.
        let inv_g = [i, hi].map(|k| {
            let g = h.axes[0].node(k as u32);
            if g.abs() >= 1e-3 { 1.0 / g } else { 0.0 }
        });
        DensitySlice {
            table: *self,
            rho: h.axes[1].locator(),
            z: h.axes[2].locator(),
            base: [i * per_slice, hi * per_slice],
            weight: w,
            inv_g,
        }
    }

    /// `slice(g).at(rho, z)`.
    pub fn density(&self, g: f32, rho: f32, z: f32) -> SecondScatter {
        self.slice(g).at(rho, z)
    }
}

/// A density table prepared for one `g` (see [`DensityTable::slice`]); holds its own copy of
/// the table view, so it borrows only the bytes.
#[derive(Clone, Copy, Debug)]
pub struct DensitySlice<'a> {
    table: DensityTable<'a>,
    rho: Locator,
    z: Locator,
    base: [usize; 2],
    weight: f32,
    inv_g: [f32; 2],
}

impl<'a> DensitySlice<'a> {
    /// The same slice over other bytes holding the same table ([`crate::table::Table`]'s
    /// `rebound`).
    pub(crate) fn rebound<'b>(&self, bytes: &'b [u8]) -> DensitySlice<'b> {
        DensitySlice {
            table: self.table.rebound(bytes),
            rho: self.rho,
            z: self.z,
            base: self.base,
            weight: self.weight,
            inv_g: self.inv_g,
        }
    }

    /// The bytes of the table it reads.
    pub(crate) fn bytes(&self) -> &'a [u8] {
        self.table.table().bytes()
    }

    /// The density and lobe at `(ρ, z)` (module docs for the frame and the interpolation).
    /// Domain: all `f32`. `ρ` is a distance, so `−ρ` reads as `ρ`; outside the table the decay
    /// described in the module docs applies; `±inf` gives [`SecondScatter::ZERO`] density with
    /// the edge lobe; NaN in either coordinate gives [`SecondScatter::ZERO`]. The result is
    /// always finite with `d₂ ≥ 0` and `|m| < 1`. Never panics.
    pub fn at(&self, rho: f32, z: f32) -> SecondScatter {
        self.at_attenuated(rho, z, 0.0)
    }

    /// [`DensitySlice::at`] with `d₂` multiplied by `e^{−s}` inside the same exponential
    /// (`s ≥ 0` finite; the line integral of the BSSRDF needs exactly this product).
    #[inline]
    pub(crate) fn at_attenuated(&self, rho: f32, z: f32, s: f32) -> SecondScatter {
        if rho.is_nan() || z.is_nan() {
            return SecondScatter::ZERO;
        }
        let rho = rho.abs();
        let t = &self.table.table;
        let h = t.header();
        let (i, wr) = self.rho.locate(rho);
        let (j, wz) = self.z.locate(z);
        let nz = h.axes[2].count as usize;
        // The two `z` corners of a `ρ` row are adjacent in the payload: one run of six values
        // (three channels each) per row and slice, in the accumulation order of the corners
        // (i, j), (i, j + 1), (i + 1, j), (i + 1, j + 1).
        let rows = [(i * nz + j, 1.0 - wr), ((i + 1) * nz + j, wr)];
        let mut acc = [0.0f32; 3];
        let mut arr = [0.0f32; 2];
        for ((base, inv_g), ws) in self
            .base
            .iter()
            .zip(self.inv_g)
            .zip([1.0 - self.weight, self.weight])
        {
            if ws == 0.0 {
                continue;
            }
            for &(node, w_row) in &rows {
                let run: [f32; 6] = t.stored_run((base + node) * 3);
                for (v, wc) in run.chunks_exact(3).zip([w_row * (1.0 - wz), w_row * wz]) {
                    let w = ws * wc;
                    if w == 0.0 {
                        continue;
                    }
                    for (a, &x) in acc.iter_mut().zip(v) {
                        *a += w * x;
                    }
                    let wg = w * inv_g;
                    arr[0] += wg * v[1];
                    arr[1] += wg * v[2];
                }
            }
        }
        let ch = &h.channels;
        let mut d2 = (acc[0] * ch[0].scale).max(0.0);
        let r = if ch[0].encoding == Encoding::ExpRadial {
            // Overflowing ρ² + z² gives inf and e^{−inf} = 0, as it should.
            math::sqrt(rho * rho + z * z)
        } else {
            0.0
        };
        if r + s != 0.0 {
            d2 *= math::exp_fast(-(r + s));
        }
        // m = (acc₁ s₁, acc₂ s₂), formed through the larger scale so that a table with huge
        // scales cannot overflow into inf·0 = NaN (found by fuzzing): |u| is finite because
        // stored values are finite f16 and the weights sum to 1.
        let smax = ch[1].scale.max(ch[2].scale);
        let u = [acc[1] * (ch[1].scale / smax), acc[2] * (ch[2].scale / smax)];
        let ulen = math::sqrt(u[0] * u[0] + u[1] * u[1]);
        let len = ulen * smax;
        let (lobe, g_p) = if !(ulen > 0.0 && ulen.is_finite()) {
            ([0.0, 0.0], 0.0)
        } else if len > G_MAX {
            // Not a physical lobe (|m| ≤ 1 always); keep its direction at the largest g.
            let k = G_MAX / ulen;
            ([u[0] * k, u[1] * k], G_MAX)
        } else {
            ([u[0] * smax, u[1] * smax], len)
        };
        // The arrival direction's scale does not matter: normalise through the same bounded
        // factors as u (no overflow whatever the table's scales).
        let a = [arr[0] * (ch[1].scale / smax), arr[1] * (ch[2].scale / smax)];
        let alen = math::sqrt(a[0] * a[0] + a[1] * a[1]);
        let arrival = if alen > 0.0 && alen.is_finite() {
            [a[0] / alen, a[1] / alen]
        } else {
            [0.0, 0.0]
        };
        SecondScatter {
            d2: if d2.is_finite() { d2 } else { 0.0 },
            lobe,
            g_p,
            arrival,
        }
    }
}

#[cfg(feature = "default-tables")]
static DEFAULT_BYTES: &[u8] =
    include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/density.tbl"));

/// The embedded default set, `tables/density.tbl`; its header and shape are checked when the
/// kernel compiles (a bad header is a compile error), its checksum and payload by the test suite.
#[cfg(feature = "default-tables")]
const DEFAULT: DensityTable<'static> = match DensityTable::try_from_trusted_bytes(DEFAULT_BYTES) {
    Ok(t) => t,
    Err(_) => panic!("tables/density.tbl has an invalid header: rerun `baker bake-density`"),
};

/// The embedded default density tables (`tables/density.tbl`: 36 `g` slices from −0.9 to 0.95;
/// the provenance text in the table says how it was made). Free: no parsing at run time.
#[cfg(feature = "default-tables")]
pub fn default_density() -> DensityTable<'static> {
    DEFAULT
}
