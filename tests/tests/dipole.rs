//! The comparison models against their published closed forms.

use baker::dipole::{BetterDipole, ClassicalDipole, Medium, fresnel_moment};

/// `∫₀^∞ f(r) 2πr dr` on a sinh-spaced midpoint rule out to 5000 mfp.
fn integrate(f: impl Fn(f64) -> f64) -> f64 {
    let n = 20000;
    let map = |u: f64| 1e-3 * (u * (5000.0f64 / 1e-3).asinh()).sinh();
    (0..n)
        .map(|i| {
            let (a, b) = (map(i as f64 / n as f64), map((i + 1) as f64 / n as f64));
            let r = 0.5 * (a + b);
            f(r) * 2.0 * std::f64::consts::PI * r * (b - a)
        })
        .sum()
}

#[test]
fn profiles_integrate_to_the_published_total_reflectance() {
    for (albedo, g, eta) in [
        (0.99, 0.0, 1.0),
        (0.9, 0.5, 1.3),
        (0.5, 0.0, 1.5),
        (0.999, 0.8, 1.2),
    ] {
        let m = Medium {
            sigma_t: 1.0,
            albedo,
            g,
            eta,
        };
        let c = ClassicalDipole::new(&m);
        let b = BetterDipole::new(&m);
        let (ic, ib) = (integrate(|r| c.rd(r)), integrate(|r| b.rd(r)));
        println!(
            "{albedo} {g} {eta}: classical {ic:.6} vs {:.6}; better {ib:.6} vs {:.6}",
            c.total_reflectance(),
            b.total_reflectance()
        );
        assert!((ic / c.total_reflectance() - 1.0).abs() < 1e-4);
        assert!((ib / b.total_reflectance() - 1.0).abs() < 1e-4);
        // Physical: reflectance below the albedo, positive profile.
        assert!(ic > 0.0 && ic < albedo && ib > 0.0 && ib < albedo);
    }
}

#[test]
fn fresnel_moments_match_the_empirical_fit_and_limits() {
    // η = 1: no reflection.
    assert!(fresnel_moment(1.0, 1).abs() < 1e-12);
    // 2 c₁ of the internal reflectance is the diffuse reflectance F_dr, which the empirical fit
    // of Jensen et al. (Egan & Hilgeman) approximates to about 1 %.
    for eta in [1.2f64, 1.3, 1.4, 1.5] {
        let fdr = -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
        let exact = 2.0 * fresnel_moment(1.0 / eta, 1);
        println!("η = {eta}: 2c₁ = {exact:.4}, fit {fdr:.4}");
        assert!((exact - fdr).abs() < 0.01, "{eta}: {exact} vs {fdr}");
    }
    // External and internal diffuse reflectance are linked by energy: 1 − F_dr,int = (1 − F_dr,ext)/η².
    for eta in [1.1f64, 1.33, 1.6] {
        let (int, ext) = (
            2.0 * fresnel_moment(1.0 / eta, 1),
            2.0 * fresnel_moment(eta, 1),
        );
        let diff = ((1.0 - int) - (1.0 - ext) / (eta * eta)).abs();
        println!("η = {eta}: energy identity off by {diff:.1e}");
        assert!(diff < 1e-6, "{eta}: {diff}");
    }
}

#[test]
fn better_dipole_exit_is_normalised_and_classical_matches_its_formula() {
    let m = Medium {
        sigma_t: 2.0,
        albedo: 0.95,
        g: 0.3,
        eta: 1.3,
    };
    let b = BetterDipole::new(&m);
    // ∫ S cos θo dωo = F_t(θi) R(r).
    let n = 2000;
    let (r, cos_i) = (0.7, 0.8);
    let mut acc = 0.0;
    for k in 0..n {
        let mu = (k as f64 + 0.5) / n as f64;
        acc += b.bssrdf(r, cos_i, mu) * mu * 2.0 * std::f64::consts::PI / n as f64;
    }
    let ft = 1.0 - baker::optics64::fresnel_dielectric(cos_i, 1.3);
    assert!((acc / (ft * b.rd(r)) - 1.0).abs() < 1e-4, "{acc}");
    // Classical: the published expression evaluated by hand at one point.
    let c = ClassicalDipole::new(&m);
    let (sa, sp) = (2.0 * 0.05, 2.0 * 0.95 * 0.7);
    let stp = sa + sp;
    let fdr = -1.440 / 1.69 + 0.710 / 1.3 + 0.668 + 0.0636 * 1.3;
    let a = (1.0 + fdr) / (1.0 - fdr);
    let (zr, str_) = (1.0 / stp, (3.0f64 * sa * stp).sqrt());
    let zv = zr + 4.0 * a / (3.0 * stp);
    let term = |z: f64| {
        let d = (r * r + z * z).sqrt();
        z * (str_ * d + 1.0) * (-str_ * d).exp() / d.powi(3)
    };
    let rd = sp / stp / (4.0 * std::f64::consts::PI) * (term(zr) + term(zv));
    assert!((c.rd(r) / rd - 1.0).abs() < 1e-12);
}

#[test]
fn better_dipole_exitance_is_the_p1_partial_current() {
    // The outgoing partial current of the P1 radiance L(μ) = φ/4π + 3Eμ/4π through the
    // boundary (transmission 1 − F_int(μ), relative index 1/η) is C_φ φ + C_E E. Checked by
    // direct quadrature in μ for φ and E separately. (A sign error in C_E was caught this way.)
    for eta in [1.0f64, 1.2, 1.3, 1.5] {
        let b = BetterDipole::new(&Medium {
            sigma_t: 1.0,
            albedo: 0.9,
            g: 0.0,
            eta,
        });
        let (c_phi, c_e) = b.exitance_coefficients();
        let n = 200_000;
        let (mut j_phi, mut j_e) = (0.0, 0.0);
        for k in 0..n {
            let mu = (k as f64 + 0.5) / n as f64;
            let t = 1.0 - baker::optics64::fresnel_dielectric(mu, 1.0 / eta);
            let w = 2.0 * std::f64::consts::PI * mu * t / n as f64;
            j_phi += w / (4.0 * std::f64::consts::PI);
            j_e += w * 3.0 * mu / (4.0 * std::f64::consts::PI);
        }
        assert!(
            (j_phi - c_phi).abs() < 1e-4,
            "η {eta}: C_φ {c_phi} vs {j_phi}"
        );
        assert!((j_e - c_e).abs() < 1e-4, "η {eta}: C_E {c_e} vs {j_e}");
    }
}
