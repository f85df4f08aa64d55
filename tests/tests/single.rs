//! Single scattering as its own component (`Prepared::single_scattering`): its integral over the
//! outgoing hemisphere against the simulator's analog single-scattering escapes at normal and
//! oblique incidence, the closed form of the isotropic, index-matched case, and the edges.
//!
//! Tolerances. The hemisphere integral is a midpoint rule over `(μo, φo)` converged to 1e−3
//! (doubling the nodes changes it by less); the allowance is 0.5 % plus 4 standard errors of
//! the simulator's estimate. `-- --nocapture` prints every ratio.

use baker::sim;
use translucent::{
    Geometry, Material, Prepared, Vec3, default_coefficients, default_density, default_profiles,
    reflectance,
};

fn prepared(albedo: f32, g: f32, eta: f32, sigma_t: f32) -> Prepared<'static> {
    let m = Material {
        sigma_t: [sigma_t; 3],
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

fn incident(theta_deg: f32) -> Vec3 {
    let t = theta_deg.to_radians();
    Vec3::new(t.sin(), 0.0, -t.cos())
}

/// `∫ f₁ cos θo dωo` by the midpoint rule in `(μo, φo)` with `n × 2n` cells.
fn hemisphere(p: &Prepared, wi: Vec3, n: usize) -> f32 {
    let mut sum = 0.0f64;
    for i in 0..n {
        let mu = (i as f32 + 0.5) / n as f32;
        let sin = (1.0 - mu * mu).sqrt();
        for j in 0..2 * n {
            let phi = (j as f32 + 0.5) / (2 * n) as f32 * std::f32::consts::TAU;
            let wo = Vec3::new(sin * phi.cos(), sin * phi.sin(), mu);
            let geo = Geometry {
                xi: Vec3::ZERO,
                wi,
                xo: Vec3::ZERO,
                wo,
                n: Vec3::Z,
            };
            sum += f64::from(p.single_scattering(&geo)[0] * mu);
        }
    }
    (sum * (1.0 / n as f64) * (std::f64::consts::TAU / (2 * n) as f64)) as f32
}

#[test]
fn its_reflectance_matches_the_simulator_at_normal_and_oblique_incidence() {
    let profiles = default_profiles();
    for (albedo, g, eta) in [
        (0.9, 0.0, 1.0),
        (0.95, 0.3, 1.3),
        (0.8, -0.3, 1.5),
        (0.6, 0.7, 1.4),
    ] {
        let p = prepared(albedo as f32, g as f32, eta as f32, 1.0);
        for theta in [0.0, 60.0] {
            let model = hemisphere(&p, incident(theta as f32), 200);
            let finer = hemisphere(&p, incident(theta as f32), 400);
            assert!((finer / model - 1.0).abs() < 1e-3, "{model} {finer}");
            if theta == 0.0 {
                let closed = reflectance(albedo as f32, g as f32, eta as f32, &profiles).single;
                assert!(
                    (model / closed - 1.0).abs() < 1e-3,
                    "{model} vs R₁ {closed}"
                );
            }
            let cfg = sim::Config::totals(sim::Material { albedo, g, eta }, theta, 100_000, 13, 2);
            let out = sim::run(&cfg, |_, _, _| {}).unwrap();
            let s = out.angles[0].analog[0];
            let ratio = f64::from(model) / s.value;
            let sigma = s.stderr / s.value;
            println!(
                "α {albedo} g {g} η {eta} θi {theta}: f₁ integrates to {model:.5}, simulator \
                 {:.5} ± {:.5}: ratio {ratio:.4} (σ {sigma:.4})",
                s.value, s.stderr
            );
            assert!(
                (ratio - 1.0).abs() <= 0.005 + 4.0 * sigma,
                "α {albedo} g {g} η {eta} θi {theta}: {ratio} ± {sigma}"
            );
        }
    }
}

#[test]
fn isotropic_index_matched_is_chandrasekhars_law() {
    let p = prepared(0.7, 0.0, 1.0, 3.0);
    for (ti, to, phi) in [
        (0.0f32, 0.0f32, 0.0f32),
        (30.0, 60.0, 1.0),
        (80.0, 10.0, 3.0),
        (89.0, 89.0, 0.5),
    ] {
        let wi = incident(ti);
        let (st, ct) = to.to_radians().sin_cos();
        let wo = Vec3::new(st * f32::cos(phi), st * f32::sin(phi), ct);
        let geo = Geometry {
            xi: Vec3::ZERO,
            wi,
            xo: Vec3::ZERO,
            wo,
            n: Vec3::Z,
        };
        let f = p.single_scattering(&geo);
        let exact = 0.7 / (4.0 * std::f32::consts::PI * (-wi.z + wo.z));
        for v in f {
            assert!((v / exact - 1.0).abs() < 1e-5, "{v} vs {exact}");
        }
    }
}

#[test]
fn edges_give_zeros_or_finite_values_and_points_are_not_read() {
    let p = prepared(0.9, 0.5, 1.3, 1.0);
    let base = Geometry {
        xi: Vec3::ZERO,
        wi: incident(30.0),
        xo: Vec3::ZERO,
        wo: Vec3::new(0.0, 0.6, 0.8),
        n: Vec3::Z,
    };
    let f = p.single_scattering(&base);
    assert!(f.iter().all(|v| v.is_finite() && *v > 0.0));
    // Points, σt and the length of the directions do not matter.
    let moved = Geometry {
        xi: Vec3::new(5.0, -2.0, 0.0),
        xo: Vec3::new(f32::NAN, 1e30, 3.0),
        wi: base.wi * 7.0,
        wo: base.wo * 1e-3,
        ..base
    };
    assert_eq!(p.single_scattering(&moved), f);
    assert_eq!(prepared(0.9, 0.5, 1.3, 1e4).single_scattering(&base), f);
    let zero = [0.0; 3];
    for geo in [
        Geometry {
            wi: -base.wi,
            ..base
        },
        Geometry {
            wo: -base.wo,
            ..base
        },
        Geometry {
            wi: Vec3::ZERO,
            ..base
        },
        Geometry {
            wo: Vec3::splat(f32::NAN),
            ..base
        },
        Geometry {
            n: Vec3::ZERO,
            ..base
        },
        Geometry {
            wi: Vec3::new(1.0, 0.0, 0.0),
            ..base
        },
    ] {
        assert_eq!(p.single_scattering(&geo), zero, "{geo:?}");
    }
    // η < 1: light from outside beyond the critical angle does not enter.
    let thin = prepared(0.9, 0.5, 0.7, 1.0);
    assert_eq!(
        thin.single_scattering(&Geometry {
            wi: incident(60.0),
            ..base
        }),
        zero
    );
    assert!(
        thin.single_scattering(&Geometry {
            wi: incident(20.0),
            ..base
        })[0]
            > 0.0
    );
    // Grazing and a nearly singular forward lobe stay finite.
    let forward = prepared(1.0, 0.9999, 1.0, 1.0);
    let graze = Geometry {
        wi: incident(89.999),
        wo: Vec3::new(1.0, 0.0, 1e-5),
        ..base
    };
    for v in forward.single_scattering(&graze) {
        assert!(v.is_finite() && v >= 0.0, "{v}");
    }
}
