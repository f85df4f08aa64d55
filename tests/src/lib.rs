//! Workspace-level tests live in `tests/`; this library holds helpers they share.

pub use baker::quadrature::gauss_legendre_8;
