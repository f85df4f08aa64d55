//! The density of second collisions around the refracted incident ray, by deterministic
//! quadrature (NOTES §4): groundwork for the density tables.
//!
//! Frame: cylindrical `(ρ, z)` around the ray `R` that starts at the entry point and runs along
//! `+z` (here `z` is the distance along `R`, not the depth). Infinite medium, `σt = 1`, before
//! albedo. First collisions lie on `R` at `t` with density `e^{−t}`; the density per unit volume
//! of second collisions at `(ρ, z)` is
//! `c₃(ρ, z) = ∫₀^∞ e^{−t} p(g, cos β) e^{−s}/s² dt`, `s = √(ρ² + (z − t)²)`, `cos β = (z − t)/s`.
//!
//! With `t = z + ρ tan ψ` the `1/s²` peak at the closest approach becomes flat:
//! `dt/s² = dψ/ρ`, `s = ρ sec ψ`, `cos β = −sin ψ`, so
//! `d₂(ρ, z) = 2πρ c₃ = 2π ∫_{ψ₀}^{π/2} e^{−z − ρ tan ψ} p(g, −sin ψ) e^{−ρ sec ψ} dψ`,
//! `ψ₀ = −atan(z/ρ)`: finite at the axis and smooth in `ψ`.
//! The mean arrival direction has components `(cos ψ, −sin ψ)` along `(ρ̂, ẑ)` under the same
//! weight.

use crate::optics64 as o;
use std::f64::consts::PI;

/// Second-collision quantities at one `(ρ, z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondCollisions {
    /// `d₂ = 2πρ c₃`, the density per unit `ρ` and `z` (finite at the axis).
    pub d2d: f64,
    /// `c₃`, the density per unit volume.
    pub c3d: f64,
    /// Mean arrival direction `(ρ̂, ẑ)` components (length ≤ 1). For HG the mean direction after
    /// the second scatter is `g` times this vector.
    pub mean_dir: [f64; 2],
}

/// The quadrature with `n` Simpson intervals (made even) in `x ∈ [0, 1]`,
/// `ψ = π/2 − (π/2 − ψ₀)(1 − x)²`: the quadratic map crowds nodes toward `ψ = π/2`, where a
/// backward lobe meets the `e^{−ρ tan ψ}` cut-off in a feature of width `~ρ`.
/// Requires `ρ > 0`; `g ∈ (−1, 1)`. Convergence is tested in `tests/tests/density.rs`.
pub fn second_collisions(g: f64, rho: f64, z: f64, n: usize) -> SecondCollisions {
    let n = n.max(2) & !1;
    let psi0 = -(z / rho).atan();
    let span = 0.5 * PI - psi0;
    let h = 1.0 / n as f64;
    let (mut w, mut wr, mut wz) = (0.0, 0.0, 0.0);
    for i in 0..=n {
        let x = i as f64 * h;
        let psi = 0.5 * PI - span * (1.0 - x) * (1.0 - x);
        let jacobian = 2.0 * span * (1.0 - x);
        let (s, c) = psi.sin_cos();
        let simpson = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let f = if c <= 0.0 || jacobian <= 0.0 {
            0.0
        } else {
            let t = z + rho * s / c;
            jacobian * (-t - rho / c).exp() * o::henyey_greenstein(-s, g)
        };
        w += simpson * f;
        wr += simpson * f * c;
        wz += simpson * f * -s;
    }
    let d2d = 2.0 * PI * w * h / 3.0;
    SecondCollisions {
        d2d,
        c3d: d2d / (2.0 * PI * rho),
        mean_dir: if w > 0.0 {
            [wr / w, wz / w]
        } else {
            [0.0, 0.0]
        },
    }
}
