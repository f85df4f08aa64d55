//! Properties of the extrapolation `f(x; a, b, p)`: null at the origin, C¹ at `x₀`, continuous,
//! increasing, non-negative and finite, over random coefficients (fixed seed) and at every
//! degenerate edge of the coefficients and of `x`.

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use translucent::extrapolate as ex;
use translucent::extrapolate::{Extrapolation, Fallback, P_MAX, P_MIN};

fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 / 9_007_199_254_740_992.0
}

/// Random coefficients over many decades: a, b ∈ [1e−4, 1e2], p ∈ (0, 1).
fn coefficients(rng: &mut Xoshiro256PlusPlus) -> (f32, f32, f32) {
    let a = 10f64.powf(-4.0 + 6.0 * uniform(rng)) as f32;
    let b = 10f64.powf(-4.0 + 6.0 * uniform(rng)) as f32;
    let p = (0.01 + 0.98 * uniform(rng)) as f32;
    (a, b, p)
}

#[test]
fn paper_form_and_c1_at_x0() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    for _ in 0..2000 {
        let (a, b, p) = coefficients(&mut rng);
        let f = Extrapolation::new(a, b, p);
        assert_eq!(f.fallback(), Fallback::None);
        let x0 = f.x0();
        let expect_x0 = f64::from(p) * f64::from(b) / (f64::from(a) * (1.0 - f64::from(p)));
        assert!((f64::from(x0) / expect_x0 - 1.0).abs() < 1e-6);
        // Value at x₀ from both sides: b/(1−p) = a x₀ + b.
        let at = f.eval(x0);
        let above = f.eval(x0 * (1.0 + 1e-6));
        let below = f.eval(x0 * (1.0 - 1e-6));
        let v = f64::from(b) / (1.0 - f64::from(p));
        assert!(
            (f64::from(at) / v - 1.0).abs() < 1e-5,
            "{a} {b} {p}: {at} vs {v}"
        );
        assert!((f64::from(above) / v - 1.0).abs() < 1e-5);
        assert!((f64::from(below) / v - 1.0).abs() < 1e-5);
        // One-sided slopes at x₀ both equal a (C¹), to the accuracy of f32 differences: over a
        // 1 % step f changes by a fraction 0.01·p of its value, so an f32 rounding error ε ≈ 1e−6
        // of each value moves the difference quotient by 2ε/(0.01 p).
        let h = f64::from(x0) * 1e-2;
        let noise = 2.0 * 1e-6 / (0.01 * f64::from(p));
        let right = (f64::from(f.eval((f64::from(x0) + h) as f32)) - f64::from(at)) / h;
        let left = (f64::from(at) - f64::from(f.eval((f64::from(x0) - h) as f32))) / h;
        assert!(
            (right / f64::from(a) - 1.0).abs() < 1e-4 + noise,
            "right slope {right} vs {a}"
        );
        // The left slope of a concave power law over a 1 % step: within (1 − p)·1 % of a.
        assert!(
            (left / f64::from(a) - 1.0).abs() < 1.2e-2 + noise,
            "left slope {left} vs {a}"
        );
        // Affine above, power law below.
        let x = 3.0 * x0;
        assert!((f.eval(x) / (a * x + b) - 1.0).abs() < 1e-6);
        let x = 0.25 * x0;
        let pw = v * 0.25f64.powf(f64::from(p));
        assert!((f64::from(f.eval(x)) / pw - 1.0).abs() < 1e-5);
    }
}

#[test]
fn null_at_origin_increasing_non_negative_finite() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for _ in 0..300 {
        let (a, b, p) = coefficients(&mut rng);
        let f = Extrapolation::new(a, b, p);
        assert_eq!(f.eval(0.0), 0.0);
        assert_eq!(f.eval(-0.0), 0.0);
        assert_eq!(f.eval(-1.0), 0.0);
        assert_eq!(f.eval(f32::NAN), 0.0);
        assert_eq!(f.eval(f32::NEG_INFINITY), 0.0);
        // Monotone over 90 decades including subnormals, then up to f32::MAX.
        let mut prev = 0.0f32;
        for k in 0..=200 {
            let x = 10f64.powf(-44.0 + 82.0 * k as f64 / 200.0) as f32;
            let y = f.eval(x);
            assert!(y.is_finite() && y >= 0.0, "f({x}) = {y}");
            assert!(y >= prev, "not increasing at {x}: {y} < {prev}");
            prev = y;
        }
        assert!(f.eval(f32::MAX).is_finite());
        assert_eq!(f.eval(f32::MAX), f32::MAX.min(a * f32::MAX + b));
        // Continuity at the origin: f(x)/f(x₀) = (x/x₀)^p → 0, also for subnormal x.
        let x0 = f64::from(f.x0());
        for x in [1e-40f32, 1e-45] {
            let got = f64::from(f.eval(x));
            let expect = f64::from(f.eval(f.x0())) * (f64::from(x) / x0).powf(f64::from(p));
            // Relative 1e−3, or the f32 subnormal spacing where the value itself underflows.
            assert!(
                (got - expect).abs() <= 1e-3 * expect + 2e-45,
                "{a} {b} {p} at {x}: {got} vs {expect}"
            );
        }
    }
}

#[test]
fn degenerate_coefficients_follow_the_documented_fallbacks() {
    // a ≤ 0 or non-finite coefficients: f ≡ 0.
    for (a, b, p) in [
        (0.0, 0.1, 0.5),
        (-1.0, 0.1, 0.5),
        (f32::NAN, 0.1, 0.5),
        (1.0, f32::NAN, 0.5),
        (1.0, 0.1, f32::NAN),
        (f32::INFINITY, 0.1, 0.5),
        (1.0, f32::INFINITY, 0.5),
    ] {
        let f = Extrapolation::new(a, b, p);
        assert_eq!(f.fallback(), Fallback::Zero, "{a} {b} {p}");
        for x in [0.0, 1e-30, 1.0, 1e30, f32::MAX] {
            assert_eq!(f.eval(x), 0.0);
        }
    }
    // b ≤ 0: f = a x.
    for b in [0.0, -0.0, -0.3, -1e30] {
        let f = Extrapolation::new(2.0, b, 0.5);
        assert_eq!(f.fallback(), Fallback::Linear);
        assert_eq!(f.eval(3.0), 6.0);
        assert_eq!(f.eval(-3.0), 0.0);
        assert_eq!(f.eval(f32::MAX), f32::MAX);
    }
    // b → 0⁺ approaches the linear fallback continuously.
    let lin = Extrapolation::new(2.0, 0.0, 0.5);
    let tiny = Extrapolation::new(2.0, 1e-30, 0.5);
    for x in [1e-3f32, 1.0, 10.0] {
        assert!((tiny.eval(x) / lin.eval(x) - 1.0).abs() < 1e-6);
    }
    // p clamped to [P_MIN, P_MAX]; p → 1 approaches f = a x below x₀, p → 0 a step of height b.
    for (p, clamped) in [(0.0, P_MIN), (-5.0, P_MIN), (1.0, P_MAX), (7.0, P_MAX)] {
        let f = Extrapolation::new(1.0, 0.1, p);
        assert_eq!(f.coefficients().2, clamped);
        for x in [1e-20f32, 1e-3, 1.0, 1e6] {
            let y = f.eval(x);
            assert!(y.is_finite() && y >= 0.0);
        }
    }
    let near_one = Extrapolation::new(1.5, 0.1, P_MAX);
    assert!((near_one.eval(0.2) / (1.5 * 0.2) - 1.0).abs() < 1e-4);
    // Tiny a: x₀ overflows f32; the power branch stays finite.
    let f = Extrapolation::new(1e-38, 10.0, 0.9);
    assert!(f.x0().is_infinite());
    for x in [1e-30f32, 1.0, 1e30, f32::MAX] {
        let y = f.eval(x);
        assert!(y.is_finite() && y >= 0.0, "{x}: {y}");
    }
    // The free function is the prepared one.
    assert_eq!(
        ex::extrapolate(0.3, 1.0, 0.1, 0.5),
        Extrapolation::new(1.0, 0.1, 0.5).eval(0.3)
    );
}

#[test]
fn matches_an_f64_evaluation() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(6);
    let mut worst = 0.0f64;
    for _ in 0..20000 {
        let (a, b, p) = coefficients(&mut rng);
        let f = Extrapolation::new(a, b, p);
        let x = (f64::from(f.x0()) * 10f64.powf(-6.0 + 8.0 * uniform(&mut rng))) as f32;
        let (a64, b64, p64, x64) = (f64::from(a), f64::from(b), f64::from(p), f64::from(x));
        let x0 = p64 * b64 / (a64 * (1.0 - p64));
        let y = if x64 > x0 {
            a64 * x64 + b64
        } else {
            b64 / (1.0 - p64) * (x64 / x0).powf(p64)
        };
        worst = worst.max((f64::from(f.eval(x)) / y - 1.0).abs());
    }
    println!("worst relative error against f64: {worst:.2e}");
    assert!(worst < 2e-5, "{worst}");
}
