//! # translucent
//!
//! Double- and multiple-scattering BSSRDF of homogeneous translucent materials (milk, marble,
//! jade, wax, skin), after Holzschuch & Gascuel, "Double and multiple-scattering effects in
//! translucent materials": light leaving after exactly two scattering events comes from a compact
//! precomputed density, and higher orders are extrapolated from it.
//!
//! `#![no_std]`, no allocation, no `unsafe`, and no function panics.
//!
//! ## Conventions
//! - Local frame: the medium is the half-space `z < 0`, the surface is `z = 0`, the normal
//!   `n = +z` points out of the medium.
//! - Directions are *propagation* directions (where light goes), unit vectors.
//! - `η = n_inside / n_outside` for a material; each optical primitive takes the relative index
//!   `η = n_beyond / n_before` of the crossing it models. Inside, `sin θ' = sin θ / η`.
//! - Henyey–Greenstein `cos θ` is between the propagation directions before and after the event.
//! - Lengths in mean free paths unless a function says otherwise.
//! - All arithmetic is `f32`; all transcendental math goes through [`math`] (libm).
//!
//! ## Optical primitives
//! [`henyey_greenstein`], [`sample_henyey_greenstein`], [`fresnel_dielectric`],
//! [`refract_cos`], [`refract`], [`Frame`]. Each documents its domain, its behaviour at and
//! beyond the edges, and its measured accuracy against an `f64` reference.

#![no_std]
#![forbid(unsafe_code)]

pub mod density;
pub mod extrapolate;
pub mod frame;
pub mod fresnel;
pub mod math;
pub mod phase;
pub mod refract;
pub mod table;

pub use density::{DensitySlice, DensityTable, SecondScatter, default_density};
pub use extrapolate::{CoefficientTable, Coefficients, Extrapolation, extrapolate};
pub use frame::Frame;
pub use fresnel::fresnel_dielectric;
pub use glam::Vec3;
pub use phase::{
    AngleSample, henyey_greenstein, sample_henyey_greenstein, sample_henyey_greenstein_direction,
};
pub use refract::{refract, refract_cos};
pub use table::{Table, TableError};
