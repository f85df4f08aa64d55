//! `Options::rotation`: with a fresh Cranley–Patterson offset per call, the average of many
//! evaluations converges to the integral, where the fixed nodes keep their error at every call
//! (a progressive renderer would converge to the fixed nodes' value). Tolerances: 4 standard
//! errors of the mean over the rotations (seeded), plus the reference's own convergence where
//! the reference is a fixed-node value (the table model at 4096 samples: 1e−3, from
//! `bssrdf.rs`'s convergence test).

use baker::double_accuracy::{Case, kernel_geometry, prepared};
use baker::exact::{self, Tolerance};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use translucent::{DoubleModel, Options};

fn cases() -> [Case; 3] {
    let c = |g, eta, r, theta_s, theta_o, phi_o| Case {
        albedo: 0.9,
        g,
        eta,
        theta_i: 30.0,
        r,
        theta_s,
        theta_o,
        phi_o,
    };
    [
        c(0.3, 1.3, 0.8, 20.0, 40.0, 150.0),
        c(0.9, 1.0, 0.5, 0.0, 40.0, 3.0),
        c(-0.3, 1.5, 3.0, 90.0, 60.0, 45.0),
    ]
}

/// Mean and standard error of `n` rotated evaluations.
fn rotated_mean(c: &Case, opts: Options, n: usize, seed: u64) -> (f64, f64) {
    let p = prepared(c);
    let geo = kernel_geometry(c);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let u = (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        let v = f64::from(
            p.evaluate_channel(
                &geo,
                &Options {
                    rotation: Some(u),
                    ..opts
                },
                0,
            )
            .0,
        );
        s += v;
        s2 += v * v;
    }
    let mean = s / n as f64;
    let var = (s2 / n as f64 - mean * mean).max(0.0);
    (mean, (var / n as f64).sqrt())
}

#[test]
fn rotated_evaluations_average_to_the_integral() {
    for (i, c) in cases().iter().enumerate() {
        for model in [DoubleModel::Table, DoubleModel::Quadrature] {
            let base = Options {
                multiple: false,
                double_model: model,
                ..Options::default()
            };
            let geo = kernel_geometry(c);
            let fixed8 = f64::from(prepared(c).evaluate_channel(&geo, &base, 0).0);
            let (mean8, se8) = rotated_mean(c, base, 4000, 7 + i as u64);
            // The reference: the table model converged at 4096 fixed samples; the quadrature's
            // outer integral converged by its own rotated mean at 15 samples, the most that keep
            // the inner rule of 8 samples (`nested::inner_counts` per strategy below 16: the
            // rotation averages the outer rule only), printed beside the exact value.
            let (reference, se_ref, allowance) = match model {
                DoubleModel::Table => {
                    let v = prepared(c)
                        .evaluate_channel(
                            &geo,
                            &Options {
                                samples: 4096,
                                ..base
                            },
                            0,
                        )
                        .0;
                    (f64::from(v), 0.0, 1e-3)
                }
                DoubleModel::Quadrature => {
                    let (m, se) = rotated_mean(
                        c,
                        Options {
                            samples: 15,
                            ..base
                        },
                        2000,
                        70 + i as u64,
                    );
                    (m, se, 0.0)
                }
            };
            let exact = exact::double(&c.channel(), &c.geometry(), Tolerance::FINE).total();
            println!(
                "case {i} {model:?}: fixed 8 samples {:.4}, rotated mean {:.4} ± {:.4}, reference {:.4} ± {:.4} (of exact)",
                fixed8 / exact,
                mean8 / exact,
                se8 / exact,
                reference / exact,
                se_ref / exact
            );
            let tol = 4.0 * (se8 * se8 + se_ref * se_ref).sqrt() + allowance * reference;
            assert!(
                (mean8 - reference).abs() <= tol,
                "case {i} {model:?}: {mean8} against {reference} (tolerance {tol})"
            );
        }
    }
}

#[test]
fn rotations_at_the_edges_are_finite() {
    let c = cases()[1];
    let (p, geo) = (prepared(&c), kernel_geometry(&c));
    for model in [DoubleModel::Table, DoubleModel::Quadrature] {
        for r in [
            0.0,
            0.999_999_9,
            1.0,
            7.25,
            -0.25,
            f32::NAN,
            f32::INFINITY,
            -1e30,
        ] {
            for samples in [1, 8, 32, 100] {
                let o = Options {
                    samples,
                    rotation: Some(r),
                    double_model: model,
                    ..Options::default()
                };
                let e = p.evaluate(&geo, &o);
                assert!(
                    e.double
                        .iter()
                        .chain(&e.multiple)
                        .all(|x| x.is_finite() && *x >= 0.0),
                    "{model:?} rotation {r} samples {samples}: {e:?}"
                );
            }
        }
        // ξ is taken modulo 1.
        let at = |r| {
            p.evaluate(
                &geo,
                &Options {
                    rotation: Some(r),
                    double_model: model,
                    ..Options::default()
                },
            )
        };
        assert_eq!(at(0.25), at(1.25));
    }
}
