//! A candidate for the kernel's next double-scattering model, evaluated in `f64` without tables:
//! the arrival directions at each point split into `K` arcs of equal weight, each arc an HG lobe
//! around its own mean direction, and the internally reflected flights weighted by the Fresnel
//! reflectance of each arc's own mean direction. `K = 1` is the kernel's present model (one lobe
//! around the mean arrival direction, the image source with one Fresnel angle); as `K` grows the
//! model tends to the exact double scattering of [`crate::exact`]. `baker double-accuracy
//! --lobes 1,2,4` measures what a table of `K` arcs per `(ρ, z)` would gain (`2 + 3(K − 1)`
//! channels instead of 3) before any table is baked.
//!
//! Quadrature: the arcs from 256 midpoint nodes of the map of [`crate::density`] in `ψ`, the ray
//! by 1500 midpoint nodes of the sinh map of [`crate::exact`]: where the 1-arc model is exact
//! (g = 0, direct flights) it agrees with [`crate::exact`] within 5.4e−4 on the 23 such cases
//! of `double-accuracy` (`tests/tests/exact_double.rs`), far below the differences it shows.

use crate::double_accuracy::Case;
use crate::optics64 as o;
use glam::DVec3;
use std::f64::consts::PI;

/// `(d₂, arcs)` at `(ρ, z)` (the frame of [`crate::density`]): each arc's share of the
/// second collisions and its mean arrival direction on `(ρ̂, ẑ)`.
fn arcs(g: f64, rho: f64, z: f64, k: usize) -> (f64, Vec<(f64, [f64; 2])>) {
    const N: usize = 256;
    let psi0 = -(z / rho).atan();
    let span = 0.5 * PI - psi0;
    let h = 1.0 / N as f64;
    let nodes: Vec<(f64, f64, f64)> = (0..N)
        .map(|i| {
            let x = (i as f64 + 0.5) * h;
            let psi = 0.5 * PI - span * (1.0 - x) * (1.0 - x);
            let (s, c) = psi.sin_cos();
            let t = z + rho * s / c;
            let w = 2.0 * span * (1.0 - x) * h * (-t - rho / c).exp() * o::henyey_greenstein(-s, g);
            (w, c, -s)
        })
        .collect();
    let total: f64 = nodes.iter().map(|n| n.0).sum();
    let mut out = vec![(0.0, [0.0, 0.0]); k];
    let mut cum = 0.0;
    for &(w, c, s) in &nodes {
        let b = (((cum + 0.5 * w) / total * k as f64) as usize).min(k - 1);
        cum += w;
        out[b].0 += w;
        out[b].1[0] += w * c;
        out[b].1[1] += w * s;
    }
    for a in &mut out {
        if a.0 > 0.0 {
            a.1 = [a.1[0] / a.0, a.1[1] / a.0];
            a.0 /= total;
        }
    }
    (2.0 * PI * total, out)
}

/// The `K`-arc model's `S₂` for a case (`σt = 1`), 1/(mfp²·sr) per unit incident power, with
/// (`image`) or without the internally reflected flights; 0 where the case has no refracted
/// directions.
pub fn double(c: &Case, k: usize, image: bool) -> f64 {
    let geo = c.geometry();
    let n = geo.n;
    let (Some(a), Some(down)) = (o::refract(geo.wi, n, c.eta), o::refract(-geo.wo, n, c.eta))
    else {
        return 0.0;
    };
    let (a, down) = (a.normalize(), down.normalize());
    let up = -down;
    let d = geo.xo;
    let map = crate::exact::RayMap::new(d, a, down);
    let at = |p: DVec3, mirrored: bool| -> f64 {
        let z = p.dot(a);
        let radial = p - a * z;
        let rho = radial.length().max(1e-12);
        let rho_hat = radial / rho;
        let (d2d, arcs) = arcs(c.g, rho, z, k.max(1));
        let mut v = 0.0;
        for (w, md) in arcs {
            if w <= 0.0 {
                continue;
            }
            let mut dir = rho_hat * md[0] + a * md[1];
            let mut weight = w;
            if mirrored {
                let l = dir.length();
                weight *= if l > 1e-9 {
                    o::fresnel_dielectric(dir.dot(n).abs() / l, 1.0 / c.eta)
                } else {
                    0.0
                };
                dir -= n * (2.0 * dir.dot(n));
            }
            let m = dir * c.g;
            let m2 = m.length_squared();
            let den = 1.0 + m2 - 2.0 * m.dot(up);
            v += weight * (1.0 - m2) / (4.0 * PI * den * den.sqrt());
        }
        d2d / (2.0 * PI * rho) * v
    };
    const NODES: usize = 1500;
    let du = (map.u_hi - map.u_lo) / NODES as f64;
    let mut total = 0.0;
    for i in 0..NODES {
        let u = map.u_lo + du * (i as f64 + 0.5);
        let s = map.s(u);
        if s < 0.0 {
            continue;
        }
        let p = d + down * s;
        let mut v = at(p, false);
        if image && c.eta != 1.0 {
            v += at(p - n * (2.0 * p.dot(n)), true);
        }
        total += v * (-s).exp() * map.jacobian(u) * du;
    }
    let fresnel = (1.0 - o::fresnel_dielectric(-geo.wi.dot(n), c.eta))
        * (1.0 - o::fresnel_dielectric(geo.wo.dot(n), c.eta))
        / (c.eta * c.eta);
    c.albedo * c.albedo * fresnel * total
}
