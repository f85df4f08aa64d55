//! Properties and edges of the optical primitives (the kernel alone; the comparisons against the
//! f64 reference are in the workspace `tests/` crate).

use translucent::{
    Frame, Vec3, fresnel_dielectric, henyey_greenstein, refract, refract_cos,
    sample_henyey_greenstein, sample_henyey_greenstein_direction,
};

const GS: [f32; 8] = [-0.99, -0.5, -1e-6, 0.0, 1e-6, 0.3, 0.9, 0.99];

/// Composite Simpson on [a, b] in f64 with `n` (even) intervals.
fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + inner + f(b)) * h / 3.0
}

/// ∫ over the sphere of `w(μ)·p(μ)`: panels crowd geometrically toward μ = ±1 where the lobes are.
fn sphere_integral(g: f32, w: fn(f64) -> f64) -> f64 {
    let f = |mu: f64| 2.0 * std::f64::consts::PI * w(mu) * henyey_greenstein(mu as f32, g) as f64;
    let mut edges = vec![-1.0f64];
    for k in (1..=28).rev() {
        edges.push(-1.0 + 10f64.powf(-(k as f64) / 4.0));
    }
    for k in 1..=28 {
        edges.push(1.0 - 10f64.powf(-(k as f64) / 4.0));
    }
    edges.push(1.0);
    edges
        .windows(2)
        .map(|e| integrate(&f, e[0], e[1], 512))
        .sum()
}

#[test]
fn hg_normalised_and_mean_cosine_is_g() {
    for g in GS {
        let norm = sphere_integral(g, |_| 1.0);
        let mean = sphere_integral(g, |mu| mu);
        println!("g={g:>8}: integral {norm:.8}, mean cosine {mean:.8}");
        assert!((norm - 1.0).abs() < 1e-4, "g={g}: integral {norm}");
        assert!((mean - g as f64).abs() < 1e-4, "g={g}: mean cosine {mean}");
    }
}

#[test]
fn hg_sign_convention_forward_for_positive_g() {
    // cos θ is between propagation directions before and after: g > 0 favours cos θ = +1.
    assert!(henyey_greenstein(1.0, 0.5) > henyey_greenstein(-1.0, 0.5));
    assert_eq!(henyey_greenstein(1.0, 0.5), henyey_greenstein(-1.0, -0.5));
    // A photon travelling along +x scattered with g = 0.9 keeps going along +x on average.
    let dir = Vec3::X;
    let n = 20_000;
    let mut mean = 0.0f64;
    for i in 0..n {
        let u1 = (i as f32 + 0.5) / n as f32;
        let u2 = ((i as u64 * 2_654_435_761) % n as u64) as f32 / n as f32;
        mean += sample_henyey_greenstein_direction(dir, 0.9, u1, u2).dot(dir) as f64;
    }
    mean /= n as f64;
    assert!(
        (mean - 0.9).abs() < 1e-3,
        "mean cosine along propagation {mean}"
    );
}

#[test]
fn hg_sampling_endpoints_and_isotropic_limit() {
    for g in [-0.9999f32, -0.5, 0.0, 1e-7, 0.5, 0.9999] {
        assert_eq!(sample_henyey_greenstein(g, 0.0).cos_theta, -1.0, "g={g}");
        assert_eq!(sample_henyey_greenstein(g, 1.0).cos_theta, 1.0, "g={g}");
        assert_eq!(sample_henyey_greenstein(g, 0.0).sin_theta, 0.0, "g={g}");
    }
    // g = 0 is uniform in cos θ: μ = 2u − 1.
    for i in 0..=100 {
        let u = i as f32 / 100.0;
        let s = sample_henyey_greenstein(0.0, u);
        assert!((s.cos_theta - (2.0 * u - 1.0)).abs() < 2e-7, "u={u}: {s:?}");
    }
    // No 0/0 near g = 0: samples are continuous through g = 0.
    for g in [-1e-3f32, -1e-6, -1e-30, 0.0, 1e-30, 1e-6, 1e-3] {
        let s = sample_henyey_greenstein(g, 0.3);
        let expect = -0.4 + 1.5 * g * (1.0 - 0.16);
        assert!((s.cos_theta - expect).abs() < 2e-6, "g={g}: {s:?}");
    }
}

#[test]
fn hg_strongly_peaked_lobes_stay_accurate() {
    // g = 0.9999: the peak value is (1+g)/(4π(1−g)²).
    let g = 0.9999f32;
    let peak = henyey_greenstein(1.0, g) as f64;
    let want = (1.0 + g as f64) / (4.0 * std::f64::consts::PI * (1.0 - g as f64).powi(2));
    assert!((peak / want - 1.0).abs() < 1e-5, "{peak} vs {want}");
    // Median sample of a forward lobe: 1 − μ is tiny but its sine is resolved.
    let s = sample_henyey_greenstein(g, 0.5);
    assert!(s.sin_theta > 0.0 && s.sin_theta < 1e-3, "{s:?}");
}

#[test]
fn fresnel_normal_incidence_grazing_and_tir() {
    for eta in [0.5f32, 1.0 / 1.3, 0.99, 1.01, 1.3, 1.5, 2.5] {
        let want = ((eta - 1.0) / (eta + 1.0)).powi(2);
        let got = fresnel_dielectric(1.0, eta);
        assert!(
            (got - want).abs() <= 1e-6 * want.max(1e-3),
            "eta={eta}: {got} vs {want}"
        );
        assert_eq!(fresnel_dielectric(0.0, eta), 1.0, "grazing, eta={eta}");
    }
    assert!(fresnel_dielectric(1e-4, 1.5) > 0.999);
    assert_eq!(fresnel_dielectric(0.3, 1.0), 0.0);
    assert_eq!(fresnel_dielectric(0.0, 1.0), 0.0);
    // Beyond the critical angle, sin θ_c = η for η < 1.
    let eta = 1.0 / 1.5f32;
    for s in [0.67f32, 0.7, 0.9, 0.999_999] {
        let c = (1.0 - s * s).sqrt();
        assert_eq!(fresnel_dielectric(c, eta), 1.0, "sin={s}");
    }
    assert!(fresnel_dielectric((1.0f32 - 0.66 * 0.66).sqrt(), eta) < 1.0);
}

#[test]
fn fresnel_same_from_both_sides_of_a_refracted_pair() {
    for eta in [1.01f32, 1.3, 1.5, 2.5] {
        for i in 0..=200 {
            let ci = i as f32 / 200.0;
            let ct = refract_cos(ci, eta).expect("entering a denser medium never reflects totally");
            // Seen from inside, a grazing outside ray sits at the critical angle, where f32
            // rounding of η⁻² − 1 + cos²θ_t is amplified by κ = (η cos θ_t / cos θ_i)²: that
            // band is ill-conditioned for any formula, so the pair is compared where κ ≤ 50.
            if (eta * ct / ci).powi(2) > 50.0 {
                continue;
            }
            let a = fresnel_dielectric(ci, eta);
            let b = fresnel_dielectric(ct, 1.0 / eta);
            assert!(
                (a - b).abs() <= 2e-5 * a.max(1e-2),
                "eta={eta} ci={ci}: {a} vs {b}"
            );
        }
    }
}

/// sin of the angle with ±z, from the tangential components (no cancellation near the normal).
fn sin_of(v: Vec3) -> f32 {
    v.x.hypot(v.y)
}

#[test]
fn refraction_obeys_snell_and_is_reversible() {
    let n = Vec3::Z;
    for eta in [1.0f32 / 1.5, 0.9, 1.0, 1.3, 1.5, 2.5] {
        for i in 0..90 {
            let th = (i as f32).to_radians();
            for phi in [0.0f32, 1.0, 2.5, 4.0] {
                // Arriving from above, propagating downwards.
                let d = Vec3::new(th.sin() * phi.cos(), th.sin() * phi.sin(), -th.cos());
                let Some(t) = refract(d, n, eta) else {
                    assert!(
                        th.sin() > eta * (1.0 - 1e-6),
                        "TIR below critical: eta={eta} th={i}"
                    );
                    continue;
                };
                assert!((t.length() - 1.0).abs() < 2e-6, "unit: {t:?}");
                assert!(t.z <= 0.0, "goes through the surface");
                let (si, st) = (sin_of(d), sin_of(t));
                assert!(
                    (st * eta - si).abs() < 2e-5,
                    "Snell eta={eta} th={i}: {st} {si}"
                );
                // In the plane of incidence: same azimuth as d.
                assert!(d.cross(n).dot(t).abs() < 2e-6);
                let back = refract(t, n, 1.0 / eta).expect("the reverse path exists");
                assert!(
                    (back - d).length() < 2e-5,
                    "reversible: eta={eta} th={i}: {back:?} {d:?}"
                );
            }
        }
    }
    // The normal may be given on either side.
    let d = Vec3::new(0.6, 0.0, -0.8);
    assert_eq!(refract(d, Vec3::Z, 1.3), refract(d, -Vec3::Z, 1.3));
    assert_eq!(refract_cos(0.37, 1.0), Some(0.37));
    assert_eq!(refract_cos(0.0, 1.5).map(|c| c > 0.74), Some(true));
    assert_eq!(refract_cos(0.5, 0.5), None);
}

#[test]
fn frame_is_orthonormal_everywhere() {
    let tricky = [
        Vec3::Z,
        -Vec3::Z,
        Vec3::X,
        -Vec3::Y,
        Vec3::new(0.0, 0.0, -0.0),
        Vec3::new(1e-30, 0.0, -1.0),
        Vec3::new(1.0, 1e-20, -1e-20),
        Vec3::new(3.0, 4.0, 0.0),
        Vec3::new(1e-40, 1e-40, -1e-40),
        Vec3::new(f32::MAX, f32::MAX, 1.0),
    ];
    for n in tricky {
        let f = Frame::from_normal(n);
        for (a, b, w) in [
            (f.t, f.t, 1.0),
            (f.b, f.b, 1.0),
            (f.n, f.n, 1.0),
            (f.t, f.b, 0.0),
            (f.t, f.n, 0.0),
            (f.b, f.n, 0.0),
        ] {
            assert!((a.dot(b) - w).abs() < 1e-6, "n={n:?} frame={f:?}");
        }
        assert!(
            (f.t.cross(f.b) - f.n).length() < 1e-6,
            "right-handed: {f:?}"
        );
        let v = Vec3::new(0.3, -0.2, 0.9);
        assert!((f.to_world(f.to_local(v)) - v).length() < 1e-6);
    }
    // Zero and non-finite give the canonical frame.
    for n in [
        Vec3::ZERO,
        Vec3::new(f32::NAN, 0.0, 1.0),
        Vec3::new(f32::INFINITY, 0.0, 0.0),
    ] {
        assert_eq!(Frame::from_normal(n).n, Vec3::Z);
    }
}

/// Values at and beyond the edges of every domain.
const SPECIAL: [f32; 24] = [
    0.0,
    -0.0,
    1e-45,
    -1e-45,
    1e-39,
    -1e-39,
    1e-30,
    1e-7,
    -1e-7,
    0.5,
    -0.5,
    0.999_999_9,
    1.0,
    -1.0,
    1.000_000_1,
    -1.000_000_1,
    1.3,
    0.7,
    2.0,
    -2.0,
    f32::MAX,
    f32::MIN,
    f32::INFINITY,
    f32::NEG_INFINITY,
];

#[test]
fn no_nan_no_panic_at_the_edges() {
    for &a in &SPECIAL {
        for &b in &SPECIAL {
            let p = henyey_greenstein(a, b);
            assert!(p.is_finite() && p > 0.0, "hg({a}, {b}) = {p}");
            let s = sample_henyey_greenstein(a, b);
            assert!(
                s.cos_theta.abs() <= 1.0 && (0.0..=1.0).contains(&s.sin_theta),
                "sample({a}, {b}) = {s:?}"
            );
            let f = fresnel_dielectric(a, b);
            assert!((0.0..=1.0).contains(&f), "fresnel({a}, {b}) = {f}");
            if let Some(c) = refract_cos(a, b) {
                assert!((0.0..=1.0).contains(&c), "refract_cos({a}, {b}) = {c}");
            }
            for &c in &SPECIAL[..16] {
                let v = Vec3::new(a, b, c);
                let f = Frame::from_normal(v);
                assert!(
                    f.t.is_finite() && f.b.is_finite() && f.n.is_finite(),
                    "frame({v:?})"
                );
                let d = sample_henyey_greenstein_direction(v, a, b.abs().min(1.0), 0.3);
                assert!(d.is_finite(), "direction({v:?}, {a}, {b})");
                if v.is_finite() {
                    if let Some(t) = refract(Frame::from_normal(v).n, Vec3::Z, b) {
                        assert!(t.is_finite(), "refract({v:?}, {b}) = {t:?}");
                    }
                }
            }
        }
    }
    // NaN propagates rather than being hidden.
    assert!(henyey_greenstein(f32::NAN, 0.3).is_nan());
    assert!(fresnel_dielectric(0.5, f32::NAN).is_nan());
}

/// `math::exp_fast` against libm's `expf` on a dense sweep, and exactly libm outside its range.
#[test]
fn exp_fast_matches_libm() {
    use translucent::math::{exp, exp_fast};
    let mut worst = 0.0f64;
    let n = 2_000_000;
    for i in 0..=n {
        let x = -87.0 + 175.0 * i as f32 / n as f32;
        let (a, b) = (exp_fast(x) as f64, exp(x) as f64);
        worst = worst.max(((a - b) / b).abs());
    }
    println!("exp_fast: worst relative error {worst:e}");
    assert!(worst <= 3e-7, "worst relative error {worst:e}");
    for x in [0.0f32, -0.0, 1.0, -1.0, 0.5, -0.346, 0.347, 88.0, -87.0] {
        let (a, b) = (exp_fast(x) as f64, exp(x) as f64);
        assert!(((a - b) / b).abs() <= 3e-7, "{x}: {a} vs {b}");
    }
    for x in [
        -87.01f32,
        -100.0,
        -104.0,
        -1e30,
        88.01,
        89.0,
        1e30,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MIN_POSITIVE,
    ] {
        assert_eq!(exp_fast(x).to_bits(), exp(x).to_bits(), "{x}");
    }
    assert!(exp_fast(f32::NAN).is_nan());
    assert_eq!(exp_fast(0.0), 1.0);
}

/// `math::asinh_fast` against libm's `asinhf` (absolute error below 1, relative above) on a dense sweep of `|x|` from
/// 1e−8 to 1e9 of both signs, and exactly libm beyond.
#[test]
fn asinh_fast_matches_libm() {
    use translucent::math::{asinh, asinh_fast};
    let mut worst = 0.0f64;
    let n = 1_000_000;
    for i in 0..=n {
        let a = 10f32.powf(-8.0 + 17.0 * i as f32 / n as f32);
        for x in [a, -a] {
            worst = worst.max(
                (asinh_fast(x) as f64 - asinh(x) as f64).abs() / (asinh(x).abs() as f64).max(1.0),
            );
        }
    }
    for i in 0..=n {
        let x = -30.0 + 60.0 * i as f32 / n as f32;
        worst = worst
            .max((asinh_fast(x) as f64 - asinh(x) as f64).abs() / (asinh(x).abs() as f64).max(1.0));
    }
    println!("asinh_fast: worst error {worst:e}");
    assert!(worst <= 3e-7, "worst error {worst:e}");
    assert_eq!(asinh_fast(0.0), 0.0);
    assert!(asinh_fast(-0.0) == 0.0 && asinh_fast(-0.0).is_sign_negative());
    for x in [
        1e9f32,
        -1e9,
        3e20,
        f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ] {
        assert_eq!(asinh_fast(x).to_bits(), asinh(x).to_bits(), "{x}");
    }
    assert!(asinh_fast(f32::NAN).is_nan());
}

/// `math::atan2_fast` against libm's `atan2f` within 2e−5 rad on a dense sweep of directions
/// at several radii (both signs of zero on the axes), `(0, 0)` gives 0 and NaN stays NaN.
#[test]
fn atan2_fast_matches_libm() {
    use translucent::math::{atan2, atan2_fast};
    let mut worst = 0.0f64;
    let n = 400_000;
    for i in 0..n {
        let t = -core::f32::consts::PI + core::f32::consts::TAU * i as f32 / n as f32;
        for r in [1e-30f32, 1e-3, 1.0, 7.5, 1e30] {
            let (y, x) = (r * t.sin(), r * t.cos());
            worst = worst.max((atan2_fast(y, x) as f64 - atan2(y, x) as f64).abs());
        }
    }
    for (y, x) in [
        (0.0f32, 1.0f32),
        (1.0, 0.0),
        (0.0, -1.0),
        (-1.0, 0.0),
        (-0.0, -1.0),
    ] {
        worst = worst.max((atan2_fast(y, x) as f64 - atan2(y, x) as f64).abs());
    }
    println!("atan2_fast: worst error {worst:e}");
    assert!(worst <= 2e-5, "worst error {worst:e}");
    assert_eq!(atan2_fast(0.0, 0.0), 0.0);
    assert!(atan2_fast(f32::NAN, 1.0).is_nan() && atan2_fast(1.0, f32::NAN).is_nan());
    assert!(atan2_fast(f32::NAN, f32::NAN).is_nan());
}

/// `math::copysign` moves the sign bit exactly as `f32::copysign` (std) does, NaN and ±0 included.
#[test]
fn copysign_is_the_sign_bit() {
    let values = [
        0.0f32,
        -0.0,
        1.5,
        -2.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -f32::NAN,
        1e-45,
        f32::MAX,
    ];
    for &x in &values {
        for &s in &values {
            assert_eq!(
                translucent::math::copysign(x, s).to_bits(),
                x.copysign(s).to_bits(),
                "{x} {s}"
            );
        }
    }
}
