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
//! [`RadialSampler`] is radial only; the azimuth at oblique incidence is [`ProbeSampler`]'s.
//!
//! ## The probe-ray workflow
//! On real geometry the exit point is found by intersecting a *probe segment* with the
//! surface, as pbrt-v4's BSSRDF does: [`ProbeSampler::probe`] picks an axis of the frame at
//! `xi` (the normal with probability ½, each tangent ¼: [`AXIS_PROBABILITY`]), a channel
//! (uniformly among those with a profile table), a radius from that channel's
//! [`RadialSampler`] truncated to its `r_max`, and an azimuth around the axis; the segment is
//! the chord through the sphere of radius `r_max` around `xi`, parallel to the axis, at that
//! radius and azimuth. The renderer intersects it with the object's surface; for a hit `xo`
//! with normal `no`, [`ProbeSampler::pdf`] is the density per unit area of `xo` combined over
//! the three axes and the channels (`Σ_axis Σ_channel P · p_disc · |no · axis|`), the one
//! the estimator divides by (if the segment hits the surface `k` times, pick one uniformly
//! and divide its pdf by `k`). Probes along the tangents find the surface where it curves
//! away from the plane of `xi`; on a flat surface they miss it, which the combined pdf
//! accounts for (it integrates to ½ over a plane through `xi`).
//!
//! Around the normal, the azimuth `φ` from the beam's horizontal direction follows the
//! model: a quarter of the samples uniform, the rest in proportion to the profile's
//! azimuthal factor `A(φ; θi, r)` of orders ≥ 3 ([`crate::ExitProfile::azimuth`], the factor
//! [`crate::Prepared::evaluate`] applies) at the sampled radius, piecewise constant over
//! [`AZIMUTH_BINS`] bins of `|φ|`; the uniform share keeps the density positive wherever double
//! scattering, whose asymmetry is not tabulated, leaves light. Around a tangent the azimuth is
//! uniform. Sampling and pdf agree exactly (`tests/tests/sampling.rs` checks hit counts against
//! the pdf's integrals on flat and tilted planes). Never panics, never allocates.

use crate::albedo::Parts;
use crate::bssrdf::Prepared;
use crate::frame::Frame;
use crate::math;
use crate::profile::{ChannelProfile, ProfileTable};
use glam::Vec3;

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

/// Probability of probing along the first tangent, the second tangent and the normal.
pub const AXIS_PROBABILITY: [f32; 3] = [0.25, 0.25, 0.5];
/// Bins of `|φ|` over `[0, π]` of the azimuth density around the normal (module docs).
pub const AZIMUTH_BINS: usize = 16;
/// The share of azimuths around the normal drawn uniformly.
const UNIFORM_AZIMUTH: f32 = 0.25;

/// Exit-point sampling by probe segments for a path tracer (module docs): per channel a
/// [`RadialSampler`] and its `r_max`, with a copy of the prepared material for the azimuthal
/// profile (so it borrows only what the material does). Built by [`Prepared::probe_sampler`].
#[derive(Clone, Copy, Debug)]
pub struct ProbeSampler<'a> {
    prepared: Prepared<'a>,
    /// Per channel; `None` for a channel without a profile table (never chosen).
    radial: [Option<RadialSampler>; 3],
    /// Probability of a sampled radius within `r_max`: the truncation.
    fraction: f32,
    /// Per channel, scene units (0 without a profile table).
    r_max: [f32; 3],
}

/// A probe segment (module docs): the renderer intersects `start → end` with its surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// Start of the segment (world space).
    pub start: Vec3,
    /// End of the segment.
    pub end: Vec3,
    /// The frame axis it is parallel to: 0 and 1 the tangents, 2 the normal.
    pub axis: usize,
    /// The channel whose distribution chose it.
    pub channel: usize,
    /// Its distance from the axis through `xi`, scene units.
    pub r: f32,
}

/// The frame at `xi` whose first tangent is the beam's horizontal direction (the profile's
/// `x̂`), or any tangent at normal incidence; and the incidence angle from its normal, degrees.
fn beam_frame(n: Vec3, wi: Vec3) -> (Frame, f32) {
    let f = Frame::from_normal(n);
    let n = f.n;
    let theta_i = math::acos(math::clamp(-wi.normalize_or_zero().dot(n), -1.0, 1.0)).to_degrees();
    let h = wi - n * wi.dot(n);
    let len = h.length();
    let frame = if len > 1e-6 && len.is_finite() {
        let t = h / len;
        Frame {
            t,
            b: n.cross(t),
            n,
        }
    } else {
        f
    };
    (frame, theta_i)
}

impl<'a> ProbeSampler<'a> {
    /// The same sampler over other bytes ([`Prepared`]'s `rebound`).
    #[cfg_attr(not(feature = "alloc"), allow(dead_code))]
    pub(crate) fn rebound<'b>(&self, bytes: impl FnMut(&'a [u8]) -> &'b [u8]) -> ProbeSampler<'b> {
        ProbeSampler {
            prepared: self.prepared.rebound(bytes),
            radial: self.radial,
            fraction: self.fraction,
            r_max: self.r_max,
        }
    }

    pub(crate) fn new(prepared: &Prepared<'a>, fraction: f32) -> Self {
        let fraction = if fraction.is_nan() {
            0.999
        } else {
            math::clamp(fraction, 0.5, 1.0)
        };
        let parts = prepared.albedo_parts();
        let radial = [0, 1, 2].map(|c| prepared.radial_sampler_with(c, &parts));
        Self {
            prepared: *prepared,
            radial,
            fraction,
            r_max: radial.map(|s| s.map_or(0.0, |s| s.radius_for_fraction(fraction))),
        }
    }

    /// The radius within which `channel`'s probes lie (scene units; 0 for a channel without a
    /// profile table or beyond 2).
    pub fn r_max(&self, channel: usize) -> f32 {
        self.r_max.get(channel).copied().unwrap_or(0.0)
    }

    fn active_count(&self) -> usize {
        self.radial.iter().filter(|s| s.is_some()).count()
    }

    /// The azimuth density around the normal at radius `r` (scene units) of `channel`, per
    /// radian over `(−π, π]`: per-bin values of `|φ|` (module docs), or `None` where it is
    /// uniform.
    fn azimuth_bins(
        &self,
        channel: usize,
        theta_i_deg: f32,
        r: f32,
    ) -> Option<[f32; AZIMUTH_BINS]> {
        let (table, ch, sigma_t) = self.prepared.channel(channel)?;
        let profile = table.at(ch, theta_i_deg, r * sigma_t);
        let width = core::f32::consts::PI / AZIMUTH_BINS as f32;
        let mut bins = [0.0f32; AZIMUTH_BINS];
        let mut total = 0.0;
        for (k, b) in bins.iter_mut().enumerate() {
            *b = profile.azimuth(math::sin_cos((k as f32 + 0.5) * width).1);
            total += *b;
        }
        // Density per radian over the full circle (both signs of φ).
        let norm = 2.0 * total * width;
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        let uniform = UNIFORM_AZIMUTH / (2.0 * core::f32::consts::PI);
        for b in &mut bins {
            *b = uniform + (1.0 - UNIFORM_AZIMUTH) * *b / norm;
        }
        Some(bins)
    }

    /// A probe for entry point `xi` with outward normal `n` and incident propagation direction
    /// `wi`, from four uniform numbers: `u[0]` the axis, `u[1]` the channel, `u[2]` the radius,
    /// `u[3]` the azimuth (each clamped to `[0, 1)`; NaN → 0). `None` when no channel has a
    /// profile table. Never panics.
    pub fn probe(&self, xi: Vec3, n: Vec3, wi: Vec3, u: [f32; 4]) -> Option<Probe> {
        let [ua, uc, ur, up] = u.map(|x| {
            if x.is_nan() {
                0.0
            } else {
                math::clamp(x, 0.0, 1.0 - f32::EPSILON)
            }
        });
        let count = self.active_count();
        if count == 0 {
            return None;
        }
        let axis = if ua < AXIS_PROBABILITY[0] {
            0
        } else if ua < AXIS_PROBABILITY[0] + AXIS_PROBABILITY[1] {
            1
        } else {
            2
        };
        let pick = ((uc * count as f32) as usize).min(count - 1);
        let (channel, radial) = self
            .radial
            .iter()
            .enumerate()
            .filter_map(|(c, s)| Some((c, s.as_ref()?)))
            .nth(pick)?;
        let r = radial.sample(ur * self.fraction).r;
        let r_max = self.r_max(channel).max(r);
        let (frame, theta_i) = beam_frame(n, wi);
        let (ea, eu, ev) = match axis {
            0 => (frame.t, frame.b, frame.n),
            1 => (frame.b, frame.n, frame.t),
            _ => (frame.n, frame.t, frame.b),
        };
        let phi = if axis == 2 {
            sample_azimuth(self.azimuth_bins(channel, theta_i, r), up)
        } else {
            (2.0 * up - 1.0) * core::f32::consts::PI
        };
        let half = math::sqrt((r_max * r_max - r * r).max(0.0));
        let (sin, cos) = math::sin_cos(phi);
        let centre = xi + (eu * cos + ev * sin) * r;
        Some(Probe {
            start: centre - ea * half,
            end: centre + ea * half,
            axis,
            channel,
            r,
        })
    }

    /// The density per unit area of the exit point `xo` (with outward normal `no` there) that
    /// [`ProbeSampler::probe`] and an intersection produce for the same `xi`, `n`, `wi`,
    /// combined over the axes and channels (module docs), 1/scene-unit². 0 for points no
    /// probe reaches (beyond every channel's `r_max`) and for non-finite input. Never panics.
    pub fn pdf(&self, xi: Vec3, n: Vec3, wi: Vec3, xo: Vec3, no: Vec3) -> f32 {
        let count = self.active_count();
        if count == 0 {
            return 0.0;
        }
        let (frame, theta_i) = beam_frame(n, wi);
        let d = frame.to_local(xo - xi);
        let nl = frame.to_local(no.normalize_or_zero());
        if !(d.is_finite() && nl.is_finite()) {
            return 0.0;
        }
        let dist2 = d.length_squared();
        let radii = [
            math::sqrt(d.y * d.y + d.z * d.z),
            math::sqrt(d.z * d.z + d.x * d.x),
            math::sqrt(d.x * d.x + d.y * d.y),
        ];
        let cosines = [nl.x.abs(), nl.y.abs(), nl.z.abs()];
        let mut total = 0.0;
        for (c, (radial, &r_max)) in self.radial.iter().zip(&self.r_max).enumerate() {
            let Some(radial) = radial else {
                continue;
            };
            if dist2 > r_max * r_max {
                continue;
            }
            for (axis, ((&r, &cos), &p_axis)) in radii
                .iter()
                .zip(&cosines)
                .zip(&AXIS_PROBABILITY)
                .enumerate()
            {
                if r.is_nan() || r <= 0.0 || cos == 0.0 {
                    continue;
                }
                let p_r = radial.pdf(r) / self.fraction;
                let p_phi = if axis == 2 {
                    let phi = math::atan2(d.y, d.x);
                    azimuth_density(self.azimuth_bins(c, theta_i, r), phi)
                } else {
                    1.0 / (2.0 * core::f32::consts::PI)
                };
                total += p_axis * p_r * p_phi / r * cos;
            }
        }
        let p = total / count as f32;
        if p.is_finite() { p } else { 0.0 }
    }
}

/// The azimuth for `u ∈ [0, 1)` from the bin densities (`None`: uniform), `φ ∈ (−π, π]`.
fn sample_azimuth(bins: Option<[f32; AZIMUTH_BINS]>, u: f32) -> f32 {
    let pi = core::f32::consts::PI;
    let Some(bins) = bins else {
        return (2.0 * u - 1.0) * pi;
    };
    // The sign of φ by the first half of u, |φ| by the rest (the density is even in φ).
    let (sign, v) = if u < 0.5 {
        (-1.0, 2.0 * u)
    } else {
        (1.0, 2.0 * u - 1.0)
    };
    let width = pi / AZIMUTH_BINS as f32;
    // Each bin's probability within a half: 2 · density · width.
    let mut acc = 0.0;
    for (k, &b) in bins.iter().enumerate() {
        let p = 2.0 * b * width;
        if v < acc + p || k == AZIMUTH_BINS - 1 {
            let t = if p > 0.0 {
                math::clamp((v - acc) / p, 0.0, 1.0)
            } else {
                0.5
            };
            return sign * (k as f32 + t) * width;
        }
        acc += p;
    }
    0.0
}

/// The density per radian of `φ` under the bin densities (`None`: uniform).
fn azimuth_density(bins: Option<[f32; AZIMUTH_BINS]>, phi: f32) -> f32 {
    let Some(bins) = bins else {
        return 1.0 / (2.0 * core::f32::consts::PI);
    };
    let k = (phi.abs() / core::f32::consts::PI * AZIMUTH_BINS as f32) as usize;
    bins.get(k.min(AZIMUTH_BINS - 1)).copied().unwrap_or(0.0)
}
