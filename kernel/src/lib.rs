//! # translucent
//!
//! Double- and multiple-scattering BSSRDF of homogeneous translucent materials (milk, marble,
//! jade, wax, skin), after Holzschuch & Gascuel, "Double and multiple-scattering effects in
//! translucent materials". Light leaving after exactly two scattering events is by default the
//! two-collision integral itself, internal reflection included, by a fixed nested quadrature
//! ([`DoubleModel::Quadrature`]); the paper's compact precomputed density with one lobe per
//! point, which misses up to 29 % of it for forward scattering, stays available
//! ([`DoubleModel::Table`]). Higher orders come by default from exit profiles tabulated from a
//! Monte Carlo simulation (energy, radial and azimuthal shape, exit direction: [`profile`]); the
//! paper's extrapolation from double scattering, which loses light (it carries 2–93 % of orders
//! ≥ 3 at albedo ≥ 0.8, `baker energy`), stays available as [`MultipleModel::Paper`]. The
//! paper's whole method is [`Options::paper`].
//!
//! `#![no_std]`, no allocation, no `unsafe`, and no function panics.
//!
//! ## Conventions
//! - Local frame: the medium is the half-space `z < 0`, the surface is `z = 0`, the normal
//!   `n = +z` points out of the medium.
//! - Directions are *propagation* directions (where light goes), unit vectors. From the
//!   convention of pbrt, Mitsuba and Cycles (both directions pointing away from the surface) use
//!   [`Geometry::from_away_directions`]; materials given as `(σa, σs, g)` or `(σa, σs′, g)`:
//!   [`Material::from_coefficients`], [`Material::from_reduced`].
//! - `η = n_inside / n_outside` for a material; each optical primitive takes the relative index
//!   `η = n_beyond / n_before` of the crossing it models. Inside, `sin θ' = sin θ / η`.
//! - Henyey–Greenstein `cos θ` is between the propagation directions before and after the event.
//! - Units: the BSSRDF ([`Material`], [`Prepared`], [`Geometry`], [`sampling`]) takes lengths in
//!   the scene's unit and `σt` per that unit, and returns 1/(unit²·sr) per unit incident power;
//!   the tables and the functions that say so work in mean free paths (`σt = 1`).
//! - All arithmetic is `f32`; all transcendental math goes through [`math`] (libm).
//! - Vectors are glam's [`Vec3`] (`#[repr(C)]`, three `f32`): what the kernel computes with, so
//!   nothing converts in the evaluation path; from other math libraries `Vec3::from([x, y, z])`
//!   and `to_array()`. glam comes with `nostd-libm` only and leaves a `std` user's glam as is.
//! - Everything borrows the bytes of its tables (free for the embedded ones, `'static`); for
//!   blobs loaded at run time, the owned holders of the `owned` module (feature `alloc`).
//!
//! ## The BSSRDF
//! Prepare a material once with the tables, then evaluate per point pair:
//!
//! ```
//! use translucent::{default_density, default_profiles, extrapolate::default_coefficients};
//! use translucent::{Geometry, Material, Options, Prepared, Vec3};
//!
//! // The paper's Figure 1 material, σt per millimetre.
//! let m = Material { sigma_t: [0.164, 0.26, 1.192], albedo: [0.95; 3], g: 0.3, eta: 1.3 };
//! let p = Prepared::new(&m, &default_density(), &default_coefficients(), &default_profiles());
//! let s = p.evaluate(
//!     &Geometry {
//!         xi: Vec3::ZERO,
//!         wi: Vec3::new(0.5, 0.0, -0.866), // light travelling into the surface
//!         xo: Vec3::new(2.0, 1.0, 0.0),    // 2.2 mm away
//!         wo: Vec3::new(0.0, 0.3, 0.954),  // leaving the surface
//!         n: Vec3::Z,
//!     },
//!     &Options::default(), // 8 samples, quadrature double + tabulated multiple scattering
//! );
//! let rgb = s.orders_ge2(); // 1/(mm²·sr) per unit incident power
//! assert!(rgb.iter().all(|x| x.is_finite() && *x > 0.0));
//! assert!(p.validity().profiles);
//! ```
//!
//! ## Single scattering
//! Light that scatters once leaves where the refracted rays from `xi` and towards `xo` meet —
//! a distribution no sampling of `xi` hits — so it is its own component, integrated over the
//! entry points: [`Prepared::single_scattering`] is the BRDF `f₁` (1/sr) with which it leaves
//! `xo` under an irradiance uniform over a few mean free paths (a distant or a large light).
//! Where the light varies on that scale (shadow edges, a small local light), march the
//! refracted outgoing ray with the renderer's own lights: attenuate, refract the light in,
//! apply the phase function and the two Fresnel transmissions. For a distant light along `wl`
//! (propagation direction) seen along `wo`, the march equals the closed form:
//!
//! ```
//! use translucent::{default_coefficients, default_density, default_profiles};
//! use translucent::{fresnel_dielectric, henyey_greenstein, refract, sample_distance};
//! use translucent::{Geometry, Material, Prepared, Vec3};
//!
//! let (sigma_t, albedo, g, eta) = (2.0f32, 0.95, 0.3, 1.3);
//! let m = Material { sigma_t: [sigma_t; 3], albedo: [albedo; 3], g, eta };
//! let p = Prepared::new(&m, &default_density(), &default_coefficients(), &default_profiles());
//! let n = Vec3::Z;
//! let wl = Vec3::new(0.6, 0.0, -0.8); // the light's propagation direction
//! let wo = Vec3::new(0.0, 0.6, 0.8); // towards the eye
//! // Refracted directions inside: the light's, and the one that exits along wo.
//! let li = refract(wl, n, eta).expect("light enters");
//! let lo = -refract(-wo, n, eta).expect("eye ray enters");
//! let t = (1.0 - fresnel_dielectric(-wl.z, eta)) * (1.0 - fresnel_dielectric(wo.z, eta)) / (eta * eta);
//! let phase = henyey_greenstein(li.dot(lo), g);
//! // Irradiance E on the surface: E/|li.z| per unit area across the refracted beam inside.
//! let beam = 1.0 / -li.z;
//! let samples = 64;
//! let mut sum = 0.0;
//! for k in 0..samples {
//!     // Distance along the eye ray by the attenuation, with its pdf.
//!     let (s, pdf) = sample_distance((k as f32 + 0.5) / samples as f32, sigma_t);
//!     let depth = s * lo.z; // below the surface
//!     let s_light = depth / -li.z; // path of the light from the surface down to the point
//!     let value = sigma_t * albedo * phase * beam * (-sigma_t * (s + s_light)).exp() * t;
//!     sum += value / pdf;
//! }
//! let marched = sum / samples as f32; // radiance per unit irradiance on the surface
//! let geo = Geometry { xi: Vec3::ZERO, wi: wl, xo: Vec3::ZERO, wo, n };
//! let f1 = p.single_scattering(&geo)[0];
//! assert!((marched / f1 - 1.0).abs() < 1e-3, "{marched} {f1}");
//! ```
//!
//! ## In a path tracer
//! Exit points come from probe segments intersected with the renderer's geometry
//! ([`Prepared::probe_sampler`], [`sampling`]: the axis, channel, radius and azimuth chosen by
//! the model's own profile, with the combined pdf per unit area of the hit); a hit's own normal
//! goes into [`Geometry::from_two_normals`]. The loop below is a renderer's, on a plane (its
//! "intersection" is one line): it estimates the energy that orders ≥ 2 return for light
//! arriving along the normal, `∫∫ S cos θo dωo dA`, which is the effective albedo
//! [`Prepared::effective_albedo`] gives — up to the estimate's noise and the model's own
//! energy closure (orders ≥ 2 within about 1 % of the tables' integral, `baker energy`).
//!
//! ```
//! use translucent::{default_coefficients, default_density, default_profiles};
//! use translucent::{Geometry, Material, Options, Prepared, Vec3};
//!
//! let m = Material { sigma_t: [0.5, 1.0, 2.0], albedo: [0.99, 0.95, 0.8], g: 0.3, eta: 1.3 };
//! let p = Prepared::new(&m, &default_density(), &default_coefficients(), &default_profiles());
//! let sampler = p.probe_sampler(0.999);
//! let (xi, n, wi) = (Vec3::ZERO, Vec3::Z, -Vec3::Z);
//! let mut rng = 0x2545_f491_u32; // any generator of uniform numbers in [0, 1)
//! let mut u = move || {
//!     rng ^= rng << 13; rng ^= rng >> 17; rng ^= rng << 5;
//!     (rng >> 8) as f32 / 16_777_216.0
//! };
//! let samples = 20_000;
//! let (mut sum, mut sum2) = ([0.0f64; 3], [0.0f64; 3]);
//! for _ in 0..samples {
//!     let mut value = [0.0f32; 3];
//!     if let Some(probe) = sampler.probe(xi, n, wi, [u(), u(), u(), u()]) {
//!         // The renderer's intersection of the segment with its surface (here: z = 0).
//!         let (a, b) = (probe.start.z, probe.end.z);
//!         if a * b <= 0.0 && a != b {
//!             let xo = probe.start + (probe.end - probe.start) * (a / (a - b));
//!             let pdf_xo = sampler.pdf(xi, n, wi, xo, n);
//!             // A cosine-weighted exit direction, pdf cos θo / π.
//!             let (r, phi) = (u().sqrt(), std::f32::consts::TAU * u());
//!             let wo = Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - r * r).sqrt());
//!             let geo = Geometry::from_two_normals(xi, n, wi, xo, n, wo);
//!             let s = p.evaluate(&geo, &Options::default()).orders_ge2();
//!             if pdf_xo > 0.0 {
//!                 value = s.map(|s| s * std::f32::consts::PI / pdf_xo);
//!             }
//!         }
//!     }
//!     for c in 0..3 {
//!         sum[c] += f64::from(value[c]);
//!         sum2[c] += f64::from(value[c]).powi(2);
//!     }
//! }
//! let rho = p.effective_albedo();
//! for c in 0..3 {
//!     let mean = sum[c] / samples as f64;
//!     let stderr = ((sum2[c] / samples as f64 - mean * mean) / samples as f64).sqrt();
//!     let want = f64::from(rho[c].unwrap().orders_ge2());
//!     // Four standard errors, plus the model's 1 % closure.
//!     assert!((mean - want).abs() <= 4.0 * stderr + 0.01 * want, "{c}: {mean} ± {stderr} vs {want}");
//! }
//! ```
//!
//! Single scattering is added by [`Prepared::single_scattering`] (above);
//! [`Prepared::radial_sampler`] gives a channel's radial distribution alone, with its quantiles,
//! and [`sample_distance`] points along a refracted ray. [`Prepared::effective_albedo`] gives
//! each channel's reflectance per order (to normalise a pdf or pick a channel), and
//! [`Material::from_surface_albedo`] builds a material from a surface colour and mean free
//! paths ([`albedo`]). Everything the kernel evaluates is deterministic given its inputs;
//! [`Options::rotation`] turns its samples along the ray into an unbiased estimate for
//! renderers that average evaluations.
//!
//! ## Scenes
//! A scene blob from `baker bake-scene` holds only what a handful of materials need: one density
//! table per distinct `g`, one single-node profile table per distinct channel and each
//! material's own fitted coefficients ([`scene`]). Load one at
//! run time with [`Scene::try_from_bytes`] or embed one at build time (feature `embed-scene`,
//! path in `TRANSLUCENT_SCENE_BLOB`), then [`Scene::prepare_named`]; a material that is not in
//! the blob is an error there, never at evaluation.
//!
//! ## Baked materials
//! Where one material is shaded many times, bake it once into a [`baked`] table (2.0 MB of
//! 16-bit log codes on the default [`baked::Grid`], 15 MB on the fine one, from
//! [`Prepared::evaluate`] with the options you choose, fitted to the centres of its cells) and
//! look it up: a multilinear lookup of the logarithm in a five-dimensional grid over the
//! geometry, 1.7–2× an `f32` dipole's cost on the default grid and 2.3–4.5× on the fine one
//! (1.8–2.5× over queries in a coherent order) instead of the evaluation's 160–240× (`baker
//! bench-kernel` on two machines; [`baked::Baked::evaluate_many`] is the faster), at the
//! grid's accuracy (`baker baked-accuracy`: pointwise 0.6–2.3 % in median from the evaluation
//! it was baked from for 18 materials on the default grid, 0.3–0.7 % for the four measured on
//! the fine one, tens of percent at worst near the entry point and for forward scattering, the
//! energy of orders ≥ 2 within 1 % of it).
//! The table holds the ratios of the channels' `σt`, not their scale, so one bake serves any
//! density of the material. A table travels as a file of its codes and what it was baked from
//! ([`baked::write_file`]; `baker bake-material` writes one), looked up in its bytes in place
//! ([`baked::Baked::from_file`], e.g. over `include_bytes!`) or copied out
//! ([`baked::read_codes`]), refused with a typed error when it is damaged or its grid is not
//! one of this kernel's.
//!
//! ```no_run
//! use translucent::baked::{self, Baked};
//! use translucent::{Geometry, Material, Options, Prepared, Vec3};
//! use translucent::{default_coefficients, default_density, default_profiles};
//!
//! let m = Material { sigma_t: [0.164, 0.26, 1.192], albedo: [0.95; 3], g: 0.3, eta: 1.3 };
//! let p = Prepared::new(&m, &default_density(), &default_coefficients(), &default_profiles());
//! let r_max = baked::default_r_max(&p);
//! let opts = Options::default();
//! let grid = baked::Grid::default(); // or Grid::Fine: finer, larger, slower to bake
//! let mut values = vec![0u16; grid.len()]; // or static buffers: the kernel never allocates
//! let mut centres = vec![0u16; grid.centre_len()];
//! let mut scratch = vec![0.0f32; grid.fit_scratch_len()];
//! // Seconds on one core; split the angle nodes over threads with `first` and sub-slices.
//! baked::bake(&p, &opts, grid, r_max, 0, &mut values);
//! baked::bake_centres(&p, &opts, grid, r_max, 0, &mut centres);
//! baked::fit(&mut values, &centres, &mut scratch).expect("whole buffers");
//! // Store it with what it was baked from (`baker bake-material` writes the same file) ...
//! let info = baked::FileInfo { grid, material: m, r_max, samples: opts.samples };
//! let mut file = vec![0u8; grid.file_len()];
//! baked::write_file(&values, &info, &mut file).expect("a whole table");
//! // ... and load it later: validated completely, a typed error for anything else.
//! let info = baked::read_codes(&file, &mut values).expect("a file of this kernel");
//! // (A file of unknown grid: `baked::read_file(&file)?.grid.len()` codes.)
//! let m = &info.material;
//! let b = Baked::new(&values, info.r_max, m.sigma_t, m.g, m.eta)
//!     .expect("a file's material");
//! let rgb = b.evaluate(&Geometry {
//!     xi: Vec3::ZERO,
//!     wi: Vec3::new(0.5, 0.0, -0.866),
//!     xo: Vec3::new(2.0, 1.0, 0.0),
//!     wo: Vec3::new(0.0, 0.3, 0.954),
//!     n: Vec3::Z,
//! }); // orders ≥ 2, 1/(mm²·sr) per unit incident power
//! ```
//!
//! ## Features
//! All default: `double` (density tables, the BSSRDF with both double models, the effective
//! albedo, scenes), `multiple` (multiple scattering in
//! [`Prepared::evaluate`]), `image-source`, `runtime-loading` (the `try_from_bytes`
//! validators), `default-tables` (embeds `tables/`). Not default: `embed-scene`. With none, the
//! kernel is the optical primitives, the table format and the extrapolation.
//!
//! ## Optical primitives
//! [`henyey_greenstein`], [`sample_henyey_greenstein`], [`fresnel_dielectric`],
//! [`refract_cos`], [`refract()`], [`Frame`]. Each documents its domain, its behaviour at and
//! beyond the edges, and its measured accuracy against an `f64` reference.

#![no_std]
#![forbid(unsafe_code)]

#[cfg(feature = "double")]
pub mod albedo;
#[cfg(feature = "double")]
pub mod baked;
#[cfg(feature = "double")]
pub mod bssrdf;
#[cfg(feature = "double")]
pub mod density;
pub mod extrapolate;
pub mod frame;
pub mod fresnel;
pub mod math;
#[cfg(feature = "double")]
mod nested;
#[cfg(feature = "alloc")]
pub mod owned;
pub mod phase;
pub mod profile;
pub mod refract;
#[cfg(feature = "double")]
pub mod sampling;
#[cfg(feature = "double")]
pub mod scene;
pub mod table;

#[cfg(feature = "double")]
pub use albedo::{Reflectance, reflectance};
#[cfg(feature = "double")]
pub use bssrdf::{
    DoubleModel, Evaluation, Geometry, Material, MaterialError, MultipleModel, Options, Prepared,
    Validity, sample_distance,
};
#[cfg(all(feature = "double", feature = "default-tables"))]
pub use density::default_density;
#[cfg(feature = "double")]
pub use density::{DensitySlice, DensityTable, SecondScatter};
#[cfg(feature = "default-tables")]
pub use extrapolate::default_coefficients;
pub use extrapolate::{CoefficientTable, Coefficients, Extrapolation, extrapolate};
pub use frame::Frame;
pub use fresnel::fresnel_dielectric;
pub use glam::Vec3;
pub use phase::{
    AngleSample, henyey_greenstein, sample_henyey_greenstein, sample_henyey_greenstein_direction,
};
#[cfg(feature = "default-tables")]
pub use profile::default_profiles;
pub use profile::{ChannelProfile, ExitProfile, ProfileTable};
pub use refract::{refract, refract_cos};
#[cfg(feature = "double")]
pub use scene::{AskedName, Scene, SceneError, SceneMaterial};
pub use table::{Table, TableError};
