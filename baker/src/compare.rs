//! Models on the simulator's bins: each bin's value averaged over its detector disk and its
//! direction bucket (weighted by `cos θo dω`, as the simulator bins radiance), so a model and
//! the reference measure the same quantity.

use crate::sim::grid::Grid;
use translucent::{Geometry, Options, Prepared, Vec3};

/// Averages `f(xo, ωo) → [v₀, v₁]` over every bin of `grid` (entry point at the origin, beam's
/// horizontal component along `+x`, normal `+z`).
pub fn bin_average(grid: &Grid, mut f: impl FnMut(Vec3, Vec3) -> [f64; 2]) -> Vec<[f64; 2]> {
    let dt = std::f64::consts::FRAC_PI_2 / grid.theta_o_bins as f64;
    let dp = std::f64::consts::TAU / grid.phi_o_bins as f64;
    // Disk average: 6 points on the circle of radius R/√2, equal weights (exact for any
    // function of the form c₀ + c₁·x + c₂·y + c₃·|x|² over the disk).
    let ring: Vec<(f64, f64)> = (0..6)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 6.0;
            (
                a.cos() * std::f64::consts::FRAC_1_SQRT_2,
                a.sin() * std::f64::consts::FRAC_1_SQRT_2,
            )
        })
        .collect();
    let mut out = vec![[0.0; 2]; grid.bins()];
    for (ir, &r) in grid.r.iter().enumerate() {
        let radius = grid.detector_radius(r);
        for (is, &ts) in grid.theta_s_deg.iter().enumerate() {
            let ts = ts.to_radians();
            let centre = (r * ts.cos(), r * ts.sin());
            for it in 0..grid.theta_o_bins {
                for ip in 0..grid.phi_o_bins {
                    let (mut acc, mut wsum) = ([0.0f64; 2], 0.0);
                    // 2 × 2 sub-bucket midpoints, weighted by cos θo sin θo (∝ cos θo dω).
                    for (a, b) in [(0.25, 0.25), (0.25, 0.75), (0.75, 0.25), (0.75, 0.75)] {
                        let to = (it as f64 + a) * dt;
                        let po = (ip as f64 + b - 0.5) * dp;
                        let w = to.cos() * to.sin();
                        let wo = Vec3::new(
                            (to.sin() * po.cos()) as f32,
                            (to.sin() * po.sin()) as f32,
                            to.cos() as f32,
                        );
                        for &(u, v) in &ring {
                            let xo = Vec3::new(
                                (centre.0 + radius * u) as f32,
                                (centre.1 + radius * v) as f32,
                                0.0,
                            );
                            let e = f(xo, wo);
                            acc[0] += w * e[0];
                            acc[1] += w * e[1];
                            wsum += w;
                        }
                    }
                    out[grid.index(ir, is, it, ip)] = [acc[0] / wsum, acc[1] / wsum];
                }
            }
        }
    }
    out
}

/// The kernel on the default tables for a grey material in mean free paths (`σt = 1`, the same
/// albedo in every channel): how the baker's comparisons prepare it.
pub fn grey_unit(albedo: f64, g: f64, eta: f64) -> Prepared<'static> {
    Prepared::new(
        &translucent::Material {
            sigma_t: [1.0; 3],
            albedo: [albedo as f32; 3],
            g: g as f32,
            eta: eta as f32,
        },
        &translucent::default_density(),
        &translucent::extrapolate::default_coefficients(),
        &translucent::default_profiles(),
    )
}

/// The incident propagation direction of the simulator's beam at `theta_i_deg`.
pub fn incident(theta_i_deg: f64) -> Vec3 {
    let ti = theta_i_deg.to_radians();
    Vec3::new(ti.sin() as f32, 0.0, -(ti.cos() as f32))
}

/// Kernel values `(double, multiple ≥ 3)` of channel 0 on every bin.
pub fn kernel_bins(
    p: &Prepared<'_>,
    grid: &Grid,
    theta_i_deg: f64,
    opts: &Options,
) -> Vec<[f64; 2]> {
    let wi = incident(theta_i_deg);
    bin_average(grid, |xo, wo| {
        let (d, m) = p.evaluate_channel(
            &Geometry {
                xi: Vec3::ZERO,
                wi,
                xo,
                wo,
                n: Vec3::Z,
            },
            opts,
            0,
        );
        [d as f64, m as f64]
    })
}
