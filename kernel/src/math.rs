//! The one shim for transcendental math.
//!
//! Every `exp`, `sqrt`, `pow`, `log` and trigonometric call of the kernel goes through here, so
//! the `no_std` build and the host build compute bit-identical results (libm on both) and a
//! change of math backend is one file. Nothing here may panic; NaN propagates as IEEE says.
//!
//! Three functions are our own, for the evaluation's inner loops, where libm's calls were a
//! third of the time (`perf`): [`exp_fast`] (the density's attenuation, the line integral's
//! sample weights, the profile's flux) and [`asinh_fast`] (the inverse of the tables' sinh
//! axes), and for the baked lookup's azimuth ([`crate::baked`]) [`atan2_fast`]; and, private
//! to the crate, `exp4`, an exponential of four lanes to `exp_fast`'s accuracy (the quadrature
//! model's attenuations, the baked lookup's three channels). All are plain f32 arithmetic, so
//! they too are bit-identical on every target; their error bounds
//! against libm are documented and tested, and what the first two changed in the kernel's
//! values was measured against the exact reference before they landed (at most 9e−7 relative
//! at the 200 `baker double-accuracy` geometries).

use glam::Vec4;

/// `acos(x)` in radians, `x` clamped to `[−1, 1]` (NaN stays NaN).
#[inline]
pub fn acos(x: f32) -> f32 {
    libm::acosf(if x.is_nan() { x } else { clamp(x, -1.0, 1.0) })
}

/// `asin(x)` in radians, `x` clamped to `[−1, 1]` (NaN stays NaN).
#[inline]
pub fn asin(x: f32) -> f32 {
    libm::asinf(if x.is_nan() { x } else { clamp(x, -1.0, 1.0) })
}

/// `√x` (NaN for `x < 0`, as IEEE).
#[inline]
pub fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// `eˣ`.
#[inline]
pub fn exp(x: f32) -> f32 {
    libm::expf(x)
}

/// `ln x`.
#[inline]
pub fn ln(x: f32) -> f32 {
    libm::logf(x)
}

/// `ln(1 + x)`, accurate for small `x`.
#[inline]
pub fn ln_1p(x: f32) -> f32 {
    libm::log1pf(x)
}

/// `asinh x`.
#[inline]
pub fn asinh(x: f32) -> f32 {
    libm::asinhf(x)
}

/// `sinh x`.
#[inline]
pub fn sinh(x: f32) -> f32 {
    libm::sinhf(x)
}

/// `atan x` in `(−π/2, π/2)`.
#[inline]
pub fn atan(x: f32) -> f32 {
    libm::atanf(x)
}

/// `atan2(y, x)` in `[−π, π]`.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    libm::atan2f(y, x)
}

/// `atanh x` (±inf at ±1, NaN beyond).
#[inline]
pub fn atanh(x: f32) -> f32 {
    libm::atanhf(x)
}

/// `tanh x`.
#[inline]
pub fn tanh(x: f32) -> f32 {
    libm::tanhf(x)
}

/// `eˣ` for the evaluation's inner loops, inlined: `x` rounded to `k ln 2 + f` with
/// `|f| ≤ ln 2 / 2` (`ln 2` in two parts), `e^f` by its Taylor polynomial of degree 7 and `2^k`
/// put into the exponent bits. Relative error against [`exp`] at most 3e−7 on `[−87, 88]`
/// (tested on a dense sweep; the polynomial's own remainder is below 6e−9, the rest is f32
/// rounding). Outside `[−87, 88]`, NaN included, it *is* [`exp`] (subnormals, 0, +inf and NaN
/// exactly as libm gives them). Never panics.
#[inline]
pub fn exp_fast(x: f32) -> f32 {
    if !(-87.0..=88.0).contains(&x) {
        return exp(x);
    }
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    // Round half away from zero; |x log₂e| ≤ 127, so the conversion is exact and k + 127 ≥ 1.
    let k = (x * core::f32::consts::LOG2_E + copysign(0.5, x)) as i32;
    let kf = k as f32;
    let f = (x - kf * LN2_HI) - kf * LN2_LO;
    let p = 1.0
        + f * (1.0
            + f * (0.5
                + f * (1.0 / 6.0
                    + f * (1.0 / 24.0
                        + f * (1.0 / 120.0 + f * (1.0 / 720.0 + f * (1.0 / 5040.0)))))));
    // k ∈ [−126, 127]: a normal power of two.
    p * f32::from_bits(((k + 127) as u32) << 23)
}

/// `eʸ` of four lanes, `y` clamped to `[−87, 88]` first (a NaN lane stays NaN): [`exp_fast`]'s
/// reduction and polynomial (evaluated in another order), with `k` rounded to nearest (even) by
/// adding and subtracting `1.5·2²³` and `2^k` built from the bits of `k + 127 + 2²³`, so no
/// lane leaves the float registers (`exp_fast` rounds ties away from zero, so the two can
/// differ in the last bit where `y log₂e` is a half-integer). Relative error against libm's
/// `expf` below 3e−7 on `[−87, 88]` (tested). Never panics.
#[inline]
pub(crate) fn exp4(y: Vec4) -> Vec4 {
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    const ROUND: f32 = 12_582_912.0; // 1.5·2²³
    let y = clamp4(y, -87.0, 88.0);
    // |y log₂e| ≤ 127: k exact, f ∈ [−ln 2/2, ln 2/2].
    let k = (y * core::f32::consts::LOG2_E + ROUND) - ROUND;
    let f = (y - k * LN2_HI) - k * LN2_LO;
    // The degree-7 Taylor polynomial by Estrin's scheme: three levels of independent
    // multiply-adds instead of Horner's chain of seven.
    let f2 = f * f;
    let f4 = f2 * f2;
    let p01 = Vec4::ONE + f;
    let p23 = 0.5 + f * (1.0 / 6.0);
    let p45 = (1.0 / 24.0) + f * (1.0 / 120.0);
    let p67 = (1.0 / 720.0) + f * (1.0 / 5040.0);
    let p = (p01 + f2 * p23) + f4 * (p45 + f2 * p67);
    // k + 127 ∈ [1, 254] sits in the low mantissa bits of k + 127 + 2²³; shifted into the
    // exponent field (the higher bits fall off) it is the normal number 2^k.
    let biased = (k + (127.0 + 8_388_608.0)).to_array();
    let scale = Vec4::from_array(biased.map(|b| f32::from_bits(b.to_bits() << 23)));
    p * scale
}

/// `x` clamped to `[lo, hi]` per lane, as [`clamp`] for finite lanes.
#[inline]
pub(crate) fn clamp4(x: Vec4, lo: f32, hi: f32) -> Vec4 {
    let x = Vec4::select(x.cmplt(Vec4::splat(lo)), Vec4::splat(lo), x);
    Vec4::select(x.cmpgt(Vec4::splat(hi)), Vec4::splat(hi), x)
}

/// `asinh x` for the table axes' inverse mapping, inlined: `sign(x) · ln(|x| + √(x² + 1))`
/// with the logarithm by its exponent and the series `2 atanh s` of the mantissa folded into
/// `[1/√2, √2]` (`|s| ≤ 0.172`, five terms). Error against [`asinh`] at most
/// `3e−7 · max(1, |asinh x|)` for `|x| < 1e9` (tested on a dense sweep): absolute below 1, so
/// the relative error is not small for `|x| ≲ 1e−6`, where the absolute error is what an axis
/// lookup needs. For `|x| ≥ 1e9`, ±inf and NaN it
/// *is* [`asinh`]. Never panics.
#[inline]
pub fn asinh_fast(x: f32) -> f32 {
    let a = x.abs();
    if a.is_nan() || a >= 1.0e9 {
        return asinh(x);
    }
    // v ∈ [1, 2e9]: normal, positive.
    let v = a + sqrt(a * a + 1.0);
    let bits = v.to_bits();
    let mut e = (bits >> 23) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    if m > core::f32::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let series =
        2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (0.2 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0)))));
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let ef = e as f32;
    copysign(ef * LN2_HI + (ef * LN2_LO + series), x)
}

/// `atan2(y, x)` in `[−π, π]`, inlined, for the baked table's azimuth axis
/// ([`crate::baked`]): the ratio of the smaller to the larger magnitude, an odd polynomial of
/// degree 11 for `atan` on `[0, 1]`, and the octant put back. Error against [`atan2`] at most
/// 2e−5 rad (tested on a dense sweep of directions); `(0, 0)` gives 0 and any NaN gives NaN.
/// Never panics.
#[inline]
pub fn atan2_fast(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax > ay { (ay, ax) } else { (ax, ay) };
    if hi == 0.0 {
        return if x.is_nan() || y.is_nan() {
            f32::NAN
        } else {
            0.0
        };
    }
    let a = lo / hi;
    let a2 = a * a;
    let mut t = a
        * (0.999_977_26
            + a2 * (-0.332_623_47
                + a2 * (0.193_543_46
                    + a2 * (-0.116_432_87 + a2 * (0.052_653_32 + a2 * -0.011_721_2)))));
    if ay > ax {
        t = core::f32::consts::FRAC_PI_2 - t;
    }
    if x < 0.0 {
        t = core::f32::consts::PI - t;
    }
    copysign(t, y)
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f32) -> (f32, f32) {
    libm::sincosf(x)
}

/// `|x|` with the sign of `s`.
#[inline]
pub fn copysign(x: f32, s: f32) -> f32 {
    // The sign bit moved by hand (what libm's `copysignf` does, without its call).
    f32::from_bits((x.to_bits() & 0x7fff_ffff) | (s.to_bits() & 0x8000_0000))
}

/// `√x` for `x ≥ 0`, and `0` for negative inputs produced by rounding (`-0.0`, `-1e-9`).
/// NaN stays NaN.
#[inline]
pub fn sqrt_clamped(x: f32) -> f32 {
    // `max` would turn NaN into 0 and hide a bug upstream, so compare explicitly.
    if x < 0.0 { 0.0 } else { sqrt(x) }
}

/// Clamp that keeps NaN as NaN (unlike `f32::max(f32::min(..))` chains, which drop it).
#[inline]
pub fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp4_is_expf_to_3e_7_within_its_range_and_clamps_beyond() {
        let n = 400_001;
        for k in 0..n {
            let y = -87.0 + 175.0 * k as f32 / (n - 1) as f32;
            // Each lane a different input, so that no lane leans on another.
            let ys = Vec4::new(y, -y.min(87.0), 0.5 * y, y * 1e-3);
            let got = exp4(ys).to_array();
            for (g, x) in got.iter().zip(ys.to_array()) {
                let e = exp(x);
                assert!(((g - e) / e).abs() <= 3e-7, "at {x}: {g} vs {e}");
            }
        }
        let edges = Vec4::new(-1e30, -87.5, 88.5, f32::INFINITY);
        let got = exp4(edges).to_array();
        assert_eq!([got[0], got[1]], [exp4(Vec4::splat(-87.0)).x; 2]);
        assert_eq!([got[2], got[3]], [exp4(Vec4::splat(88.0)).x; 2]);
        assert!(exp4(Vec4::new(f32::NAN, 0.0, 0.0, 0.0)).x.is_nan());
    }
}
