//! `baker bake-coefficients`: the extrapolation coefficients `(a, b, p)` of
//! `L≥3 ≈ f(L₂; a, b, p)` over a grid of `(g, α, η)`, each node fitted on its own simulation,
//! written as a [`Kind::Coefficients`] table (`tables/coefficients.tbl`) with the kernel's
//! writer; and the error of interpolating them, measured at held-out cell midpoints.
//!
//! Per node: `baker simulate` physics on a coarser sample grid than the paper's (the same 12
//! `r`, `θs` every 30°, 10° × 15° direction buckets: fewer, less noisy bins), three incidence
//! angles pooled — the paper's model is independent of `θi` — and `f` fitted as in
//! [`crate::correlation::fit_f`] (energy-weighted relative least squares over the bins above
//! 3 standard errors). `y` is orders ≥ 3, so a renderer computes `L₂ + f(L₂)`.
//!
//! Axes: `g`, then `s = √(1 − α)` (multiple scattering is smooth in `s`, not in `α`, near
//! `α = 1`), then `η`. Deterministic: every node has its own seed, and the simulator's output
//! does not depend on the thread count.

use crate::bake::axis;
use crate::correlation::{self, Multiple, Point};
use crate::sim::{self, Material, grid::Grid};
use std::time::Instant;
use translucent::table::{Axis, Channel, Encoding, Header, Kind, Mapping};

/// The grid of nodes and the simulation behind each.
#[derive(Clone, Debug, PartialEq)]
pub struct CoefficientGrid {
    /// `g` axis.
    pub g: Axis,
    /// `s = √(1 − α)` axis.
    pub s: Axis,
    /// `η` axis.
    pub eta: Axis,
    /// Photons per incidence angle per node.
    pub photons: u64,
    /// Incidence angles pooled per node.
    pub theta_i: Vec<f64>,
    /// Base seed (node `k` uses `seed + k`).
    pub seed: u64,
}

impl CoefficientGrid {
    /// The default table: 9 `g` (tanh, −0.9 … 0.95), 6 `s` (sinh c = 0.1, 0 … 0.9, so
    /// `α` from 0.19 to 1), 3 `η` (1, 1.25, 1.5); 10 000 photons at θi ∈ {0, 40, 70}.
    pub fn default_set() -> Self {
        Self {
            g: axis(9, Mapping::Tanh, -0.9, 0.95, 0.0),
            s: axis(6, Mapping::Sinh, 0.0, 0.9, 0.1),
            eta: axis(3, Mapping::Linear, 1.0, 1.5, 0.0),
            photons: 10_000,
            theta_i: vec![0.0, 40.0, 70.0],
            seed: 1,
        }
    }

    /// Nodes in the table.
    pub fn nodes(&self) -> usize {
        (self.g.count * self.s.count * self.eta.count) as usize
    }

    /// The material at node `k` (`g`-major, `η` fastest).
    pub fn material(&self, k: usize) -> Material {
        let (ns, ne) = (self.s.count as usize, self.eta.count as usize);
        let (i, j, l) = (k / (ns * ne), (k / ne) % ns, k % ne);
        let s = self.s.node(j as u32) as f64;
        Material {
            g: self.g.node(i as u32) as f64,
            albedo: 1.0 - s * s,
            eta: self.eta.node(l as u32) as f64,
        }
    }

    /// The arguments of `baker bake-coefficients` that make this grid.
    pub fn args(&self) -> String {
        format!(
            "--g {} --s {} --eta {} --photons {} --theta-i {} --seed {}",
            crate::bake::axis_arg(&self.g),
            crate::bake::axis_arg(&self.s),
            crate::bake::axis_arg(&self.eta),
            self.photons,
            self.theta_i
                .iter()
                .map(|t| format!("{t}"))
                .collect::<Vec<_>>()
                .join(","),
            self.seed
        )
    }
}

/// The sample grid of the fits.
pub fn fit_sample_grid() -> Grid {
    Grid {
        theta_s_deg: (0..=6).map(|i| 30.0 * i as f64).collect(),
        theta_o_bins: 9,
        phi_o_bins: 24,
        ..Grid::paper()
    }
}

/// One material's fit.
#[derive(Clone, Copy, Debug)]
pub struct Fit {
    /// The material.
    pub material: Material,
    /// `(a, b, p)`; `(0, 0, 0.5)` when fewer than 3 bins counted.
    pub coefficients: (f64, f64, f64),
    /// Bins that counted (all angles).
    pub used: usize,
    /// Share of the energy of `L≥3` in the counted bins.
    pub energy_share: f64,
    /// Energy-weighted mean relative error of `f` on the counted bins.
    pub error: f64,
    /// What pure Monte Carlo noise would give.
    pub noise_floor: f64,
}

/// Simulates `m` and returns the counted points of every angle, pooled, and the energy share.
pub fn points(
    m: Material,
    photons: u64,
    theta_i: &[f64],
    seed: u64,
    threads: usize,
) -> Result<(Vec<Point>, f64), String> {
    let grid = fit_sample_grid();
    let cfg = sim::Config::three_classes(m, theta_i, grid.clone(), photons, seed, threads);
    let out = sim::run(&cfg, |_, _, _| {})?;
    let (mut pts, mut used, mut total) = (Vec::new(), 0.0, 0.0);
    for a in &out.angles {
        let bins = correlation::bins(&grid, a);
        total += bins.iter().map(|b| b.measure * b.y3.max(0.0)).sum::<f64>();
        let p = correlation::points(&bins, Multiple::Ge3);
        used += p.iter().map(|q| q.m * q.y).sum::<f64>();
        pts.extend(p);
    }
    Ok((pts, used / total.max(1e-300)))
}

/// Energy-weighted relative error of `f(·; a, b, p)` on `pts` and the noise floor.
pub fn errors(pts: &[Point], (a, b, p): (f64, f64, f64)) -> (f64, f64) {
    let err = correlation::energy_rel_error(pts, |x| correlation::f64_extrapolate(x, a, b, p));
    (err, correlation::noise_floor(pts))
}

/// Fits one material.
pub fn fit_material(
    m: Material,
    photons: u64,
    theta_i: &[f64],
    seed: u64,
    threads: usize,
) -> Result<Fit, String> {
    let (pts, share) = points(m, photons, theta_i, seed, threads)?;
    let coefficients = if pts.len() >= 3 {
        correlation::fit_f(&pts)
    } else {
        (0.0, 0.0, 0.5)
    };
    let (error, noise_floor) = errors(&pts, coefficients);
    Ok(Fit {
        material: m,
        coefficients,
        used: pts.len(),
        energy_share: share,
        error,
        noise_floor,
    })
}

/// Encodes node coefficients as a coefficient table with the kernel's writer. Each channel is
/// scaled so its largest value is stored as 2¹⁵ (f16 keeps 4.9e−4 relative precision down to
/// 1.9e−9 of it). A node with a non-finite or out-of-range coefficient (beyond ±1e4, which the
/// bounded fit never returns) is stored as the zero fallback `(0, 0, 0.5)`.
pub fn encode(grid: &CoefficientGrid, fits: &[Fit], provenance: &str) -> Result<Vec<u8>, String> {
    if fits.len() != grid.nodes() {
        return Err("node count does not match the axes".into());
    }
    let values: Vec<[f64; 3]> = fits
        .iter()
        .map(|f| {
            let (a, b, p) = f.coefficients;
            let sane = |x: f64| x.is_finite() && x.abs() <= 1e4;
            if sane(a) && sane(b) && sane(p) {
                [a, b, p]
            } else {
                [0.0, 0.0, 0.5]
            }
        })
        .collect();
    let channels: Vec<Channel> = (0..3)
        .map(|c| {
            let max = values.iter().map(|v| v[c].abs()).fold(0.0, f64::max);
            Channel {
                encoding: Encoding::Linear,
                scale: if max > 0.0 {
                    (max / 32768.0) as f32
                } else {
                    1.0
                },
            }
        })
        .collect();
    let header = Header::new(Kind::Coefficients, &[grid.g, grid.s, grid.eta], &channels)
        .map_err(|e| e.to_string())?;
    let stored = values
        .iter()
        .flat_map(|v| [0, 1, 2].map(|c| v[c] / f64::from(channels[c].scale)));
    let bytes = crate::bake::table_bytes(&header, provenance, stored)?;
    translucent::CoefficientTable::try_from_bytes(&bytes)
        .map_err(|e| format!("baked table: {e}"))?;
    Ok(bytes)
}

/// Fits every node; `progress(done, total, seconds)` after each.
pub fn bake(
    grid: &CoefficientGrid,
    threads: usize,
    provenance: &str,
    mut progress: impl FnMut(u64, u64, f64),
) -> Result<(Vec<u8>, Vec<Fit>), String> {
    let start = Instant::now();
    let mut fits = Vec::with_capacity(grid.nodes());
    for k in 0..grid.nodes() {
        let fit = fit_material(
            grid.material(k),
            grid.photons,
            &grid.theta_i,
            grid.seed + k as u64,
            threads,
        )?;
        // Each fit on stderr as it completes, so a long bake's work is never only in memory.
        let (m, (a, b, p)) = (fit.material, fit.coefficients);
        eprintln!(
            "node {k}: g {} albedo {} eta {}: a {a:e} b {b:e} p {p} (bins {}, error {:.3})",
            m.g, m.albedo, m.eta, fit.used, fit.error
        );
        fits.push(fit);
        progress(
            k as u64 + 1,
            grid.nodes() as u64,
            start.elapsed().as_secs_f64(),
        );
    }
    Ok((encode(grid, &fits, provenance)?, fits))
}

/// A held-out material: its own fit against the table's interpolated coefficients, on the
/// same bins.
#[derive(Clone, Copy, Debug)]
pub struct HeldOut {
    /// Its own fit.
    pub own: Fit,
    /// The table's coefficients for it.
    pub interpolated: (f64, f64, f64),
    /// Error of the interpolated coefficients on its bins (same metric as `own.error`).
    pub interpolated_error: f64,
}

/// Fits the centres of `count` grid cells (spread over the grid deterministically) and
/// compares with the table's interpolation there.
pub fn held_out(
    grid: &CoefficientGrid,
    table: &translucent::CoefficientTable<'_>,
    count: usize,
    threads: usize,
    mut progress: impl FnMut(u64, u64, f64),
) -> Result<Vec<HeldOut>, String> {
    let start = Instant::now();
    let (cg, cs, ce) = (
        grid.g.count - 1,
        grid.s.count - 1,
        grid.eta.count.max(2) - 1,
    );
    let cells = (cg * cs * ce) as usize;
    let mut out = Vec::new();
    for n in 0..count.min(cells) {
        // A stride coprime with the cell count visits cells spread over the grid.
        let c = (n * 7919 + 3) % cells;
        let (i, j, l) = (
            c / (cs * ce) as usize,
            (c / ce as usize) % cs as usize,
            c % ce as usize,
        );
        let mid = |a: &Axis, i: usize| {
            if a.count == 1 {
                a.lo as f64
            } else {
                0.5 * (a.node(i as u32) as f64 + a.node(i as u32 + 1) as f64)
            }
        };
        let s = mid(&grid.s, j);
        let m = Material {
            g: mid(&grid.g, i),
            albedo: 1.0 - s * s,
            eta: mid(&grid.eta, l),
        };
        let seed = 1_000_000 + grid.seed + n as u64;
        let (pts, share) = points(m, grid.photons, &grid.theta_i, seed, threads)?;
        let own_c = if pts.len() >= 3 {
            correlation::fit_f(&pts)
        } else {
            (0.0, 0.0, 0.5)
        };
        let (own_err, noise) = errors(&pts, own_c);
        let k = table.lookup(m.g as f32, m.albedo as f32, m.eta as f32);
        let (a, b, p) = k.extrapolation.coefficients();
        let interp_err =
            correlation::energy_rel_error(&pts, |x| k.extrapolation.eval(x as f32) as f64);
        out.push(HeldOut {
            own: Fit {
                material: m,
                coefficients: own_c,
                used: pts.len(),
                energy_share: share,
                error: own_err,
                noise_floor: noise,
            },
            interpolated: (a as f64, b as f64, p as f64),
            interpolated_error: interp_err,
        });
        progress(n as u64 + 1, count as u64, start.elapsed().as_secs_f64());
    }
    Ok(out)
}
