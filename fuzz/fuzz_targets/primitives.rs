//! Arbitrary bits into every optical primitive: no panic, and no NaN or out-of-range value from
//! non-NaN inputs.
#![no_main]

use libfuzzer_sys::fuzz_target;
use translucent::{
    Frame, Vec3, fresnel_dielectric, henyey_greenstein, refract, refract_cos,
    sample_henyey_greenstein, sample_henyey_greenstein_direction,
};

fuzz_target!(|data: [u32; 6]| {
    let [a, b, c, d, e, f] = data.map(f32::from_bits);
    let any_nan = |xs: &[f32]| xs.iter().any(|x| x.is_nan());

    let p = henyey_greenstein(a, b);
    if !any_nan(&[a, b]) {
        assert!(p.is_finite() && p > 0.0, "hg({a}, {b}) = {p}");
    }
    let s = sample_henyey_greenstein(a, b);
    if !any_nan(&[a, b]) {
        assert!(s.cos_theta.abs() <= 1.0 && (0.0..=1.0).contains(&s.sin_theta));
    }
    let fr = fresnel_dielectric(a, b);
    if !any_nan(&[a, b]) {
        assert!((0.0..=1.0).contains(&fr), "fresnel({a}, {b}) = {fr}");
    }
    if let Some(t) = refract_cos(a, b) {
        if !any_nan(&[a, b]) {
            assert!((0.0..=1.0).contains(&t));
        }
    }
    let v = Vec3::new(c, d, e);
    let frame = Frame::from_normal(v);
    assert!(frame.t.is_finite() && frame.b.is_finite() && frame.n.is_finite());
    let w = sample_henyey_greenstein_direction(v, a, b, f);
    if !any_nan(&[a, b, f]) {
        assert!(w.is_finite(), "direction {w:?}");
    }
    if let Some(t) = refract(frame.n, Vec3::Z, f) {
        if !f.is_nan() {
            assert!(t.is_finite(), "refract {t:?}");
        }
    }
});
