//! The one shim for transcendental math.
//!
//! Every `exp`, `sqrt`, `pow`, `log` and trigonometric call of the kernel goes through here, so
//! the `no_std` build and the host build compute bit-identical results (libm on both) and a
//! change of math backend is one file. Nothing here may panic; NaN propagates as IEEE says.

/// `acos(x)` in radians, `x` clamped to `[−1, 1]` (NaN stays NaN).
#[inline]
pub fn acos(x: f32) -> f32 {
    libm::acosf(if x.is_nan() { x } else { clamp(x, -1.0, 1.0) })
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

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f32) -> (f32, f32) {
    libm::sincosf(x)
}

/// `|x|` with the sign of `s`.
#[inline]
pub fn copysign(x: f32, s: f32) -> f32 {
    libm::copysignf(x, s)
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
