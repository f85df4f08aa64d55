//! The kernel's BSSRDF: double scattering against the simulator where the model is exact up to
//! the lobe fit (η = 1, NOTES §3), convergence in the sample count, and the documented edge
//! behaviour for every kind of bad input.

use baker::{compare, correlation, sim};
use translucent::extrapolate::default_coefficients;
use translucent::{
    DoubleModel, Evaluation, Geometry, Material, Options, Prepared, Vec3, default_density,
    default_profiles,
};

fn prepared(albedo: f32, g: f32, eta: f32, sigma_t: [f32; 3]) -> Prepared<'static> {
    let m = Material {
        sigma_t,
        albedo: [albedo; 3],
        g,
        eta,
    };
    Prepared::new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
}

#[test]
fn double_scattering_matches_the_simulator_at_eta_one() {
    // η = 1: the half-space is convex, so the table integrated along the refracted ray is the
    // exact double scattering up to the HG fit of the lobe (and the table's interpolation,
    // ~0.5 %), and the quadrature model is it up to its quadrature. The model allowance is 3 %
    // on the energy-weighted sum over the grid; the statistical part is 4 standard errors of
    // that sum.
    let grid = sim::grid::Grid {
        r: vec![0.2, 0.6, 1.0, 2.0],
        theta_s_deg: vec![0.0, 90.0, 180.0],
        theta_o_bins: 3,
        phi_o_bins: 8,
        ..sim::grid::Grid::paper()
    };
    for (g, theta_i) in [(0.0, 0.0), (0.6, 50.0)] {
        let cfg = sim::Config {
            material: sim::Material {
                albedo: 0.5,
                g,
                eta: 1.0,
            },
            theta_i_deg: vec![theta_i],
            grid: Some(grid.clone()),
            photons: 150_000,
            seed: 21,
            orders: 3,
            max_order: 10_000,
            skip_attenuation: 1e-6,
            threads: 2,
        };
        let out = sim::run(&cfg, |_, _, _| {}).unwrap();
        let bins = correlation::bins(&grid, &out.angles[0]);
        let p = prepared(0.5, g as f32, 1.0, [1.0; 3]);
        for double_model in [DoubleModel::Quadrature, DoubleModel::Table] {
            let k = compare::kernel_bins(
                &p,
                &grid,
                theta_i,
                &Options {
                    samples: 16,
                    multiple: false,
                    image_source: false,
                    double_model,
                    ..Options::default()
                },
            );
            let (mut sk, mut ss, mut var) = (0.0, 0.0, 0.0);
            for (b, kv) in bins.iter().zip(&k) {
                sk += b.measure * kv[0];
                ss += b.measure * b.x;
                var += (b.measure * b.sx).powi(2);
            }
            let ratio = sk / ss;
            let sigma = var.sqrt() / ss;
            println!(
                "g = {g}, θi = {theta_i}, {double_model:?}: kernel / simulator = {ratio:.4} ± {sigma:.4}"
            );
            assert!(
                (ratio - 1.0).abs() < 0.03 + 4.0 * sigma,
                "{double_model:?}: {ratio} ± {sigma}"
            );
        }
    }
}

#[test]
fn the_line_integral_converges_in_the_sample_count() {
    // The table model against 1024 samples, including a ray that crosses the incident axis (log
    // singularity). (The quadrature model uses at most 32; `tests/tests/quadrature.rs` measures
    // it against the exact reference.)
    let p = prepared(0.9, 0.3, 1.3, [1.0; 3]);
    let wi = Vec3::new(0.5, 0.0, -0.866);
    for (xo, wo) in [
        (Vec3::new(0.8, 0.3, 0.0), Vec3::new(0.2, 0.1, 0.97)),
        (Vec3::new(0.5, 0.0, 0.0), Vec3::new(-0.6, 0.0, 0.8)),
        (Vec3::new(3.0, -1.0, 0.0), Vec3::new(0.0, 0.6, 0.8)),
    ] {
        let geo = Geometry {
            xi: Vec3::ZERO,
            wi,
            xo,
            wo: wo.normalize(),
            n: Vec3::Z,
        };
        let eval = |n| {
            p.evaluate(
                &geo,
                &Options {
                    samples: n,
                    multiple: false,
                    image_source: false,
                    double_model: DoubleModel::Table,
                    ..Options::default()
                },
            )
            .double[0]
        };
        let reference = eval(1024);
        let e8 = (eval(8) / reference - 1.0).abs();
        let e32 = (eval(32) / reference - 1.0).abs();
        println!("{xo:?}: 8 samples {e8:.2e}, 32 samples {e32:.2e}");
        assert!(reference > 0.0 && e32 < 0.02 && e8 < 0.1, "{e8} {e32}");
    }
}

#[test]
fn edges_give_zero_or_finite_non_negative_values() {
    let p = prepared(0.95, 0.3, 1.3, [0.164, 0.26, 1.192]);
    let ok = Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(0.3, 0.0, -0.95).normalize(),
        xo: Vec3::new(1.0, 0.5, 0.0),
        wo: Vec3::new(0.1, 0.2, 0.97).normalize(),
        n: Vec3::Z,
    };
    let opts = Options::default();
    let v = p.evaluate(&ok, &opts);
    assert!(v.double.iter().all(|x| *x > 0.0) && v.multiple.iter().all(|x| *x >= 0.0));
    let zero = |g: Geometry, o: &Options| {
        let e = p.evaluate(&g, o);
        e.double == [0.0; 3] && e.multiple == [0.0; 3]
    };
    // Opposite hemispheres, zero or NaN directions, no samples: zeros.
    assert!(zero(Geometry { wi: -ok.wi, ..ok }, &opts));
    assert!(zero(Geometry { wo: -ok.wo, ..ok }, &opts));
    assert!(zero(
        Geometry {
            wi: Vec3::ZERO,
            ..ok
        },
        &opts
    ));
    assert!(zero(
        Geometry {
            n: Vec3::ZERO,
            ..ok
        },
        &opts
    ));
    assert!(zero(
        Geometry {
            xo: Vec3::splat(f32::NAN),
            ..ok
        },
        &opts
    ));
    assert!(zero(
        Geometry {
            wo: Vec3::splat(f32::NAN),
            ..ok
        },
        &opts
    ));
    assert!(zero(
        ok,
        &Options {
            samples: 0,
            ..Options::default()
        }
    ));
    // One channel alone is that channel of the full evaluation; no fourth channel.
    for c in 0..3 {
        assert_eq!(
            p.evaluate_channel(&ok, &opts, c),
            (v.double[c], v.multiple[c])
        );
    }
    assert_eq!(p.evaluate_channel(&ok, &opts, 3), (0.0, 0.0));
    // Non-unit directions are normalised.
    let scaled = p.evaluate(
        &Geometry {
            wi: ok.wi * 7.0,
            wo: ok.wo * 0.01,
            ..ok
        },
        &opts,
    );
    for c in 0..3 {
        assert!((scaled.double[c] / v.double[c] - 1.0).abs() < 1e-4);
    }
    // Grazing, normal, coincident points, far points, huge and tiny σt, subnormal offsets.
    for (xo, wi, wo) in [
        (Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), Vec3::Z),
        (
            Vec3::new(1e-30, 0.0, 0.0),
            Vec3::new(1.0, 0.0, -1e-7),
            Vec3::new(1.0, 0.0, 1e-7),
        ),
        (Vec3::new(1e4, 0.0, 0.0), Vec3::new(0.0, 0.0, -1.0), Vec3::Z),
        (
            Vec3::new(1e-40, -1e-40, 0.0),
            Vec3::new(0.7, 0.7, -0.1),
            Vec3::new(-0.5, 0.5, 0.7),
        ),
    ] {
        for sigma in [[1e-3, 1.0, 1e6], [1e30, 1e-30, 5.0]] {
            let q = prepared(0.95, 0.3, 1.3, sigma);
            let e = q.evaluate(
                &Geometry {
                    xi: Vec3::ZERO,
                    wi,
                    xo,
                    wo,
                    n: Vec3::Z,
                },
                &opts,
            );
            for x in e.double.iter().chain(&e.multiple) {
                assert!(x.is_finite() && *x >= 0.0, "{xo:?} {sigma:?}: {e:?}");
            }
        }
    }
    // Validity flags: a material outside the validated range is flagged, not rejected.
    let bad = Prepared::new(
        &Material {
            sigma_t: [f32::NAN, -1.0, 1.0],
            albedo: [2.0, 0.5, 0.5],
            g: -0.8,
            eta: 1.3,
        },
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    let vd = bad.validity();
    assert!(!vd.physical && !vd.coefficients);
    // A NaN parameter runs on its sanitised value but never reads as validated: NaN g runs as
    // g = 0 (in every table), NaN α as 0, NaN η as 1.
    let good = Material {
        sigma_t: [1.0; 3],
        albedo: [0.9; 3],
        g: 0.3,
        eta: 1.3,
    };
    let nan_g = Material {
        g: f32::NAN,
        ..good
    };
    let nan_albedo = Material {
        albedo: [0.9, f32::NAN, 0.9],
        ..good
    };
    let nan_eta = Material {
        eta: f32::NAN,
        ..good
    };
    let v = |m: &Material| {
        Prepared::new(
            m,
            &default_density(),
            &default_coefficients(),
            &default_profiles(),
        )
        .validity()
    };
    let vg = v(&good);
    assert!(
        vg.physical && vg.g_in_table && vg.coefficients && vg.profiles,
        "{vg:?}"
    );
    for (name, m) in [("g", nan_g), ("albedo", nan_albedo), ("eta", nan_eta)] {
        let vn = v(&m);
        println!("NaN {name}: {vn:?}");
        assert!(
            !vn.physical && !vn.coefficients && !vn.profiles,
            "NaN {name}: {vn:?}"
        );
    }
    assert!(!v(&nan_g).g_in_table);
    let e = bad.evaluate(&ok, &opts);
    assert!(translucent_tests::finite_non_negative(&e), "{e:?}");
}

#[test]
fn materials_from_coefficients_and_the_away_convention() {
    // σa, σs → σt = σa + σs, α = σs/σt; the reduced form divides σs′ by 1 − g first.
    let m = Material::from_coefficients([0.1, 0.0, 2.0], [0.9, 0.0, 2.0], 0.3, 1.3);
    assert_eq!(m.sigma_t, [1.0, 0.0, 4.0]);
    assert_eq!(m.albedo, [0.9, 0.0, 0.5]);
    assert_eq!((m.g, m.eta), (0.3, 1.3));
    let r = Material::from_reduced([0.1, 0.1, 0.1], [0.63, 0.63, 0.63], 0.3, 1.3);
    let direct = Material::from_coefficients([0.1; 3], [0.63 / 0.7; 3], 0.3, 1.3);
    for c in 0..3 {
        assert!((r.sigma_t[c] - direct.sigma_t[c]).abs() < 1e-6);
        assert!((r.albedo[c] - direct.albedo[c]).abs() < 1e-6);
    }
    // A channel with σt = 0 is flagged, not silently accepted.
    let p = Prepared::new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    assert!(!p.validity().physical);
    // Both directions pointing away from the surface (pbrt, Mitsuba, Cycles): the helper gives
    // the same geometry, so the same bits; passing the away direction as wi gives zeros.
    let good = Material::from_coefficients([0.05; 3], [0.95; 3], 0.3, 1.3);
    let p = Prepared::new(
        &good,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    let to_light = Vec3::new(-0.5, 0.1, 0.86).normalize();
    let to_viewer = Vec3::new(0.3, -0.2, 0.93).normalize();
    let (xi, xo) = (Vec3::ZERO, Vec3::new(0.7, 0.2, 0.0));
    let away = Geometry::from_away_directions(xi, to_light, xo, to_viewer, Vec3::Z);
    let propagation = Geometry {
        xi,
        wi: -to_light,
        xo,
        wo: to_viewer,
        n: Vec3::Z,
    };
    let opts = Options::default();
    let (a, b) = (p.evaluate(&away, &opts), p.evaluate(&propagation, &opts));
    assert_eq!(a, b);
    assert!(a.double[0] > 0.0 && a.multiple[0] > 0.0);
    let wrong = Geometry {
        wi: to_light,
        ..propagation
    };
    assert_eq!(p.evaluate(&wrong, &opts), Evaluation::default());
}

/// `Material::check` and `Prepared::try_new`: the first parameter outside its physical domain
/// is a typed error naming it (and its channel), and the per-channel validity flags say which
/// channel lies outside the tables.
#[test]
fn checked_preparation_names_the_bad_parameter_and_the_channel() {
    use translucent::MaterialError;
    let good = Material {
        sigma_t: [1.0, 2.0, 3.0],
        albedo: [0.9, 0.8, 0.7],
        g: 0.3,
        eta: 1.3,
    };
    assert_eq!(good.check(), Ok(()));
    let with = |f: &dyn Fn(&mut Material)| {
        let mut m = good;
        f(&mut m);
        m
    };
    let cases: Vec<(Material, MaterialError)> = vec![
        (
            with(&|m| m.sigma_t[1] = f32::NAN),
            MaterialError::SigmaT {
                channel: 1,
                value: f32::NAN,
            },
        ),
        (
            with(&|m| m.sigma_t[2] = 0.0),
            MaterialError::SigmaT {
                channel: 2,
                value: 0.0,
            },
        ),
        (
            with(&|m| m.sigma_t[0] = f32::INFINITY),
            MaterialError::SigmaT {
                channel: 0,
                value: f32::INFINITY,
            },
        ),
        (
            with(&|m| m.albedo[2] = 1.5),
            MaterialError::Albedo {
                channel: 2,
                value: 1.5,
            },
        ),
        (
            with(&|m| m.albedo[0] = -0.1),
            MaterialError::Albedo {
                channel: 0,
                value: -0.1,
            },
        ),
        (with(&|m| m.g = f32::NAN), MaterialError::G(f32::NAN)),
        (with(&|m| m.g = 1.0), MaterialError::G(1.0)),
        (with(&|m| m.g = -1.0), MaterialError::G(-1.0)),
        (with(&|m| m.eta = 0.0), MaterialError::Eta(0.0)),
        (with(&|m| m.eta = f32::NAN), MaterialError::Eta(f32::NAN)),
    ];
    let tables = (
        default_density(),
        default_coefficients(),
        translucent::default_profiles(),
    );
    for (m, want) in cases {
        let got = m.check().unwrap_err();
        // NaN values compare unequal: compare the variant and the printed message instead.
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "{m:?}");
        assert!(!got.to_string().is_empty());
        let err = Prepared::try_new(&m, &tables.0, &tables.1, &tables.2).unwrap_err();
        assert_eq!(format!("{err:?}"), format!("{want:?}"));
    }
    // The first bad parameter in the documented order: σt before α before g before η.
    let m = with(&|m| {
        m.eta = -1.0;
        m.albedo[1] = 2.0;
    });
    assert!(matches!(
        m.check(),
        Err(MaterialError::Albedo { channel: 1, .. })
    ));
    // Valid, and the same as `new`.
    let p = Prepared::try_new(&good, &tables.0, &tables.1, &tables.2).unwrap();
    let q = Prepared::new(&good, &tables.0, &tables.1, &tables.2);
    let geo = Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(0.5, 0.0, -0.866),
        xo: Vec3::new(0.4, 0.3, 0.0),
        wo: Vec3::new(0.2, 0.1, 0.97),
        n: Vec3::Z,
    };
    assert_eq!(
        p.evaluate(&geo, &Options::default()),
        q.evaluate(&geo, &Options::default())
    );
    assert_eq!(p.validity().channel_profiles, [true; 3]);
    assert_eq!(p.validity().channel_coefficients, [true; 3]);
    // Physical but outside the tables in one channel (α = 0.02: below both tables' albedo
    // axes): that channel's flags alone are false, and the summary flags with it.
    let dark = with(&|m| m.albedo[1] = 0.02);
    let p = Prepared::try_new(&dark, &tables.0, &tables.1, &tables.2).unwrap();
    let v = p.validity();
    assert_eq!(v.channel_profiles, [true, false, true]);
    assert_eq!(v.channel_coefficients, [true, false, true]);
    assert!(!v.profiles && !v.coefficients && v.physical);
}

/// `evaluate_many` is `evaluate` per geometry, bit for bit; `evaluate_with_albedo` with the
/// material's albedo is `evaluate` bit for bit, and with another albedo it is the evaluation of
/// a material prepared with that albedo (profile model), also for a scene's material.
#[test]
fn batches_and_per_query_albedo_match_the_scalar_calls_bit_for_bit() {
    let m = Material {
        sigma_t: [0.8, 1.1, 1.6],
        albedo: [0.97, 0.9, 0.6],
        g: 0.5,
        eta: 1.3,
    };
    let tables = (
        default_density(),
        default_coefficients(),
        default_profiles(),
    );
    let p = Prepared::new(&m, &tables.0, &tables.1, &tables.2);
    let geos: Vec<Geometry> = (0..50)
        .map(|i| {
            let t = i as f32 * 0.31;
            Geometry {
                xi: Vec3::ZERO,
                wi: Vec3::new((0.3 * t).sin(), 0.0, -(0.3 * t).cos()),
                xo: Vec3::new(t.cos() * 0.2 * t, t.sin() * 0.2 * t, 0.0),
                wo: Vec3::new(0.5 * (1.3 * t).cos(), 0.5 * (1.3 * t).sin(), 0.866),
                n: Vec3::Z,
            }
        })
        .collect();
    let other = [0.5, 0.99, 0.2];
    let q = Prepared::new(
        &Material { albedo: other, ..m },
        &tables.0,
        &tables.1,
        &tables.2,
    );
    let mut out = vec![Evaluation::default(); geos.len() + 3];
    // Both double-scattering models (the default quadrature, the table).
    for double_model in [DoubleModel::Quadrature, DoubleModel::Table] {
        let opts = Options {
            double_model,
            ..Options::default()
        };
        assert_eq!(p.evaluate_many(&geos, &opts, &mut out), geos.len());
        for (g, e) in geos.iter().zip(&out) {
            let want = p.evaluate(g, &opts);
            assert_eq!(*e, want);
            assert_eq!(p.evaluate_with_albedo(g, &opts, m.albedo), want);
            assert_eq!(
                p.evaluate_with_albedo(g, &opts, other),
                q.evaluate(g, &opts)
            );
        }
    }
    let opts = Options::default();
    assert_eq!(p.evaluate_many(&geos[..2], &opts, &mut out[..1]), 1);
    // Sanitised like `new`: NaN → 0 gives zeros, as a black channel does.
    let e = p.evaluate_with_albedo(&geos[7], &opts, [f32::NAN, 0.0, 2.0]);
    assert_eq!((e.double[0], e.multiple[0], e.double[1]), (0.0, 0.0, 0.0));
    assert!(e.double[2] > 0.0 && e.multiple[2].is_finite());
    // A scene's material.
    let blob = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tables/scenes/paper.blob"
    ))
    .unwrap();
    let s = translucent::Scene::try_from_bytes(&blob).unwrap();
    let sp = s.prepare(s.find("fig8").unwrap()).unwrap();
    let own = s.material(s.find("fig8").unwrap()).unwrap().material.albedo;
    for g in &geos[..10] {
        assert_eq!(
            sp.evaluate_with_albedo(g, &opts, own),
            sp.evaluate(g, &opts)
        );
    }
}
