//! Bakes the exit profiles of orders ≥ 3 (`tables/profiles.tbl`, kind 3 of `tables/FORMAT.md`)
//! from the simulator's physics: for each `(g, η, θi)` one set of analog walks without
//! absorption, reweighted by `α^n` for every albedo node (a walk's geometry does not depend on
//! `α`; with implicit capture its weight after `n` collisions is `α^n` times the Fresnel factors),
//! so the whole albedo axis costs one simulation.
//!
//! Per node and radial cell the table stores (channels, in this order):
//! 0. `ln E − 3 ln α`: `E` the exit flux per unit area of orders ≥ 3, per unit power *entering*
//!    the medium (divide out the entry Fresnel transmission `T(θi)`), 1/mfp²; `α³` divided out
//!    because orders ≥ 3 scale like it at low albedo, which keeps the interpolation over `α`
//!    smooth. The node values are those whose interpolant (the kernel's) carries each cell's
//!    energy exactly;
//! 1–5. `b_k = ⟨cos kθs⟩`, `k = 1 … 5`, over the energy leaving the cell (`θs` from the
//!    beam's horizontal direction): the azimuthal density is `(1 + 2 Σ b_k cos kθs) / 2π`
//!    (three harmonics left sector shares 8 % off at 60° incidence; five bring them within the
//!    noise);
//! 6–7. `⟨μo⟩`, `⟨μo²⟩`: moments of the cosine of the exit direction outside, over the same
//!    energy;
//! 8–9. `⟨u_r⟩`, `⟨u_x⟩`: moments of the exit direction's horizontal part `h` (outside,
//!    `|h| = sin θo`): `u_r = h · r̂`, its component away from the entry point, and `u_x = h · x̂`,
//!    along the beam's horizontal direction. Light leaving orders ≥ 3 is tilted away from
//!    the entry point (the flux of a diffusing medium flows down its gradient), which a
//!    function of `μo` alone misses.
//!
//! Cells are centred on the `r` axis's nodes (sinh map from 0), their edges at the midpoints in
//! the map's coordinate. Up to the last cell with a relative standard error below
//! [`RELIABLE`], each cell takes its estimate from the smallest symmetric window of cells
//! around it whose pooled error is below [`SMOOTH_LN_E`] (`ln E`, by a weighted straight-line
//! fit against radius) or [`SMOOTH_MOMENTS`] (the moments); beyond the last reliable cell `ln E` continues along the slope of the
//! reliable cells before it (the far field decays exponentially), and the moments hold the
//! energy-weighted values of those cells. At `θi = 0` the `b_k` and `⟨u_x⟩` are 0 by symmetry.
//!
//! Deterministic: job `j` (the `(g, η, θi)` triples in table order) draws from
//! `seed_from_u64(seed)` jumped `j` times, whatever thread runs it.

use crate::optics64 as o;
use crate::sim::walk::{free_path, scatter, uniform};
use glam::DVec3;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;
use translucent::table::{Axis, Channel, Encoding, Header, Kind, Mapping};

/// Channels per node (see the module docs).
pub const CHANNELS: usize = 10;
/// Moment channels per node (all but `ln E`).
pub const MOMENTS: usize = CHANNELS - 1;
/// Azimuthal harmonics stored (`b_1 … b_5`).
pub const HARMONICS: usize = 5;
/// Relative standard error above which an end cell is replaced (module docs).
pub const RELIABLE: f64 = 0.05;
/// Pooled relative error below which a window of cells gives a cell's `ln E` (module docs).
pub const SMOOTH_LN_E: f64 = 0.02;
/// Pooled relative error below which a window of cells gives a cell's moments.
pub const SMOOTH_MOMENTS: f64 = 0.012;
/// Lowest `ln E` stored.
pub const LN_E_FLOOR: f64 = -60.0;
/// A cell without escapes.
const EMPTY: [f64; CHANNELS] = [
    LN_E_FLOOR,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.5,
    1.0 / 3.0,
    0.0,
    0.0,
];
/// Whether moment `k` (0-based, channel `k + 1`) vanishes at normal incidence by symmetry.
fn zero_at_normal_incidence(k: usize) -> bool {
    k < HARMONICS || k == MOMENTS - 1
}

/// The nodes of a profile table and the walks that fill them.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileGrid {
    /// `g` axis.
    pub g: Axis,
    /// `s = √(1 − α)` axis.
    pub s: Axis,
    /// `η` axis.
    pub eta: Axis,
    /// Incidence angle axis, degrees.
    pub theta_i: Axis,
    /// Radius axis, mean free paths: sinh map from 0.
    pub r: Axis,
    /// Photons per `(g, η, θi)`.
    pub photons: u64,
    /// Collisions followed at most (the energy beyond is reported, not stored).
    pub max_order: u32,
    /// Seed of all streams.
    pub seed: u64,
}

impl ProfileGrid {
    /// The committed default set (`tables/profiles.tbl`).
    pub fn default_set() -> Self {
        use crate::bake::axis;
        Self {
            g: axis(12, Mapping::Tanh, -0.5, 0.95, 0.0),
            s: axis(12, Mapping::Sinh, 0.01, 0.97, 0.03),
            eta: axis(5, Mapping::SinhFromLo, 1.0, 1.5, 0.1),
            theta_i: axis(6, Mapping::Linear, 0.0, 80.0, 0.0),
            r: axis(40, Mapping::Sinh, 0.0, 2000.0, 0.05),
            photons: 120_000,
            max_order: 30_000,
            seed: 2026,
        }
    }

    /// The command-line arguments that make this grid (for provenance strings).
    pub fn args(&self) -> String {
        use crate::bake::axis_arg;
        format!(
            "--g {} --s {} --eta {} --theta-i {} --r {} --photons {} --max-order {} --seed {}",
            axis_arg(&self.g),
            axis_arg(&self.s),
            axis_arg(&self.eta),
            axis_arg(&self.theta_i),
            axis_arg(&self.r),
            self.photons,
            self.max_order,
            self.seed
        )
    }

    /// The five axes in table order.
    pub fn axes(&self) -> [Axis; 5] {
        [self.g, self.s, self.eta, self.theta_i, self.r]
    }

    /// Checks the grid before any work; the message names the bad axis.
    pub fn validate(&self) -> Result<(), String> {
        let lin = Channel {
            encoding: Encoding::Linear,
            scale: 1.0,
        };
        for (name, a) in ["g", "s", "eta", "theta-i", "r"].iter().zip(self.axes()) {
            Header::new(Kind::Profile, &[a], &[lin])
                .map_err(|e| format!("--{name} {}: {e}", crate::bake::axis_arg(&a)))?;
        }
        let bad = |name: &str, a: &Axis, why: &str| {
            Err(format!("--{name} {}: {why}", crate::bake::axis_arg(a)))
        };
        if !(self.g.lo > -1.0 && self.g.hi < 1.0) {
            return bad("g", &self.g, "g must lie in (-1, 1)");
        }
        if !(self.s.lo >= 0.0 && self.s.hi < 1.0) {
            return bad("s", &self.s, "s must lie in [0, 1)");
        }
        if self.eta.lo <= 0.0 {
            return bad("eta", &self.eta, "eta must be positive");
        }
        if !(self.theta_i.lo >= 0.0 && self.theta_i.hi < 90.0) {
            return bad("theta-i", &self.theta_i, "angles must lie in [0, 90)");
        }
        if self.r.mapping != Mapping::Sinh || self.r.lo != 0.0 || self.r.count < 3 {
            return bad(
                "r",
                &self.r,
                "r must be a sinh map from 0 with at least 3 nodes",
            );
        }
        if self.photons == 0 || self.max_order < 3 {
            return Err("photons must be positive and max-order at least 3".into());
        }
        Ok(())
    }
}

/// Sums over the escapes of orders ≥ 3 into one radial cell, at one albedo.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cell {
    /// Σ w.
    pub w: f64,
    /// Σ w².
    pub w2: f64,
    /// Σ w x for each moment x of channels 1 … 9 (module docs): cos kθs (k = 1 … 5), μo, μo²,
    /// u_r, u_x.
    pub m: [f64; MOMENTS],
}

/// The walks of one `(g, η, θi)`, tallied for every albedo.
#[derive(Clone, Debug)]
pub struct Walks {
    /// Albedos tallied.
    pub albedos: Vec<f64>,
    /// Per albedo, one cell per `r` node.
    pub cells: Vec<Vec<Cell>>,
    /// Per albedo, Σ w of escapes beyond the last cell.
    pub beyond: Vec<f64>,
    /// Per albedo, Σ of the weight still inside after `max_order` collisions.
    pub truncated: Vec<f64>,
    /// Photons walked.
    pub photons: u64,
}

/// The radial cell of `r` on a sinh axis from 0 (cells centred on the nodes), or `None` beyond
/// the last.
pub fn cell_of(r: f64, axis: &Axis) -> Option<usize> {
    let c = axis.param as f64;
    let step = (axis.hi as f64 / c).asinh() / (axis.count - 1) as f64;
    let j = ((r / c).asinh() / step + 0.5).floor();
    (j < axis.count as f64).then_some(j as usize)
}

/// Edges `(r_lo, r_hi)` of cell `j` (see [`cell_of`]).
pub fn cell_edges(j: usize, axis: &Axis) -> (f64, f64) {
    let c = axis.param as f64;
    let step = (axis.hi as f64 / c).asinh() / (axis.count - 1) as f64;
    let edge = |x: f64| if x <= 0.0 { 0.0 } else { c * (x * step).sinh() };
    (edge(j as f64 - 0.5), edge(j as f64 + 0.5))
}

/// Walks `photons` photons entering at `theta_i_deg` without absorption (weight 1 after entry:
/// the tallies are per unit power entering) and tallies the orders ≥ 3 escapes for each albedo.
#[allow(clippy::too_many_arguments)]
pub fn walk(
    g: f64,
    eta: f64,
    theta_i_deg: f64,
    albedos: &[f64],
    r_axis: &Axis,
    photons: u64,
    max_order: u32,
    rng: &mut Xoshiro256PlusPlus,
) -> Walks {
    let th = theta_i_deg.to_radians();
    let d = DVec3::new(th.sin(), 0.0, -th.cos());
    let dir_in = o::refract(d, DVec3::Z, eta)
        .unwrap_or(-DVec3::Z)
        .normalize();
    let ln_a: Vec<f64> = albedos.iter().map(|a| a.ln()).collect();
    let nr = r_axis.count as usize;
    let na = albedos.len();
    let mut out = Walks {
        albedos: albedos.to_vec(),
        cells: vec![vec![Cell::default(); nr]; na],
        beyond: vec![0.0; na],
        truncated: vec![0.0; na],
        photons,
    };
    let inv_eta = 1.0 / eta;
    let roulette_below = 1e-3;
    // Σw² is over photons: a photon's escapes are summed per cell (`mine`, indexed
    // `albedo × nr + cell`, with the touched indices in `touched`) before squaring.
    let mut mine = vec![0.0f64; na * nr];
    let mut touched: Vec<usize> = Vec::new();
    for _ in 0..photons {
        let mut pos = DVec3::ZERO;
        let mut dir = dir_in;
        let mut w = 1.0f64;
        let mut order: u32 = 0;
        loop {
            let t = free_path(rng);
            if dir.z > 0.0 {
                let s = -pos.z / dir.z;
                if t >= s {
                    let f = o::fresnel_dielectric(dir.z, inv_eta);
                    pos = DVec3::new(pos.x + s * dir.x, pos.y + s * dir.y, 0.0);
                    if order >= 3 && f < 1.0 {
                        let e = w * (1.0 - f);
                        let r = pos.x.hypot(pos.y);
                        let c1 = if r > 0.0 { pos.x / r } else { 1.0 };
                        let c2 = 2.0 * c1 * c1 - 1.0;
                        let c3 = 2.0 * c1 * c2 - c1;
                        let c4 = 2.0 * c1 * c3 - c2;
                        let c5 = 2.0 * c1 * c4 - c3;
                        let mu_in = dir.z;
                        let mu_o = (1.0 - eta * eta * (1.0 - mu_in * mu_in)).max(0.0).sqrt();
                        // The horizontal part of the exit direction outside is η times the
                        // inside one (Snell); towards +x where r = 0.
                        let (ux, uy) = (eta * dir.x, eta * dir.y);
                        let u_r = if r > 0.0 {
                            (ux * pos.x + uy * pos.y) / r
                        } else {
                            ux
                        };
                        let x = [c1, c2, c3, c4, c5, mu_o, mu_o * mu_o, u_r, ux];
                        let cell = cell_of(r, r_axis);
                        for (k, &la) in ln_a.iter().enumerate() {
                            let v = e * (order as f64 * la).exp();
                            let Some(j) = cell else {
                                out.beyond[k] += v;
                                continue;
                            };
                            let c = &mut out.cells[k][j];
                            c.w += v;
                            for (s, x) in c.m.iter_mut().zip(&x) {
                                *s += v * x;
                            }
                            let idx = k * nr + j;
                            if mine[idx] == 0.0 {
                                touched.push(idx);
                            }
                            mine[idx] += v;
                        }
                    }
                    w *= f;
                    if w <= 0.0 {
                        break;
                    }
                    dir.z = -dir.z;
                    continue;
                }
            }
            pos += dir * t;
            order += 1;
            if order > max_order {
                for (k, &la) in ln_a.iter().enumerate() {
                    out.truncated[k] += w * (max_order as f64 * la).exp();
                }
                break;
            }
            dir = scatter(dir, g, rng);
            if w < roulette_below {
                if uniform(rng) * roulette_below < w {
                    w = roulette_below;
                } else {
                    break;
                }
            }
        }
        for &idx in &touched {
            out.cells[idx / nr][idx % nr].w2 += mine[idx] * mine[idx];
            mine[idx] = 0.0;
        }
        touched.clear();
    }
    out
}

/// One node's stored profile (see the module docs), before f16 encoding.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeProfile {
    /// Per node: `[ln E − 3 ln α, b1 … b5, ⟨μo⟩, ⟨μo²⟩, ⟨u_r⟩, ⟨u_x⟩]`.
    pub values: Vec<[f64; CHANNELS]>,
    /// Orders ≥ 3 per unit power entering (all escapes, also beyond the last cell).
    pub total: f64,
    /// Share of `total` beyond the last cell.
    pub beyond: f64,
    /// Weight still inside after `max_order` collisions, per unit power entering.
    pub truncated: f64,
    /// Last reliable cell (beyond it the far field is extrapolated).
    pub reliable_end: usize,
    /// Worst relative mismatch, over the cells up to `reliable_end`, between a cell's energy
    /// and the stored interpolant's (NaN without a reliable cell).
    pub fit_error: f64,
}

/// `∫ e^{ℓ(r)} 2πr dr` over `[lo, hi]` for the kernel's interpolant `ℓ` of the node values
/// `v` (linear in `r` between nodes, continued along the last slope, never rising, beyond the
/// last node): 8-point Gauss–Legendre on each piece between nodes.
fn interpolant_energy(v: &[f64], r_axis: &Axis, lo: f64, hi: f64) -> f64 {
    let n = v.len();
    let node = |j: usize| r_axis.node(j as u32) as f64;
    let ln_e = |r: f64| {
        let last = n - 1;
        if r >= node(last) {
            let slope = ((v[last] - v[last - 1]) / (node(last) - node(last - 1))).min(0.0);
            return v[last] + slope * (r - node(last));
        }
        let i = (0..last).rfind(|&i| node(i) <= r).unwrap_or(0);
        let t = (r - node(i)) / (node(i + 1) - node(i));
        v[i] + t * (v[i + 1] - v[i])
    };
    let mut cuts = vec![lo];
    cuts.extend((0..n).map(node).filter(|&x| x > lo && x < hi));
    cuts.push(hi);
    cuts.windows(2)
        .flat_map(|w| crate::quadrature::gauss_legendre_8(w[0], w[1]))
        .map(|(r, w)| w * std::f64::consts::TAU * r * ln_e(r).exp())
        .sum()
}

/// Turns the cells of one albedo into the stored profile (module docs): per-cell estimates
/// (unreliable cells before the last reliable one averaged over the smallest symmetric window
/// of neighbours that is reliable; the far field extrapolated), then node values whose
/// interpolant carries exactly each cell's energy.
pub fn node_profile(
    cells: &[Cell],
    beyond: f64,
    truncated: f64,
    photons: u64,
    r_axis: &Axis,
    albedo: f64,
    symmetric: bool,
) -> NodeProfile {
    let n = photons as f64;
    let nr = cells.len();
    let centre = |j: usize| r_axis.node(j as u32) as f64;
    let area = |j: usize| {
        let (lo, hi) = cell_edges(j, r_axis);
        std::f64::consts::PI * (hi * hi - lo * lo)
    };
    // Relative standard error; no estimate where the squares underflow (reweighted escapes of
    // absurdly small weight).
    let rel_of = |w: f64, w2: f64| {
        if w > 0.0 && w2 > 0.0 {
            w2.sqrt() / w
        } else {
            f64::INFINITY
        }
    };
    let total = (cells.iter().map(|c| c.w).sum::<f64>() + beyond) / n;
    let ln_a3 = 3.0 * albedo.ln();
    // Per cell: [ln E, moments] from the sums over cells lo..=hi.
    let estimate = |lo: usize, hi: usize| -> ([f64; CHANNELS], f64) {
        let (mut w, mut w2, mut a) = (0.0, 0.0, 0.0);
        let mut m = [0.0; MOMENTS];
        for (j, c) in cells.iter().enumerate().take(hi + 1).skip(lo) {
            w += c.w;
            w2 += c.w2;
            a += area(j);
            for (x, y) in m.iter_mut().zip(&c.m) {
                *x += y;
            }
        }
        if w <= 0.0 {
            return (EMPTY, f64::INFINITY);
        }
        let mut v = [(w / (n * a)).ln(); CHANNELS];
        for (k, (out, x)) in v[1..].iter_mut().zip(&m).enumerate() {
            *out = if symmetric && zero_at_normal_incidence(k) {
                0.0
            } else {
                x / w
            };
        }
        (v, rel_of(w, w2))
    };
    let ok: Vec<bool> = cells.iter().map(|c| rel_of(c.w, c.w2) < RELIABLE).collect();
    let Some(j1) = ok.iter().rposition(|&x| x) else {
        // No reliable cell at all: the raw cells, stored as they are.
        let values = (0..nr)
            .map(|j| {
                let mut v = estimate(j, j).0;
                v[0] = (v[0] - ln_a3).max(LN_E_FLOOR);
                v
            })
            .collect();
        return NodeProfile {
            values,
            total,
            beyond: if total > 0.0 { beyond / n / total } else { 0.0 },
            truncated: truncated / n,
            reliable_end: 0,
            fit_error: f64::NAN,
        };
    };
    // Per cell up to the last reliable one, from the smallest symmetric window of cells around
    // it whose pooled relative error is below SMOOTH_LN_E (for ln E, by a straight-line fit of
    // the cells' ln E against their centroid radius, weighted by their effective photon
    // counts: exact for an exponential, where a pooled average would lean towards the outer,
    // larger cells) and below SMOOTH_MOMENTS (for the moments, pooled).
    let centroid = |j: usize| {
        let (lo, hi) = cell_edges(j, r_axis);
        2.0 / 3.0 * (hi * hi * hi - lo * lo * lo) / (hi * hi - lo * lo)
    };
    let window = |j: usize, rel_max: f64| {
        let mut m = 0;
        loop {
            let (lo, hi) = (j.saturating_sub(m), (j + m).min(j1));
            let (v, rel) = estimate(lo, hi);
            if rel < rel_max || m > nr {
                return (lo, hi, v);
            }
            m += 1;
        }
    };
    // A weighted straight line through (centroid, y) of the cells lo..=hi, at cell j's
    // centroid; the weights are the cells' effective photon counts.
    let line = |j: usize, lo: usize, hi: usize, y: &dyn Fn(&Cell, usize) -> f64| -> Option<f64> {
        let pts: Vec<(f64, f64, f64)> = (lo..=hi)
            .filter(|&i| cells[i].w > 0.0 && cells[i].w2 > 0.0)
            .map(|i| {
                let c = &cells[i];
                (centroid(i), y(c, i), c.w * c.w / c.w2)
            })
            .collect();
        if pts.len() < 2 {
            return None;
        }
        let sw: f64 = pts.iter().map(|p| p.2).sum();
        let mx = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / sw;
        let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / sw;
        let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.0 - mx)).sum();
        let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
        let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        Some(my + slope * (centroid(j) - mx))
    };
    let mut cell: Vec<[f64; CHANNELS]> = Vec::with_capacity(nr);
    for j in 0..=j1 {
        let (lo, hi, mut v) = window(j, SMOOTH_LN_E);
        if let Some(y) = line(j, lo, hi, &|c, i| (c.w / (n * area(i))).ln()) {
            v[0] = y;
        }
        let (lo, hi, m) = window(j, SMOOTH_MOMENTS);
        v[1..].copy_from_slice(&m[1..]);
        for (k, out) in v[1..].iter_mut().enumerate() {
            if symmetric && zero_at_normal_incidence(k) {
                continue;
            }
            let moment = |c: &Cell, _: usize| c.m[k] / c.w;
            if let Some(y) = line(j, lo, hi, &moment) {
                *out = y;
            }
        }
        cell.push(v);
    }
    // Far field: ln E along the slope of the reliable cells in [r(j1)/2, r(j1)], moments held
    // at their energy-weighted values there.
    let mut slope = 0.0;
    if j1 + 1 < nr {
        let fit: Vec<usize> = (0..=j1)
            .filter(|&j| ok[j] && centre(j) >= 0.5 * centre(j1))
            .collect();
        let fit = if fit.len() >= 2 {
            fit
        } else {
            (0..=j1).filter(|&j| ok[j]).rev().take(3).collect()
        };
        slope = if fit.len() >= 2 {
            let m = fit.len() as f64;
            let (sx, sy) = fit
                .iter()
                .fold((0.0, 0.0), |(a, b), &j| (a + centre(j), b + cell[j][0]));
            let (mx, my) = (sx / m, sy / m);
            let (num, den) = fit.iter().fold((0.0, 0.0), |(a, b), &j| {
                let dx = centre(j) - mx;
                (a + dx * (cell[j][0] - my), b + dx * dx)
            });
            (num / den.max(1e-300)).min(0.0)
        } else {
            -1.0
        };
        let wsum: f64 = fit.iter().map(|&j| cells[j].w).sum::<f64>().max(1e-300);
        let held: [f64; CHANNELS] = std::array::from_fn(|c| {
            fit.iter().map(|&j| cells[j].w * cell[j][c]).sum::<f64>() / wsum
        });
        for _ in j1 + 1..nr {
            let mut v = held;
            v[0] = 0.0;
            cell.push(v);
        }
    }
    // Node values whose interpolant carries each reliable-range cell's energy (damped fixed
    // point in ln E); beyond, the far-field line from the last node (an exponential, which the
    // interpolant reproduces exactly).
    let target: Vec<f64> = (0..=j1).map(|j| cell[j][0].exp() * area(j)).collect();
    let mut v: Vec<f64> = cell.iter().map(|c| c[0]).collect();
    let extend = |v: &mut Vec<f64>| {
        for j in j1 + 1..nr {
            v[j] = v[j1] + slope * (centre(j) - centre(j1));
        }
    };
    extend(&mut v);
    let initial = v.clone();
    for _ in 0..60 {
        for j in 0..=j1 {
            let (lo, hi) = cell_edges(j, r_axis);
            let model = interpolant_energy(&v, r_axis, lo, hi);
            if model > 0.0 && target[j] > 0.0 {
                let step = 0.7 * (target[j] / model).ln();
                v[j] = (v[j] + step).clamp(initial[j] - 1.0, initial[j] + 1.0);
            }
        }
        extend(&mut v);
    }
    let fit_error = (0..=j1)
        .map(|j| {
            let (lo, hi) = cell_edges(j, r_axis);
            (interpolant_energy(&v, r_axis, lo, hi) / target[j] - 1.0).abs()
        })
        .fold(0.0, f64::max);
    for (j, c) in cell.iter_mut().enumerate() {
        c[0] = v[j];
    }
    let values = (0..nr)
        .map(|j| {
            let mut out = cell[j];
            out[0] = (v[j] - ln_a3).max(LN_E_FLOOR);
            out
        })
        .collect();
    NodeProfile {
        values,
        total,
        beyond: if total > 0.0 { beyond / n / total } else { 0.0 },
        truncated: truncated / n,
        reliable_end: j1,
        fit_error,
    }
}

/// The albedo of each `s` node.
pub fn albedos(s: &Axis) -> Vec<f64> {
    (0..s.count)
        .map(|i| {
            let s = s.node(i) as f64;
            1.0 - s * s
        })
        .collect()
}

/// What [`bake`] produced.
#[derive(Clone, Debug)]
pub struct Baked {
    /// The table's bytes.
    pub bytes: Vec<u8>,
    /// Per node in table order: the profile before encoding.
    pub nodes: Vec<NodeProfile>,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// Runs the walks of every `(g, η, θi)` on `threads` threads and writes the table; calls
/// `progress(done_jobs, jobs, seconds)` after each.
pub fn bake(
    grid: &ProfileGrid,
    provenance: &str,
    threads: usize,
    mut progress: impl FnMut(u64, u64, f64),
) -> Result<Baked, String> {
    grid.validate()?;
    let start = Instant::now();
    let albedos = albedos(&grid.s);
    let (ng, ne, nt) = (grid.g.count, grid.eta.count, grid.theta_i.count);
    let jobs: Vec<(u32, u32, u32)> = (0..ng)
        .flat_map(|i| (0..ne).flat_map(move |k| (0..nt).map(move |t| (i, k, t))))
        .collect();
    let results: Vec<Vec<NodeProfile>> = crate::parallel::map(
        jobs.len(),
        threads,
        |j| {
            let (ig, ie, it) = jobs[j];
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(grid.seed);
            for _ in 0..j {
                rng.jump();
            }
            let theta = grid.theta_i.node(it) as f64;
            let w = walk(
                grid.g.node(ig) as f64,
                grid.eta.node(ie) as f64,
                theta,
                &albedos,
                &grid.r,
                grid.photons,
                grid.max_order,
                &mut rng,
            );
            (0..albedos.len())
                .map(|k| {
                    node_profile(
                        &w.cells[k],
                        w.beyond[k],
                        w.truncated[k],
                        w.photons,
                        &grid.r,
                        albedos[k],
                        theta == 0.0,
                    )
                })
                .collect()
        },
        |done, n| progress(done as u64, n as u64, start.elapsed().as_secs_f64()),
    );
    // Table order (g, s, η, θi, r): job (g, η, θi) holds every s.
    let ns = grid.s.count as usize;
    let mut nodes = Vec::with_capacity(results.len() * ns);
    for ig in 0..ng as usize {
        for is in 0..ns {
            for ie in 0..ne as usize {
                for it in 0..nt as usize {
                    let job: &[NodeProfile] = &results[(ig * ne as usize + ie) * nt as usize + it];
                    nodes.push(job[is].clone());
                }
            }
        }
    }
    let bytes = table_bytes(grid, provenance, &nodes)?;
    Ok(Baked {
        bytes,
        nodes,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Encodes `nodes` (table order) as a profile table of `grid`'s axes.
pub fn table_bytes(
    grid: &ProfileGrid,
    provenance: &str,
    nodes: &[NodeProfile],
) -> Result<Vec<u8>, String> {
    let lin = Channel {
        encoding: Encoding::Linear,
        scale: 1.0,
    };
    let header =
        Header::new(Kind::Profile, &grid.axes(), &[lin; CHANNELS]).map_err(|e| e.to_string())?;
    crate::bake::table_bytes(
        &header,
        provenance,
        nodes
            .iter()
            .flat_map(|n| n.values.iter().flatten().copied()),
    )
}
