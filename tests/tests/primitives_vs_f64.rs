//! The kernel's f32 primitives against the baker's f64 reference formulas, and the HG sampler
//! against the HG distribution.

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

#[test]
fn every_primitive_within_its_documented_error() {
    let reports = baker::accuracy::primitive_errors();
    for r in &reports {
        println!(
            "{:<44} {:>9} worst {:.3e} (target {:.0e}) at {}",
            r.name, r.metric, r.worst, r.target, r.at
        );
    }
    for r in &reports {
        assert!(
            r.worst <= r.target,
            "{} worst {} > {} at {}",
            r.name,
            r.worst,
            r.target,
            r.at
        );
    }
}

/// Upper critical value of χ² with `k` degrees of freedom at the standard-normal quantile `z`
/// (Wilson–Hilferty).
fn chi2_critical(k: f64, z: f64) -> f64 {
    let h = 2.0 / (9.0 * k);
    k * (1.0 - h + z * h.sqrt()).powi(3)
}

#[test]
fn hg_sampling_matches_the_density() {
    const BINS: usize = 40;
    const N: usize = 200_000;
    // z = 4.75: a correct sampler fails this with probability ~1e−6 per g (fixed seed, so the
    // outcome is deterministic; the bound only says how surprising a failure would be).
    let crit = chi2_critical((BINS - 1) as f64, 4.75);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0002);
    for g in [-0.99f64, -0.5, -1e-6, 0.0, 1e-6, 0.3, 0.9, 0.99] {
        // Bin edges at equal probability under the closed-form CDF (found by bisection), so
        // every bin expects N/BINS samples.
        let edges: Vec<f64> = (1..BINS)
            .map(|j| {
                let target = j as f64 / BINS as f64;
                let (mut lo, mut hi) = (-1.0f64, 1.0f64);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if baker::optics64::henyey_greenstein_cdf(mid, g) < target {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                0.5 * (lo + hi)
            })
            .collect();
        let mut counts = [0usize; BINS];
        for _ in 0..N {
            let u = (rng.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0);
            let mu = translucent::sample_henyey_greenstein(g as f32, u).cos_theta as f64;
            counts[edges.partition_point(|&e| e < mu)] += 1;
        }
        let expect = N as f64 / BINS as f64;
        let chi2: f64 = counts
            .iter()
            .map(|&c| (c as f64 - expect).powi(2) / expect)
            .sum();
        println!(
            "g={g:>6}: chi2 = {chi2:.1} (critical {crit:.1}, {} dof)",
            BINS - 1
        );
        assert!(
            chi2 < crit,
            "g={g}: chi2 {chi2} >= {crit}; counts {counts:?}"
        );
    }
}
