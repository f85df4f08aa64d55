//! `baker render-beam` (`baker::render`): the output's shape on a small render, and the image
//! detector's physics — the simulator's single-scattering image summed over the picture equals
//! the exact quadrature along the beam within 4 standard errors of the batches (the quadrature's
//! own error, a midpoint rule of 400 steps per pixel along 40 mean free paths, is far below).

use baker::progress::Progress;
use baker::render::{BeamOptions, render_beam, total};

fn small() -> BeamOptions {
    BeamOptions {
        pixels: 24,
        supersample: 1,
        photons: 200_000,
        batches: 8,
        ..BeamOptions::figure7(2)
    }
}

#[test]
fn a_small_render_has_every_image_and_a_png_and_summary_of_the_right_shape() {
    let o = small();
    let b = render_beam(&o, &mut Progress::hidden()).unwrap();
    assert_eq!(b.models.len(), 5);
    for m in &b.models {
        assert_eq!(m.ge2.len(), 24 * 24);
        assert_eq!(m.all.len(), 24 * 24);
        assert!(
            m.all.iter().flatten().all(|v| v.is_finite() && *v >= 0.0),
            "{}",
            m.name
        );
    }
    assert!(b.models[3].single_double.is_none() && b.models[1].single_double.is_some());
    let png = b.png().unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, at bytes 16..24: 4 panels and 5 rows of 24 px.
    let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((w, h), (4 * 24 + 5 * 4, 5 * 24 + 6 * 4 + 12 + 4));
    let md = b.summary("test", "beam.png");
    for m in &b.models {
        assert!(md.contains(&format!("| {} |", m.name)), "{md}");
    }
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
