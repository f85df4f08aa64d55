//! What the no_std consumers share: the panic handler and the evaluation loop at a geometry the
//! optimiser cannot see through.
#![no_std]

use core::hint::black_box;
use translucent::{Evaluation, Geometry, Vec3};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Calls `evaluate` forever at an opaque geometry and keeps each result.
pub fn run(evaluate: impl Fn(&Geometry) -> Evaluation) -> ! {
    let geo = black_box(Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(0.5, 0.0, -0.866),
        xo: Vec3::new(1.0, 0.5, 0.0),
        wo: Vec3::new(0.1, 0.2, 0.97),
        n: Vec3::Z,
    });
    loop {
        black_box(evaluate(&geo));
    }
}

/// Stops forever (a consumer's error path).
pub fn halt() -> ! {
    loop {
        black_box(0u32);
    }
}
