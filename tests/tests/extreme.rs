//! Stiff and extreme inputs to the kernel's BSSRDF, each with its expected behaviour, against
//! an f64 evaluation of the same model without tables (`baker::reference64`) where the result
//! is defined. `cargo test -p translucent-tests --test extreme -- --nocapture` prints every
//! case with the kernel's relative error at 8 and 256 samples.
//!
//! Tolerance. What the kernel adds to the model is (a) the density table's interpolation and
//! f16 storage, whose pointwise error the density report puts at ≤ 3.9e−2 at the 99th
//! percentile of the energy (worst g, `tables/density-report.md`), and which the line integral
//! averages, plus the lobe's mean-vector error (≤ 1.3e−3); (b) f32 arithmetic (~1e−6); (c) the
//! line integral's finite samples. With 256 samples (c) is below 1e−3 on these rays, so a
//! defined case must agree within 4 % (the table's p99 error, rounded up). The default 8
//! samples add their sampling error; it is printed, not asserted (the sample count is the
//! caller's quality knob; `bssrdf.rs` tests its convergence).
//!
//! Near the entry point (`r < 1e−2` mean free paths, or a ray starting there) `d₂` depends only
//! on the direction from the entry point (at `R ≪ 1`, `d₂(λρ, λz) → d₂(ρ, z)`), which no
//! `(ρ, z)` grid resolves below its first node spacing: there the kernel's error is printed
//! and only its finiteness and sign are asserted.

use baker::reference64::{self, Channel64, Geometry64, Resolution};
use translucent::bssrdf::RHO_REG;
use translucent::extrapolate::Fallback;
use translucent::extrapolate::default_coefficients;
use translucent::{
    Evaluation, Geometry, Material, MultipleModel, Options, Prepared, Validity, Vec3,
    default_density, default_profiles,
};
use translucent_tests::{dir, finite_non_negative};

const TOL_256: f64 = 0.04;

fn grey(g: f32, albedo: f32, eta: f32, sigma_t: f32) -> Material {
    Material {
        sigma_t: [sigma_t; 3],
        albedo: [albedo; 3],
        g,
        eta,
    }
}

fn base() -> Geometry {
    Geometry {
        xi: Vec3::ZERO,
        wi: dir(30.0, 0.0, false),
        xo: Vec3::new(0.7, 0.3, 0.0),
        wo: dir(40.0, 120.0, true),
        n: Vec3::Z,
    }
}

fn reference(m: &Material, geo: &Geometry, c: usize, g_model: f64, res: Resolution) -> f64 {
    let ch = Channel64 {
        sigma_t: m.sigma_t[c] as f64,
        albedo: m.albedo[c] as f64,
        g: g_model,
        eta: m.eta as f64,
    };
    reference64::double(&ch, &Geometry64::from_f32(geo), res)
}

fn kernel(m: &Material, geo: &Geometry, samples: u32) -> (Evaluation, Validity) {
    let p = Prepared::new(
        m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    let opts = Options {
        samples,
        multiple: true,
        // The extrapolation in f64 is this file's reference for orders ≥ 3; the profile
        // model's edges are tested in `tests/tests/profile.rs`.
        multiple_model: MultipleModel::Paper,
        image_source: false,
        exit_tilt: false,
        double_model: translucent::DoubleModel::Table,
        rotation: None,
    };
    (p.evaluate(geo, &opts), p.validity())
}

fn rel(a: f32, b: f64) -> f64 {
    if b == 0.0 {
        if a == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        (a as f64 / b - 1.0).abs()
    }
}

/// What a case must do.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    /// Agree with the f64 model (at `g` clamped into the table's range) within the tolerances.
    Model,
    /// Exactly zero, kernel and model alike.
    Zero,
    /// Within `1e−2` mean free paths of the entry point: compared and printed, not asserted.
    NearOrigin,
}

struct Case {
    name: String,
    m: Material,
    geo: Geometry,
    expect: Expect,
    /// Expected `Validity::g_in_table` and `Validity::coefficients`.
    flags: (bool, bool),
}

fn case(
    name: impl Into<String>,
    m: Material,
    geo: Geometry,
    expect: Expect,
    flags: (bool, bool),
) -> Case {
    Case {
        name: name.into(),
        m,
        geo,
        expect,
        flags,
    }
}

/// The density table's `g` range (`tables/density.tbl`), where the kernel clamps `g`.
fn g_model(g: f32) -> f64 {
    let (lo, hi) = default_density().g_range();
    f64::from(g.clamp(lo, hi))
}

/// Every case of the issue with a result, and what it must do.
fn cases() -> Vec<Case> {
    let std_m = grey(0.3, 0.9, 1.3, 1.0);
    let ok = (true, true);
    let mut v = Vec::new();
    for g in [-0.99f32, -0.5, -1e-7, 0.0, 1e-7, 0.95, 0.999] {
        let in_table = (-0.9..=0.95).contains(&g);
        let flags = (in_table, in_table && g >= -0.5);
        v.push(case(
            format!("g = {g:e}"),
            grey(g, 0.9, 1.3, 1.0),
            base(),
            Expect::Model,
            flags,
        ));
    }
    for a in [0.0f32, 1e-6, 0.5, 0.999999, 1.0] {
        let expect = if a == 0.0 {
            Expect::Zero
        } else {
            Expect::Model
        };
        // The coefficient table spans √(1 − α) ∈ [0, 0.9], α ≥ 0.19.
        v.push(case(
            format!("α = {a}"),
            grey(0.3, a, 1.3, 1.0),
            base(),
            expect,
            (true, a >= 0.19),
        ));
    }
    for eta in [1.0f32, 1.0 + 1e-6, 1.5, 2.5, 0.75] {
        let flags = (true, (1.0..=1.5).contains(&eta));
        v.push(case(
            format!("η = {eta}"),
            grey(0.3, 0.9, eta, 1.0),
            base(),
            Expect::Model,
            flags,
        ));
    }
    // η < 1: an outgoing direction beyond the critical angle has no refracted ray inside.
    let tir = Geometry {
        wo: dir(60.0, 120.0, true),
        ..base()
    };
    v.push(case(
        "η = 0.75, θo = 60 (no ray inside)",
        grey(0.3, 0.9, 0.75, 1.0),
        tir,
        Expect::Zero,
        (true, false),
    ));
    for (name, wi, wo, expect) in [
        ("θi = 89.9", dir(89.9, 0.0, false), base().wo, Expect::Model),
        ("θi = 90", dir(90.0, 0.0, false), base().wo, Expect::Zero),
        (
            "θo = 89.9",
            base().wi,
            dir(89.9, 120.0, true),
            Expect::Model,
        ),
        ("θo = 90", base().wi, dir(90.0, 120.0, true), Expect::Zero),
        (
            "θi = θo = 0",
            dir(0.0, 0.0, false),
            dir(0.0, 0.0, true),
            Expect::Model,
        ),
    ] {
        v.push(case(name, std_m, Geometry { wi, wo, ..base() }, expect, ok));
    }
    for (name, xo, expect) in [
        (
            "r = 0 (both rays start on the axis)",
            Vec3::ZERO,
            Expect::NearOrigin,
        ),
        ("r = 1e-6", Vec3::new(1e-6, 0.0, 0.0), Expect::NearOrigin),
        ("r = 1e-3", Vec3::new(1e-3, 0.0, 0.0), Expect::NearOrigin),
        ("r = 1e-2", Vec3::new(1e-2, 0.0, 0.0), Expect::Model),
        ("r = 5", Vec3::new(5.0, 0.0, 0.0), Expect::Model),
        (
            "r = 1e4 (underflow)",
            Vec3::new(1e4, 0.0, 0.0),
            Expect::Zero,
        ),
    ] {
        v.push(case(name, std_m, Geometry { xo, ..base() }, expect, ok));
    }
    // The outgoing refracted ray through the incident one (NOTES §5) and along it.
    v.push(case(
        "ray crosses the axis",
        std_m,
        crossing(0.0),
        Expect::Model,
        ok,
    ));
    v.push(case(
        "ray 1e-2 from the axis",
        std_m,
        crossing(1e-2),
        Expect::Model,
        ok,
    ));
    let axis = Geometry {
        xo: Vec3::ZERO,
        wi: dir(0.0, 0.0, false),
        wo: dir(0.0, 0.0, true),
        ..base()
    };
    v.push(case(
        "ray along the axis",
        std_m,
        axis,
        Expect::NearOrigin,
        ok,
    ));
    for s in [1e-3f32, 1e6] {
        let geo = Geometry {
            xo: base().xo / s,
            ..base()
        };
        v.push(case(
            format!("σt = {s:e}"),
            grey(0.3, 0.9, 1.3, s),
            geo,
            Expect::Model,
            ok,
        ));
    }
    v
}

/// A ray in the plane of incidence whose refracted ray crosses the refracted incident ray,
/// moved `offset` mean free paths sideways (0: exact crossing).
fn crossing(offset: f32) -> Geometry {
    Geometry {
        xo: Vec3::new(0.5, offset, 0.0),
        wo: dir(40.0, 0.0, true),
        ..base()
    }
}

fn eval_both(m: &Material, geo: &Geometry) -> (Evaluation, Evaluation, Validity) {
    let (k8, v) = kernel(m, geo, 8);
    let (k256, _) = kernel(m, geo, 256);
    (k8, k256, v)
}

#[test]
fn every_case_matches_the_f64_model_or_is_exactly_zero() {
    println!(
        "| case | f64 model | kernel, 8 samples | rel. error | kernel, 256 | rel. error | orders ≥ 3 rel. error (256) |"
    );
    println!("|---|---|---|---|---|---|---|");
    let (mut worst8, mut worst256, mut worst_multiple, mut near) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for c in cases() {
        let gm = g_model(c.m.g);
        let r = reference(&c.m, &c.geo, 0, gm, Resolution::FINE);
        let (k8, k256, validity) = eval_both(&c.m, &c.geo);
        assert_eq!(
            (validity.g_in_table, validity.coefficients),
            c.flags,
            "{}: {validity:?}",
            c.name
        );
        for e in [&k8, &k256] {
            assert!(finite_non_negative(e), "{}: {e:?}", c.name);
        }
        match c.expect {
            Expect::Zero => {
                assert_eq!(r, 0.0, "{}", c.name);
                assert_eq!(k8, Evaluation::default(), "{}", c.name);
                assert_eq!(k256, Evaluation::default(), "{}", c.name);
                println!("| {} | 0 | 0 | — | 0 | — | — |", c.name);
            }
            Expect::Model | Expect::NearOrigin => {
                // The reference is converged: doubling both resolutions moves it < 1e−3.
                let finer = Resolution {
                    nodes: 2 * Resolution::FINE.nodes,
                    intervals: 2 * Resolution::FINE.intervals,
                    ..Resolution::FINE
                };
                let r2 = reference(&c.m, &c.geo, 0, gm, finer);
                assert!(
                    (r2 / r - 1.0).abs() < 1e-3,
                    "{}: reference {r} vs {r2}",
                    c.name
                );
                let (e8, e256) = (rel(k8.double[0], r), rel(k256.double[0], r));
                // Orders ≥ 3 from the same x with the kernel's coefficients in f64: f is
                // increasing and at most linear, so its relative error is at most x's.
                let k = default_coefficients()
                    .lookup(c.m.g, c.m.albedo[0], c.m.eta)
                    .extrapolation;
                let em = if k.fallback() == Fallback::None {
                    let (a, b, p) = k.coefficients();
                    let ch = Channel64 {
                        sigma_t: f64::from(c.m.sigma_t[0]),
                        albedo: 0.0,
                        g: gm,
                        eta: 1.0,
                    };
                    let mref = reference64::multiple(&ch, r, (a.into(), b.into(), p.into()));
                    let em = rel(k256.multiple[0], mref);
                    assert!(
                        em <= e256 + 1e-4,
                        "{}: orders ≥ 3 error {em} > double's {e256}",
                        c.name
                    );
                    if c.expect == Expect::Model {
                        worst_multiple = worst_multiple.max(em);
                    }
                    format!("{em:.1e}")
                } else {
                    format!("fallback {:?}", k.fallback())
                };
                println!(
                    "| {} | {r:.4e} | {:.4e} | {e8:.1e} | {:.4e} | {e256:.1e} | {em} |",
                    c.name, k8.double[0], k256.double[0]
                );
                assert!(
                    r > 0.0 && k8.double[0] > 0.0 && k256.double[0] > 0.0,
                    "{}",
                    c.name
                );
                if c.expect == Expect::Model {
                    assert!(e256 < TOL_256, "{}: 256 samples {e256}", c.name);
                    worst8 = worst8.max(e8);
                    worst256 = worst256.max(e256);
                } else {
                    near = near.max(e256).max(e8);
                }
            }
        }
    }
    println!(
        "worst relative error against the f64 model: {worst8:.2e} (8 samples), {worst256:.2e} \
         (256 samples), orders ≥ 3 {worst_multiple:.2e} (256); near the entry point {near:.2e}"
    );
}

#[test]
fn singular_rays_give_the_value_regularised_at_rho_reg() {
    // The unregularised model diverges like ln(1/δ) as a ray approaches the incident axis
    // (NOTES §5); the kernel cuts the 1/ρ density off at RHO_REG. Printed: the unregularised
    // f64 model at distance δ, the kernel at the singular ray and at δ. Asserted: the kernel at
    // the exact crossing equals the regularised f64 model within the tolerance, is finite, and
    // lies between the unregularised model at δ = RHO_REG and at RHO_REG/10 (a cut-off at
    // RHO_REG acts like passing the axis at a distance of that order), while for δ ≥ RHO_REG
    // the kernel follows the unregularised model within the tolerance.
    let m = grey(0.3, 0.9, 1.3, 1.0);
    let open = Resolution {
        rho_reg: 0.0,
        ..Resolution::FINE
    };
    let exact = crossing(0.0);
    let reg = reference(&m, &exact, 0, 0.3, Resolution::FINE);
    let (_, k_exact, _) = eval_both(&m, &exact);
    println!(
        "regularised f64 model at the crossing {reg:.4e}, kernel (256) {:.4e}",
        k_exact.double[0]
    );
    println!("| δ (mfp) | unregularised f64 model | kernel, 256 samples |");
    let mut bounds = [0.0f64; 2];
    for delta in [1e-1f32, 1e-2, 1e-3, RHO_REG, RHO_REG / 10.0, 1e-6] {
        let geo = crossing(delta);
        // The sideways offset in y is the distance between the two rays at the crossing
        // (both lie in the xz plane there).
        let r = reference(&m, &geo, 0, 0.3, open);
        let (_, k, _) = eval_both(&m, &geo);
        println!("| {delta:e} | {r:.4e} | {:.4e} |", k.double[0]);
        if delta >= RHO_REG {
            assert!(rel(k.double[0], r) < TOL_256, "δ = {delta}");
        }
        if delta == RHO_REG {
            bounds[0] = r;
        }
        if delta == RHO_REG / 10.0 {
            bounds[1] = r;
        }
    }
    let k = f64::from(k_exact.double[0]);
    assert!(k.is_finite() && rel(k_exact.double[0], reg) < TOL_256);
    assert!(bounds[0] < k && k < bounds[1], "{k} outside {bounds:?}");
}

#[test]
fn direction_and_position_inputs_of_any_magnitude() {
    let m = grey(0.3, 0.9, 1.3, 1.0);
    let p = Prepared::new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    let opts = Options::default();
    let unit = p.evaluate(&base(), &opts);
    // Non-unit directions of any finite magnitude, subnormal to f32::MAX, normalise.
    for k in [1e-40f32, 1e-30, 0.5, 3.0, 1e30, f32::MAX / 2.0] {
        let geo = Geometry {
            wi: base().wi * k,
            wo: base().wo * k,
            n: base().n * k,
            ..base()
        };
        let e = p.evaluate(&geo, &opts);
        for c in 0..3 {
            assert!(
                rel(e.double[c], f64::from(unit.double[c])) < 1e-5,
                "×{k}: {e:?} vs {unit:?}"
            );
        }
    }
    // Opposite hemispheres, zero, infinite and NaN directions: zeros.
    let zero = Evaluation::default();
    for (wi, wo) in [
        (-base().wi, base().wo),
        (base().wi, -base().wo),
        (Vec3::ZERO, base().wo),
        (Vec3::new(f32::INFINITY, 0.0, -1.0), base().wo),
        (base().wi, Vec3::new(0.0, f32::NAN, 1.0)),
    ] {
        assert_eq!(p.evaluate(&Geometry { wi, wo, ..base() }, &opts), zero);
    }
    // Translation far from the origin: finite, and the same result while the offset is
    // representable (f32 positions near 1e3 keep the offset to ~1e−4 relative).
    for t in [1e3f32, 1e20, 3e38] {
        let geo = Geometry {
            xi: base().xi + Vec3::splat(t),
            xo: base().xo + Vec3::splat(t),
            ..base()
        };
        let e = p.evaluate(&geo, &opts);
        assert!(finite_non_negative(&e), "{t}: {e:?}");
        if t == 1e3 {
            assert!(rel(e.double[0], f64::from(unit.double[0])) < 1e-2, "{e:?}");
        }
    }
    // Points at ±f32::MAX: the offset overflows to inf; zeros, not NaN.
    let geo = Geometry {
        xi: Vec3::splat(-f32::MAX),
        xo: Vec3::splat(f32::MAX),
        ..base()
    };
    let e = p.evaluate(&geo, &opts);
    assert!(finite_non_negative(&e), "{e:?}");
}

#[test]
fn inputs_just_off_a_special_value_are_continuous() {
    // g = ±1e−7 against 0, η = 1 + 1e−6 against 1, α = 0.999999 against 1: no branch jumps.
    // Tolerances: f32 rounding for the double term; the coefficients are linear in
    // s = √(1 − α), which moves by 1e−3 between the last pair, so orders ≥ 3 may move by that
    // much (slope O(1)), and by 1e−4 elsewhere.
    let geo = base();
    let at = |m: Material| kernel(&m, &geo, 8).0;
    let pairs = [
        (grey(-1e-7, 0.9, 1.3, 1.0), grey(0.0, 0.9, 1.3, 1.0), 1e-4),
        (grey(1e-7, 0.9, 1.3, 1.0), grey(0.0, 0.9, 1.3, 1.0), 1e-4),
        (
            grey(0.3, 0.9, 1.0 + 1e-6, 1.0),
            grey(0.3, 0.9, 1.0, 1.0),
            1e-4,
        ),
        (
            grey(0.3, 0.999999, 1.3, 1.0),
            grey(0.3, 1.0, 1.3, 1.0),
            1e-3,
        ),
    ];
    for (a, b, tol_multiple) in pairs {
        let (ea, eb) = (at(a), at(b));
        for c in 0..3 {
            assert!(
                rel(ea.double[c], f64::from(eb.double[c])) < 1e-5,
                "{a:?}: {ea:?} vs {eb:?}"
            );
            let dm = rel(ea.multiple[c], f64::from(eb.multiple[c]));
            assert!(dm < tol_multiple, "{a:?}: {ea:?} vs {eb:?}");
        }
    }
}

#[test]
fn beyond_the_table_the_value_decays_and_stays_finite() {
    // The table covers ρ ≤ 20, |z| ≤ 20 mean free paths; beyond, the stored part is held at its
    // edge value while e^{−distance} continues (module docs of `density`). Printed: the
    // relative error against the f64 model there (values below 1e−8 of the near field).
    let m = grey(0.3, 0.9, 1.3, 1.0);
    let near = kernel(&m, &base(), 8).0.double[0];
    let mut last = f32::INFINITY;
    println!("| r (mfp) | f64 model | kernel, 256 | rel. error |");
    for r in [15.0f32, 20.0, 25.0, 30.0, 40.0, 60.0, 90.0] {
        let geo = Geometry {
            xo: Vec3::new(r, 0.0, 0.0),
            ..base()
        };
        let (_, k, _) = eval_both(&m, &geo);
        let rf = reference(&m, &geo, 0, 0.3, Resolution::FINE);
        let v = k.double[0];
        println!("| {r} | {rf:.3e} | {v:.3e} | {:.2e} |", rel(v, rf));
        assert!(
            v.is_finite() && v >= 0.0 && v < last,
            "r = {r}: {v} after {last}"
        );
        if r >= 20.0 {
            assert!(v < 1e-8 * near, "r = {r}: {v}");
        }
        last = v.max(f32::MIN_POSITIVE);
    }
}
