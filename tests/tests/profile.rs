//! The default multiple-scattering term (the tabulated exit profiles of orders ≥ 3) against the
//! simulator, like with like: the kernel integrated over each radial bin, azimuthal cell and the
//! outgoing hemisphere (`baker::energy`) against the analog escapes of `baker simulate` in the
//! same binning (`baker::radial`).
//!
//! The materials sit on nodes of the default table, so what is tested is the whole pipeline —
//! the reweighted walks of the bake, the cell estimates and their node values, the f16 storage,
//! the lookup, the azimuthal and exit-direction factors of the kernel (the exit tilt against
//! the simulator's distribution of exit directions per radius band) — not the interpolation
//! between nodes, which is a measurement (`baker energy`, `baker report`: the closing numbers in
//! `docs/multiple-scattering.md`). Tolerances are the energy issue's goals (2 % in energy, 5 % per radial bin
//! holding ≥ 1 % of orders ≥ 3, 5 % per sector share in bands holding ≥ 5 %) widened by 3
//! standard errors of the fixed-seed reference; the kernel's own integration error is below
//! 1e−3 (`baker profile` prints it).

use baker::{energy, sim};
use translucent::extrapolate::default_coefficients;
use translucent::{Material, MultipleModel, Options, Prepared, default_density, default_profiles};

struct Case {
    albedo: f64,
    g: f64,
    eta: f64,
    theta_i: f64,
    photons: u64,
}

/// A material on the nodes `(ig, is, ie, it)` of the default profile table.
fn on_node(ig: u32, is: u32, ie: u32, it: u32, photons: u64) -> Case {
    let a = default_profiles().table().header().axes;
    let s = f64::from(a[1].node(is));
    Case {
        albedo: 1.0 - s * s,
        g: f64::from(a[0].node(ig)),
        eta: f64::from(a[2].node(ie)),
        theta_i: f64::from(a[3].node(it)),
        photons,
    }
}

fn cases() -> Vec<Case> {
    vec![
        // Isotropic-ish, moderate albedo, oblique.
        on_node(5, 8, 3, 3, 200_000),
        // Backward, η = 1, low albedo, near normal.
        on_node(1, 10, 0, 1, 400_000),
        // Forward, high albedo, grazing-ish, η = 1.5.
        on_node(8, 4, 4, 4, 40_000),
        // Milk/skin class: α ≈ 0.9995, g ≈ 0.89, normal incidence.
        on_node(9, 1, 3, 0, 20_000),
    ]
}

fn reference(c: &Case, seed: u64) -> sim::AngleResult {
    let cfg = sim::Config {
        material: sim::Material {
            albedo: c.albedo,
            g: c.g,
            eta: c.eta,
        },
        theta_i_deg: vec![c.theta_i],
        grid: None,
        photons: c.photons,
        seed,
        orders: 3,
        max_order: 1_000_000,
        skip_attenuation: 0.0,
        threads: 2,
    };
    sim::run(&cfg, |_, _, _| {}).unwrap().angles.remove(0)
}

fn prepared(c: &Case) -> Prepared<'static> {
    let m = Material {
        sigma_t: [1.0; 3],
        albedo: [c.albedo as f32; 3],
        g: c.g as f32,
        eta: c.eta as f32,
    };
    Prepared::new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
}

fn kernel(c: &Case) -> energy::KernelProfile {
    let p = prepared(c);
    assert!(p.validity().profiles);
    // One sample: the double term is not measured here and the profile term does not use it.
    let opts = Options {
        samples: 1,
        multiple_model: MultipleModel::Profile,
        ..Options::default()
    };
    energy::kernel_profile(&p, c.theta_i, &opts, energy::Resolution::BASE, true, 2)
}

#[test]
fn profile_term_closes_energy_and_follows_the_simulator() {
    for (i, c) in cases().iter().enumerate() {
        let s = reference(c, 100 + i as u64);
        let k = kernel(c);
        let truth = s.ge3[0];
        let total = k.total()[1];
        let ratio = total / truth.value;
        let sigma = truth.stderr / truth.value;
        println!(
            "α {} g {} η {} θi {}: R≥3 kernel {total:.5} / true {:.5} ± {:.5} = {ratio:.4}",
            c.albedo, c.g, c.eta, c.theta_i, truth.value, truth.stderr
        );
        assert!(
            (ratio - 1.0).abs() <= 0.02 + 3.0 * sigma,
            "energy: ratio {ratio} (σ {sigma})"
        );
        // Radial bins holding ≥ 1 % of R≥3, and the sector shares within bands holding ≥ 5 %.
        let radial = energy::radial_deviation(&k, &s, 0.05);
        println!(
            "  worst radial bin holding >= 1 %: {:.4} (σ {:.4}); {} of {} bins beyond 5 % + 3σ",
            radial.worst, radial.sigma, radial.over, radial.cells
        );
        assert!(radial.cells > 0 && radial.over == 0, "{radial:?}");
        let shares = energy::sector_share_deviation(&k, &s, 0.05);
        println!(
            "  worst sector share: {:.4} (σ {:.4}); {} of {} beyond 5 % + 3σ",
            shares.worst, shares.sigma, shares.over, shares.cells
        );
        assert!(shares.cells > 0 && shares.over == 0, "{shares:?}");
        // Exit directions: the tilt must bring the kernel's distribution of exit directions
        // closer to the simulator's than the same term without it.
        let [with, without, noise] =
            energy::exit_direction_distances(&prepared(c), c.theta_i, &s, 2);
        println!(
            "  exit directions (TV distance): with tilt {with:.4}, without {without:.4}, noise {noise:.4}"
        );
        // 5 % in the total-variation distance (the share of the band's energy leaving in the
        // wrong directions), widened by three times the distance the reference's own noise
        // gives; and at least halved by the tilt.
        assert!(
            with <= 0.05 + 3.0 * noise,
            "exit directions: {with} (noise {noise})"
        );
        assert!(with < 0.5 * without, "tilt {with} vs none {without}");
    }
}

#[test]
fn profile_lookup_edges() {
    let t = default_profiles();
    let bytes = t.table().bytes();
    translucent::ProfileTable::try_from_bytes(bytes).expect("the embedded table validates");
    let ch = t.prepare(0.3, 0.95, 1.3);
    assert!(ch.validated);
    for r in [
        0.0,
        1e-6,
        0.5,
        10.0,
        1999.0,
        2000.0,
        2500.0,
        1e5,
        f32::MAX,
        -1.0,
    ] {
        for th in [0.0, 40.0, 80.0, 89.9, -5.0, f32::NAN] {
            let p = t.at(&ch, th, r);
            assert!(p.flux.is_finite() && p.flux >= 0.0, "{r} {th}: {p:?}");
            assert!(p.azimuth(0.3).is_finite() && p.azimuth(f32::NAN) >= 0.0);
        }
    }
    // Decreasing beyond the table, never rising.
    let (a, b, c) = (
        t.at(&ch, 30.0, 2000.0),
        t.at(&ch, 30.0, 3000.0),
        t.at(&ch, 30.0, 1e5),
    );
    assert!(a.flux >= b.flux && b.flux >= c.flux);
    for r in [f32::NAN, f32::INFINITY] {
        assert_eq!(t.at(&ch, 30.0, r).flux, 0.0);
    }
    // Outside the axes: the edge, flagged.
    for (g, a, eta) in [
        (-0.9, 0.9, 1.3),
        (0.99, 0.9, 1.3),
        (0.3, 0.01, 1.3),
        (0.3, 0.9, 1.8),
    ] {
        let ch = t.prepare(g, a, eta);
        assert!(!ch.validated, "{g} {a} {eta}");
        assert!(t.at(&ch, 0.0, 1.0).flux.is_finite());
    }
    assert!(!t.prepare(f32::NAN, 0.9, 1.3).validated);
    assert!(!t.prepare(0.3, f32::NAN, 1.3).validated);
}

#[test]
fn profile_bake_is_reproducible_for_any_thread_count() {
    use baker::bake::parse_axis;
    use baker::profiles::{ProfileGrid, bake};
    let grid = ProfileGrid {
        g: parse_axis("2:tanh:-0.5:0.9").unwrap(),
        s: parse_axis("3:sinh:0.01:0.8:0.02").unwrap(),
        eta: parse_axis("2:linear:1:1.4").unwrap(),
        theta_i: parse_axis("2:linear:0:60").unwrap(),
        r: parse_axis("12:sinh:0:100:0.05").unwrap(),
        photons: 1500,
        max_order: 5000,
        seed: 3,
    };
    let one = bake(&grid, "test", 1, |_, _, _| {}).unwrap();
    let two = bake(&grid, "test", 2, |_, _, _| {}).unwrap();
    assert_eq!(one.bytes, two.bytes);
    let t = translucent::ProfileTable::try_from_bytes(&one.bytes).unwrap();
    assert_eq!(
        t.table().header().version,
        translucent::table::VERSION_16_CHANNELS
    );
    assert_eq!(t.table().header().nodes(), 2 * 3 * 2 * 2 * 12);
    // Normal incidence is symmetric: every b_k and ⟨u_x⟩ stored as 0, ⟨u_r⟩ not.
    for n in one.nodes.iter().step_by(2) {
        assert!(
            n.values
                .iter()
                .all(|v| v[1..6].iter().all(|&b| b == 0.0) && v[9] == 0.0)
        );
        assert!(n.values.iter().any(|v| v[8] > 0.0));
    }
    // Invalid grids are rejected before any work, naming the axis.
    let bad = ProfileGrid {
        r: parse_axis("12:linear:0:100").unwrap(),
        ..grid
    };
    assert!(
        bake(&bad, "test", 1, |_, _, _| {})
            .unwrap_err()
            .contains("--r")
    );
}

/// The exit tilt redistributes the profile term over the exit azimuth only: at every exit point
/// the hemispherical integral is the same with and without it (the wrapped Cauchy factor
/// averages to 1 over the azimuth at each `θo`), and it is finite and non-negative at the
/// edges (the entry point itself, grazing exits straight outwards, normal incidence).
#[test]
fn exit_tilt_keeps_the_energy_at_every_point() {
    use translucent::{Geometry, Vec3};
    let c = on_node(5, 8, 3, 3, 0);
    let p = prepared(&c);
    let opts = |exit_tilt| Options {
        samples: 1,
        exit_tilt,
        ..Options::default()
    };
    let wi = baker::compare::incident(c.theta_i);
    let geo = |xo: Vec3, wo: Vec3| Geometry {
        xi: Vec3::ZERO,
        wi,
        xo,
        wo,
        n: Vec3::Z,
    };
    // ∫ S μo dω: Gauss–Legendre in μo (4 panels), the periodic trapezoid rule in φo (256
    // points: the factor is analytic and periodic, the rule's error ~ (|q| sin θo)^256).
    let hemisphere = |xo: Vec3, exit_tilt: bool| -> f64 {
        let mut acc = 0.0;
        for panel in 0..4 {
            let (a, b) = (panel as f64 / 4.0, (panel + 1) as f64 / 4.0);
            for (mu, wm) in baker::quadrature::gauss_legendre_8(a, b) {
                let sin = (1.0 - mu * mu).sqrt();
                for k in 0..256 {
                    let phi = k as f64 * std::f64::consts::TAU / 256.0;
                    let wo = Vec3::new(
                        (sin * phi.cos()) as f32,
                        (sin * phi.sin()) as f32,
                        mu as f32,
                    );
                    let m = p.evaluate_channel(&geo(xo, wo), &opts(exit_tilt), 0).1;
                    acc += wm * mu * f64::from(m) * std::f64::consts::TAU / 256.0;
                }
            }
        }
        acc
    };
    let mut tilted = 0;
    for (r, ts) in [
        (0.05f32, 0.0f32),
        (0.5, 1.0),
        (2.0, 2.0),
        (6.0, 3.0),
        (20.0, 0.5),
    ] {
        let xo = Vec3::new(r * ts.cos(), r * ts.sin(), 0.0);
        let (with, without) = (hemisphere(xo, true), hemisphere(xo, false));
        assert!(without > 0.0);
        assert!(
            (with / without - 1.0).abs() < 1e-4,
            "r {r} θs {ts}: {with} vs {without}"
        );
        // ... and the tilt is there: leaving outwards at 60° is brighter than inwards.
        let out = Vec3::new(ts.cos() * 0.866, ts.sin() * 0.866, 0.5);
        let inw = Vec3::new(-out.x, -out.y, 0.5);
        let (mo, mi) = (
            p.evaluate_channel(&geo(xo, out), &opts(true), 0).1,
            p.evaluate_channel(&geo(xo, inw), &opts(true), 0).1,
        );
        tilted += usize::from(mo > 1.2 * mi);
    }
    assert!(
        tilted >= 4,
        "outward exits brighter at {tilted} of 5 points"
    );
    // Edges: at the entry point, grazing outwards, normal incidence, NaN.
    let normal = Prepared::new(
        &Material {
            sigma_t: [1.0; 3],
            albedo: [c.albedo as f32; 3],
            g: c.g as f32,
            eta: c.eta as f32,
        },
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    let down = Vec3::new(0.0, 0.0, -1.0);
    for (wi, xo, wo) in [
        (down, Vec3::ZERO, Vec3::new(0.6, 0.0, 0.8)),
        (wi, Vec3::ZERO, Vec3::new(0.6, 0.0, 0.8)),
        (wi, Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 1e-4)),
        (down, Vec3::new(0.0, 3.0, 0.0), Vec3::new(0.0, 1.0, 1e-6)),
        (wi, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Z),
        (wi, Vec3::new(1e30, 0.0, 0.0), Vec3::Z),
    ] {
        let g = Geometry {
            xi: Vec3::ZERO,
            wi,
            xo,
            wo,
            n: Vec3::Z,
        };
        for t in [true, false] {
            let (d, m) = normal.evaluate_channel(&g, &opts(t), 0);
            assert!(
                d.is_finite() && d >= 0.0 && m.is_finite() && m >= 0.0,
                "{g:?}"
            );
        }
        // At the entry point under normal incidence there is no outward direction: no tilt.
        if wi == down && xo == Vec3::ZERO {
            assert_eq!(
                normal.evaluate_channel(&g, &opts(true), 0),
                normal.evaluate_channel(&g, &opts(false), 0)
            );
        }
    }
}
