//! Workspace-level tests live in `tests/`; this library holds helpers they share.

pub use baker::quadrature::gauss_legendre_8;

/// The README's Rust code blocks, compiled and run as doctests.
#[doc = include_str!("../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
