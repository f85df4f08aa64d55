//! Double scattering only from the embedded default density tables: no coefficient lookups,
//! no multiple scattering, no runtime loading, no image-source term.
#![no_std]
#![no_main]

use core::hint::black_box;
use translucent::{Geometry, Material, Options, Prepared, Vec3, default_density};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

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
