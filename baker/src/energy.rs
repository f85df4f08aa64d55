//! Energy closure: the kernel's BSSRDF integrated over surface regions and the outgoing
//! hemisphere — the exit energy per radial bin and per azimuthal cell of `crate::radial`, in
//! the units of `baker simulate`'s analog escapes (energy per unit incident power), so a model
//! is compared with the simulator like with like.
//!
//! Quadrature: composite 8-point Gauss–Legendre in `r` (in `ln r` for bins away from 0), in
//! `θs` over `[θ₀, θ₁]` (the mirror half `−θs` counted by a factor 2) and in `μo`; the periodic
//! trapezoid rule in `φo`. [`Resolution::doubled`] doubles every count: the difference between
//! the two is the integration's own error estimate.

use crate::radial;
use translucent::{Geometry, Options, Prepared, Vec3};

/// Panels (8 Gauss points each) per dimension, and trapezoid points in `φo`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Resolution {
    /// Panels in `r`.
    pub r: usize,
    /// Panels in `θs`.
    pub theta_s: usize,
    /// Panels in `μo`.
    pub mu: usize,
    /// Points in `φo`.
    pub phi: usize,
}

impl Resolution {
    /// The default of `baker profile`.
    pub const BASE: Self = Self {
        r: 1,
        theta_s: 1,
        mu: 1,
        phi: 16,
    };

    /// Every count doubled.
    pub fn doubled(&self) -> Self {
        Self {
            r: 2 * self.r,
            theta_s: 2 * self.theta_s,
            mu: 2 * self.mu,
            phi: 2 * self.phi,
        }
    }
}

/// Outer radius used for the open last bin and band (beyond it the kernel's profile is
/// negligible for every tabulated material).
pub const R_OUTER: f64 = 3.0e4;

fn panels(a: f64, b: f64, n: usize) -> Vec<(f64, f64)> {
    let h = (b - a) / n as f64;
    (0..n)
        .flat_map(|i| crate::quadrature::gauss_legendre_8(a + i as f64 * h, a + (i + 1) as f64 * h))
        .collect()
}

/// `(r, weight)` with `Σ w f(r) ≈ ∫ f(r) r dr` over `[lo, hi]`.
fn radial_nodes(lo: f64, hi: f64, n: usize) -> Vec<(f64, f64)> {
    let hi = hi.min(R_OUTER);
    if lo <= 0.0 {
        panels(0.0, hi, n)
            .into_iter()
            .map(|(r, w)| (r, w * r))
            .collect()
    } else {
        panels(lo.ln(), hi.ln(), n)
            .into_iter()
            .map(|(u, w)| {
                let r = u.exp();
                (r, w * r * r)
            })
            .collect()
    }
}

/// `[double, multiple]` energy leaving the region `r ∈ [r_lo, r_hi]`, `|θs| ∈ [th_lo, th_hi]`
/// (radians; both mirror halves), per unit incident power, for a material prepared with
/// `σt = 1` (channel 0).
#[allow(clippy::too_many_arguments)]
pub fn region(
    p: &Prepared<'_>,
    theta_i_deg: f64,
    opts: &Options,
    r_lo: f64,
    r_hi: f64,
    th_lo: f64,
    th_hi: f64,
    res: Resolution,
) -> [f64; 2] {
    let wi = crate::compare::incident(theta_i_deg);
    region_of(r_lo, r_hi, th_lo, th_hi, res, |xo, wo| {
        channel0(p, opts, wi, xo, wo)
    })
}

/// `[double, multiple]` of channel 0 for light entering at the origin along `wi` and leaving
/// at `xo` along `wo` (normal `+z`).
fn channel0(p: &Prepared<'_>, opts: &Options, wi: Vec3, xo: Vec3, wo: Vec3) -> [f64; 2] {
    let geo = Geometry {
        xi: Vec3::ZERO,
        wi,
        xo,
        wo,
        n: Vec3::Z,
    };
    let (d, m) = p.evaluate_channel(&geo, opts, 0);
    [d as f64, m as f64]
}

/// [`region`] for any model `f(xo, ωo) → [v₀, v₁]` (radiance per unit incident power, entry at
/// the origin, beam's horizontal component along `+x`, normal `+z`).
pub fn region_of<const N: usize>(
    r_lo: f64,
    r_hi: f64,
    th_lo: f64,
    th_hi: f64,
    res: Resolution,
    mut f: impl FnMut(Vec3, Vec3) -> [f64; N],
) -> [f64; N] {
    let rs = radial_nodes(r_lo, r_hi, res.r);
    let ths = panels(th_lo, th_hi, res.theta_s);
    let mus = panels(0.0, 1.0, res.mu);
    let dphi = std::f64::consts::TAU / res.phi as f64;
    let mut acc = [0.0f64; N];
    for &(r, wr) in &rs {
        for &(th, wt) in &ths {
            let xo = Vec3::new((r * th.cos()) as f32, (r * th.sin()) as f32, 0.0);
            let mut hemi = [0.0f64; N];
            for &(mu, wm) in &mus {
                let sin = (1.0 - mu * mu).max(0.0).sqrt();
                for k in 0..res.phi {
                    // θs nodes (Gauss) never lie in the plane of incidence, so no node is on
                    // the singular set of double scattering (NOTES §5).
                    let phi = k as f64 * dphi;
                    let wo = Vec3::new(
                        (sin * phi.cos()) as f32,
                        (sin * phi.sin()) as f32,
                        mu as f32,
                    );
                    let v = f(xo, wo);
                    for (h, x) in hemi.iter_mut().zip(v) {
                        *h += wm * mu * x;
                    }
                }
            }
            for (a, h) in acc.iter_mut().zip(hemi) {
                *a += 2.0 * wr * wt * h * dphi;
            }
        }
    }
    acc
}

/// `[double, multiple]` energy leaving the band `r ∈ [r_lo, r_hi]` (all `θs`) in the exit
/// directions `μo ∈ [mu_lo, mu_hi]`, `|ψ| ∈ [psi_lo, psi_hi]` (radians; `ψ` the azimuth of the
/// exit direction from the direction away from the entry point, both signs), per unit incident
/// power, for a material prepared with `σt = 1` (channel 0). Gauss–Legendre panels as in
/// [`region_of`]: `2 res.r` in `r`, `3 res.theta_s` over `θs ∈ [0, π]`, `res.mu` in `μo`, one
/// per sign of `ψ`.
#[allow(clippy::too_many_arguments)]
pub fn direction_region(
    p: &Prepared<'_>,
    theta_i_deg: f64,
    opts: &Options,
    (r_lo, r_hi): (f64, f64),
    (mu_lo, mu_hi): (f64, f64),
    (psi_lo, psi_hi): (f64, f64),
    res: Resolution,
) -> [f64; 2] {
    let wi = crate::compare::incident(theta_i_deg);
    let rs = radial_nodes(r_lo, r_hi, 2 * res.r);
    let ths = panels(0.0, std::f64::consts::PI, 3 * res.theta_s);
    let mus = panels(mu_lo, mu_hi, res.mu);
    let psis = panels(psi_lo, psi_hi, 1);
    let mut acc = [0.0f64; 2];
    for &(r, wr) in &rs {
        for &(th, wt) in &ths {
            let xo = Vec3::new((r * th.cos()) as f32, (r * th.sin()) as f32, 0.0);
            for &(mu, wm) in &mus {
                let sin = (1.0 - mu * mu).max(0.0).sqrt();
                for &(psi, wp) in &psis {
                    for phi in [th + psi, th - psi] {
                        let wo = Vec3::new(
                            (sin * phi.cos()) as f32,
                            (sin * phi.sin()) as f32,
                            mu as f32,
                        );
                        let v = channel0(p, opts, wi, xo, wo);
                        let w = 2.0 * wr * wt * wm * wp * mu;
                        acc[0] += w * v[0];
                        acc[1] += w * v[1];
                    }
                }
            }
        }
    }
    acc
}

/// The kernel's exit energy per exit-direction cell of `crate::radial` (60: radius band × `θo`
/// band × `ψ` sector), `[double, multiple]`, on `threads` threads.
pub fn kernel_directions(
    p: &Prepared<'_>,
    theta_i_deg: f64,
    opts: &Options,
    res: Resolution,
    threads: usize,
) -> Vec<[f64; 2]> {
    crate::parallel::map(
        radial::DIRECTION_CELLS,
        threads,
        |c| {
            let band = radial::band_edges(c / radial::DIRECTIONS);
            let (t0, t1, p0, p1) = radial::direction_edges(c % radial::DIRECTIONS);
            let mu = (t1.to_radians().cos().max(0.0), t0.to_radians().cos());
            direction_region(
                p,
                theta_i_deg,
                opts,
                band,
                mu,
                (p0.to_radians(), p1.to_radians()),
                res,
            )
        },
        |_, _| {},
    )
}

/// Per radial bin of `crate::radial` (49, the last to [`R_OUTER`]): `∫∫ f(r, μo) μo dωo dA`
/// for a radially symmetric model (the dipoles: `f` is `S(r, cos θo)` with the incidence fixed),
/// energy per unit incident power.
pub fn symmetric_profile(f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let mus = panels(0.0, 1.0, 2);
    (0..=radial::RADIAL_BINS)
        .map(|k| {
            let (lo, hi) = radial::radial_edges(k);
            radial_nodes(lo, hi, if hi.is_infinite() { 8 } else { 1 })
                .iter()
                .map(|&(r, wr)| {
                    let hemi: f64 = mus.iter().map(|&(mu, wm)| wm * mu * f(r, mu)).sum();
                    std::f64::consts::TAU * wr * hemi * std::f64::consts::TAU
                })
                .sum::<f64>()
        })
        .collect()
}

/// The kernel's exit energy per radial bin (49: the 48 of `crate::radial` and the one beyond
/// 1000 mfp, integrated to [`R_OUTER`]) and per azimuthal cell (30), `[double, multiple]`.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelProfile {
    /// Per radial bin.
    pub radial: Vec<[f64; 2]>,
    /// Per band × sector.
    pub azimuth: Vec<[f64; 2]>,
}

impl KernelProfile {
    /// Σ over the radial bins.
    pub fn total(&self) -> [f64; 2] {
        self.radial
            .iter()
            .fold([0.0; 2], |a, v| [a[0] + v[0], a[1] + v[1]])
    }
}

/// Radial bin `k` of `crate::radial` (`k = RADIAL_BINS`: the one beyond the last edge) as it
/// is integrated over the surface: its edges and its radial panels (`res.r`, eight times as
/// many for the unbounded bin).
pub fn radial_bin(k: usize, res: Resolution) -> (f64, f64, usize) {
    let (lo, hi) = radial::radial_edges(k);
    (lo, hi, if hi.is_infinite() { 8 * res.r } else { res.r })
}

/// Integrates the kernel over every radial bin of `crate::radial` and, with `azimuth`, every
/// azimuthal cell (else `azimuth` is empty), on `threads` threads.
pub fn kernel_profile(
    p: &Prepared<'_>,
    theta_i_deg: f64,
    opts: &Options,
    res: Resolution,
    azimuth: bool,
    threads: usize,
) -> KernelProfile {
    use std::f64::consts::PI;
    let sector = PI / radial::SECTORS as f64;
    // Work items: radial bins, then azimuthal cells (bands are wide: 4× the r panels).
    let items: Vec<(f64, f64, f64, f64, usize)> = (0..=radial::RADIAL_BINS)
        .map(|k| {
            let (lo, hi, n) = radial_bin(k, res);
            (lo, hi, 0.0, PI, n)
        })
        .chain((0..radial::AZIMUTH_CELLS).filter(|_| azimuth).map(|c| {
            let (lo, hi) = radial::band_edges(c / radial::SECTORS);
            let s = (c % radial::SECTORS) as f64 * sector;
            (lo, hi, s, s + sector, 4 * res.r)
        }))
        .collect();
    let mut all = crate::parallel::map(
        items.len(),
        threads,
        |i| {
            let (lo, hi, t0, t1, nr) = items[i];
            region(
                p,
                theta_i_deg,
                opts,
                lo,
                hi,
                t0,
                t1,
                Resolution { r: nr, ..res },
            )
        },
        |_, _| {},
    );
    let azimuth = all.split_off(radial::RADIAL_BINS + 1);
    KernelProfile {
        radial: all,
        azimuth,
    }
}

/// How far a model's exit-direction distribution of one order class is from the simulator's:
/// per radius band, half the sum over its 12 direction cells of `|model share − simulator
/// share|` (the total-variation distance of the two distributions of exit directions in the
/// band: 0 when they agree, 1 when they do not overlap), averaged over the bands with the
/// simulator's energy as weight. `model` and `sim` are per cell of `crate::radial`'s
/// exit-direction split (60, one class). Returns `(distance, noise)`, the noise the same
/// figure for the simulator's own standard errors (`Σ 0.8 σ / 2` per band: the mean absolute
/// deviation of a normal error), below which a distance measures the reference.
pub fn direction_distance(model: &[f64], sim: &[crate::sim::Estimate]) -> (f64, f64) {
    let d = radial::DIRECTIONS;
    let total: f64 = sim.iter().map(|e| e.value).sum();
    if total <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let (mut dist, mut noise) = (0.0, 0.0);
    for b in 0..radial::BAND_EDGES.len() {
        let cells = b * d..(b + 1) * d;
        let s_band: f64 = sim[cells.clone()].iter().map(|e| e.value).sum();
        let k_band: f64 = model[cells.clone()].iter().sum();
        if s_band <= 0.0 || k_band <= 0.0 {
            continue;
        }
        let tv: f64 = cells
            .clone()
            .map(|c| (model[c] / k_band - sim[c].value / s_band).abs())
            .sum::<f64>()
            / 2.0;
        let nv: f64 = cells.map(|c| 0.8 * sim[c].stderr / s_band).sum::<f64>() / 2.0;
        dist += s_band / total * tv;
        noise += s_band / total * nv;
    }
    (dist, noise)
}

/// The exit directions of orders ≥ 3 of the kernel's default profile model against the
/// simulator's (`sim`: a run whose third order class is "≥ 3", as `orders: 3` and
/// `Config::three_classes` give): `[distance with the exit tilt, without it, the reference's
/// noise figure]` ([`direction_distance`]; one sample, as the double term is not used).
pub fn exit_direction_distances(
    p: &Prepared<'_>,
    theta_i_deg: f64,
    sim: &crate::sim::AngleResult,
    threads: usize,
) -> [f64; 3] {
    let class3 = &sim.direction[2 * radial::DIRECTION_CELLS..3 * radial::DIRECTION_CELLS];
    let run = |exit_tilt| {
        let o = Options {
            samples: 1,
            exit_tilt,
            ..Default::default()
        };
        let k = kernel_directions(p, theta_i_deg, &o, Resolution::BASE, threads);
        let m: Vec<f64> = k.iter().map(|v| v[1]).collect();
        direction_distance(&m, class3)
    };
    let ((with, noise), (without, _)) = (run(true), run(false));
    [with, without, noise]
}

/// How far the kernel's orders ≥ 3 are from the simulator's over a set of cells, against the
/// energy issue's per-cell goals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deviation {
    /// Largest `|kernel / simulator − 1|` over the cells (0 without cells).
    pub worst: f64,
    /// The simulator's relative standard error in that cell.
    pub sigma: f64,
    /// Cells compared.
    pub cells: usize,
    /// Cells beyond `tolerance + 3σ` (σ each cell's own).
    pub over: usize,
}

impl Deviation {
    fn add(&mut self, rel: f64, sigma: f64, tolerance: f64) {
        self.cells += 1;
        if rel.abs() > self.worst {
            (self.worst, self.sigma) = (rel.abs(), sigma);
        }
        if rel.abs() > tolerance + 3.0 * sigma {
            self.over += 1;
        }
    }

    const NONE: Self = Self {
        worst: 0.0,
        sigma: 0.0,
        cells: 0,
        over: 0,
    };
}

/// The energy issue's radial goal: per radial bin holding ≥ 1 % of the simulator's R≥3, the
/// kernel's orders ≥ 3 against the simulator's analog escapes (`tolerance` 0.05 in the issue).
pub fn radial_deviation(
    k: &KernelProfile,
    s: &crate::sim::AngleResult,
    tolerance: f64,
) -> Deviation {
    let per = radial::RADIAL_BINS + 1;
    let truth = s.ge3[0].value;
    let mut d = Deviation::NONE;
    for (b, kernel) in k.radial.iter().enumerate().take(per) {
        let e = s.profile[2 * per + b];
        if e.value >= 0.01 * truth && e.value > 0.0 {
            d.add(kernel[1] / e.value - 1.0, e.stderr / e.value, tolerance);
        }
    }
    d
}

/// The energy issue's azimuthal goal: in every radius band holding ≥ 5 % of the simulator's
/// R≥3, each θs sector's share of the band's orders-≥3 energy, kernel against simulator
/// (relative; `tolerance` 0.05 in the issue; σ the sector's relative standard error).
pub fn sector_share_deviation(
    k: &KernelProfile,
    s: &crate::sim::AngleResult,
    tolerance: f64,
) -> Deviation {
    let cells = radial::AZIMUTH_CELLS;
    let truth = s.ge3[0].value;
    let mut d = Deviation::NONE;
    if k.azimuth.len() < cells {
        return d;
    }
    for band in 0..radial::BAND_EDGES.len() {
        let range = band * radial::SECTORS..(band + 1) * radial::SECTORS;
        let sim_band: f64 = range.clone().map(|j| s.azimuth[2 * cells + j].value).sum();
        let ker_band: f64 = range.clone().map(|j| k.azimuth[j][1]).sum();
        if sim_band < 0.05 * truth || sim_band <= 0.0 || ker_band <= 0.0 {
            continue;
        }
        for j in range {
            let e = s.azimuth[2 * cells + j];
            if e.value <= 0.0 {
                continue;
            }
            let (ss, ks) = (e.value / sim_band, k.azimuth[j][1] / ker_band);
            d.add(ks / ss - 1.0, e.stderr / e.value, tolerance);
        }
    }
    d
}

/// Radii bounding the pieces of [`double_against_exact`]'s surface (mean free paths).
pub const EXACT_BINS: [f64; 8] = [0.0, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0, R_OUTER];

/// Double scattering's energy leaving the whole surface into the whole hemisphere, per unit
/// incident power (`σt = 1`, channel 0): the kernel's with each of `opts` and `crate::exact`'s
/// (direct and internally reflected flights, at `tol`), all on the same nodes — [`region_of`]
/// over the pieces `EXACT_BINS` × two halves of `|θs|` with [`Resolution::BASE`] but 8 points in
/// `φo` (57 344 exits). The nodes are the same, so a ratio is the kernel's pointwise error
/// weighted by where the energy leaves, without the simulator's noise and with most of the
/// integration's own error (the log singularity's, ~2 % of either total at this resolution)
/// common to both. Returns `([kernel per option], exact)` (at most 7 options); `threads`
/// workers over the 14 pieces, `progress(done, 14)` after each.
pub fn double_against_exact<const K: usize>(
    m: &crate::reference64::Channel64,
    theta_i_deg: f64,
    opts: &[Options; K],
    tol: crate::exact::Tolerance,
    threads: usize,
    progress: impl FnMut(usize, usize),
) -> ([f64; K], f64) {
    use std::f64::consts::PI;
    const { assert!(K <= 7, "at most 7 kernel options") };
    let p = crate::compare::grey_unit(m.albedo, m.g, m.eta);
    let wi = crate::compare::incident(theta_i_deg);
    let res = Resolution {
        phi: 8,
        ..Resolution::BASE
    };
    let pieces: Vec<(f64, f64, f64, f64)> = EXACT_BINS
        .windows(2)
        .flat_map(|w| [(w[0], w[1], 0.0, 0.5 * PI), (w[0], w[1], 0.5 * PI, PI)])
        .collect();
    let parts = crate::parallel::map(
        pieces.len(),
        threads,
        |i| {
            let (lo, hi, t0, t1) = pieces[i];
            // K kernels, then the exact value.
            let v: [f64; 8] = region_of(lo, hi, t0, t1, res, |xo, wo| {
                let mut out = [0.0; 8];
                for (o, opt) in out.iter_mut().zip(opts) {
                    *o = channel0(&p, opt, wi, xo, wo)[0];
                }
                let geo = crate::reference64::Geometry64 {
                    xi: glam::DVec3::ZERO,
                    wi: wi.as_dvec3(),
                    xo: xo.as_dvec3(),
                    wo: wo.as_dvec3(),
                    n: glam::DVec3::Z,
                };
                out[7] = crate::exact::double(m, &geo, tol).total();
                out
            });
            v
        },
        progress,
    );
    let mut kernel = [0.0; K];
    let mut exact = 0.0;
    for v in &parts {
        for (k, x) in kernel.iter_mut().zip(v) {
            *k += x;
        }
        exact += v[7];
    }
    (kernel, exact)
}
