//! Everything: default features, the embedded default tables, runtime loading of a table
//! handed over at run time, double + multiple scattering and the image-source term.
#![no_std]
#![no_main]

use core::hint::black_box;
use translucent::extrapolate::default_coefficients;
use translucent::{DensityTable, Material, MultipleModel, Options, Prepared, default_density};

static RUNTIME_BYTES: [u8; 4] = [0; 4];

/// Entry point.
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let density = match DensityTable::try_from_bytes(black_box(&RUNTIME_BYTES[..])) {
        Ok(t) => t,
        Err(_) => default_density(),
    };
    let m = black_box(Material {
        sigma_t: [0.164, 0.26, 1.192],
        albedo: [0.95; 3],
        g: 0.3,
        eta: 1.3,
    });
    let p = Prepared::new(
        &m,
        &density,
        &default_coefficients(),
        &translucent::default_profiles(),
    );
    let opts = black_box(Options {
        samples: 8,
        multiple: true,
        multiple_model: MultipleModel::Profile,
        image_source: true,
        exit_tilt: true,
        // Behind black_box: both double-scattering models are linked (and, in no-panic,
        // proven free of panic paths).
        double_model: translucent::DoubleModel::Quadrature,
        // Behind black_box too: the rotated and the fixed nodes are both linked.
        rotation: Some(0.3),
    });
    size_common::run(|geo| p.evaluate(geo, &opts))
}
