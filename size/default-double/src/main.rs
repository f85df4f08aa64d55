//! Double scattering only from the embedded default density tables: no coefficient lookups,
//! no multiple scattering, no runtime loading, no image-source term.
#![no_std]
#![no_main]

use core::hint::black_box;
use translucent::{Material, Options, Prepared, default_density};

/// Entry point.
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let m = black_box(Material {
        sigma_t: [0.164, 0.26, 1.192],
        albedo: [0.95; 3],
        g: 0.3,
        eta: 1.3,
    });
    let p = Prepared::without_multiple(&m, &default_density());
    let opts = black_box(Options::default());
    size_common::run(|geo| p.evaluate(geo, &opts))
}
