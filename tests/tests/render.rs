//! `baker render-beam` (`baker::render`): the output's shape on a small render, and the image
//! detector's physics — the simulator's single-scattering image summed over the picture equals
//! the exact quadrature along the beam within 4 standard errors of the batches (the quadrature's
//! own error, a midpoint rule of 400 steps per pixel along 40 mean free paths, is far below).

use baker::progress::Progress;
use baker::render::{BeamOptions, render_beam, total};
use translucent::baked::Grid;

fn small() -> BeamOptions {
    BeamOptions {
        pixels: 24,
        supersample: 1,
        photons: 200_000,
        batches: 8,
        baked: Vec::new(),
        ..BeamOptions::figure7(2)
    }
}

#[test]
fn a_small_render_has_every_image_and_a_png_and_summary_of_the_right_shape() {
    // With the baked table's row (one bake of the material, a few seconds).
    let o = BeamOptions {
        baked: vec![Grid::Compact],
        ..small()
    };
    let b = render_beam(&o, &mut Progress::hidden()).unwrap();
    let names: Vec<&str> = b.models.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "reference (simulator)",
            "kernel (default)",
            "kernel (baked table)",
            "kernel (paper's method)",
            "classical dipole",
            "better dipole"
        ]
    );
    for m in &b.models {
        assert_eq!(m.ge2.len(), 24 * 24);
        assert_eq!(m.all.len(), 24 * 24);
        assert!(
            m.all.iter().flatten().all(|v| v.is_finite() && *v >= 0.0),
            "{}",
            m.name
        );
    }
    // Double scattering apart: the kernel's modes, not the baked table or the dipoles.
    let apart: Vec<bool> = b.models.iter().map(|m| m.single_double.is_some()).collect();
    assert_eq!(apart, [true, true, false, true, false, false]);
    // Only the baked table is prepared before its images.
    let prepared: Vec<bool> = b
        .models
        .iter()
        .map(|m| m.prepare_seconds.is_some())
        .collect();
    assert_eq!(prepared, [false, false, true, false, false, false]);
    // The table, baked from the default evaluation, close to it in the image's orders ≥ 2
    // (both noise-free): within 5 %, above the largest `∫|baked − default|` of docs/baked.md's
    // 18 materials over the surface and the hemisphere (4.3 % of R≥2).
    let dev = baker::render::energy_error(&b.models[2].ge2, &b.models[1].ge2);
    assert!(dev < 0.05, "{dev}");
    let png = b.png().unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, at bytes 16..24: 4 panels and 6 rows of 24 px.
    let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((w, h), (4 * 24 + 5 * 4, 6 * 24 + 7 * 4 + 12 + 4));
    let md = b.summary("test", "beam.png");
    for m in &b.models {
        assert!(md.contains(&format!("| {} |", m.name)), "{md}");
    }
    assert!(md.contains("(bake "), "{md}");
}

#[test]
fn the_reference_single_scattering_image_sums_to_the_exact_one() {
    for o in [
        small(),
        BeamOptions {
            g: 0.5,
            eta: 1.3,
            camera_deg: 30.0,
            ..small()
        },
    ] {
        let b = render_beam(&o, &mut Progress::hidden()).unwrap();
        let pixel = 2.0 * o.half_width / o.pixels as f64;
        let (sim, exact) = (total(&b.reference_single, pixel), total(&b.single, pixel));
        for c in 0..3 {
            println!(
                "g {} η {} camera {}°, channel {c}: simulator {:.4e} ± {:.1e}, exact {:.4e}",
                o.g, o.eta, o.camera_deg, sim[c], b.single_stderr[c], exact[c]
            );
            assert!(
                (sim[c] - exact[c]).abs() <= 4.0 * b.single_stderr[c],
                "channel {c}: {} vs {} ± {}",
                sim[c],
                exact[c],
                b.single_stderr[c]
            );
        }
    }
}
