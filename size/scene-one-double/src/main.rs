//! A one-material scene blob embedded at build time (TRANSLUCENT_SCENE_BLOB), double scattering
//! only: no multiple scattering, no default tables, no runtime loading, no image-source term.
#![no_std]
#![no_main]

use core::hint::black_box;
use translucent::scene::embedded_scene;
use translucent::{Geometry, Options, Vec3};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Entry point.
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let Ok(p) = embedded_scene().prepare(black_box(0)) else {
        loop {}
    };
    let geo = black_box(Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(0.5, 0.0, -0.866),
        xo: Vec3::new(1.0, 0.5, 0.0),
        wo: Vec3::new(0.1, 0.2, 0.97),
        n: Vec3::Z,
    });
    let opts = black_box(Options::default());
    loop {
        black_box(p.evaluate(&geo, &opts));
    }
}
