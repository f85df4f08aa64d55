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
    Frame, Material, Options, Prepared, Vec3, default_coefficients, default_density,
    default_profiles,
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

/// The hit of a probe segment with the plane through `xi` normal to `m`.
fn hit_plane(probe: &translucent::sampling::Probe, xi: Vec3, m: Vec3) -> Option<Vec3> {
    let (a, b) = ((probe.start - xi).dot(m), (probe.end - xi).dot(m));
    if a * b > 0.0 || a == b {
        return None;
    }
    Some(probe.start + (probe.end - probe.start) * (a / (a - b)))
}

/// Probe hits on planes through `xi` (the surface itself, and one tilted by 50°, which the
/// tangent probes find) fall into regions of the plane with the probabilities the combined pdf
/// integrates to there: 200 000 seeded probes at 60° incidence (the azimuthal profile
/// asymmetric), 4 radial rings × 8 sectors, each within 4 binomial standard errors plus the
/// quadrature's own error (the change from halving its cells).
#[test]
fn probe_hits_follow_the_combined_pdf_on_flat_and_tilted_planes() {
    let p = prepared(&MATERIALS[0]);
    let sampler = p.probe_sampler(0.999);
    let xi = Vec3::new(0.3, -0.2, 0.0);
    let n = Vec3::Z;
    let wi = Vec3::new(0.866, 0.0, -0.5);
    let r_max = (0..3).map(|c| sampler.r_max(c)).fold(0.0, f32::max);
    let rings = [0.0, 0.3 * r_max.min(1.0), 1.0, 4.0, r_max];
    let sectors = 8;
    for tilt in [0.0f32, 50.0] {
        let m = Vec3::new(tilt.to_radians().sin(), 0.0, tilt.to_radians().cos());
        let frame = Frame::from_normal(m);
        let region = |x: Vec3| -> Option<usize> {
            let d = frame.to_local(x - xi);
            let r = (d.x * d.x + d.y * d.y).sqrt();
            let ring = rings.windows(2).position(|w| r >= w[0] && r < w[1])?;
            let phi = d.y.atan2(d.x) + std::f32::consts::PI;
            let sector = ((phi / std::f32::consts::TAU * sectors as f32) as usize).min(sectors - 1);
            Some(ring * sectors + sector)
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
        let mut unif = || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        let total = 200_000usize;
        let mut counts = vec![0usize; (rings.len() - 1) * sectors];
        let mut hits = 0;
        for _ in 0..total {
            let probe = sampler
                .probe(xi, n, wi, [unif(), unif(), unif(), unif()])
                .unwrap();
            if let Some(x) = hit_plane(&probe, xi, m) {
                hits += 1;
                if let Some(k) = region(x) {
                    counts[k] += 1;
                }
            }
        }
        // ∫ pdf over each region by the midpoint rule in (ln r, φ) (a plain r for the disc).
        let integral = |cells: usize| -> Vec<f64> {
            let mut out = vec![0.0f64; counts.len()];
            for ring in 0..rings.len() - 1 {
                let (lo, hi) = (rings[ring], rings[ring + 1]);
                for sector in 0..sectors {
                    let mut sum = 0.0f64;
                    for i in 0..cells {
                        let (r, dr) = if lo == 0.0 {
                            let h = hi / cells as f32;
                            ((i as f32 + 0.5) * h, h)
                        } else {
                            let l = (hi / lo).ln() / cells as f32;
                            let r = lo * ((i as f32 + 0.5) * l).exp();
                            (r, r * l)
                        };
                        for j in 0..cells {
                            let w = std::f32::consts::TAU / (sectors * cells) as f32;
                            let phi =
                                (sector * cells + j) as f32 * w + 0.5 * w - std::f32::consts::PI;
                            let x =
                                xi + frame.to_world(Vec3::new(r * phi.cos(), r * phi.sin(), 0.0));
                            sum += f64::from(sampler.pdf(xi, n, wi, x, m) * r * dr * w);
                        }
                    }
                    out[ring * sectors + sector] = sum;
                }
            }
            out
        };
        let (coarse, fine) = (integral(24), integral(48));
        let hit_fraction = hits as f64 / total as f64;
        let pdf_total: f64 = fine.iter().sum();
        println!(
            "tilt {tilt}°: probes hitting {hit_fraction:.4}, pdf integrates to {pdf_total:.4} over the rings"
        );
        if tilt == 0.0 {
            // Only the normal's probes meet the plane of xi, and all of them do: a binomial ½.
            let sigma = (0.25 / total as f64).sqrt();
            assert!((hit_fraction - 0.5).abs() < 4.0 * sigma, "{hit_fraction}");
        }
        let mut worst = 0.0f64;
        for (k, &c) in counts.iter().enumerate() {
            let q = fine[k];
            let observed = c as f64 / total as f64;
            let sigma = (q.max(1e-6) * (1.0 - q) / total as f64).sqrt();
            let allowance = 4.0 * sigma + (fine[k] - coarse[k]).abs();
            worst = worst.max((observed - q).abs() / allowance);
            assert!(
                (observed - q).abs() <= allowance,
                "tilt {tilt}, region {k}: {observed} vs ∫ pdf {q} (allowance {allowance})"
            );
        }
        println!("  worst region at {worst:.2} of its allowance");
    }
}

#[test]
fn probes_and_pdf_at_the_edges() {
    let p = prepared(&MATERIALS[1]);
    let s = p.probe_sampler(f32::NAN);
    let (xi, n, wi) = (Vec3::ZERO, Vec3::Z, -Vec3::Z);
    for u in [[f32::NAN; 4], [0.0; 4], [1.0; 4], [-3.0, 7.0, 0.5, 2.0]] {
        let probe = s.probe(xi, n, wi, u).unwrap();
        assert!(
            probe.start.is_finite() && probe.end.is_finite() && probe.r >= 0.0,
            "{u:?}"
        );
        assert!(probe.axis < 3 && probe.channel < 3);
    }
    // A zero normal or direction still gives finite probes and pdfs.
    assert!(
        s.probe(xi, Vec3::ZERO, Vec3::ZERO, [0.7; 4])
            .unwrap()
            .end
            .is_finite()
    );
    assert_eq!(s.pdf(xi, n, wi, Vec3::splat(f32::NAN), n), 0.0);
    assert_eq!(s.pdf(xi, n, wi, Vec3::new(1e6, 0.0, 0.0), n), 0.0);
    assert_eq!(s.pdf(xi, n, wi, Vec3::new(0.5, 0.0, 0.0), Vec3::X), 0.0); // the normal's probes run along the plane
    assert!(s.pdf(xi, n, wi, Vec3::new(0.5, 0.0, 0.0), n) > 0.0);
    assert_eq!(s.r_max(3), 0.0);
    // Without profile tables nothing is sampled.
    let m = MATERIALS[1];
    let bare = Prepared::without_multiple(&m, &default_density());
    let none = bare.probe_sampler(0.99);
    assert!(none.probe(xi, n, wi, [0.5; 4]).is_none());
    assert_eq!(none.pdf(xi, n, wi, Vec3::X, n), 0.0);
}
