//! A one-material scene blob embedded at build time (TRANSLUCENT_SCENE_BLOB), no default
//! tables, no runtime loading, no image-source term; with multiple scattering in `scene-one`,
//! double scattering only in `scene-one-double` (the same source, built without `multiple`).
#![no_std]
#![no_main]

use core::hint::black_box;
use translucent::Options;
use translucent::scene::embedded_scene;

/// Entry point.
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let Ok(p) = embedded_scene().prepare(black_box(0)) else {
        size_common::halt()
    };
    let opts = black_box(Options::default());
    size_common::run(|geo| p.evaluate(geo, &opts))
}
