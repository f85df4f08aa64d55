//! The build-time choice, checked from the outside (`tests/tests/build_choice.rs`): prints the
//! embedded scene's materials and, for each, whether preparing it from the embedded blob and
//! from the same blob loaded at run time (path as the first argument) gives identical results.

use translucent::scene::embedded_scene;
use translucent::{Geometry, Options, Scene, Vec3};

fn main() {
    let embedded = embedded_scene();
    let path = std::env::args().nth(1).expect("usage: probe BLOB");
    let bytes = std::fs::read(&path).expect("blob readable");
    let loaded = Scene::try_from_bytes(&bytes).expect("blob valid");
    let geo = Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(0.5, 0.0, -0.866),
        xo: Vec3::new(1.0, 0.5, 0.0),
        wo: Vec3::new(0.1, 0.2, 0.97),
        n: Vec3::Z,
    };
    let opts = Options::default();
    for i in 0..embedded.len() {
        let name = embedded.material(i).expect("in range").name;
        let a = embedded.prepare(i).expect("prepares").evaluate(&geo, &opts);
        let b = loaded
            .prepare_named(name)
            .expect("same names")
            .evaluate(&geo, &opts);
        println!(
            "{name} {} {:?}",
            if a == b { "same" } else { "DIFFERENT" },
            a.orders_ge2()
        );
    }
    match embedded.prepare_named("not-in-the-scene") {
        Err(e) => println!("unknown: {e}"),
        Ok(_) => println!("unknown: prepared?!"),
    }
}
