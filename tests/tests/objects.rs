//! `baker render` (`baker::objects`): where the kernel's flat-surface model is exact — a thick
//! flat slab, a large sphere — the volumetric path-traced reference and the kernel rendered by
//! probe sampling must agree, which checks both renderers (the reference's light paths through
//! faces and through the sphere, the probe estimator); and the command's outputs have their
//! documented shape. Fixed seeds; tolerances 4σ of the two estimates plus the kernel's own
//! energy closure (2 %, `baker energy`).

use baker::objects::{ObjectOptions, ObjectScene, Shape, paper_scenes, png, render_scene, summary};

/// The mean over the image and its standard error, channel 0, of render `i`.
fn mean(r: &baker::objects::SceneRenders, i: usize) -> (f64, f64) {
    let m = &r.renders[i];
    let n = m.image.len() as f64;
    let mean = m.image.iter().map(|v| v[0]).sum::<f64>() / n;
    let se = m.stderr.iter().map(|v| v[0] * v[0]).sum::<f64>().sqrt() / n;
    (mean, se)
}

fn options(scene: ObjectScene, half_view: f64, spp: usize) -> ObjectOptions {
    let mut o = ObjectOptions::paper(2);
    o.scenes = vec![scene];
    o.pixels = 2;
    o.half_view = half_view;
    o.model_spp = spp;
    o.reference_spp = spp;
    o
}

fn agree(o: &ObjectOptions, allowance: f64) {
    let r = render_scene(o, &o.scenes[0]).unwrap();
    let (reference, se_r) = mean(&r, 0);
    let (kernel, se_k) = mean(&r, 1);
    let sigma = (se_r * se_r + se_k * se_k).sqrt();
    println!(
        "{}: reference {reference:.5} ± {se_r:.5}, kernel {kernel:.5} ± {se_k:.5}, ratio {:.4}",
        o.scenes[0].name,
        kernel / reference
    );
    assert!(
        (kernel - reference).abs() <= 4.0 * sigma + allowance * reference,
        "kernel {kernel} against reference {reference} (σ {sigma})"
    );
}

#[test]
fn on_a_thick_flat_slab_the_reference_and_the_kernel_agree() {
    let slab = ObjectScene {
        name: "flat slab".into(),
        // No groove (depth 0): a box 120 × 120 × 60 mean free paths, seen at its centre.
        shape: Shape::GroovedSlab {
            half_width: 60.0,
            half_thickness: 30.0,
            groove_half_width: 1.0,
            groove_depth: 0.0,
        },
        sigma_t: [1.0; 3],
        albedo: [0.9; 3],
        g: 0.5,
        eta: 1.3,
    };
    agree(&options(slab, 2.0, 1500), 0.02);
}

#[test]
fn under_a_large_sphere_surface_single_scattering_matches_the_closed_form() {
    // Albedo 0.05: single scattering dominates, lit through the sphere's curved boundary (the
    // reference's meridian-plane roots and ray-tube spreading) against the kernel's closed form.
    let sphere = ObjectScene {
        name: "large sphere".into(),
        shape: Shape::Sphere { radius: 200.0 },
        sigma_t: [1.0; 3],
        albedo: [0.05; 3],
        g: 0.0,
        eta: 1.3,
    };
    agree(&options(sphere, 1.0, 1500), 0.02);
}

#[test]
fn the_quick_outputs_have_their_documented_shape() {
    let mut o = ObjectOptions::paper(2).quick();
    o.pixels = 6;
    o.model_spp = 2;
    o.reference_spp = 2;
    o.scenes = paper_scenes()
        .into_iter()
        .filter(|s| s.name == "sphere-fig8" || s.name == "slab-fig8")
        .collect();
    let all: Vec<_> = o
        .scenes
        .iter()
        .map(|s| render_scene(&o, s).unwrap())
        .collect();
    for r in &all {
        assert_eq!(r.renders.len(), 5);
        for m in &r.renders {
            assert_eq!(m.image.len(), 36);
            assert!(m.image.iter().flatten().all(|v| v.is_finite() && *v >= 0.0));
        }
    }
    // The slab has pixels on its thin part, the sphere none.
    assert!(all[1].thin.iter().any(|&t| t) && !all[0].thin.iter().any(|&t| t));
    let bytes = png(&all.iter().collect::<Vec<_>>(), o.pixels).unwrap();
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    // Six panels and seven gaps of 3 pixels; two rows, three gaps and the colour bar.
    assert_eq!(
        (info.width, info.height),
        (6 * 6 + 7 * 3, 2 * 6 + 3 * 3 + 8 + 3)
    );
    let md = summary(&o, &all, "test", &["sphere.png", "slab.png"]);
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| sphere-fig8 |"))
            .count(),
        5
    );
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| slab-fig8 |"))
            .count(),
        5
    );
}

/// Reciprocity: the object's total light towards the camera, `∫ L dA⊥` over the image, is the
/// same with the camera and the light exchanged. The camera side of the reference is sampled
/// (free flights, Fresnel reflection), its light side deterministic (entry points, internal
/// reflections before the first scattering); this checks one against the other, on the thin
/// slab (total internal reflection at its walls) and on a sphere. No environment.
#[test]
fn the_reference_is_reciprocal() {
    let c = [0.0, -0.766, 0.643];
    let l = [-0.45, -0.25, 1.0];
    for (shape, sigma_t) in [
        (paper_scenes()[5].shape, 0.25),
        (Shape::Sphere { radius: 5.0 }, 1.0),
    ] {
        let scene = ObjectScene {
            name: "reciprocity".into(),
            shape,
            sigma_t: [sigma_t; 3],
            albedo: [0.9; 3],
            g: 0.5,
            eta: 1.3,
        };
        let mut totals = Vec::new();
        for (cam, light) in [(c, l), (l, c)] {
            let mut o = options(scene.clone(), 10.0, 200);
            o.pixels = 20;
            o.to_camera = cam;
            o.to_light = light;
            o.environment = 0.0;
            let r = render_scene(&o, &scene).unwrap();
            let (m, se) = mean(&r, 0);
            let k = (o.pixels * o.pixels) as f64 * o.pixel_area();
            totals.push((m * k, se * k));
        }
        let ((a, sa), (b, sb)) = (totals[0], totals[1]);
        let sigma = (sa * sa + sb * sb).sqrt();
        println!("{shape:?}: {a:.4} ± {sa:.4} against {b:.4} ± {sb:.4}");
        assert!(
            (a - b).abs() <= 4.0 * sigma,
            "{a} ± {sa} against {b} ± {sb}"
        );
    }
}
