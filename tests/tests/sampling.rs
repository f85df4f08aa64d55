//! Exit-radius sampling (`translucent::sampling`): the sampler agrees with its own pdf and
//! quantiles, its samples follow its pdf (a seeded histogram, 4 standard errors per bin), and
//! its distribution follows the model's own radial profile of orders ≥ 2 (the kernel integrated
//! over the surface and the hemisphere, `baker::energy`) up to what it does not tabulate: the
//! radial shape of double scattering, a proxy — so the allowance on the cumulative fraction is
//! double scattering's share of the energy plus the integration's 1 %.

use baker::energy::{self, Resolution};
use baker::radial;
use rand_core::Rng;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use translucent::sampling::R_MAX;
use translucent::{
    Material, Options, Prepared, default_coefficients, default_density, default_profiles,
};

fn prepared(m: &Material) -> Prepared<'static> {
    Prepared::new(
        m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
}

const MATERIALS: [Material; 3] = [
    Material {
        sigma_t: [1.0, 2.0, 0.5],
        albedo: [0.99, 0.9, 0.6],
        g: 0.3,
        eta: 1.3,
    },
    Material {
        sigma_t: [1.0; 3],
        albedo: [0.999, 0.95, 0.3],
        g: 0.9,
        eta: 1.4,
    },
    Material {
        sigma_t: [4.0, 1.0, 0.25],
        albedo: [0.8, 0.5, 0.0],
        g: -0.3,
        eta: 1.0,
    },
];

#[test]
fn sample_pdf_and_quantiles_agree() {
    for m in &MATERIALS {
        let p = prepared(m);
        assert!(p.radial_sampler(3).is_none());
        for c in 0..3 {
            let s = p.radial_sampler(c).unwrap();
            let mut last = 0.0f32;
            for k in 0..=1000 {
                let u = k as f32 / 1000.0;
                let x = s.sample(u);
                assert!(
                    x.r >= last && x.r.is_finite(),
                    "{m:?} {c}: not monotone at {u}"
                );
                assert!(x.pdf >= 0.0 && x.pdf == s.pdf(x.r));
                assert_eq!(s.radius_for_fraction(u), x.r);
                last = x.r;
            }
            // The quantile of 1 is where the distribution ends: at most R_MAX mean free paths.
            assert!(s.sample(1.0).r * m.sigma_t[c] <= R_MAX * (1.0 + 1e-6));
            // The pdf integrates to 1 (in ln r; the disc below the first bin by its area law).
            let (lo, hi) = ((1e-3f64).ln(), (R_MAX as f64).ln());
            let n = 20_000;
            let h = (hi - lo) / n as f64;
            let mut total = 0.0;
            for k in 0..n {
                let x = (lo + (k as f64 + 0.5) * h).exp() / f64::from(m.sigma_t[c]);
                total += f64::from(s.pdf(x as f32)) * x * h;
            }
            let r0 = 1e-3 / m.sigma_t[c];
            total += f64::from(s.pdf(r0)) * f64::from(r0) / 2.0;
            assert!(
                (total - 1.0).abs() < 2e-3,
                "{m:?} channel {c}: ∫ pdf = {total}"
            );
            for bad in [-1.0, f32::NAN, 2.0 * R_MAX / m.sigma_t[c]] {
                assert_eq!(s.pdf(bad), 0.0);
            }
            assert!(s.sample(f32::NAN).r >= 0.0);
        }
    }
}

#[test]
fn samples_follow_the_pdf() {
    let p = prepared(&MATERIALS[0]);
    let s = p.radial_sampler(0).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2026);
    let n = 200_000usize;
    // Ten bins at the sampler's own deciles: each holds a tenth.
    let edges: Vec<f32> = (0..=10)
        .map(|k| s.radius_for_fraction(k as f32 / 10.0))
        .collect();
    let mut counts = [0usize; 10];
    for _ in 0..n {
        let u = (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        let r = s.sample(u).r;
        let k = edges.partition_point(|&e| e <= r).clamp(1, 10) - 1;
        counts[k] += 1;
    }
    let (expect, sigma) = (n as f64 / 10.0, (n as f64 * 0.1 * 0.9).sqrt());
    for (k, &c) in counts.iter().enumerate() {
        assert!(
            (c as f64 - expect).abs() <= 4.0 * sigma,
            "decile {k}: {c} against {expect} ± {sigma}"
        );
    }
}

#[test]
fn follows_the_models_radial_profile() {
    for (m, c) in [(MATERIALS[0], 0), (MATERIALS[1], 0), (MATERIALS[2], 1)] {
        let grey = Material {
            sigma_t: [1.0; 3],
            albedo: [m.albedo[c]; 3],
            ..m
        };
        let p = prepared(&grey);
        let s = p.radial_sampler(0).unwrap();
        let profile =
            energy::kernel_profile(&p, 0.0, &Options::default(), Resolution::BASE, false, 2);
        let total: f64 = profile.radial.iter().map(|v| v[0] + v[1]).sum();
        let share = profile.total()[0] / total;
        let mut worst = 0.0f64;
        let mut cumulative = 0.0;
        for (k, v) in profile.radial.iter().enumerate().take(radial::RADIAL_BINS) {
            cumulative += v[0] + v[1];
            let r = radial::radial_edges(k).1;
            // The sampler's fraction within r: its quantile function inverted by bisection.
            let (mut lo, mut hi) = (0.0f32, 1.0f32);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if f64::from(s.sample(mid).r) < r {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            worst = worst.max((f64::from(lo) - cumulative / total).abs());
        }
        println!(
            "α {} g {} η {}: worst cumulative difference {worst:.4} (double scattering's share {share:.4})",
            grey.albedo[0], grey.g, grey.eta
        );
        assert!(worst <= share + 0.01, "{worst} against {share} + 0.01");
    }
}
