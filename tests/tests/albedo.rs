//! The effective albedo (`translucent::albedo`): each order's reflectance at normal incidence
//! against the simulator's analog escapes, and the artist-facing inversion
//! (`Material::from_surface_albedo`) by round trip and at its edges.
//!
//! Tolerances. Single and double scattering are plane-parallel integrals evaluated by
//! quadrature, converged to 5e−4 (the kernel's unit test doubles every node count) and exact
//! against the closed form where one exists; their allowance here is 0.5 % plus 4 standard
//! errors of the simulator's estimate. Orders ≥ 3 come from the profile table, whose
//! documented closure is 2 % (`baker energy`), plus 4 standard errors. `-- --nocapture`
//! prints every ratio.

use baker::sim;
use translucent::{
    Material, MaterialError, Prepared, default_coefficients, default_density, default_profiles,
    reflectance,
};

fn simulate(albedo: f64, g: f64, eta: f64, photons: u64) -> [sim::Estimate; 3] {
    let cfg = sim::Config::totals(sim::Material { albedo, g, eta }, 0.0, photons, 11, 2);
    let out = sim::run(&cfg, |_, _, _| {}).unwrap();
    let s = &out.angles[0];
    [s.analog[0], s.analog[1], s.ge3[0]]
}

#[test]
fn each_order_matches_the_simulator() {
    let profiles = default_profiles();
    for (albedo, g, eta) in [
        (0.9, 0.0, 1.0),
        (0.95, 0.3, 1.3),
        (0.8, -0.3, 1.5),
        (0.6, 0.9, 1.4),
        (0.5, -0.7, 1.1),
    ] {
        let r = reflectance(albedo as f32, g as f32, eta as f32, &profiles);
        let [s1, s2, s3] = simulate(albedo, g, eta, 100_000);
        for (name, model, sim, allowance) in [
            ("single", r.single, s1, 0.005),
            ("double", r.double, s2, 0.005),
            ("multiple", r.multiple, s3, 0.02),
        ] {
            let ratio = f64::from(model) / sim.value;
            let sigma = sim.stderr / sim.value;
            println!(
                "α {albedo} g {g} η {eta} {name}: model {model:.5}, simulator {:.5} ± {:.5}: \
                 ratio {ratio:.4} (σ {sigma:.4})",
                sim.value, sim.stderr
            );
            assert!(
                (ratio - 1.0).abs() <= allowance + 4.0 * sigma,
                "α {albedo} g {g} η {eta} {name}: {ratio} ± {sigma}"
            );
        }
    }
}

#[test]
fn surface_albedo_round_trips_and_the_prepared_material_agrees() {
    let profiles = default_profiles();
    // Skin-like colours, a milky white and a dark channel, three (g, η).
    for (surface, g, eta) in [
        ([0.48, 0.22, 0.12], 0.0, 1.4),
        ([0.8, 0.75, 0.7], 0.9, 1.3),
        ([0.05, 0.5, 0.0], -0.3, 1.0),
    ] {
        let mfp = [2.0, 1.0, 0.5];
        let m = Material::from_surface_albedo(surface, mfp, g, eta, &profiles).unwrap();
        assert_eq!(m.sigma_t, [0.5, 1.0, 2.0]);
        assert_eq!((m.g, m.eta), (g, eta));
        let p =
            Prepared::try_new(&m, &default_density(), &default_coefficients(), &profiles).unwrap();
        let prepared = p.effective_albedo();
        for ((&target, &albedo), prepared) in surface.iter().zip(&m.albedo).zip(prepared) {
            let direct = reflectance(albedo, g, eta, &profiles);
            assert_eq!(Some(direct), prepared);
            let back = direct.total();
            println!("surface {target} → α {albedo} → {back} (g {g}, η {eta})");
            assert!((back - target).abs() <= 1e-4, "{back} vs {target}");
        }
    }
}

#[test]
fn surface_albedo_edges_are_typed_errors() {
    let profiles = default_profiles();
    let ok = |s: [f32; 3], l: [f32; 3]| Material::from_surface_albedo(s, l, 0.5, 1.3, &profiles);
    // Zero is black: α = 0; the brightest reachable is α = 1.
    let m = ok([0.0, 0.5, 0.5], [1.0; 3]).unwrap();
    assert_eq!(m.albedo[0], 0.0);
    let max = reflectance(1.0, 0.5, 1.3, &profiles).total();
    assert!(max > 0.5 && max < 1.0, "{max}");
    assert!((ok([max, 0.5, 0.5], [1.0; 3]).unwrap().albedo[0] - 1.0).abs() < 1e-6);
    for bad in [max + 1e-3, 1.0, -0.1, f32::NAN] {
        match ok([0.5, bad, 0.5], [1.0; 3]) {
            Err(MaterialError::SurfaceAlbedo {
                channel: 1,
                value,
                max: m,
            }) => {
                assert!(value.to_bits() == bad.to_bits() && m == max);
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    for bad in [0.0, -1.0, f32::INFINITY, f32::NAN] {
        assert!(matches!(
            ok([0.5; 3], [1.0, 1.0, bad]),
            Err(MaterialError::SigmaT { channel: 2, .. })
        ));
    }
    let e = Material::from_surface_albedo([0.5; 3], [1.0; 3], f32::NAN, 1.3, &profiles);
    assert!(matches!(e, Err(MaterialError::G(_))));
    let e = Material::from_surface_albedo([0.5; 3], [1.0; 3], 0.5, 0.0, &profiles);
    assert!(matches!(e, Err(MaterialError::Eta(_))));
    assert!(
        ok([0.5, 2.0, 0.5], [1.0; 3])
            .unwrap_err()
            .to_string()
            .contains("surface albedo of channel 1 is 2")
    );
}
