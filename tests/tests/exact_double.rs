//! The exact double-scattering reference (`baker::exact`): against the table-free f64 model where
//! that model is exact (isotropic scattering, η = 1: the single HG lobe of an isotropic phase
//! function is the phase function itself), for convergence, and against the simulator's bins
//! where internal reflection matters (η = 1.5).

use baker::double_accuracy::Case;
use baker::exact::{self, Tolerance};
use baker::reference64::{self, Channel64, Geometry64, Resolution};
use glam::DVec3;

fn geometry(theta_i: f64, r: f64, theta_s: f64, theta_o: f64, phi_o: f64) -> Geometry64 {
    Case {
        albedo: 0.0,
        g: 0.0,
        eta: 1.0,
        theta_i,
        r,
        theta_s,
        theta_o,
        phi_o,
    }
    .geometry()
}

/// Off-singular geometries: `(θi, r, θs, θo, φo)`.
const GEOMETRIES: [(f64, f64, f64, f64, f64); 6] = [
    (0.0, 1.0, 0.0, 30.0, 160.0),
    (30.0, 0.3, 45.0, 10.0, 20.0),
    (60.0, 2.0, 90.0, 60.0, 200.0),
    (45.0, 0.05, 135.0, 45.0, 90.0),
    (70.0, 5.0, 20.0, 75.0, 300.0),
    (10.0, 0.6, 170.0, 80.0, 10.0),
];

#[test]
fn isotropic_unit_index_matches_the_table_free_model() {
    let res = Resolution {
        rho_reg: 0.0,
        ..Resolution::FINE
    };
    for (k, &(ti, r, ts, to, po)) in GEOMETRIES.iter().enumerate() {
        let m = Channel64 {
            sigma_t: 1.0 + 0.5 * k as f64,
            albedo: 0.8,
            g: 0.0,
            eta: 1.0,
        };
        let geo = geometry(ti, r, ts, to, po);
        let t = std::time::Instant::now();
        let e = exact::double(&m, &geo, Tolerance::FINE);
        let dt = t.elapsed();
        let f = reference64::double(&m, &geo, res);
        println!(
            "{geo:?}: exact {:.8e} (±{:.1e}, {dt:?}) model {f:.8e}",
            e.total(),
            e.error
        );
        assert_eq!(e.reflected, 0.0);
        assert!((e.total() / f - 1.0).abs() < 2e-5, "{} vs {f}", e.total());
    }
}

#[test]
fn the_quadrature_converges() {
    // Forward scattering with internal reflection, the hardest integrands: the fast tolerance
    // within 1e−4 of the fine one, the fine one within 1e−6 of a tighter run.
    let tight = Tolerance {
        outer: 1e-10,
        inner: 1e-12,
        max_panels: 1000,
        initial: [32, 16],
    };
    for (k, &(ti, r, ts, to, po)) in GEOMETRIES.iter().enumerate() {
        let m = Channel64 {
            sigma_t: 1.0,
            albedo: 0.95,
            g: [0.9, 0.7, -0.5, 0.95, 0.3, 0.8][k],
            eta: 1.5,
        };
        let geo = geometry(ti, r, ts, to, po);
        let [fast, fine, best] =
            [Tolerance::FAST, Tolerance::FINE, tight].map(|t| exact::double(&m, &geo, t));
        println!(
            "g {}: fast {:.9e} fine {:.9e} tight {:.9e} (reflected {:.3} of total)",
            m.g,
            fast.total(),
            fine.total(),
            best.total(),
            best.reflected / best.total()
        );
        for (v, tol) in [(fast.total(), 1e-4), (fine.total(), 1e-6)] {
            assert!(
                (v / best.total() - 1.0).abs() < tol,
                "{v} vs {}",
                best.total()
            );
        }
        for part in [fine.direct, fine.reflected] {
            assert!(part.is_finite() && part > 0.0);
        }
    }
}

#[test]
fn internal_reflection_matches_the_simulator() {
    // η = 1.5, backward scattering at oblique incidence: a large share of double scattering
    // reflects internally between the two collisions. The exitance-weighted sum of order 2 over
    // every bin of a small grid: the reference averaged over each bin (`compare::bin_average`)
    // against the simulator's next-event bins; allowed: 4 standard errors of the simulator's sum
    // plus 1 % for the bin average's own rule (2 × 2 directions × 6 disk points per bin). The
    // direct flights alone must fail the same test: it has the power to see the term.
    use baker::{compare, correlation, sim};
    let grid = sim::grid::Grid {
        r: vec![0.3, 1.0, 2.0],
        theta_s_deg: vec![0.0, 90.0, 180.0],
        theta_o_bins: 3,
        phi_o_bins: 8,
        ..sim::grid::Grid::paper()
    };
    let (albedo, g, eta, theta_i) = (0.5, -0.3, 1.5, 60.0);
    let cfg = sim::Config {
        material: sim::Material { albedo, g, eta },
        theta_i_deg: vec![theta_i],
        grid: Some(grid.clone()),
        photons: 400_000,
        seed: 77,
        orders: 3,
        max_order: 10_000,
        skip_attenuation: 1e-6,
        threads: 2,
    };
    let out = sim::run(&cfg, |_, _, _| {}).unwrap();
    let bins = correlation::bins(&grid, &out.angles[0]);
    let m = Channel64 {
        sigma_t: 1.0,
        albedo,
        g,
        eta,
    };
    let wi = compare::incident(theta_i);
    let reference = compare::bin_average(&grid, |xo, wo| {
        let d = |v: translucent::Vec3| DVec3::new(v.x.into(), v.y.into(), v.z.into());
        let e = exact::double(
            &m,
            &Geometry64 {
                xi: DVec3::ZERO,
                wi: d(wi),
                xo: d(xo),
                wo: d(wo),
                n: DVec3::Z,
            },
            Tolerance::ENERGY,
        );
        [e.total(), e.direct]
    });
    let (mut sim, mut var, mut total, mut direct) = (0.0, 0.0, 0.0, 0.0);
    for (b, e) in bins.iter().zip(&reference) {
        sim += b.measure * b.x;
        var += (b.measure * b.sx).powi(2);
        total += b.measure * e[0];
        direct += b.measure * e[1];
    }
    let sigma = var.sqrt() / sim;
    let allowed = 4.0 * sigma + 0.01;
    println!(
        "exact / simulator {:.4} ± {sigma:.4} (direct flights only {:.4})",
        total / sim,
        direct / sim
    );
    assert!(
        (total / sim - 1.0).abs() < allowed,
        "{} ± {sigma}",
        total / sim
    );
    assert!(
        (direct / sim - 1.0).abs() > allowed,
        "{} ± {sigma}",
        direct / sim
    );
}

#[test]
fn the_one_arc_model_is_exact_for_isotropic_direct_flights() {
    // baker::lobes with one arc is the paper's lobe model without its table; for g = 0 the
    // lobe is the phase function itself, so on the direct flights it must equal the exact
    // reference up to its own quadrature (256 × 1500 midpoint nodes; measured ≤ 5.4e−4).
    let cases: Vec<_> = baker::double_accuracy::cases(200, 2026)
        .into_iter()
        .filter(|c| c.g == 0.0)
        .collect();
    assert!(cases.len() >= 20);
    let mut worst = 0.0f64;
    for c in &cases {
        let e = exact::double(&c.channel(), &c.geometry(), Tolerance::FINE);
        let one = baker::lobes::double(c, 1, false);
        worst = worst.max((one / e.direct - 1.0).abs());
    }
    println!(
        "{} cases at g = 0: worst |1-arc / exact − 1| = {worst:.2e}",
        cases.len()
    );
    assert!(worst < 1e-3, "{worst}");
}
