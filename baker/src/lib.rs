//! The baker: everything `std` around the `translucent` kernel — the Monte Carlo reference,
//! the studies, the table bakes, the comparison models and the reports. The CLI is in
//! `main.rs`; this library is what the workspace tests call.

pub mod accuracy;
pub mod bake;
pub mod baked;
pub mod bench;
pub mod coefficients;
pub mod compare;
pub mod correlation;
pub mod density;
pub mod density_report;
pub mod dipole;
pub mod double_accuracy;
pub mod energy;
pub mod exact;
pub mod lobes;
pub mod objects;
pub mod optics64;
pub mod parallel;
pub mod plot;
pub mod profiles;
pub mod progress;
pub mod quadrature;
pub mod radial;
pub mod reference64;
pub mod render;
pub mod report;
pub mod scene;
pub mod sim;
pub mod study;
