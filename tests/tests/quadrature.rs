//! The table-free double-scattering model (`DoubleModel::Quadrature`, `kernel/src/nested.rs`):
//! against the exact reference (`baker::exact`), and at the edges of its domain.
//!
//! Tolerances. The model is the exact two-collision integral evaluated by a fixed nested
//! Gauss–Legendre quadrature, so its error is the quadrature's: `baker double-accuracy`
//! measures it over 200 seeded off-singular geometries at median 0.3 %, worst 3.4 % with 8
//! samples (8 outer nodes in the envelope map, inner nodes `[5, 3, 3, 5, 5]` per strategy,
//! 5 each for `g ≥ 0.7`, `[4, 2, 2, 4, 4]` on the reflected flights' range of partial reflection) and 0.1 %, 1.1 %
//! with 16. The test takes the first 60 of the same geometries and requires the goals
//! at both: 2 % for the median, 5 % for the worst (before the critical-angle split the 8-sample
//! worst was 5.7 % and the guard 6 %). The computation is deterministic, so there is no noise
//! to allow for.
//! `cargo test -p translucent-tests --test quadrature -- --nocapture` prints the figures.

use baker::double_accuracy::{cases, kernel_geometry, prepared};
use baker::exact::{self, Tolerance};
use translucent::{
    DoubleModel, Evaluation, Geometry, Material, Options, Prepared, Vec3, default_coefficients,
    default_density, default_profiles,
};
use translucent_tests::{dir, finite_non_negative};

fn quadrature(samples: u32) -> Options {
    Options {
        samples,
        multiple: false,
        double_model: DoubleModel::Quadrature,
        ..Options::default()
    }
}

#[test]
fn agrees_with_the_exact_double_scattering() {
    let exact: Vec<f64> = cases(200, 2026)
        .iter()
        .take(60)
        .map(|c| exact::double(&c.channel(), &c.geometry(), Tolerance::FINE).total())
        .collect();
    for (samples, worst_guard) in [(8, 0.05), (16, 0.05)] {
        let mut errors: Vec<(f64, usize)> = cases(200, 2026)
            .iter()
            .zip(&exact)
            .enumerate()
            .map(|(i, (c, exact))| {
                let k = f64::from(
                    prepared(c)
                        .evaluate_channel(&kernel_geometry(c), &quadrature(samples), 0)
                        .0,
                );
                ((k / exact - 1.0).abs(), i)
            })
            .collect();
        errors.sort_by(|a, b| a.0.total_cmp(&b.0));
        let median = errors[errors.len() / 2].0;
        let worst = errors[errors.len() - 1];
        println!(
            "quadrature model, {samples} samples: median |err| {:.2} %, worst {:.2} % (case {})",
            100.0 * median,
            100.0 * worst.0,
            worst.1
        );
        assert!(median <= 0.02, "{samples} samples: median {median}");
        assert!(worst.0 <= worst_guard, "{samples} samples: worst {worst:?}");
    }
}

fn grey(g: f32, eta: f32) -> Material {
    Material {
        sigma_t: [1.0, 2.5, 0.3],
        albedo: [0.9; 3],
        g,
        eta,
    }
}

fn at(m: &Material, geo: &Geometry, opts: &Options) -> Evaluation {
    Prepared::new(
        m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
    .evaluate(geo, opts)
}

/// The singular and extreme geometries of the BSSRDF's domain: finite, non-negative values for
/// every `g` and `η` at the ends of their ranges.
#[test]
fn finite_at_the_edges() {
    let base = Geometry {
        xi: Vec3::ZERO,
        wi: dir(30.0, 0.0, false),
        xo: Vec3::new(0.7, 0.3, 0.0),
        wo: dir(40.0, 120.0, true),
        n: Vec3::Z,
    };
    let geometries = [
        base,
        // xo = xi: both rays start on the axis.
        Geometry {
            xo: Vec3::ZERO,
            ..base
        },
        // The outgoing refracted ray crosses the incident one (log singularity) ...
        Geometry {
            xo: Vec3::new(0.5, 0.0, 0.0),
            wo: dir(40.0, 0.0, true),
            ..base
        },
        // ... and runs along it (normal incidence, normal exit at the entry point).
        Geometry {
            wi: -Vec3::Z,
            xo: Vec3::ZERO,
            wo: Vec3::Z,
            ..base
        },
        // Grazing in and out, far away, very close.
        Geometry {
            wi: dir(89.99, 0.0, false),
            wo: dir(89.99, 180.0, true),
            ..base
        },
        Geometry {
            xo: Vec3::new(1e3, 0.0, 0.0),
            ..base
        },
        Geometry {
            xo: Vec3::new(1e-7, 0.0, 0.0),
            ..base
        },
    ];
    for g in [-0.9999f32, -0.5, 0.0, 1e-7, 0.5, 0.95, 0.9999] {
        for eta in [1.0f32, 1.0 + 1e-6, 1.5, 0.7, 3.0] {
            for geo in &geometries {
                for samples in [1, 8, 16, 1000] {
                    let e = at(&grey(g, eta), geo, &quadrature(samples));
                    assert!(
                        finite_non_negative(&e),
                        "g {g} η {eta} {geo:?} {samples}: {e:?}"
                    );
                }
            }
        }
    }
    // No samples: zeros. Above two panels of 16 outer nodes (32 samples): 32.
    let m = grey(0.3, 1.3);
    assert_eq!(at(&m, &base, &quadrature(0)), Evaluation::default());
    assert_eq!(
        at(&m, &base, &quadrature(1000)),
        at(&m, &base, &quadrature(32))
    );
    assert_ne!(
        at(&m, &base, &quadrature(31)),
        at(&m, &base, &quadrature(32))
    );
    // Far away the value decays to (nearly) nothing.
    let far = at(
        &m,
        &Geometry {
            xo: Vec3::new(1e3, 0.0, 0.0),
            ..base
        },
        &quadrature(8),
    );
    assert!(far.double.iter().all(|&x| x < 1e-30), "{far:?}");
}

/// No jumps where a branch changes: `g` across 0, `η` across 1 (where the reflected flights
/// switch on), within f32 rounding and the reflectance's own size at `η = 1 + 10⁻⁶`.
#[test]
fn continuous_across_special_values() {
    let geo = Geometry {
        xi: Vec3::ZERO,
        wi: dir(30.0, 0.0, false),
        xo: Vec3::new(0.7, 0.3, 0.0),
        wo: dir(40.0, 120.0, true),
        n: Vec3::Z,
    };
    let opts = quadrature(8);
    let rel = |a: &Evaluation, b: &Evaluation| {
        (0..3)
            .map(|c| ((a.double[c] - b.double[c]) / b.double[c]).abs())
            .fold(0.0f32, f32::max)
    };
    let zero = at(&grey(0.0, 1.3), &geo, &opts);
    for g in [-1e-7f32, 1e-7] {
        let d = rel(&at(&grey(g, 1.3), &geo, &opts), &zero);
        assert!(d < 1e-4, "g {g}: {d}");
    }
    let one = at(&grey(0.3, 1.0), &geo, &opts);
    let d = rel(&at(&grey(0.3, 1.0 + 1e-6), &geo, &opts), &one);
    assert!(d < 1e-4, "η 1 + 1e-6: {d}");
}

/// `Prepared::double_evaluations`: fixed by the options and the material, three times one
/// channel's work for three distinct `σt` and once for a grey one, the internally reflected
/// flights' ranges only at `η ≠ 1` with the image source on, zero for the table model and for
/// no samples; and the evaluation costs about what it says (timed in `baker bench-kernel`, not
/// here).
#[test]
fn double_evaluations_follow_the_rule() {
    let prepare = |m: &Material| {
        Prepared::new(
            m,
            &default_density(),
            &default_coefficients(),
            &default_profiles(),
        )
    };
    let three = prepare(&grey(0.3, 1.3));
    let one = prepare(&Material {
        sigma_t: [1.0; 3],
        ..grey(0.3, 1.3)
    });
    let opts = quadrature(8);
    // Two steps of four outer points; per point the direct range (16 nodes at g = 0.3), the
    // totally reflected (16) and the partially reflected one (12).
    assert_eq!(one.double_evaluations(&opts), 2 * (16 + 16 + 12));
    assert_eq!(three.double_evaluations(&opts), 3 * 2 * (16 + 16 + 12));
    let no_image = Options {
        image_source: false,
        ..opts
    };
    assert_eq!(one.double_evaluations(&no_image), 2 * 16);
    let matched = prepare(&Material {
        sigma_t: [1.0; 3],
        ..grey(0.3, 1.0)
    });
    assert_eq!(matched.double_evaluations(&opts), 2 * 16);
    assert_eq!(one.double_evaluations(&quadrature(0)), 0);
    let table = Options {
        double_model: DoubleModel::Table,
        ..opts
    };
    assert_eq!(one.double_evaluations(&table), 0);
    // More samples, more work, never less.
    let mut last = 0;
    for n in 1..=40 {
        let w = one.double_evaluations(&quadrature(n));
        assert!(w >= last, "samples {n}: {w} < {last}");
        last = w;
    }
}
