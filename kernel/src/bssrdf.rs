//! The BSSRDF a renderer calls: double scattering (by default the two-collision integral itself,
//! [`DoubleModel::Quadrature`]; or the paper's density table and lobe integrated along the
//! refracted outgoing ray, its eq. 8) and multiple scattering (by default the simulator's
//! tabulated exit profile; or the paper's extrapolation from double scattering).
//!
//! ## Units and conventions
//! - Positions in scene units; `σt` in 1/scene-unit per channel. Inside, everything runs in
//!   reduced units (lengths × `σt`), so each channel has its own geometry.
//! - `S(xi, ωi; xo, ωo)` is outgoing radiance at `xo` towards `ωo` per unit power arriving at
//!   `xi` from `ωi`, in 1/(scene-unit²·sr), entry and exit Fresnel included (the convention of
//!   `baker simulate`, scaled by `σt²`).
//! - `ωi` is the *propagation* direction of the incident light (pointing into the surface,
//!   `ωi·n < 0`); `ωo` the propagation direction of the outgoing light (`ωo·n > 0`); `n` the
//!   unit outward normal of the locally flat surface through `xi` and `xo`.
//!
//! ## Double scattering: the paper's model, [`DoubleModel::Table`]
//! `S₂ = σt² · T(θi) · α² · T(θo)/η² · ∫₀^∞ c₃(P(s)) · p_P(ω′o) · e^{−s} ds`, with `ω′o` the
//! refracted outgoing direction inside, `P(s) = xo − s ω′o` (reduced units), `c₃ = d₂/(2πρ)`
//! the table's density per volume in the frame of the refracted incident ray, and `p_P` the HG
//! lobe with mean vector `m` from the table (`p = (1 − |m|²)/(4π (1 + |m|² − 2 m·ω)^{3/2})`).
//! For `η = 1` the half-space is convex and this is the exact double scattering up to the lobe
//! fit and the table (NOTES §3).
//!
//! The integral has an integrable `1/ρ` peak where the ray passes the incident axis (a log
//! singularity when it crosses it, NOTES §5). It is estimated with `n` deterministic samples
//! from two strategies combined by the balance heuristic: `⌈n/2⌉` stratified samples of
//! `e^{−s}` (the paper's) and `⌊n/2⌋` of a sinh map centred on the closest approach
//! (`s = c + h sinh u`, density `∝ 1/√(h² + (s − c)²)`), which flattens the peak. `n` is the
//! quality knob; the cost is `n` table lookups per channel.
//!
//! ## Internal reflection: the image source (on by default)
//! For `η ≠ 1` the flight between the two collisions may reflect internally at the surface
//! (at `η = 1.3` every flight beyond ~50° from the normal does). Those collisions at `P` are the
//! table's collisions at the mirror image `P'` of `P` across the surface (the table holds the
//! infinite medium, so `P'` above the surface is in it), with the lobe mirrored back and
//! weighted by the internal Fresnel reflectance at the angle of the mean arrival direction at
//! `P'` (the table's lobe over `g`, interpolated between `g` slices; where a slice at `g = 0`
//! has no direction, the segment from the point one mean free path along the incident ray to
//! `P'`). One direction stands for a spread of flights, so this is an approximation: against
//! the exact reference (`baker double-accuracy`, 145 geometries with `η ∈ (1, 1.5]`) the median
//! error of `S₂` is 4.5 % with the term and 22 % without (always low: the paper's model misses
//! 10–60 % of `S₂` there). It costs a second table lookup per sample.
//! [`Options::image_source`] `= false` gives the paper's model.
//!
//! ## Double scattering without a table: [`DoubleModel::Quadrature`] (the default)
//! The same `S₂` with the two-collision integral itself in place of the density table and its
//! single lobe: the first collision along the refracted incident ray, the second along the
//! refracted outgoing ray, each arrival direction scattering with the material's own `g`, and
//! each internally reflected flight weighted by the Fresnel reflectance of its own angle, by a
//! fixed nested Gauss–Legendre quadrature (`crate::nested`: `samples` points along the ray,
//! at most 32; two to five per inner strategy below 16 samples, three to five from 16; the
//! internally reflected flights' range split at the critical angle). Against the exact
//! reference (`baker double-accuracy`, 200 geometries) its median error at the default 8
//! samples is 0.3 % and its worst 3.4 %, at 16 samples 0.1 % and 1.1 % — against the
//! table model's 3.9 % and 74 % at 8 samples (and 2.3 % and 81 % at 256: the lobe's error,
//! not the sampling's). Integrated over the surface it closes the energy of double scattering
//! where the single lobe loses it (forward scattering near the incident axis, internal
//! reflection; `baker energy`: `R₂` 0.97–1.01 of the simulator where the table model gives
//! 0.71–1.03), at about the table model's cost (`baker bench-kernel`), and it needs no density
//! table. The table model stays for comparison and for [`Options::paper`].

//! ## Multiple scattering
//! Orders ≥ 3, two models ([`MultipleModel`]):
//! - **Profile** (the default): the simulator's exit profile of orders ≥ 3 from the profile
//!   table ([`crate::profile`]), `S_{≥3} = σt² · T(θi) · E(r; θi) · A(θs) · D(μo)`: `E` the
//!   exit flux per unit area at the projected distance `r` (reduced units) per unit power
//!   entering, `A = 1 + 2 Σ b_k cos kθs` its azimuthal variation (`θs` between `xo − xi` and the
//!   incident beam's horizontal direction), and `D(μo) = T(θo) · (β₀ + β₁ μo + β₂ μo²)` the
//!   exit-direction distribution: Fresnel-diffuse, corrected by the quadratic whose moments
//!   `∫ D μo dω = 1`, `∫ D μo² dω = ⟨μo⟩`, `∫ D μo³ dω = ⟨μo²⟩` match the table's, times
//!   the tilt `W = (1 − |q|² |h|²) / (1 + |q|² |h|² − 2 q · h)` of the exit direction's
//!   horizontal part `h` (`|h| = sin θo`): a wrapped Cauchy density in the azimuth of `h` whose
//!   concentration grows like `sin θo`, around the mean horizontal exit vector the table gives
//!   (`q = m / (1 − ⟨μo²⟩)`, `m = a r̂ + c x̂`, [`crate::ExitProfile::tilt`]). Light of orders
//!   ≥ 3 leaves tilted away from the entry point, which a factor of `μo` alone misses (without
//!   the tilt 9–22 % of its energy leaves in the wrong directions, with it 0.9–2.3 %:
//!   `baker energy`). `W` averages to 1 over the
//!   azimuth at every `θo`, so the term integrates over the outgoing hemisphere to `E·A`
//!   exactly and its energy is the simulator's (up to the table's interpolation and noise).
//! - **Paper**: the paper's extrapolation, `σt² · f(S₂/σt²; a, b, p)` with the coefficients of
//!   the material's `(g, α, η)` per channel; kept for comparison. It follows double scattering,
//!   which decays like `e^{−r}` where multiple scattering decays like `e^{−σtr r}`, so it loses
//!   light: it carries 2–93 % of orders ≥ 3 at `α ≥ 0.8` (`baker energy`).
//!
//! Orders ≥ 2 is `S₂` plus that.
//!
//! This module never panics and never allocates.

use crate::density::{DensitySlice, DensityTable};
use crate::extrapolate::{CoefficientTable, Extrapolation};
use crate::fresnel::{clamp_eta, fresnel_dielectric};
use crate::math;
use crate::phase::clamp_g;
use crate::profile::{ChannelProfile, ProfileTable};
use crate::refract::refract;
use glam::Vec3;

/// Regularisation radius of the `1/ρ` density near the incident axis, in mean free paths: the
/// density per volume is evaluated at `max(ρ, RHO_REG)`, and the sinh strategy's width is at
/// least this. Where the model is singular — an outgoing ray through the incident axis (a log
/// singularity), `xo = xi` (both rays start on the axis), an outgoing ray along the axis (a
/// `1/ρ` line singularity: infinite radiance) — the result is the model's value with the
/// density cut off at this radius: finite, and between the unregularised model's values for a
/// ray passing `RHO_REG` and `RHO_REG/10` from the axis (`tests/tests/extreme.rs` measures it:
/// 5 % above the former). Rays passing farther than `RHO_REG` from the axis are not affected.
pub const RHO_REG: f32 = 1.0e-4;

/// A homogeneous material, per RGB channel where it varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Extinction coefficient `σt`, 1/scene-unit, per channel.
    pub sigma_t: [f32; 3],
    /// Single-scattering albedo `σs/σt`, per channel, in `[0, 1]`.
    pub albedo: [f32; 3],
    /// Henyey–Greenstein mean cosine.
    pub g: f32,
    /// `n_inside / n_outside`.
    pub eta: f32,
}

impl Material {
    /// From the absorption and scattering coefficients `σa`, `σs` (1/scene-unit, per channel),
    /// the HG mean cosine `g` and `η`: `σt = σa + σs`, `α = σs/σt`. Domain: `σa, σs ≥ 0`
    /// finite; a channel with `σt = 0` gets `α = 0` (and `σt = 0`, which
    /// [`Prepared`] flags as not physical). Non-finite or negative inputs pass through the
    /// arithmetic unchanged, so [`Prepared::validity`] reports them. Never panics.
    pub fn from_coefficients(sigma_a: [f32; 3], sigma_s: [f32; 3], g: f32, eta: f32) -> Self {
        let sigma_t = [0, 1, 2].map(|c| sigma_a[c] + sigma_s[c]);
        Self {
            sigma_t,
            albedo: [0, 1, 2].map(|c| {
                if sigma_t[c] == 0.0 {
                    0.0
                } else {
                    sigma_s[c] / sigma_t[c]
                }
            }),
            g,
            eta,
        }
    }

    /// From `σa` and the *reduced* scattering coefficient `σs′ = σs (1 − g)` (what diffusion
    /// models and many measured tables give) with the `g` to use: `σs = σs′/(1 − g)`, then
    /// [`Material::from_coefficients`]. `g` must be below 1 (`g ≥ 1` gives an infinite `σs`,
    /// which [`Prepared::validity`] reports as not physical). Never panics.
    pub fn from_reduced(sigma_a: [f32; 3], sigma_s_reduced: [f32; 3], g: f32, eta: f32) -> Self {
        let k = 1.0 / (1.0 - g);
        Self::from_coefficients(sigma_a, sigma_s_reduced.map(|s| s * k), g, eta)
    }

    /// From the parameters artists and engines use: the surface albedo (the diffuse
    /// reflectance at normal incidence a renderer should show, per channel, all scattering
    /// orders, the surface's specular reflection excluded) and the mean free path `1/σt`
    /// (scene units, per channel), with `g` and `η` — pbrt's `SubsurfaceFromDiffuse`
    /// convention. Each channel's single-scattering albedo is found by inverting the model's
    /// own effective albedo ([`crate::albedo::reflectance`]: single and double scattering by
    /// their plane-parallel integrals, orders ≥ 3 from `profiles`, the table the evaluation
    /// reads) in `√(1 − α)` by regula falsi, to 1e−6 in the reflectance where `f32` resolves
    /// it (near `α = 1` the resolution of `α` limits the round trip to a few 1e−5). Costs a few
    /// milliseconds per material (`baker albedo` prints the round trips and the times).
    ///
    /// Errors: [`MaterialError::SigmaT`] for a mean free path that is not finite and positive
    /// (with `1/mfp`), [`MaterialError::G`], [`MaterialError::Eta`] as [`Material::check`],
    /// and [`MaterialError::SurfaceAlbedo`] for a surface albedo outside `[0, max]`, `max` the
    /// channel's reflectance at `α = 1` (a material cannot be brighter than one that does not
    /// absorb). Never panics.
    pub fn from_surface_albedo(
        surface_albedo: [f32; 3],
        mean_free_path: [f32; 3],
        g: f32,
        eta: f32,
        profiles: &ProfileTable<'_>,
    ) -> Result<Self, MaterialError> {
        let mut m = Self {
            sigma_t: mean_free_path.map(|l| 1.0 / l),
            albedo: [1.0; 3],
            g,
            eta,
        };
        for (c, &l) in mean_free_path.iter().enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(MaterialError::SigmaT {
                    channel: c as u8,
                    value: 1.0 / l,
                });
            }
        }
        m.check()?;
        let parts = crate::albedo::Parts::new(g, eta);
        for (c, &target) in surface_albedo.iter().enumerate() {
            let rho = |a: f32| parts.reflectance(a, profiles).total();
            let max = rho(1.0);
            if !(0.0..=max).contains(&target) {
                return Err(MaterialError::SurfaceAlbedo {
                    channel: c as u8,
                    value: target,
                    max,
                });
            }
            // ρ falls as s = √(1 − α) rises: f(s) = ρ − target from f(0) ≥ 0 to f(1) ≤ 0,
            // by regula falsi with the Illinois halving (a few evaluations), stopping at 1e−6.
            let f = |s: f32| rho(1.0 - s * s) - target;
            let (mut lo, mut f_lo, mut hi, mut f_hi) = (0.0f32, max - target, 1.0f32, -target);
            let mut s = 1.0;
            for _ in 0..40 {
                if f_lo - f_hi <= 0.0 {
                    break;
                }
                s = math::clamp(lo + f_lo * (hi - lo) / (f_lo - f_hi), lo, hi);
                let fs = f(s);
                if fs.abs() <= 1e-6 {
                    break;
                }
                if fs > 0.0 {
                    (lo, f_lo) = (s, fs);
                    f_hi *= 0.5;
                } else {
                    (hi, f_hi) = (s, fs);
                    f_lo *= 0.5;
                }
            }
            if let Some(a) = m.albedo.get_mut(c) {
                *a = if target == 0.0 { 0.0 } else { 1.0 - s * s };
            }
        }
        Ok(m)
    }

    /// The first parameter outside its physical domain, as a typed error: `σt` finite and
    /// `> 0`, `α ∈ [0, 1]` (per channel, in channel order), `g ∈ (−1, 1)`, `η` finite and
    /// `> 0`; NaN is outside every domain. [`Prepared::try_new`] runs it; [`Prepared::new`]
    /// sanitises instead. Never panics.
    pub fn check(&self) -> Result<(), MaterialError> {
        for (c, &s) in self.sigma_t.iter().enumerate() {
            if !(s.is_finite() && s > 0.0) {
                return Err(MaterialError::SigmaT {
                    channel: c as u8,
                    value: s,
                });
            }
        }
        for (c, &a) in self.albedo.iter().enumerate() {
            if !(0.0..=1.0).contains(&a) {
                return Err(MaterialError::Albedo {
                    channel: c as u8,
                    value: a,
                });
            }
        }
        if !(self.g > -1.0 && self.g < 1.0) {
            return Err(MaterialError::G(self.g));
        }
        if !(self.eta.is_finite() && self.eta > 0.0) {
            return Err(MaterialError::Eta(self.eta));
        }
        Ok(())
    }
}

/// A material parameter outside its physical domain ([`Material::check`]), with the value given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MaterialError {
    /// `σt` of `channel` not finite or not positive.
    SigmaT {
        /// Channel, 0–2.
        channel: u8,
        /// The value given.
        value: f32,
    },
    /// `α` of `channel` outside `[0, 1]` or NaN.
    Albedo {
        /// Channel, 0–2.
        channel: u8,
        /// The value given.
        value: f32,
    },
    /// `g` outside `(−1, 1)` or NaN.
    G(f32),
    /// `η` not finite or not positive.
    Eta(f32),
    /// A surface albedo ([`Material::from_surface_albedo`]) outside `[0, max]`.
    SurfaceAlbedo {
        /// Channel, 0–2.
        channel: u8,
        /// The value given.
        value: f32,
        /// The channel's reflectance at `α = 1`, the brightest it can be.
        max: f32,
    },
}

impl core::fmt::Display for MaterialError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Self::SigmaT { channel, value } => write!(
                f,
                "sigma_t of channel {channel} is {value}: it must be finite and positive"
            ),
            Self::Albedo { channel, value } => write!(
                f,
                "albedo of channel {channel} is {value}: it must lie in [0, 1]"
            ),
            Self::G(g) => write!(f, "g is {g}: it must lie in (-1, 1)"),
            Self::Eta(e) => write!(f, "eta is {e}: it must be finite and positive"),
            Self::SurfaceAlbedo {
                channel,
                value,
                max,
            } => write!(
                f,
                "surface albedo of channel {channel} is {value}: it must lie in [0, {max}] \
                 (the reflectance of a non-absorbing material with this g and eta)"
            ),
        }
    }
}

impl core::error::Error for MaterialError {}

/// Which model gives multiple scattering (orders ≥ 3); see the module docs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MultipleModel {
    /// The simulator's tabulated exit profile: its energy, radial profile, azimuthal variation
    /// and exit direction (`μo` moments and the tilt away from the entry point; energy within
    /// 2 % of the simulator for most tested materials, exit directions within 0.9–2.3 % in
    /// total-variation distance, `baker energy`).
    #[default]
    Profile,
    /// The paper's extrapolation `f(L₂)` (loses light; for comparison).
    Paper,
}

/// Which model gives double scattering (exactly two collisions); see the module docs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DoubleModel {
    /// The paper's: the second-collision density table and one Henyey–Greenstein lobe per point
    /// (its mean arrival direction), integrated along the refracted outgoing ray with
    /// `Options::samples` samples; internally reflected flights by the image source. The
    /// default before the quadrature model; kept for comparison ([`Options::paper`]).
    Table,
    /// No table and no lobe: the two-collision integral itself by a fixed nested
    /// Gauss–Legendre quadrature (`crate::nested`), each arrival direction scattering with the
    /// material's `g` and each reflected flight with the Fresnel reflectance of its own angle;
    /// `Options::samples` Gauss–Legendre points along the outgoing ray (at most 32) in a map
    /// that follows the light's attenuation and the ray's closest approach to the incident
    /// axis, three to five nodes per inner strategy below 16 points, five from 16. The default.
    #[default]
    Quadrature,
}

/// What to compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Samples along the refracted outgoing ray per channel (0 gives zeros); with
    /// [`DoubleModel::Quadrature`] Gauss–Legendre nodes, at most 32 are used, and the inner
    /// integral's nodes grow with them (2 to 5 per strategy below 16, 3 to 5 from 16):
    /// 16 samples cost 2.0× the default 8 (`baker bench-kernel`) and cut the median and worst
    /// error against the exact double scattering from 0.3 % and 3.4 % to 0.1 % and 1.1 %
    /// (module docs).
    pub samples: u32,
    /// Compute multiple scattering (orders ≥ 3). Ignored (zeros) without the `multiple`
    /// feature.
    pub multiple: bool,
    /// Which model: the tabulated profile (default) or the paper's extrapolation (which needs
    /// the double-scattering integral).
    pub multiple_model: MultipleModel,
    /// The internally reflected flights for `η ≠ 1` (on by default, `false` is the paper's
    /// model): the quadrature model's mirror-image axis, or the table model's image source
    /// (module docs); doubles the work where `η ≠ 1`. Ignored without the `image-source`
    /// feature.
    pub image_source: bool,
    /// The tilt of the exit direction away from the entry point in the profile model
    /// ([`MultipleModel::Profile`], module docs; on by default). `false` leaves the exit
    /// direction a function of `θo` alone, as before the tilt was tabulated; the energy is the
    /// same either way.
    pub exit_tilt: bool,
    /// Which double-scattering model ([`DoubleModel`]; the quadrature by default).
    pub double_model: DoubleModel,
    /// A Cranley–Patterson rotation of the samples along the ray, for renderers that average
    /// many evaluations (progressive rendering): `None` (default) uses the fixed nodes, whose
    /// error is the same at every call; `Some(ξ)`, a fresh uniform `ξ ∈ [0, 1)` per call,
    /// shifts the stratified samples of both outer strategies to `(k + ξ)/n` — also the
    /// quadrature model's, whose outer nodes become these stratified points with weight `1/n`
    /// (its inner integral keeps its fixed rule) — so that the average over independent `ξ`
    /// converges to the integral instead of the fixed nodes' value
    /// (`tests/tests/rotation.rs`). `ξ` is taken modulo 1; NaN is 0.5.
    pub rotation: Option<f32>,
}

impl Options {
    /// The paper's method, for comparison: double scattering from the density table and one
    /// lobe per point without the internally reflected flights, multiple scattering by the
    /// extrapolation `f(L₂)`, 8 samples.
    pub const fn paper() -> Self {
        Self {
            samples: 8,
            multiple: true,
            multiple_model: MultipleModel::Paper,
            image_source: false,
            exit_tilt: true,
            double_model: DoubleModel::Table,
            rotation: None,
        }
    }
}

impl Default for Options {
    fn default() -> Self {
        Self {
            samples: 8,
            multiple: true,
            multiple_model: MultipleModel::Profile,
            image_source: true,
            exit_tilt: true,
            double_model: DoubleModel::Quadrature,
            rotation: None,
        }
    }
}

/// The offset `ξ` of a stratified sample `(k + ξ)/n` in `[0, 1)`: 0.5 without a rotation
/// (the midpoints) and for NaN, else `ξ` modulo 1, kept below 1 so that no sample lands on
/// the end of its strategy's range.
pub(crate) fn stratum_offset(rotation: Option<f32>) -> f32 {
    match rotation {
        Some(x) if x.is_finite() => math::clamp(x - libm::floorf(x), 0.0, 1.0 - f32::EPSILON),
        _ => 0.5,
    }
}

/// One evaluation, per channel, 1/(scene-unit²·sr) per unit incident power.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Evaluation {
    /// Exactly two scattering events.
    pub double: [f32; 3],
    /// Three or more; zero unless [`Options::multiple`].
    pub multiple: [f32; 3],
}

impl Evaluation {
    /// Orders ≥ 2: `double + multiple`.
    pub fn orders_ge2(&self) -> [f32; 3] {
        [
            self.double[0] + self.multiple[0],
            self.double[1] + self.multiple[1],
            self.double[2] + self.multiple[2],
        ]
    }
}

/// Where the input lies relative to what the tables and fits validate. Each flag judges the
/// values as given, before sanitising: a NaN or out-of-range parameter makes the flags that
/// depend on it `false`, even though evaluation runs on its replacement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Validity {
    /// `g` within the density table's range.
    pub g_in_table: bool,
    /// Every channel's `(g, α, η)` within the coefficient table and `g ≥ −0.5` (the paper's
    /// extrapolation, [`MultipleModel::Paper`]).
    pub coefficients: bool,
    /// Every channel's `(g, α, η)` within the profile table's axes ([`MultipleModel::Profile`]);
    /// `false` also when the material has no profiles.
    pub profiles: bool,
    /// All inputs finite and in their physical ranges (`σt > 0`, `α ∈ [0, 1]`, `η > 0`).
    pub physical: bool,
    /// Per channel: its `(g, α, η)` within the coefficient table and `g ≥ −0.5`
    /// ([`Validity::coefficients`] is all three).
    pub channel_coefficients: [bool; 3],
    /// Per channel: its `(g, α, η)` within the profile table's axes ([`Validity::profiles`] is
    /// all three).
    pub channel_profiles: [bool; 3],
}

/// A material prepared for evaluation: table slice for its `g`, coefficients and profile cell
/// per channel, clamped constants. Preparing costs one coefficient and one profile lookup per
/// channel; evaluation repeats none of it.
#[derive(Clone, Copy, Debug)]
pub struct Prepared<'a> {
    slice: DensitySlice<'a>,
    extrapolation: [Extrapolation; 3],
    profiles: [Option<(ProfileTable<'a>, ChannelProfile)>; 3],
    /// `H⁻¹` of the exit-direction moments (module docs): `β = H⁻¹ (1, ⟨μo⟩, ⟨μo²⟩)`.
    exit_basis: [[f32; 3]; 3],
    sigma_t: [f32; 3],
    albedo2: [f32; 3],
    /// The sanitised `g` the profiles were located with (re-located per query by
    /// [`Prepared::evaluate_with_albedo`]).
    g: f32,
    eta: f32,
    validity: Validity,
}

/// A point pair and directions on a locally flat surface (see the module docs). `xo` is meant
/// to lie on the plane through `xi` normal to `n` ([`Geometry::off_plane`] says how far it
/// does not); for a pair on curved geometry, each point with its own normal, use
/// [`Geometry::from_two_normals`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Entry point.
    pub xi: Vec3,
    /// Incident propagation direction (unit, into the surface).
    pub wi: Vec3,
    /// Exit point.
    pub xo: Vec3,
    /// Outgoing propagation direction (unit, out of the surface).
    pub wo: Vec3,
    /// Unit outward normal.
    pub n: Vec3,
}

impl Geometry {
    /// A geometry from the convention of pbrt, Mitsuba and Cycles, where both directions point
    /// *away* from the surface: `to_light` from `xi` towards the light, `to_viewer` from `xo`
    /// towards the viewer. This crate takes propagation directions (`wi = −to_light`,
    /// `wo = to_viewer`); passing `to_light` as `wi` gives exact zeros (light leaving the
    /// surface does not enter it). Never panics.
    pub fn from_away_directions(
        xi: Vec3,
        to_light: Vec3,
        xo: Vec3,
        to_viewer: Vec3,
        n: Vec3,
    ) -> Self {
        Self {
            xi,
            wi: -to_light,
            xo,
            wo: to_viewer,
            n,
        }
    }
}

impl Geometry {
    /// A geometry for a point pair on a curved surface, each point with its own unit outward
    /// normal (`ni` at `xi`, `no` at `xo`: a probe hit has its own). The model is the BSSRDF
    /// of a flat surface; this maps the pair onto one, by a documented rule:
    /// - the surface is the plane through `xi` with the mean normal `n = (ni + no)/|ni + no|`
    ///   (`ni` if the normals are opposite, or if either is zero or not finite);
    /// - `wi` is rotated by the rotation taking `ni` to `n`, `wo` by the one taking `no` to `n`
    ///   (about `ni × n` and `no × n`), so each direction keeps its angle to its own point's
    ///   normal: the Fresnel transmissions and refraction angles are those at each point;
    /// - `xo` is moved onto that plane at its chord distance from `xi`, in the direction of the
    ///   chord projected on the plane (`xo′ = xi + |d| d_h/|d_h|`, `d = xo − xi`); a chord
    ///   along `n` (no horizontal part) keeps only its length, along the plane's first tangent.
    ///
    /// With `ni = no` and `xo` on the plane through `xi` the result is the planar geometry (up
    /// to rounding). Directions need not be unit. What the rule cannot repair is the flat-surface
    /// assumption itself: on a surface curved within a few mean free paths, or across a thin
    /// part, light the model sends through the medium below the plane would in truth leave or
    /// cross it. Never panics: non-finite inputs give a geometry that [`Prepared::evaluate`]
    /// turns into zeros.
    pub fn from_two_normals(xi: Vec3, ni: Vec3, wi: Vec3, xo: Vec3, no: Vec3, wo: Vec3) -> Self {
        let (ni, no) = (unit_or_zero(ni), unit_or_zero(no));
        let sum = unit_or_zero(ni + no);
        let n = if no == Vec3::ZERO || sum == Vec3::ZERO {
            ni
        } else {
            sum
        };
        let d = xo - xi;
        let dh = d - n * d.dot(n);
        let length = d.length();
        let along = if dh.length_squared() > 0.0 && dh.is_finite() {
            dh.normalize_or_zero()
        } else {
            crate::frame::Frame::from_normal(n).t
        };
        Self {
            xi,
            wi: rotate_between(ni, n, wi),
            xo: xi + along * length,
            wo: rotate_between(no, n, wo),
            n,
        }
    }

    /// The height of `xo` above the plane through `xi` normal to `n`, `(xo − xi) · n` with `n`
    /// normalised (scene units; NaN for a zero or non-finite normal). [`Prepared::evaluate`]
    /// takes `xo` as given: off the plane, the outgoing ray starts at that height (above the
    /// surface it enters the medium later, below it earlier), which changes values by tens of
    /// percent at half a mean free path; a renderer whose exit points come from probe hits on
    /// curved geometry should build the geometry with [`Geometry::from_two_normals`], which
    /// makes this zero. Never panics.
    pub fn off_plane(&self) -> f32 {
        let n = unit_or_zero(self.n);
        if n == Vec3::ZERO {
            return f32::NAN;
        }
        (self.xo - self.xi).dot(n)
    }
}

/// `v` rotated by the rotation taking the unit vector `a` to the unit vector `b` (about
/// `a × b`), for `a · b > −1`; `v` itself where `a` or `b` is zero or they are opposite.
fn rotate_between(a: Vec3, b: Vec3, v: Vec3) -> Vec3 {
    let c = a.dot(b);
    if a == Vec3::ZERO || b == Vec3::ZERO || c.is_nan() || c <= -0.999_999 {
        return v;
    }
    let k = a.cross(b);
    let kv = k.cross(v);
    v + kv + k.cross(kv) / (1.0 + c)
}

/// The light's two crossings of the surface ([`Prepared::crossing`]).
#[derive(Clone, Copy, Debug)]
struct Crossing {
    /// Unit normal and the unit incident and outgoing directions.
    n: Vec3,
    wi: Vec3,
    wo: Vec3,
    /// `cos θi = −ωi·n`, `cos θo = ωo·n`, both positive.
    cos_i: f32,
    cos_o: f32,
    /// The refracted incident direction inside, and the reverse of the one that leaves along
    /// `ωo` (the light inside travels along `−down`).
    ri: Vec3,
    down: Vec3,
    /// Fresnel transmissions in and out, and `t_in · t_out / η²`.
    t_in: f32,
    t_out: f32,
    fresnel: f32,
}

/// The exit direction's horizontal part `h = ωo − n (ωo · n)` against the unit vectors of the
/// profile model: `r̂` away from the entry point and `x̂` along the beam's horizontal direction
/// (`r̂ = x̂` at `r = 0`; both zero at normal incidence and `r = 0`).
#[derive(Clone, Copy, Debug, Default)]
struct ExitFrame {
    /// `h · r̂`.
    h_r: f32,
    /// `h · x̂`.
    h_x: f32,
    /// `|h|² = sin² θo`.
    h2: f32,
    /// `r̂ · x̂ = cos θs`.
    cos_s: f32,
}

/// Largest `|q|` of the exit tilt (module docs): the density at `|q| |h| → 1` tends to a
/// spike, so larger tilts the table's moments would give are scaled down to this.
const TILT_MAX: f32 = 0.9;

impl ExitFrame {
    /// The azimuthal factor of the exit direction (module docs, "Multiple scattering"): the
    /// wrapped Cauchy density `(1 − |q|² |h|²) / (1 + |q|² |h|² − 2 q · h)` around the mean
    /// horizontal exit vector `m = a r̂ + c x̂` of `p` ([`crate::ExitProfile::tilt`]), with
    /// `q = m / (1 − ⟨μo²⟩)` (`|q|` at most [`TILT_MAX`]). Its mean over the azimuth of `h`
    /// is 1 at every `θo`, so it leaves the energy and the `μo` moments as they are, and its
    /// mean of `h` is `m`. 1 where there is no tilt. Never negative.
    #[inline]
    fn tilt(&self, p: &crate::ExitProfile) -> f32 {
        // ⟨sin² θo⟩; NaN or nearly 0 (every exit along the normal): no tilt.
        let spread = 1.0 - p.mu[1];
        if spread.is_nan() || spread <= 1e-3 {
            return 1.0;
        }
        let (a, c) = p.tilt();
        let (a, c) = (a / spread, c / spread);
        let q2 = a * a + c * c + 2.0 * a * c * self.cos_s;
        if q2.is_nan() || q2 <= 0.0 || q2.is_infinite() {
            return 1.0;
        }
        let scale = if q2 > TILT_MAX * TILT_MAX {
            TILT_MAX / math::sqrt(q2)
        } else {
            1.0
        };
        let qh = scale * (a * self.h_r + c * self.h_x);
        let qq = scale * scale * q2 * self.h2;
        let w = (1.0 - qq) / (1.0 + qq - 2.0 * qh);
        if w.is_finite() { w.max(0.0) } else { 1.0 }
    }
}

fn finite_or(x: f32, fallback: f32) -> f32 {
    if x.is_finite() { x } else { fallback }
}

fn sanitized_albedo(a: f32) -> f32 {
    if a.is_nan() {
        0.0
    } else {
        math::clamp(a, 0.0, 1.0)
    }
}

impl<'a> Prepared<'a> {
    /// [`Prepared::new`] for a material that passes [`Material::check`]; the first parameter
    /// outside its physical domain is the error, and nothing is sanitised silently. Whether the
    /// values lie inside the tables is still [`Prepared::validity`] (per channel in
    /// [`Validity::channel_coefficients`] and [`Validity::channel_profiles`]). Never panics.
    pub fn try_new(
        m: &Material,
        density: &DensityTable<'a>,
        coefficients: &CoefficientTable<'_>,
        profiles: &ProfileTable<'a>,
    ) -> Result<Self, MaterialError> {
        m.check()?;
        Ok(Self::new(m, density, coefficients, profiles))
    }

    /// Prepares `m` with the given tables. Inputs are sanitised, never rejected: `σt` is
    /// clamped to `[1e−30, 1e30]` (non-finite → 1), `α` to `[0, 1]` (NaN → 0), `g` by
    /// [`clamp_g`] (NaN → 0), `η` by [`clamp_eta`] (NaN → 1); [`Prepared::validity`] tells the
    /// caller whether anything was outside the validated ranges. Never panics.
    pub fn new(
        m: &Material,
        density: &DensityTable<'a>,
        coefficients: &CoefficientTable<'_>,
        profiles: &ProfileTable<'a>,
    ) -> Self {
        let g = clamp_g(finite_or(m.g, 0.0));
        let eta = clamp_eta(finite_or(m.eta, 1.0));
        let albedo = m.albedo.map(sanitized_albedo);
        let fits = albedo.map(|a| coefficients.lookup(g, a, eta));
        let profile = albedo.map(|a| Some((*profiles, profiles.prepare(g, a, eta))));
        Self::from_parts(
            m,
            density,
            fits.map(|k| k.extrapolation),
            fits.map(|k| k.validated),
            profile,
        )
    }

    /// [`Prepared::new`] with the extrapolation and the profiles given per channel instead of
    /// looked up (a scene blob's own fits, [`crate::scene`]); `validated` (per channel) becomes
    /// [`Validity::channel_coefficients`]; a channel without a profile falls back to the extrapolation
    /// in [`MultipleModel::Profile`] too, and [`Validity::profiles`] is `false`. Same
    /// sanitising. Never panics.
    pub fn from_parts(
        m: &Material,
        density: &DensityTable<'a>,
        extrapolation: [Extrapolation; 3],
        validated: [bool; 3],
        profiles: [Option<(ProfileTable<'a>, ChannelProfile)>; 3],
    ) -> Self {
        let physical = m.sigma_t.iter().all(|s| s.is_finite() && *s > 0.0)
            && m.albedo.iter().all(|a| (0.0..=1.0).contains(a))
            && m.g.is_finite()
            && m.g > -1.0
            && m.g < 1.0
            && m.eta.is_finite()
            && m.eta > 0.0;
        let g = clamp_g(finite_or(m.g, 0.0));
        let eta = clamp_eta(finite_or(m.eta, 1.0));
        let (glo, ghi) = density.g_range();
        // The range flags judge what the caller gave, not its sanitised replacement: a NaN `g`
        // runs as 0, but it is not "in the table".
        let common = m.g.is_finite() && m.eta.is_finite() && m.eta > 0.0;
        let (mut channel_profiles, mut channel_coefficients) = ([false; 3], [false; 3]);
        for (((cp, cc), a), (p, v)) in channel_profiles
            .iter_mut()
            .zip(channel_coefficients.iter_mut())
            .zip(m.albedo)
            .zip(profiles.iter().zip(validated))
        {
            let given = common && (0.0..=1.0).contains(&a);
            *cp = given && p.is_some_and(|(_, p)| p.validated);
            *cc = given && v;
        }
        Self {
            slice: density.slice(g),
            extrapolation,
            profiles,
            exit_basis: exit_basis(eta),
            sigma_t: m
                .sigma_t
                .map(|s| math::clamp(finite_or(s, 1.0), 1e-30, 1e30)),
            albedo2: m.albedo.map(|a| {
                let a = sanitized_albedo(a);
                a * a
            }),
            g,
            eta,
            validity: Validity {
                g_in_table: m.g >= glo && m.g <= ghi,
                coefficients: channel_coefficients.iter().all(|&v| v),
                profiles: channel_profiles.iter().all(|&v| v),
                physical,
                channel_coefficients,
                channel_profiles,
            },
        }
    }

    /// This material with its extinction divided by the largest channel's (which becomes 1,
    /// the others at most 1, at least 10⁻³⁰): lengths in mean free paths of the densest
    /// channel ([`crate::baked`]'s bake; where the channels' `σt` are equal they share one
    /// double-scattering integral).
    pub(crate) fn densest_unit(&self) -> Self {
        let top = self.sigma_t.iter().fold(1e-30f32, |a, &s| a.max(s));
        let sigma_t = self.sigma_t.map(|s| math::clamp(s / top, 1e-30, 1.0));
        Self { sigma_t, ..*self }
    }

    /// The sanitised `σt` per channel, `η`, `g` and `α` per channel.
    pub(crate) fn constants(&self) -> ([f32; 3], f32, f32, [f32; 3]) {
        (
            self.sigma_t,
            self.eta,
            self.g,
            self.albedo2.map(math::sqrt_clamped),
        )
    }

    /// Double scattering only: no coefficient table needed, [`Options::multiple`] gives zeros
    /// and [`Validity::coefficients`] is `false`. Never panics.
    pub fn without_multiple(m: &Material, density: &DensityTable<'a>) -> Self {
        Self::from_parts(
            m,
            density,
            [Extrapolation::new(0.0, 0.0, 0.5); 3],
            [false; 3],
            [None; 3],
        )
    }

    /// The effective albedo of each channel: its diffuse reflectance at normal incidence per
    /// order ([`crate::albedo`]; `orders_ge2()` is what [`Prepared::evaluate`] integrates to
    /// over the surface and the hemisphere, `total()` includes single scattering, which the
    /// renderer adds). `None` for a channel without a profile table
    /// ([`Prepared::from_parts`]). A few hundred microseconds; never panics.
    pub fn effective_albedo(&self) -> [Option<crate::albedo::Reflectance>; 3] {
        let parts = self.albedo_parts();
        [0, 1, 2].map(|c| {
            let (table, _) = self.profiles.get(c)?.as_ref()?;
            let albedo = math::sqrt(*self.albedo2.get(c)?);
            Some(parts.reflectance(albedo, table))
        })
    }

    /// The distribution of exit distances of `channel` for choosing `xo` around `xi`
    /// ([`crate::sampling`]: orders ≥ 2 at normal incidence, in scene units), or `None` for a
    /// channel beyond 2 or without a profile table. About 200 profile lookups; never panics.
    pub fn radial_sampler(&self, channel: usize) -> Option<crate::sampling::RadialSampler> {
        self.radial_sampler_with(channel, &self.albedo_parts())
    }

    /// The plane-parallel single- and double-scattering integrals of this material's `(g, η)`
    /// ([`crate::albedo`]; the expensive part of the effective albedo and the samplers).
    pub(crate) fn albedo_parts(&self) -> crate::albedo::Parts {
        crate::albedo::Parts::new(self.g, self.eta)
    }

    /// [`Prepared::radial_sampler`] with the `(g, η)` integrals already computed (they are the
    /// expensive part and the same for every channel).
    pub(crate) fn radial_sampler_with(
        &self,
        channel: usize,
        parts: &crate::albedo::Parts,
    ) -> Option<crate::sampling::RadialSampler> {
        let (table, ch) = self.profiles.get(channel)?.as_ref()?;
        let albedo = math::sqrt(*self.albedo2.get(channel)?);
        Some(crate::sampling::RadialSampler::new(
            *self.sigma_t.get(channel)?,
            albedo,
            parts,
            table,
            ch,
        ))
    }

    /// Single scattering at `xo` towards `ωo` for light arriving along `ωi`, per channel, as a
    /// BRDF: `f₁ = α · T(θi) · T(θo) · p(ω′i · ω′o) / (η² (μ′i + μ′o))`, 1/sr, with `ω′i`,
    /// `ω′o` the refracted propagation directions inside, `μ′` their cosines with the normal
    /// and `p` the Henyey–Greenstein phase function of the material's `g`. It is the
    /// integral of the single-scattering BSSRDF over the entry points, `∫ S₁(xi, ωi; xo, ωo)
    /// dA(xi)` — the same units as [`Prepared::evaluate`] integrated over the surface: the
    /// radiance leaving `xo` is `f₁ · E` for an irradiance `E` on the surface (power per unit
    /// area, `cos θi` included) that is uniform over the few mean free paths around `xo` where
    /// single scattering enters. (`S₁` itself is a distribution concentrated where the
    /// refracted rays from `xi` and towards `xo` meet, which no sampling of `xi` hits, so it is
    /// its own component: add it at `xo` like a BRDF lobe, or march the refracted ray with the
    /// renderer's own lights, the crate-level recipe, where the light varies on that scale.)
    /// It depends on the directions only: `σt` cancels and `xi`, `xo` are not read. Its
    /// integral `∫ f₁ cos θo dωo` at normal incidence is [`crate::Reflectance::single`].
    ///
    /// Edges as [`Prepared::evaluate`]: directions are normalised, zero or non-finite ones and
    /// `ωi` not into or `ωo` not out of the surface give zeros, as does total internal
    /// reflection; finite and non-negative for every input. Never panics.
    pub fn single_scattering(&self, geo: &Geometry) -> [f32; 3] {
        let Some(c) = self.crossing(geo) else {
            return [0.0; 3];
        };
        let (mu_i, mu_o) = (-c.ri.dot(c.n), -c.down.dot(c.n));
        let phase = crate::phase::henyey_greenstein(-c.ri.dot(c.down), self.g);
        let f = c.fresnel * phase / (mu_i + mu_o);
        if !(f.is_finite() && f > 0.0) {
            return [0.0; 3];
        }
        self.albedo2.map(|a2| clean(math::sqrt(a2) * f))
    }

    /// The exit-point sampler of the probe-ray workflow ([`crate::sampling::ProbeSampler`]),
    /// each channel's probes within the radius holding `fraction` of its radial distribution
    /// (clamped to `[0.5, 1]`; NaN → 0.999). About 600 profile lookups; never panics.
    pub fn probe_sampler(&self, fraction: f32) -> crate::sampling::ProbeSampler<'a> {
        crate::sampling::ProbeSampler::new(self, fraction)
    }

    /// The same prepared material reading its tables from other bytes: `bytes` is called once
    /// per table it reads (the density slice, then each channel's profile table that is there, in
    /// channel order) with that table's bytes and returns the bytes to read instead — the same
    /// table, seen through another borrow (the owned holders of [`crate::owned`] park a prepared
    /// material on empty bytes and put it back on their shared copy).
    #[cfg_attr(not(feature = "alloc"), allow(dead_code))]
    pub(crate) fn rebound<'b>(&self, mut bytes: impl FnMut(&'a [u8]) -> &'b [u8]) -> Prepared<'b> {
        let slice = self.slice.rebound(bytes(self.slice.bytes()));
        let profiles = self
            .profiles
            .map(|p| p.map(|(t, ch)| (t.rebound(bytes(t.table().bytes())), ch)));
        Prepared {
            slice,
            extrapolation: self.extrapolation,
            profiles,
            exit_basis: self.exit_basis,
            sigma_t: self.sigma_t,
            albedo2: self.albedo2,
            g: self.g,
            eta: self.eta,
            validity: self.validity,
        }
    }

    /// The profile table and cell of channel `c`, its `σt` (crate-internal, for the samplers).
    pub(crate) fn channel(&self, c: usize) -> Option<(&ProfileTable<'a>, &ChannelProfile, f32)> {
        let (t, ch) = self.profiles.get(c)?.as_ref()?;
        Some((t, ch, *self.sigma_t.get(c)?))
    }

    /// Whether the material lay inside the validated ranges.
    pub fn validity(&self) -> Validity {
        self.validity
    }

    /// What one [`Prepared::evaluate`] of double scattering with [`DoubleModel::Quadrature`]
    /// (the default) costs: its four-lane integrand evaluations over the three channels
    /// (channels sharing `σt` share one integration), fixed by `opts.samples`, the material's
    /// `g` and `η` and `opts.image_source` — the same for every geometry, up to ranges empty in
    /// all four lanes, which are skipped, and geometries where no light crosses, which cost
    /// nothing (an upper bound). 0 for the table model and for `samples = 0`. Never panics.
    pub fn double_evaluations(&self, opts: &Options) -> u32 {
        if opts.double_model != DoubleModel::Quadrature {
            return 0;
        }
        let per_channel = crate::nested::evaluations(opts.samples, self.g, self.reflected(opts));
        // As `evaluate_channels` shares them: a channel whose σt an earlier one has is free.
        let s = self.sigma_t;
        let distinct = s
            .iter()
            .enumerate()
            .filter(|&(c, x)| !s.iter().take(c).any(|e| e == x))
            .count() as u32;
        distinct * per_channel
    }

    /// `S(xi, ωi; xo, ωo)` per channel (module docs). Directions need not be unit (they are
    /// normalised; zero or non-finite directions give zeros). `ωi` not pointing into the surface
    /// or `ωo` not pointing out gives zeros, as does total internal reflection. The results are
    /// finite and non-negative for every input. Never panics.
    pub fn evaluate(&self, geo: &Geometry, opts: &Options) -> Evaluation {
        self.evaluate_channels(geo, opts, [true; 3])
    }

    /// [`Prepared::evaluate`] at every geometry of `geos`, into `out` (as many as the shorter
    /// of the two; returns that count): the same values as one call per geometry, bit for bit,
    /// at the same cost per query (a loop; no batching inside yet). Never panics.
    pub fn evaluate_many(
        &self,
        geos: &[Geometry],
        opts: &Options,
        out: &mut [Evaluation],
    ) -> usize {
        for (g, e) in geos.iter().zip(out.iter_mut()) {
            *e = self.evaluate(g, opts);
        }
        geos.len().min(out.len())
    }

    /// [`Prepared::evaluate`] with the single-scattering albedo of this query instead of the
    /// material's (an albedo texture driving `α` per shading point, without preparing the
    /// material again): double scattering takes `α²`, and the profile model's multiple
    /// scattering re-locates each channel's profile cell for this `α` (a few axis lookups, no
    /// allocation; the validity flags stay the material's). The paper's extrapolation keeps the
    /// coefficients prepared for the material's albedo. `α` is sanitised as in
    /// [`Prepared::new`] (clamped to `[0, 1]`, NaN → 0). With the material's own albedo the
    /// result equals [`Prepared::evaluate`]'s bit for bit; in the profile model it equals that
    /// of a material prepared with `albedo`. Never panics.
    pub fn evaluate_with_albedo(
        &self,
        geo: &Geometry,
        opts: &Options,
        albedo: [f32; 3],
    ) -> Evaluation {
        let mut p = *self;
        for (c, &a) in albedo.iter().enumerate() {
            let a = sanitized_albedo(a);
            p.albedo2[c] = a * a;
            if let Some((t, ch)) = &mut p.profiles[c] {
                let validated = ch.validated;
                *ch = t.prepare(self.g, a, self.eta);
                ch.validated = validated;
            }
        }
        p.evaluate(geo, opts)
    }

    /// [`Prepared::evaluate`] for one channel `c ∈ {0, 1, 2}` only (a third of the cost):
    /// `(double, multiple)`. `c > 2` gives zeros. Never panics.
    pub fn evaluate_channel(&self, geo: &Geometry, opts: &Options, c: usize) -> (f32, f32) {
        let mut which = [false; 3];
        if let Some(w) = which.get_mut(c) {
            *w = true;
        } else {
            return (0.0, 0.0);
        }
        let e = self.evaluate_channels(geo, opts, which);
        (e.double[c], e.multiple[c])
    }

    /// The light's two crossings of the surface for `geo` (normalised directions, their cosines
    /// with the normal, the refracted directions inside and the Fresnel transmissions), or
    /// `None` where it does not cross: a zero or non-finite normal or direction, `ωi` not into
    /// or `ωo` not out of the surface, total internal reflection.
    fn crossing(&self, geo: &Geometry) -> Option<Crossing> {
        let (n, wi, wo) = (
            unit_or_zero(geo.n),
            unit_or_zero(geo.wi),
            unit_or_zero(geo.wo),
        );
        if n == Vec3::ZERO || wi == Vec3::ZERO || wo == Vec3::ZERO {
            return None;
        }
        let (cos_i, cos_o) = (-wi.dot(n), wo.dot(n));
        if !(cos_i > 0.0 && cos_o > 0.0) {
            return None;
        }
        let ri = refract(wi, n, self.eta)?;
        let down = refract(-wo, n, self.eta)?;
        let (t_in, t_out) = (
            1.0 - fresnel_dielectric(cos_i, self.eta),
            1.0 - fresnel_dielectric(cos_o, self.eta),
        );
        Some(Crossing {
            n,
            wi,
            wo,
            cos_i,
            cos_o,
            ri,
            down,
            t_in,
            t_out,
            fresnel: t_in * t_out / (self.eta * self.eta),
        })
    }

    fn evaluate_channels(&self, geo: &Geometry, opts: &Options, which: [bool; 3]) -> Evaluation {
        let zero = Evaluation::default();
        if opts.samples == 0 || !(geo.xi.is_finite() && geo.xo.is_finite()) {
            return zero;
        }
        let Some(Crossing {
            n,
            wi,
            wo,
            cos_i,
            cos_o,
            ri,
            down,
            t_in,
            t_out,
            fresnel,
        }) = self.crossing(geo)
        else {
            return zero;
        };
        // The light reaching xo travels along ω′o = −down inside; P(s) = xo + s·down.
        let delta = geo.xo - geo.xi;
        let multiple = cfg!(feature = "multiple") && opts.multiple;
        let profile_model = opts.multiple_model == MultipleModel::Profile;
        // Profile model: the distance projected on the surface, the azimuth from the beam's
        // horizontal direction, the incidence angle, and the exit direction's horizontal part.
        let mut exit = ExitFrame::default();
        let (r_plane, cos_theta_s, theta_i_deg) = if multiple && profile_model {
            let tilt = opts.exit_tilt;
            let (dh, wh) = (delta - n * delta.dot(n), wi - n * wi.dot(n));
            let (ld, lw) = (dh.length(), wh.length());
            let x_hat = if lw > 1e-6 { wh / lw } else { Vec3::ZERO };
            let r_hat = if ld > 0.0 { dh / ld } else { x_hat };
            let cos_s = if ld > 0.0 && lw > 1e-6 {
                r_hat.dot(x_hat)
            } else {
                1.0
            };
            let h = wo - n * cos_o;
            // At r = 0 under normal incidence there is no horizontal axis: no tilt.
            let h = if r_hat == Vec3::ZERO || !tilt {
                Vec3::ZERO
            } else {
                h
            };
            exit = ExitFrame {
                h_r: h.dot(r_hat),
                h_x: h.dot(x_hat),
                h2: h.length_squared(),
                cos_s,
            };
            (ld, cos_s, math::acos(cos_i).to_degrees())
        } else {
            (0.0, 1.0, 0.0)
        };
        let mut out = zero;
        // The integral depends on the channel only through σt: channels sharing σt (a grey
        // extinction) share one integration.
        let mut done: [Option<(f32, f32)>; 3] = [None; 3];
        for c in (0..3).filter(|&c| which[c]) {
            let sigma = self.sigma_t[c];
            let integral = match done.iter().flatten().find(|(s, _)| *s == sigma) {
                Some(&(_, v)) => v,
                None => {
                    let v = self.line_integral(delta * sigma, ri, down, n, opts);
                    done[c] = Some((sigma, v));
                    v
                }
            };
            let x = self.albedo2[c] * fresnel * integral;
            let s2 = sigma * sigma;
            out.double[c] = clean(s2 * x);
            if !multiple {
                continue;
            }
            out.multiple[c] = clean(match opts.multiple_model {
                MultipleModel::Paper => s2 * self.extrapolation[c].eval(x),
                MultipleModel::Profile => match &self.profiles[c] {
                    Some((table, ch)) => {
                        let p = table.at(ch, theta_i_deg, r_plane * sigma);
                        let h = &self.exit_basis;
                        let m = [1.0, p.mu[0], p.mu[1]];
                        let beta = h.map(|row| row[0] * m[0] + row[1] * m[1] + row[2] * m[2]);
                        let d = t_out * (beta[0] + cos_o * (beta[1] + cos_o * beta[2])).max(0.0);
                        s2 * t_in * p.flux * p.azimuth(cos_theta_s) * d * exit.tilt(&p)
                    }
                    // No profile for this channel (`Prepared::from_parts` without one): the
                    // paper's extrapolation, flagged by `Validity::profiles`.
                    None => s2 * self.extrapolation[c].eval(x),
                },
            });
        }
        out
    }

    /// `Some(η)` where the internally reflected flights are integrated (`η ≠ 1`, the image
    /// source on and compiled in), `None` where not.
    fn reflected(&self, opts: &Options) -> Option<f32> {
        (cfg!(feature = "image-source") && opts.image_source && self.eta != 1.0).then_some(self.eta)
    }

    /// `∫₀^∞ c₃(P(s)) p_P(−down) e^{−s} ds` in reduced units, `P(s) = d + s·down` relative to
    /// the entry point, `ri` the refracted incident direction.
    fn line_integral(&self, d: Vec3, ri: Vec3, down: Vec3, n: Vec3, opts: &Options) -> f32 {
        let samples = opts.samples;
        let reflected = self.reflected(opts);
        let image = reflected.is_some();
        if opts.double_model == DoubleModel::Quadrature {
            return crate::nested::line_integral(d, ri, down, n, self.g, reflected, opts);
        }
        let up = -down;
        let map = SinhMap::new(d, ri, down);
        let n_exp = samples.div_ceil(2);
        let n_sinh = samples / 2;
        let pdf_sinh = |s: f32| if n_sinh == 0 { 0.0 } else { map.pdf(s) };
        // The table's contribution at p (relative to the entry point): density, lobe and mean
        // arrival direction as world vectors.
        let contribution = |p: Vec3, s: f32| -> (f32, Vec3, Vec3) {
            let z = p.dot(ri);
            let radial = p - ri * z;
            let rho = radial.length();
            let v = self.slice.at_attenuated(rho, z, s);
            if v.d2 == 0.0 {
                return (0.0, Vec3::ZERO, Vec3::ZERO);
            }
            let rho_hat = if rho > 0.0 { radial / rho } else { Vec3::ZERO };
            (
                v.per_volume(rho.max(RHO_REG)),
                rho_hat * v.lobe[0] + ri * v.lobe[1],
                rho_hat * v.arrival[0] + ri * v.arrival[1],
            )
        };
        let phase = |m: Vec3| {
            let m2 = m.length_squared();
            let den = (1.0 + m2 - 2.0 * m.dot(up)).max(1e-12);
            (1.0 - m2) / (4.0 * core::f32::consts::PI * den * math::sqrt(den))
        };
        let integrand = |s: f32| -> f32 {
            let p = d + down * s;
            let (c3, m, _) = contribution(p, s);
            let mut value = c3 * phase(m);
            if image {
                let mirrored = p - n * (2.0 * p.dot(n));
                let (c3i, mi, arrival) = contribution(mirrored, s);
                if c3i > 0.0 {
                    // The flight's angle with the surface: that of the mean arrival direction
                    // at the image point; where the table has none (a slice at g = 0) the
                    // segment from one mean free path along the incident ray.
                    let la = arrival.length();
                    let seg = mirrored - ri;
                    let len = seg.length();
                    let cos = if la > 0.5 {
                        arrival.dot(n).abs() / la
                    } else if len > 0.0 {
                        seg.dot(n).abs() / len
                    } else {
                        1.0
                    };
                    let reflect = fresnel_dielectric(cos, 1.0 / self.eta);
                    value += reflect * c3i * phase(mi - n * (2.0 * mi.dot(n)));
                }
            }
            value
        };
        // Balance heuristic: each sample divided by the summed densities of both strategies.
        let term = |s: f32| {
            integrand(s) / (n_exp as f32 * math::exp_fast(-s) + n_sinh as f32 * pdf_sinh(s))
        };
        let mut total = 0.0f32;
        let offset = stratum_offset(opts.rotation);
        // Strategy 1: stratified e^{−s}, s = −ln(1 − ξ).
        for k in 0..n_exp {
            let xi = (k as f32 + offset) / n_exp as f32;
            total += term(-math::ln_1p(-xi));
        }
        // Strategy 2: stratified sinh map around the closest approach.
        for k in 0..n_sinh {
            total += term(map.at(k as f32 + offset, n_sinh as f32));
        }
        total
    }
}

/// The sinh map of the line integral's second strategy (module docs): `s = c + h sinh u` with
/// `c` the closest approach of the outgoing ray `d + s·down` (`s ≥ 0`) to the axis `t·axis`,
/// `h` its miss distance over the sine of the angle between the two (clamped to
/// `[RHO_REG, 1]`), and `u` uniform over `s ∈ [0, c + 20]`. Shared by both double-scattering
/// models.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SinhMap {
    center: f32,
    h: f32,
    u_lo: f32,
    span: f32,
}

/// The closest approach `c ≥ 0` of the ray `d + s·down` to the axis `t·axis` and the sinh
/// map's width `h ∈ [RHO_REG, 1]` there: the miss distance over the sine of the angle between
/// the two ([`SinhMap`], and the quadrature model's outer map).
pub(crate) fn closest_approach(d: Vec3, axis: Vec3, down: Vec3) -> (f32, f32) {
    let b = down.dot(axis);
    let sin2 = (1.0 - b * b).max(0.0);
    let (dr, dd) = (d.dot(axis), d.dot(down));
    let s_star = if sin2 > 1e-6 {
        (b * dr - dd) / sin2
    } else {
        0.0
    };
    let center = finite_or(s_star, 0.0).max(0.0);
    let p = d + down * center;
    let rho = (p - axis * p.dot(axis)).length();
    (
        center,
        math::clamp(rho / math::sqrt(sin2).max(1e-6), RHO_REG, 1.0),
    )
}

impl SinhMap {
    pub(crate) fn new(d: Vec3, axis: Vec3, down: Vec3) -> Self {
        let (center, h) = closest_approach(d, axis, down);
        let u_lo = math::asinh(-center / h);
        let u_hi = math::asinh(20.0 / h);
        Self {
            center,
            h,
            u_lo,
            span: u_hi - u_lo,
        }
    }

    /// The point at `v = k/n ∈ [0, 1]` of the map (`s ≥ 0`; `k` and `n` apart so that the
    /// table model's stratified nodes round as they always have).
    pub(crate) fn at(&self, k: f32, n: f32) -> f32 {
        (self.center + self.h * math::sinh(self.u_lo + self.span * k / n)).max(0.0)
    }

    /// The density of `s` under the map (0 beyond `c + 20` and for NaN).
    pub(crate) fn pdf(&self, s: f32) -> f32 {
        if s.is_nan() || s > self.center + 20.0 {
            0.0
        } else {
            let ds = s - self.center;
            1.0 / (self.span * math::sqrt(self.h * self.h + ds * ds))
        }
    }
}

/// `H⁻¹` for the exit-direction factor `D(μ) = T(μ)(β₀ + β₁μ + β₂μ²)` (module docs):
/// `H_jk = M_{j+k}`, `M_k = 2π ∫₀¹ T(μ) μ^{k+1} dμ` with `T` the Fresnel transmission at the
/// outside cosine `μ` (128-point midpoint rule: relative error below 1e−5). If `H` is singular
/// (never for `η > 0`) the pure Fresnel-diffuse `β = (1/M₀, 0, 0)` is used.
fn exit_basis(eta: f32) -> [[f32; 3]; 3] {
    const N: usize = 128;
    let mut m = [0.0f32; 5];
    for i in 0..N {
        let mu = (i as f32 + 0.5) / N as f32;
        let w = core::f32::consts::TAU * (1.0 - fresnel_dielectric(mu, eta)) * mu / N as f32;
        let mut p = w;
        for mk in &mut m {
            *mk += p;
            p *= mu;
        }
    }
    let h = [[m[0], m[1], m[2]], [m[1], m[2], m[3]], [m[2], m[3], m[4]]];
    // `% 3` lets the compiler see every index in range (no bounds check, size/no-panic).
    let cof = |r0: usize, r1: usize, c0: usize, c1: usize| {
        let (r0, r1, c0, c1) = (r0 % 3, r1 % 3, c0 % 3, c1 % 3);
        h[r0][c0] * h[r1][c1] - h[r0][c1] * h[r1][c0]
    };
    let det = h[0][0] * cof(1, 2, 1, 2) - h[0][1] * cof(1, 2, 0, 2) + h[0][2] * cof(1, 2, 0, 1);
    if !(det.abs() > 1e-30 && det.is_finite() && m[0] > 0.0) {
        let inv = if m[0] > 0.0 { 1.0 / m[0] } else { 0.0 };
        return [[inv, 0.0, 0.0], [0.0; 3], [0.0; 3]];
    }
    // The inverse of a symmetric matrix by cofactors.
    let i = 1.0 / det;
    [
        [
            cof(1, 2, 1, 2) * i,
            -cof(0, 2, 1, 2) * i,
            cof(0, 1, 1, 2) * i,
        ],
        [
            -cof(1, 2, 0, 2) * i,
            cof(0, 2, 0, 2) * i,
            -cof(0, 1, 0, 2) * i,
        ],
        [
            cof(1, 2, 0, 1) * i,
            -cof(0, 2, 0, 1) * i,
            cof(0, 1, 0, 1) * i,
        ],
    ]
}

/// `v/|v|`, or zero for a zero or non-finite `v`. Scaled by its largest component first, so
/// subnormal and huge (up to `f32::MAX`) components normalise like any other.
pub(crate) fn unit_or_zero(v: Vec3) -> Vec3 {
    let m = v.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return Vec3::ZERO;
    }
    (v / m).normalize_or_zero()
}

fn clean(x: f32) -> f32 {
    if x.is_finite() && x > 0.0 { x } else { 0.0 }
}

/// A distance along a ray in the medium drawn from the attenuation `σt e^{−σt s}`, for a
/// renderer's own estimators (single scattering, or connecting to a point `P` along the
/// refracted outgoing ray in a bidirectional path tracer): `u ∈ [0, 1)` ↦ `(s, pdf(s))`,
/// `s = −ln(1 − u)/σt` in scene units and `pdf = σt e^{−σt s}` per scene unit.
///
/// Domain: `u` is clamped to `[0, 1 − 2⁻²⁴]` (NaN → 0), so `s` is finite; `σt` is clamped to
/// `[1e−30, 1e30]` (non-finite → 1). Never panics.
pub fn sample_distance(u: f32, sigma_t: f32) -> (f32, f32) {
    let u = if u.is_nan() {
        0.0
    } else {
        math::clamp(u, 0.0, 1.0 - f32::EPSILON / 2.0)
    };
    let sigma = math::clamp(finite_or(sigma_t, 1.0), 1e-30, 1e30);
    let tau = -math::ln_1p(-u);
    (tau / sigma, sigma * (1.0 - u))
}
