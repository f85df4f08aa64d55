//! The owned holders (`translucent::owned`, feature `alloc`): a renderer keeps a loaded blob
//! and its prepared materials in one `'static`, `Send + Sync` struct, and what they evaluate
//! and sample is the borrowing values' result bit for bit.

use std::sync::Arc;

use translucent::owned::{NotInBytes, OwnedPrepared, OwnedProbeSampler, SharedScene};
use translucent::{
    DoubleModel, Evaluation, Geometry, Material, MultipleModel, Options, Prepared, Scene,
    SceneError, Vec3, default_coefficients, default_density, default_profiles,
};

fn blob() -> Vec<u8> {
    std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tables/scenes/paper.blob"
    ))
    .unwrap()
}

fn geometries() -> Vec<Geometry> {
    (0..40)
        .map(|i| {
            let t = i as f32 * 0.37;
            Geometry {
                xi: Vec3::ZERO,
                wi: Vec3::new((0.3 * t).sin(), 0.0, -(0.3 * t).cos()),
                xo: Vec3::new(t.cos() * 0.3 * t, t.sin() * 0.3 * t, 0.0),
                wo: Vec3::new(0.5 * (1.3 * t).cos(), 0.5 * (1.3 * t).sin(), 0.866),
                n: Vec3::Z,
            }
        })
        .collect()
}

fn bits(e: &Evaluation) -> Vec<u32> {
    e.double
        .iter()
        .chain(&e.multiple)
        .map(|x| x.to_bits())
        .collect()
}

fn option_sets() -> [Options; 3] {
    [
        Options::default(),
        Options::paper(),
        Options {
            double_model: DoubleModel::Table,
            multiple_model: MultipleModel::Profile,
            rotation: Some(0.3),
            ..Options::default()
        },
    ]
}

/// What the issue could not compile: the loaded bytes and the prepared materials in one struct
/// that outlives the buffer it was loaded from, moved to another thread.
struct Renderer {
    scene: SharedScene,
    materials: Vec<OwnedPrepared>,
    samplers: Vec<OwnedProbeSampler>,
}

fn assert_owned<T: 'static + Send + Sync + Clone>() {}

#[test]
fn holders_are_static_send_sync_and_their_size_is_printed() {
    assert_owned::<SharedScene>();
    assert_owned::<OwnedPrepared>();
    assert_owned::<OwnedProbeSampler>();
    println!(
        "size_of: Prepared {} B, OwnedPrepared {} B, ProbeSampler {} B, OwnedProbeSampler {} B, \
         SharedScene {} B",
        size_of::<Prepared<'static>>(),
        size_of::<OwnedPrepared>(),
        size_of::<translucent::sampling::ProbeSampler<'static>>(),
        size_of::<OwnedProbeSampler>(),
        size_of::<SharedScene>()
    );
    // The parked value plus the shared pointer and four table spans, nothing per table row.
    assert!(size_of::<OwnedPrepared>() <= size_of::<Prepared<'static>>() + 96);
}

#[test]
fn a_renderer_owns_its_scene_and_materials_and_they_evaluate_bit_for_bit() {
    let bytes = blob();
    let borrowed = Scene::try_from_bytes(&bytes).unwrap();
    let names: Vec<String> = borrowed.names().map(str::to_owned).collect();
    let renderer = {
        // The loaded buffer goes out of scope: the holders keep their own share.
        let loaded = blob();
        let scene = SharedScene::new(loaded).unwrap();
        let materials: Vec<OwnedPrepared> = (0..scene.scene().len())
            .map(|i| scene.prepare(i).unwrap())
            .collect();
        let samplers = materials.iter().map(|m| m.probe_sampler(0.99)).collect();
        Renderer {
            scene,
            materials,
            samplers,
        }
    };
    let renderer = std::thread::spawn(move || renderer).join().unwrap();
    assert_eq!(
        renderer.scene.scene().names().collect::<Vec<_>>(),
        names.iter().map(String::as_str).collect::<Vec<_>>()
    );
    let geos = geometries();
    let mut out = vec![Evaluation::default(); geos.len()];
    for (i, owned) in renderer.materials.iter().enumerate() {
        let p = borrowed.prepare(i).unwrap();
        assert_eq!(owned.validity(), p.validity());
        for opts in option_sets() {
            assert_eq!(owned.evaluate_many(&geos, &opts, &mut out), geos.len());
            for (g, e) in geos.iter().zip(&out) {
                let want = bits(&p.evaluate(g, &opts));
                assert_eq!(bits(&owned.evaluate(g, &opts)), want, "material {i}");
                assert_eq!(bits(e), want, "material {i}, batch");
            }
        }
        // The sampler: the same probes and densities as the borrowing one.
        let sampler = p.probe_sampler(0.99);
        let held = renderer.samplers[i].get();
        let (xi, n, wi) = (Vec3::ZERO, Vec3::Z, Vec3::new(0.5, 0.0, -0.866));
        for k in 0..64 {
            let u = [0.13, 0.37, 0.59, 0.83].map(|x: f32| (x + k as f32 * 0.618).fract());
            let (a, b) = (sampler.probe(xi, n, wi, u), held.probe(xi, n, wi, u));
            assert_eq!(a, b);
            if let Some(pr) = a {
                let xo = pr.start.lerp(pr.end, 0.5) * Vec3::new(1.0, 1.0, 0.0);
                assert_eq!(
                    sampler.pdf(xi, n, wi, xo, n).to_bits(),
                    held.pdf(xi, n, wi, xo, n).to_bits()
                );
            }
        }
    }
    // In another unit: the same as the borrowing call.
    let owned = renderer
        .scene
        .prepare_named_in_unit(&names[0], 0.001)
        .unwrap();
    let p = borrowed
        .prepare_in_unit(borrowed.find(&names[0]).unwrap(), 0.001)
        .unwrap();
    for g in &geos {
        assert_eq!(
            bits(&owned.evaluate(g, &Options::default())),
            bits(&p.evaluate(g, &Options::default()))
        );
    }
    // Clones share the bytes.
    let again = renderer.materials[0].clone();
    assert_eq!(
        bits(&again.evaluate(&geos[3], &Options::default())),
        bits(&renderer.materials[0].evaluate(&geos[3], &Options::default()))
    );
}

#[test]
fn materials_over_the_embedded_tables_are_held_as_they_are() {
    let m = Material {
        sigma_t: [0.8, 1.1, 1.6],
        albedo: [0.99, 0.9, 0.6],
        g: 0.7,
        eta: 1.4,
    };
    let p = Prepared::new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    let owned = OwnedPrepared::from(p);
    for g in &geometries() {
        for opts in option_sets() {
            assert_eq!(bits(&owned.evaluate(g, &opts)), bits(&p.evaluate(g, &opts)));
        }
    }
    // Tables outside the shared bytes given: refused, not read.
    let unrelated: Arc<[u8]> = Arc::from(blob());
    assert_eq!(OwnedPrepared::new(&p, &unrelated).err(), Some(NotInBytes));
    // A material prepared from a borrow of shared bytes is accepted by `new`.
    let scene = Scene::try_from_bytes(&unrelated).unwrap();
    let q = scene.prepare(0).unwrap();
    let held = OwnedPrepared::new(&q, &unrelated).unwrap();
    assert_eq!(
        bits(&held.evaluate(&geometries()[5], &Options::default())),
        bits(&q.evaluate(&geometries()[5], &Options::default()))
    );
}

#[test]
fn bad_blobs_and_names_are_typed_errors() {
    let bytes = blob();
    let short = bytes[..bytes.len() / 2].to_vec();
    assert!(SharedScene::new(short).is_err());
    let mut flipped = bytes.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 0x40;
    assert!(SharedScene::new(flipped).is_err());
    let scene = SharedScene::new(bytes).unwrap();
    match scene.prepare_named("no such material") {
        Err(SceneError::UnknownMaterial(asked)) => assert_eq!(asked.as_str(), "no such material"),
        other => panic!("expected UnknownMaterial, got {other:?}"),
    }
    assert!(matches!(
        scene.prepare(usize::MAX),
        Err(SceneError::IndexOutOfRange(_))
    ));
    assert!(matches!(
        scene.prepare_in_unit(0, f32::NAN),
        Err(SceneError::BadUnit)
    ));
}

#[test]
fn debug_output_names_the_bytes_by_length_only() {
    let scene = SharedScene::new(blob()).unwrap();
    let text = format!("{scene:?}");
    assert!(
        text.starts_with("SharedScene") && text.len() < 200,
        "{text}"
    );
    let p = format!("{:?}", scene.prepare(0).unwrap());
    assert!(
        p.contains("shared_bytes") && p.len() < 20_000,
        "{} characters",
        p.len()
    );
}
