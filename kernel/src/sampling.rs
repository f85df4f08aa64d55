//! Sampling the exit point's distance from the entry point, for a path tracer choosing `xo`
//! around `xi`: a radial distribution per channel built from the model's own radial profile at
//! normal incidence, with its pdf, and the radius holding a chosen fraction of the energy.
//!
//! The distribution is the exit energy of orders ≥ 2 per unit radius: orders ≥ 3 from the
//! profile table's flux `E(r)` (the table [`crate::Prepared::evaluate`] reads, `2πr E(r)`), and
//! double scattering, whose total is the plane-parallel `R₂` of [`crate::albedo`], spread as
//! `e^{−r}` (reduced units: double scattering leaves within a few mean free paths; its exact
//! radial shape is not tabulated, so this part is a proxy, and the pdf is exact for what is
//! sampled either way). It is tabulated over [`BINS`] logarithmic bins from `10⁻³` to `10³`
//! mean free paths (plus a disc below), sampled log-uniformly inside a bin (uniformly in area in
//! the disc), so `sample`, `pdf` and `radius_for_fraction` agree exactly with each other.
//!
//! Radii and pdfs are in scene units (the material's `σt` divides and multiplies). The
//! distribution is radial only: the azimuthal asymmetry at oblique incidence is not sampled.
//! Never panics, never allocates.

use crate::albedo::Parts;
use crate::math;
use crate::profile::{ChannelProfile, ProfileTable};

/// Logarithmic bins of the radial distribution, from [`R_MIN`] to [`R_MAX`].
pub const BINS: usize = 48;
/// Inner edge of the first logarithmic bin, mean free paths (below it: a disc).
pub const R_MIN: f32 = 1e-3;
/// Outer edge of the last bin, mean free paths (nothing is sampled beyond).
pub const R_MAX: f32 = 1e3;

/// The `k`-th bin edge (`k = 0` is [`R_MIN`], `k = BINS` is [`R_MAX`]), mean free paths.
fn edge(k: usize) -> f32 {
    R_MIN * math::exp(k as f32 / BINS as f32 * math::ln(R_MAX / R_MIN))
}

/// One channel's radial distribution of exit points (module docs). `Copy`, 200 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialSampler {
    /// Cumulative probability at each edge: `cdf[0]` the disc below [`R_MIN`], `cdf[BINS]` = 1.
    cdf: [f32; BINS + 1],
    sigma_t: f32,
}

/// A sampled radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadiusSample {
    /// Distance from the entry point, scene units.
    pub r: f32,
    /// Its probability density per unit radius, 1/scene-unit (divide by `2πr` for the density
    /// per unit area of `xo` with a uniform azimuth).
    pub pdf: f32,
}

impl RadialSampler {
    /// The distribution of a channel `(σt, α, g, η)` with its profile cell `ch` in `profiles`.
    /// A channel that reflects nothing (α = 0) gets the double-scattering proxy alone.
    pub(crate) fn new(
        sigma_t: f32,
        albedo: f32,
        parts: &Parts,
        profiles: &ProfileTable<'_>,
        ch: &ChannelProfile,
    ) -> Self {
        let double = parts.double_entering(albedo).max(1e-30);
        let flux = |r: f32| profiles.at(ch, 0.0, r).flux * 2.0 * core::f32::consts::PI * r;
        let mut cdf = [0.0f32; BINS + 1];
        // The disc: E at its edge times its area, and the proxy's share.
        let r0 = edge(0);
        let mut total = flux(r0) * 0.5 * r0 + double * (1.0 - math::exp(-r0));
        if let Some(c) = cdf.first_mut() {
            *c = total;
        }
        for (k, c) in cdf.iter_mut().enumerate().skip(1) {
            let (a, b) = (edge(k - 1), edge(k));
            // Four Gauss–Legendre nodes in ln r over the bin.
            let l = math::ln(b / a);
            let mut m = 0.0;
            for &(t, w) in crate::nested::gauss_legendre(4) {
                let r = a * math::exp(t * l);
                m += w * l * r * flux(r);
            }
            total += m + double * (math::exp(-a) - math::exp(-b));
            *c = total;
        }
        let inv = if total > 0.0 && total.is_finite() {
            1.0 / total
        } else {
            0.0
        };
        for c in &mut cdf {
            *c *= inv;
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        Self { cdf, sigma_t }
    }

    /// The bin of cumulative probability `u` (0 the disc) and its bounds in probability.
    fn bin_of(&self, u: f32) -> (usize, f32, f32) {
        let k = self.cdf.partition_point(|&c| c < u).min(BINS);
        let lo = if k == 0 {
            0.0
        } else {
            self.cdf.get(k - 1).copied().unwrap_or(0.0)
        };
        (k, lo, self.cdf.get(k).copied().unwrap_or(1.0))
    }

    /// A radius for `u ∈ [0, 1)` (clamped; NaN gives the disc's centre), monotone in `u`, with
    /// its pdf.
    pub fn sample(&self, u: f32) -> RadiusSample {
        let u = if u.is_nan() {
            0.0
        } else {
            math::clamp(u, 0.0, 1.0)
        };
        let (k, lo, hi) = self.bin_of(u);
        let p = hi - lo;
        let v = if p > 0.0 {
            math::clamp((u - lo) / p, 0.0, 1.0)
        } else {
            0.0
        };
        let r = if k == 0 {
            edge(0) * math::sqrt(v)
        } else {
            let (a, b) = (edge(k - 1), edge(k));
            a * math::exp(v * math::ln(b / a))
        };
        RadiusSample {
            r: r / self.sigma_t,
            pdf: self.pdf(r / self.sigma_t),
        }
    }

    /// The probability density per unit radius of `r` (scene units; 0 beyond [`R_MAX`] mean
    /// free paths and for negative or NaN `r`).
    pub fn pdf(&self, r: f32) -> f32 {
        let x = r * self.sigma_t;
        if !(0.0..=R_MAX).contains(&x) {
            return 0.0;
        }
        let r0 = edge(0);
        let per_mfp = if x <= r0 {
            // Uniform in area over the disc: p(x) = P0 · 2x / r0².
            self.cdf.first().copied().unwrap_or(0.0) * 2.0 * x / (r0 * r0)
        } else {
            let k = ((math::ln(x / R_MIN) / math::ln(R_MAX / R_MIN)) * BINS as f32) as usize + 1;
            let k = k.clamp(1, BINS);
            let (lo, hi) = (
                self.cdf.get(k - 1).copied().unwrap_or(0.0),
                self.cdf.get(k).copied().unwrap_or(1.0),
            );
            (hi - lo) / (x * math::ln(edge(k) / edge(k - 1)))
        };
        per_mfp * self.sigma_t
    }

    /// The radius (scene units) within which `fraction ∈ [0, 1]` of the distribution lies
    /// (clamped; [`R_MAX`] mean free paths for 1).
    pub fn radius_for_fraction(&self, fraction: f32) -> f32 {
        self.sample(fraction).r
    }
}
