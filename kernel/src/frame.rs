//! An orthonormal frame around a direction, without a singularity at any direction.
//!
//! Uses the branch-free construction of Duff et al. (2017, "Building an orthonormal basis,
//! revisited"), whose only case split is the sign of `n.z`, taken with `copysign` so `−0.0`
//! is handled like any negative value.

use crate::math;
use glam::Vec3;

/// A right-handed orthonormal frame `(t, b, n)`: `t × b = n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// First tangent.
    pub t: Vec3,
    /// Second tangent.
    pub b: Vec3,
    /// The axis the frame was built around (unit).
    pub n: Vec3,
}

impl Frame {
    /// The frame whose third axis is `n / |n|`.
    ///
    /// `n` need not be unit: it is rescaled by its largest component first, so subnormal and
    /// huge vectors normalise correctly. A zero, infinite or NaN vector gives the canonical frame
    /// `(+x, +y, +z)`. Never panics and never returns NaN; the axes are orthonormal to within a
    /// few ulp for every input.
    #[inline]
    pub fn from_normal(n: Vec3) -> Frame {
        let n = normalize_or_z(n);
        let sign = math::copysign(1.0, n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        Frame {
            t: Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
            b: Vec3::new(b, sign + n.y * n.y * a, -n.y),
            n,
        }
    }

    /// World vector → coordinates in this frame.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }

    /// Coordinates in this frame → world vector.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
}

/// `v / |v|`, robust to subnormal and huge components; `+z` for zero or non-finite `v`.
#[inline]
pub fn normalize_or_z(v: Vec3) -> Vec3 {
    // `max_element` skips NaN, so finiteness is checked on the vector itself.
    let m = v.abs().max_element();
    if !(m > 0.0 && v.is_finite()) {
        return Vec3::Z;
    }
    let w = v / m;
    w / math::sqrt(w.length_squared())
}
