//! Validation of the Monte Carlo reference (`baker simulate`) against analytic results, against
//! itself (two estimators), against reciprocity, and for reproducibility.
//!
//! Every comparison uses a fixed seed and a tolerance of `Z` standard errors of the quantity
//! compared, the standard errors coming from the simulation itself.

use baker::sim::{self, Config, Material, grid::Grid};

/// Sigmas allowed: with ~100 comparisons in this file, a correct simulator exceeds 4.5σ
/// somewhere with probability ~1e−3 (the seeds are fixed, so a pass or fail is repeatable).
const Z: f64 = 4.5;

fn config(m: Material, theta_i: &[f64], photons: u64) -> Config {
    Config {
        material: m,
        theta_i_deg: theta_i.to_vec(),
        grid: None,
        photons,
        seed: 2026,
        orders: 3,
        max_order: 10_000,
        skip_attenuation: 1e-6,
        threads: 2,
    }
}

fn run(cfg: &Config) -> sim::Output {
    sim::run(cfg, |_, _, _| {}).expect("valid config")
}

/// Chandrasekhar's H-function for isotropic scattering with albedo `a`, at `mu`:
/// `1/H(μ) = √(1−a) + (a/2)∫₀¹ μ'H(μ')/(μ+μ') dμ'`, iterated on a Simpson grid.
fn h_function(a: f64, mu: f64) -> f64 {
    const N: usize = 400;
    let x: Vec<f64> = (0..=N).map(|i| i as f64 / N as f64).collect();
    let wts: Vec<f64> = (0..=N)
        .map(|i| if i == 0 || i == N { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 } / (3.0 * N as f64))
        .collect();
    let integral = |h: &[f64], m: f64| -> f64 {
        (0..=N)
            .map(|j| wts[j] * x[j] * h[j] / (m + x[j]).max(1e-300))
            .sum()
    };
    let mut h = vec![1.0; N + 1];
    for _ in 0..10_000 {
        let next: Vec<f64> = x
            .iter()
            .map(|&m| 1.0 / ((1.0 - a).sqrt() + 0.5 * a * integral(&h, m)))
            .collect();
        let change = next
            .iter()
            .zip(&h)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        h = next;
        if change < 1e-13 {
            break;
        }
    }
    1.0 / ((1.0 - a).sqrt() + 0.5 * a * integral(&h, mu))
}

#[test]
fn isotropic_unit_index_matches_single_scattering_and_chandrasekhar() {
    for (albedo, photons) in [(0.5, 60_000u64), (0.9, 60_000), (0.99, 30_000)] {
        let out = run(&config(
            Material {
                albedo,
                g: 0.0,
                eta: 1.0,
            },
            &[0.0, 45.0, 75.0],
            photons,
        ));
        for a in &out.angles {
            let mu0 = a.theta_i_deg.to_radians().cos();
            let r1 = 0.5 * albedo * (1.0 - mu0 * ((1.0 + mu0) / mu0).ln());
            let total = 1.0 - h_function(albedo, mu0) * (1.0 - albedo).sqrt();
            for (name, est) in [("analog", 0), ("nee", 1)] {
                let e1 = if est == 0 { a.analog[0] } else { a.nee[0] };
                let all = a.all[est];
                // The truncated energy is at most a missing part of the total: add it to the error.
                let sigma_all = all.stderr + a.truncated.value;
                println!(
                    "albedo {albedo} theta_i {:>4}: R1 {name} {:.5} ± {:.5} (exact {r1:.5}); total {:.5} ± {:.5} (H-function {total:.5})",
                    a.theta_i_deg, e1.value, e1.stderr, all.value, all.stderr
                );
                assert!(
                    (e1.value - r1).abs() < Z * e1.stderr,
                    "R1 {name}: {e1:?} vs {r1}"
                );
                assert!(
                    (all.value - total).abs() < Z * sigma_all,
                    "total {name}: {all:?} vs {total}"
                );
            }
        }
    }
}

#[test]
fn conservative_medium_returns_all_transmitted_light() {
    for eta in [1.0, 1.3] {
        let mut cfg = config(
            Material {
                albedo: 1.0,
                g: 0.5,
                eta,
            },
            &[0.0, 70.0],
            4_000,
        );
        cfg.max_order = 2_000;
        let out = run(&cfg);
        for a in &out.angles {
            let sum = a.all[0].value + a.truncated.value;
            // σ of the sum bounded by the sum of the two σ (they are anticorrelated).
            let sigma = a.all[0].stderr + a.truncated.stderr;
            println!(
                "eta {eta} theta_i {}: sum R_k {:.5} + truncated {:.5} = {sum:.6} ± {sigma:.1e}, T = {:.6}",
                a.theta_i_deg, a.all[0].value, a.truncated.value, a.transmission
            );
            assert!(
                (sum - a.transmission).abs() <= Z * sigma + 1e-12,
                "eta {eta}: {sum} vs {}",
                a.transmission
            );
            assert!(
                a.truncated.value > 0.0,
                "a cap of 2000 collisions at albedo 1 truncates something"
            );
        }
    }
}

#[test]
fn analog_and_next_event_agree_per_order() {
    for eta in [1.0, 1.5] {
        for g in [-0.5, 0.0, 0.9] {
            let out = run(&config(
                Material {
                    albedo: 0.9,
                    g,
                    eta,
                },
                &[0.0, 60.0],
                30_000,
            ));
            for a in &out.angles {
                let pairs = [
                    ("1", a.analog[0], a.nee[0]),
                    ("2", a.analog[1], a.nee[1]),
                    ("3+", a.ge3[0], a.ge3[1]),
                    ("all", a.all[0], a.all[1]),
                ];
                for (order, x, y) in pairs {
                    // The two estimators share photons; adding variances is conservative.
                    let sigma = x.stderr.hypot(y.stderr);
                    println!(
                        "eta {eta} g {g:>4} theta_i {:>2} order {order:>3}: analog {:.5} nee {:.5} ({:+.1} sigma)",
                        a.theta_i_deg,
                        x.value,
                        y.value,
                        (x.value - y.value) / sigma
                    );
                    assert!(
                        (x.value - y.value).abs() < Z * sigma,
                        "eta {eta} g {g} order {order}: {x:?} vs {y:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn same_seed_same_bytes_for_any_thread_count() {
    let mut cfg = config(
        Material {
            albedo: 0.95,
            g: 0.3,
            eta: 1.3,
        },
        &[0.0, 60.0],
        600,
    );
    cfg.grid = Some(Grid {
        r: vec![0.1, 1.0],
        theta_s_deg: vec![0.0, 90.0, 180.0],
        ..Grid::paper()
    });
    let bytes = |threads| {
        let mut c = cfg.clone();
        c.threads = threads;
        let out = run(&c);
        (
            sim::file::bssrdf_bin(&out).unwrap(),
            sim::file::summary_csv(&out),
        )
    };
    let one = bytes(1);
    assert_eq!(one, bytes(2));
    assert_eq!(one, bytes(3));
    // And the file reads back.
    let f = sim::file::SimFile::parse(&one.0).expect("own output parses");
    assert_eq!(f.grid, *cfg.grid.as_ref().unwrap());
    assert_eq!(f.value.len(), 2 * 3 * f.grid.bins());
    assert!(f.value.iter().any(|&v| v > 0.0));
    assert!(
        sim::file::SimFile::parse(&one.0[..one.0.len() - 1]).is_err(),
        "truncated payload is rejected"
    );
}

#[test]
fn reciprocity_at_unit_index() {
    // S(r, θs, θi, θo, φo) = S(r, θs − φo, θo, θi, −φo) at η = 1. With φo = 0:
    // S(r, θs, A, B, 0) = S(r, θs, B, A, 0), and with φo = 180° and the mirror symmetry:
    // S(r, θs, A, B, 180°) = S(r, 180° − θs, B, A, 180°). The incidence angles are put at the
    // centres of θo buckets (10° wide), so the bucket averages compare like with like up to the
    // second-order bucket-averaging error.
    let (a, b) = (35.0, 65.0);
    let mut cfg = config(
        Material {
            albedo: 0.9,
            g: 0.3,
            eta: 1.0,
        },
        &[a, b],
        120_000,
    );
    cfg.grid = Some(Grid {
        r: vec![0.4, 1.0, 2.0],
        theta_s_deg: vec![0.0, 90.0, 180.0],
        detector_radius_frac: 0.25,
        detector_radius_max: 0.25,
        theta_o_bins: 9,
        phi_o_bins: 12,
    });
    let out = run(&cfg);
    let grid = cfg.grid.as_ref().unwrap();
    let bucket = |deg: f64| (deg / 10.0) as usize;
    let (ia, ib) = (bucket(a), bucket(b));
    let mut worst: f64 = 0.0;
    for class in [1usize, 2] {
        for ir in 0..3 {
            for is in 0..3 {
                for (ip, is_back) in [(0usize, is), (6, 2 - is)] {
                    let x = grid.index(ir, is, ib, ip) + class * grid.bins();
                    let y = grid.index(ir, is_back, ia, ip) + class * grid.bins();
                    let (s1, e1) = (out.angles[0].bssrdf[x], out.angles[0].bssrdf_stderr[x]);
                    let (s2, e2) = (out.angles[1].bssrdf[y], out.angles[1].bssrdf_stderr[y]);
                    let z = (s1 - s2) / e1.hypot(e2);
                    worst = worst.max(z.abs());
                    println!(
                        "class {class} r {} θs {}: S(A→B) {s1:.5} ± {e1:.5}  S(B→A) {s2:.5} ± {e2:.5}  ({z:+.1}σ)",
                        grid.r[ir], grid.theta_s_deg[is]
                    );
                    assert!(
                        z.abs() < Z,
                        "reciprocity class {class} r {} θs {}: {s1} vs {s2}",
                        grid.r[ir],
                        grid.theta_s_deg[is]
                    );
                }
            }
        }
    }
    println!("worst {worst:.1}σ");
}

#[test]
fn single_scattering_bins_match_quadrature() {
    // At η = 1 the order-1 bin is an explicit integral: first collisions on the beam line
    // x(t) = t·d (density e^{−t}), connected to every point of the detector disk:
    // S = 1/(Ω π ε²) ∫_disk dA ∫ dt e^{−t} α p(d·d̂) e^{−|d|} cos θ' / |d|² · [d̂ in the bucket].
    // This checks the bins' absolute normalisation (projected solid angle, disk average, per
    // unit power) and their bucketing, independently of the estimator.
    let (albedo, g, theta_i) = (0.9, 0.3, 45.0f64);
    let mut cfg = config(
        Material {
            albedo,
            g,
            eta: 1.0,
        },
        &[theta_i],
        200_000,
    );
    let grid = Grid {
        r: vec![1.0],
        theta_s_deg: vec![0.0, 90.0, 180.0],
        detector_radius_frac: 0.25,
        detector_radius_max: 0.25,
        theta_o_bins: 9,
        phi_o_bins: 12,
    };
    cfg.grid = Some(grid.clone());
    let out = run(&cfg);
    let bins = baker::sim::grid::DirectionBins::new(&grid);
    let d = [theta_i.to_radians().sin(), 0.0, -theta_i.to_radians().cos()];
    let eps = grid.detector_radius(1.0);
    // Gauss–Legendre 8 on the disk radius (times ρ), 32 uniform angles, 20 000 midpoints in
    // u = 1 − e^{−t}.
    let radial = translucent_tests::gauss_legendre_8(0.0, eps);
    const NT: usize = 20_000;
    const NA: usize = 32;
    let (mut worst, mut zsum, mut zsq, mut n): (f64, f64, f64, usize) = (0.0, 0.0, 0.0, 0);
    for (is, &ts) in grid.theta_s_deg.iter().enumerate() {
        let mut expect = vec![0.0f64; grid.directions()];
        let (cx, cy) = (ts.to_radians().cos(), ts.to_radians().sin());
        for &(rr, wr) in &radial {
            for ia in 0..NA {
                let a = 2.0 * std::f64::consts::PI * (ia as f64 + 0.5) / NA as f64;
                let (xo, yo) = (cx + rr * a.cos(), cy + rr * a.sin());
                let w_area = wr * rr * 2.0 * std::f64::consts::PI
                    / NA as f64
                    / (std::f64::consts::PI * eps * eps);
                for it in 0..NT {
                    let u = (it as f64 + 0.5) / NT as f64;
                    let t = -(1.0 - u).ln();
                    let v = [xo - t * d[0], yo - t * d[1], -t * d[2]];
                    let dist = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    let cos_in = v[2] / dist;
                    let mu = (d[0] * v[0] + d[1] * v[1] + d[2] * v[2]) / dist;
                    let val =
                        albedo * baker::optics64::henyey_greenstein(mu, g) * (-dist).exp() * cos_in
                            / (dist * dist);
                    let k =
                        bins.theta(1.0 - cos_in * cos_in) * grid.phi_o_bins + bins.phi(v[0], v[1]);
                    expect[k] += w_area * val / NT as f64;
                }
            }
        }
        let total: f64 = expect.iter().sum();
        for (k, &e) in expect.iter().enumerate() {
            let omega = grid.projected_solid_angle(k / grid.phi_o_bins);
            let i = grid.index(0, is, k / grid.phi_o_bins, k % grid.phi_o_bins);
            let (s, se) = (out.angles[0].bssrdf[i], out.angles[0].bssrdf_stderr[i]);
            if e > 1e-3 * total {
                let z = (s - e / omega) / se;
                worst = worst.max(z.abs());
                (zsum, zsq, n) = (zsum + z, zsq + z * z, n + 1);
                assert!(
                    z.abs() < Z,
                    "θs {ts} bucket {k}: MC {s:.5} ± {se:.5} vs quadrature {:.5} ({z:+.1}σ)",
                    e / omega
                );
            }
        }
    }
    // Also no systematic offset: the mean z of n bins is within Z/√n of 0.
    let mean_z = zsum / n as f64;
    println!(
        "order-1 bins vs quadrature: {n} bins, worst {worst:.1}σ, mean z {mean_z:+.2}, rms z {:.2}",
        (zsq / n as f64).sqrt()
    );
    assert!(
        mean_z.abs() < Z / (n as f64).sqrt(),
        "systematic offset: mean z {mean_z}"
    );
}
