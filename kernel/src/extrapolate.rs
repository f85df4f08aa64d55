//! From double to multiple scattering: the paper's C¹ extension of an affine fit, and the table
//! of its coefficients over `(g, α, η)`.
//!
//! `f(x; a, b, p) = a x + b` for `x > x₀`, `(b/(1−p)) (x/x₀)^p` for `0 < x ≤ x₀`, `0` for
//! `x ≤ 0`, with `x₀ = p b / (a (1 − p))`: null at the origin, C¹ at `x₀`, increasing, and
//! non-negative. `x` and `f` are radiances in reduced units — 1/(mfp²·sr) per unit incident
//! power, the units of `baker simulate` — so a renderer with a physical `σt` passes
//! `x / σt²` and multiplies the result by `σt²`. Which multiple scattering `f` predicts (orders
//! ≥ 2 or ≥ 3) is fixed by the table that supplies the coefficients (see its provenance).
//!
//! This module never panics and never allocates.

use crate::math;
use crate::table::{Kind, Table, TableError};

/// Smallest exponent `p` used: below it `f` approaches a step at the origin.
pub const P_MIN: f32 = 1.0e-3;
/// Largest exponent `p` used: above it `x₀` leaves the range of `f32`.
pub const P_MAX: f32 = 1.0 - 1.0e-6;

/// The extrapolation prepared for one set of coefficients (sanitised once, evaluated often).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extrapolation {
    a: f32,
    b: f32,
    p: f32,
    /// `x₀`, possibly `+inf` when it exceeds `f32`.
    x0: f32,
    /// `ln(b / (1 − p))`.
    ln_scale: f32,
    /// `ln(1/x₀) = ln a + ln(1 − p) − ln p − ln b`, formed from logarithms so that neither
    /// `x₀` overflowing nor `x/x₀` underflowing (subnormal `x`) loses the power branch.
    ln_inv_x0: f32,
    kind: Fallback,
}

/// Which branch of the sanitising rules applies (see [`Extrapolation::new`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// `a > 0`, `b > 0`: the paper's `f`.
    None,
    /// `b ≤ 0`: `f(x) = a x` (the limit `b → 0⁺`, where `x₀ → 0`).
    Linear,
    /// `a ≤ 0` or a non-finite coefficient: no usable correlation, `f ≡ 0`.
    Zero,
}

impl Extrapolation {
    /// Prepares `f(·; a, b, p)`. Domain: all `f32`; the rules, in order:
    /// - any of `a`, `b`, `p` non-finite, or `a ≤ 0` → `f ≡ 0` ([`Fallback::Zero`]);
    /// - `b ≤ 0` → `f(x) = a·max(x, 0)` ([`Fallback::Linear`]);
    /// - otherwise `p` is clamped to `[P_MIN, P_MAX]` and `f` is the paper's function.
    ///
    /// Never panics.
    pub fn new(a: f32, b: f32, p: f32) -> Self {
        let zero = Self {
            a: 0.0,
            b: 0.0,
            p: 0.5,
            x0: 0.0,
            ln_scale: 0.0,
            ln_inv_x0: 0.0,
            kind: Fallback::Zero,
        };
        if !(a.is_finite() && b.is_finite() && p.is_finite()) || a <= 0.0 {
            return zero;
        }
        if b <= 0.0 {
            return Self {
                a,
                b: 0.0,
                kind: Fallback::Linear,
                ..zero
            };
        }
        let p = math::clamp(p, P_MIN, P_MAX);
        let q = 1.0 - p;
        Self {
            a,
            b,
            p,
            // a (1−p) can underflow to 0: x₀ = +inf then, and every finite x uses the power
            // branch through ln_inv_x0, which stays finite.
            x0: p * b / (a * q),
            ln_scale: math::ln(b) - math::ln(q),
            ln_inv_x0: math::ln(a) + math::ln(q) - math::ln(p) - math::ln(b),
            kind: Fallback::None,
        }
    }

    /// Which sanitising rule applied.
    pub fn fallback(&self) -> Fallback {
        self.kind
    }

    /// `(a, b, p)` after sanitising.
    pub fn coefficients(&self) -> (f32, f32, f32) {
        (self.a, self.b, self.p)
    }

    /// `x₀`, where the power law meets the affine part (`+inf` if beyond `f32`, 0 for the
    /// fallbacks).
    pub fn x0(&self) -> f32 {
        self.x0
    }

    /// `f(x)`. Domain: all `f32`; `x ≤ 0` and NaN give `0`; the result is finite and
    /// non-negative for every finite `x` (clamped to `f32::MAX`), `+inf` only for `x = +inf`
    /// with `a > 0`. Increasing in `x`; continuous and C¹ in `x` away from the origin. Never
    /// panics.
    #[inline]
    pub fn eval(&self, x: f32) -> f32 {
        if x.is_nan() || x <= 0.0 {
            return 0.0;
        }
        let y = match self.kind {
            Fallback::Zero => 0.0,
            Fallback::Linear => self.a * x,
            Fallback::None => {
                if x > self.x0 {
                    self.a * x + self.b
                } else {
                    // (b/(1−p)) (x/x₀)^p as one exponential of logarithms: no intermediate
                    // overflows or underflows, also for subnormal x or results.
                    math::exp(self.ln_scale + self.p * (math::ln(x) + self.ln_inv_x0))
                }
            }
        };
        if x.is_finite() && y > f32::MAX {
            f32::MAX
        } else {
            y
        }
    }
}

/// `f(x; a, b, p)`: [`Extrapolation::new`]`(a, b, p).eval(x)` (prepare once when the
/// coefficients repeat).
pub fn extrapolate(x: f32, a: f32, b: f32, p: f32) -> f32 {
    Extrapolation::new(a, b, p).eval(x)
}

/// A validated coefficient table: axes `(g, s = √(1 − α), η)`, channels `(a, b, p)`, all linear.
#[derive(Clone, Copy, Debug)]
pub struct CoefficientTable<'a> {
    table: Table<'a>,
}

/// What a coefficient lookup found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// The prepared extrapolation.
    pub extrapolation: Extrapolation,
    /// `false` when `(g, α, η)` lay outside the table's axes (clamped to the nearest edge) or
    /// `g < −0.5`, where the paper finds no correlation and the fit is poor (see the study).
    pub validated: bool,
}

/// Below this `g` the correlation between double and multiple scattering breaks down.
pub const G_VALID_MIN: f32 = -0.5;

const fn check_shape(t: &Table<'_>) -> Result<(), TableError> {
    let h = t.header();
    if let Err(e) = h.expect(Kind::Coefficients, 3, 3) {
        return Err(e);
    }
    if !(h.axes[0].lo > -1.0 && h.axes[0].hi < 1.0) {
        return Err(TableError::BadAxis(0));
    }
    if h.axes[1].lo < 0.0 || h.axes[1].hi > 1.0 {
        return Err(TableError::BadAxis(1));
    }
    if h.axes[2].lo <= 0.0 {
        return Err(TableError::BadAxis(2));
    }
    Ok(())
}

crate::table::typed_table!(
    CoefficientTable,
    check_shape,
    "axes `(g ∈ (−1, 1), s ∈ [0, 1], η > 0)`, three channels."
);

impl<'a> CoefficientTable<'a> {
    /// Coefficients for a material, trilinear in `(g, √(1 − α), η)`. Outside the axes the
    /// nearest edge is used and `validated` is `false`; NaN inputs use the first node and are
    /// not validated. Never panics.
    pub fn lookup(&self, g: f32, albedo: f32, eta: f32) -> Coefficients {
        let h = self.table.header();
        let s = math::sqrt_clamped(1.0 - math::clamp(albedo, 0.0, 1.0));
        let coords = [g, s, eta];
        let mut inside = g >= G_VALID_MIN;
        let mut loc = [(0usize, 0.0f32); 3];
        for (k, (&x, l)) in coords.iter().zip(loc.iter_mut()).enumerate() {
            let a = &h.axes[k];
            inside &= x >= a.lo && x <= a.hi;
            *l = a.locate(x);
        }
        let (n1, n2) = (h.axes[1].count as usize, h.axes[2].count as usize);
        let step = |k: usize| usize::from(h.axes[k].count > 1);
        let mut acc = [0.0f32; 3];
        for corner in 0..8 {
            let mut w = 1.0;
            let mut idx = [0usize; 3];
            for k in 0..3 {
                let hi = corner >> k & 1 == 1;
                let (i, f) = loc[k];
                w *= if hi { f } else { 1.0 - f };
                idx[k] = i + if hi { step(k) } else { 0 };
            }
            if w == 0.0 {
                continue;
            }
            let node = (idx[0] * n1 + idx[1]) * n2 + idx[2];
            for (c, a) in acc.iter_mut().enumerate() {
                *a += w * self.table.stored(node * 3 + c);
            }
        }
        let ch = &h.channels;
        Coefficients {
            extrapolation: Extrapolation::new(
                acc[0] * ch[0].scale,
                acc[1] * ch[1].scale,
                acc[2] * ch[2].scale,
            ),
            validated: inside,
        }
    }
}

#[cfg(feature = "default-tables")]
static DEFAULT_BYTES: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tables/coefficients.tbl"
));

/// The embedded default coefficients, `tables/coefficients.tbl`; header and shape checked when
/// the kernel compiles, checksum and payload by the test suite.
#[cfg(feature = "default-tables")]
const DEFAULT: CoefficientTable<'static> =
    match CoefficientTable::try_from_trusted_bytes(DEFAULT_BYTES) {
        Ok(t) => t,
        Err(_) => {
            panic!("tables/coefficients.tbl has an invalid header: rerun `baker bake-coefficients`")
        }
    };

/// The embedded default coefficient table (`tables/coefficients.tbl`; its provenance text says
/// how it was made). Free: no parsing at run time.
#[cfg(feature = "default-tables")]
pub fn default_coefficients() -> CoefficientTable<'static> {
    DEFAULT
}
