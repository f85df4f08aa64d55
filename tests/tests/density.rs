//! The second-collision density by quadrature against an independent Monte Carlo histogram
//! (the paper's way of computing it).

use baker::density::second_collisions;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use translucent_tests::gauss_legendre_8;

fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

#[test]
fn quadrature_converges() {
    let mut worst: f64 = 0.0;
    for g in [-0.9, 0.0, 0.5, 0.95] {
        for (rho, z) in [
            (0.01, 0.5),
            (0.1, -0.3),
            (0.5, 2.0),
            (3.0, 1.0),
            (0.02, 5.0),
        ] {
            let a = second_collisions(g, rho, z, 2048);
            let b = second_collisions(g, rho, z, 8192);
            let rel = (a.d2d - b.d2d).abs() / b.d2d;
            worst = worst.max(rel);
            assert!(
                rel < 1e-6,
                "g={g} rho={rho} z={z}: {} vs {} ({rel:e})",
                a.d2d,
                b.d2d
            );
            assert!(
                (a.mean_dir[0] - b.mean_dir[0]).abs() < 1e-6
                    && (a.mean_dir[1] - b.mean_dir[1]).abs() < 1e-6
            );
        }
    }
    println!("2048 vs 8192 intervals: worst relative difference of d2 {worst:.1e}");
}

#[test]
fn quadrature_matches_monte_carlo_histogram() {
    // Cells in (ρ, z); the MC count in a cell is Poisson, so its standard error is √count.
    let rho_edges = [0.0, 0.05, 0.2, 0.5, 1.0, 2.0];
    let z_edges = [-1.0, -0.2, 0.0, 0.3, 0.8, 1.5, 3.0];
    const N: u64 = 2_000_000;
    for g in [-0.5, 0.0, 0.8] {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(55);
        let mut count = vec![vec![0u64; z_edges.len() - 1]; rho_edges.len() - 1];
        let mut dir_sum = vec![vec![[0.0f64; 2]; z_edges.len() - 1]; rho_edges.len() - 1];
        for _ in 0..N {
            let t = -(1.0 - uniform(&mut rng)).ln();
            let mu = baker::optics64::sample_henyey_greenstein(g, uniform(&mut rng));
            let s = -(1.0 - uniform(&mut rng)).ln();
            // By symmetry the azimuth only matters through ρ: put the path in a random plane.
            let phi = 2.0 * std::f64::consts::PI * uniform(&mut rng);
            let sin = (1.0 - mu * mu).max(0.0).sqrt();
            let (x, y, zz) = (s * sin * phi.cos(), s * sin * phi.sin(), t + s * mu);
            let rho = x.hypot(y);
            let (Some(i), Some(j)) = (cell(&rho_edges, rho), cell(&z_edges, zz)) else {
                continue;
            };
            count[i][j] += 1;
            dir_sum[i][j][0] += sin * (phi.cos() * x + phi.sin() * y) / rho.max(1e-300);
            dir_sum[i][j][1] += mu;
        }
        let mut worst: f64 = 0.0;
        for i in 0..rho_edges.len() - 1 {
            for j in 0..z_edges.len() - 1 {
                // Expected count: ∫∫ d₂ dρ dz over the cell (Gauss–Legendre 4×4 in each).
                let (expect, mean_dir) = cell_integral(
                    g,
                    rho_edges[i],
                    rho_edges[i + 1],
                    z_edges[j],
                    z_edges[j + 1],
                );
                let expect = expect * N as f64;
                let c = count[i][j] as f64;
                let z = (c - expect) / expect.sqrt();
                worst = worst.max(z.abs());
                assert!(
                    z.abs() < 4.5,
                    "g={g} cell ρ[{i}] z[{j}]: MC {c} vs quadrature {expect:.1} ({z:+.1}σ)"
                );
                if c > 10_000.0 {
                    let mc = [dir_sum[i][j][0] / c, dir_sum[i][j][1] / c];
                    for k in 0..2 {
                        // Each component is a mean of values in [−1, 1]: σ ≤ 1/√count.
                        assert!(
                            (mc[k] - mean_dir[k]).abs() < 4.5 / c.sqrt() + 2e-3,
                            "g={g} cell {i},{j} mean dir {mc:?} vs {mean_dir:?}"
                        );
                    }
                }
            }
        }
        println!("g={g}: worst cell {worst:.1}σ");
    }
}

fn cell(edges: &[f64], x: f64) -> Option<usize> {
    (x >= edges[0] && x < edges[edges.len() - 1]).then(|| edges.partition_point(|&e| e <= x) - 1)
}

/// `∫∫ d₂ dρ dz` over a cell and the d₂-weighted mean direction, 8×8 Gauss–Legendre.
fn cell_integral(g: f64, r0: f64, r1: f64, z0: f64, z1: f64) -> (f64, [f64; 2]) {
    let (mut total, mut dr, mut dz) = (0.0, 0.0, 0.0);
    let (rhos, zs) = (gauss_legendre_8(r0, r1), gauss_legendre_8(z0, z1));
    for &(rho, wa) in &rhos {
        for &(z, wb) in &zs {
            let s = second_collisions(g, rho, z, 1024);
            let w = wa * wb * s.d2d;
            total += w;
            dr += w * s.mean_dir[0];
            dz += w * s.mean_dir[1];
        }
    }
    (total, [dr / total, dz / total])
}
