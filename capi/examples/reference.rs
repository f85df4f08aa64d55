//! The Rust side of `examples/example.c`: the same queries through the kernel directly
//! (`Prepared::evaluate`, not the C layer), printed in the same format, so `.ci/run` can compare
//! the two outputs byte for byte.
//!
//! `cargo run -p translucent-c --example reference -- SCENE.blob`

use translucent::{
    Geometry, Material, Options, Prepared, Scene, Vec3, default_coefficients, default_density,
    default_profiles,
};

/// The example's linear congruential generator.
struct Lcg(u32);

impl Lcg {
    fn unit(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (self.0 >> 8) as f32 / 16_777_216.0
    }

    /// The C example's `query()`. Rust's `f32::sin`/`cos` call the platform's C library
    /// (`sinf`/`cosf`), as the example does, so both build the same geometry bits (the C side
    /// is compiled without floating-point contraction); any difference would show in the
    /// comparison.
    fn query(&mut self) -> Geometry {
        let ti = 1.4 * self.unit();
        let r = 4.0 * self.unit();
        let ts = std::f32::consts::TAU * self.unit();
        let to = 1.4 * self.unit();
        let po = std::f32::consts::TAU * self.unit();
        Geometry {
            xi: Vec3::ZERO,
            wi: Vec3::new(ti.sin(), 0.0, -ti.cos()),
            xo: Vec3::new(r * ts.cos(), r * ts.sin(), 0.0),
            wo: Vec3::new(to.sin() * po.cos(), to.sin() * po.sin(), to.cos()),
            n: Vec3::Z,
        }
    }
}

fn run(label: &str, p: &Prepared<'_>, rng: &mut Lcg) {
    for i in 0..64 {
        let e = p.evaluate(&rng.query(), &Options::default());
        let mut line = format!("{label} {i}");
        for x in e.double.iter().chain(&e.multiple) {
            line += &format!(" {:08x}", x.to_bits());
        }
        println!("{line}");
    }
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: reference SCENE.blob");
    let mut rng = Lcg(12345);
    let fig1 = Material {
        sigma_t: [0.164, 0.26, 1.192],
        albedo: [0.95; 3],
        g: 0.3,
        eta: 1.3,
    };
    let p = Prepared::try_new(
        &fig1,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
    .expect("a physical material");
    run("default", &p, &mut rng);
    let bytes = std::fs::read(&path).expect("the blob");
    let scene = Scene::try_from_bytes(&bytes).expect("a valid blob");
    let q = scene
        .prepare(scene.find("fig1").expect("fig1"))
        .expect("prepared");
    run("scene", &q, &mut rng);
}
