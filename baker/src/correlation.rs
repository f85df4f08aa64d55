//! Per-bin statistics between double scattering `x = L₂` and multiple scattering `y`, from one
//! simulated incidence angle: which bins count, the weighted correlation, the affine fit, the
//! paper's C¹ extension `f(x; a, b, p)` fitted, its error, and the uncertainty of `r`.
//!
//! - `y` is either orders ≥ 2 (`L₂ + L≥3`) or orders ≥ 3 (`L≥3`); both are reported.
//! - A bin counts when both `x` and `y` exceed 3 of their standard errors: below that the bin
//!   is noise, and noise in `x` only attenuates `r` and flattens the fit.
//! - Weights: *equal* (each counted bin 1, as the paper's scatter plot) and *energy* (a bin's
//!   energy `m·y`, with `m` the surface area its detector stands for times the projected solid
//!   angle of its direction bucket: a bin counts by the light it carries).
//! - `f` is fitted by minimising the energy-weighted squared *relative* error
//!   `Σ m y ((f(x) − y)/y)²`; its error is reported as the energy-weighted mean relative error
//!   `Σ m |f(x) − y| / Σ m y`, beside the same figure for pure noise (`√(2/π) Σ m σ_y / Σ m y`)
//!   so a reader can tell a model error from the Monte Carlo floor.
//! - The uncertainty of `r` is a parametric bootstrap: every bin is redrawn from a normal
//!   distribution with its own mean and standard error (errors of `x` and `y` taken as
//!   independent), 30 times, fixed seed; the spread of `r` is reported.

use crate::sim::AngleResult;
use crate::sim::grid::Grid;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use translucent::Extrapolation;

/// One bin's values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bin {
    /// `L₂`, 1/(mfp²·sr) per unit incident power.
    pub x: f64,
    /// Its standard error.
    pub sx: f64,
    /// `L≥3`.
    pub y3: f64,
    /// Its standard error.
    pub sy3: f64,
    /// Area (mfp²) times projected solid angle (sr) the bin stands for.
    pub measure: f64,
    /// Detector distance `r`.
    pub r: f64,
}

/// Which multiple scattering `y` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Multiple {
    /// Orders ≥ 2: `L₂ + L≥3`.
    Ge2,
    /// Orders ≥ 3.
    Ge3,
}

impl Multiple {
    /// `ge2` or `ge3`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Ge2 => "ge2",
            Self::Ge3 => "ge3",
        }
    }
}

/// Area weight of detector `(ir, is)`: the annulus cell between the midpoints of neighbouring
/// `r`, times the `θs` cell between neighbouring midpoints (one half-plane; the mirror doubles
/// every weight alike).
fn detector_area(grid: &Grid, ir: usize, is: usize) -> f64 {
    let r = &grid.r;
    let lo = if ir == 0 {
        0.0
    } else {
        0.5 * (r[ir - 1] + r[ir])
    };
    let hi = if ir + 1 < r.len() {
        0.5 * (r[ir] + r[ir + 1])
    } else if ir > 0 {
        r[ir] + 0.5 * (r[ir] - r[ir - 1])
    } else {
        2.0 * r[ir]
    };
    let t = &grid.theta_s_deg;
    let tlo = if is == 0 {
        t[0]
    } else {
        0.5 * (t[is - 1] + t[is])
    };
    let thi = if is + 1 < t.len() {
        0.5 * (t[is] + t[is + 1])
    } else {
        t[is]
    };
    0.5 * (hi * hi - lo * lo) * (thi - tlo).to_radians()
}

/// The bins of one angle of a run with order classes `1, 2, 3+`.
pub fn bins(grid: &Grid, a: &AngleResult) -> Vec<Bin> {
    let n = grid.bins();
    let mut out = Vec::with_capacity(n);
    for ir in 0..grid.r.len() {
        for is in 0..grid.theta_s_deg.len() {
            let area = detector_area(grid, ir, is);
            for it in 0..grid.theta_o_bins {
                let omega = grid.projected_solid_angle(it);
                for ip in 0..grid.phi_o_bins {
                    let k = grid.index(ir, is, it, ip);
                    out.push(Bin {
                        x: a.bssrdf[n + k],
                        sx: a.bssrdf_stderr[n + k],
                        y3: a.bssrdf[2 * n + k],
                        sy3: a.bssrdf_stderr[2 * n + k],
                        measure: area * omega,
                        r: grid.r[ir],
                    });
                }
            }
        }
    }
    out
}

/// A counted bin: `(x, y, σx, σy, m)`.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    /// Double scattering.
    pub x: f64,
    /// Multiple scattering.
    pub y: f64,
    /// Standard error of `x`.
    pub sx: f64,
    /// Standard error of `y`.
    pub sy: f64,
    /// Measure `m`.
    pub m: f64,
}

impl Bin {
    /// `(y, σy)` for the chosen multiple scattering.
    pub fn y(&self, which: Multiple) -> (f64, f64) {
        match which {
            Multiple::Ge3 => (self.y3, self.sy3),
            // The two orders come from the same photons; their covariance is ignored here.
            Multiple::Ge2 => (self.x + self.y3, self.sx.hypot(self.sy3)),
        }
    }
}

/// The bins that count (both above 3 standard errors), as points.
pub fn points(bins: &[Bin], which: Multiple) -> Vec<Point> {
    bins.iter()
        .filter_map(|b| {
            let (y, sy) = b.y(which);
            (b.x > 3.0 * b.sx && y > 3.0 * sy && b.x > 0.0).then_some(Point {
                x: b.x,
                y,
                sx: b.sx,
                sy,
                m: b.measure,
            })
        })
        .collect()
}

/// Weighted means and central second moments of `(x, y, w)`: `(x̄, ȳ, Sxx, Syy, Sxy)`
/// (sums, not divided by the weight); `None` for zero total weight.
fn moments(xy: impl Iterator<Item = (f64, f64, f64)> + Clone) -> Option<(f64, f64, f64, f64, f64)> {
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (x, y, w) in xy.clone() {
        sw += w;
        sx += w * x;
        sy += w * y;
    }
    if sw <= 0.0 {
        return None;
    }
    let (mx, my) = (sx / sw, sy / sw);
    let (mut cxx, mut cyy, mut cxy) = (0.0, 0.0, 0.0);
    for (x, y, w) in xy {
        cxx += w * (x - mx) * (x - mx);
        cyy += w * (y - my) * (y - my);
        cxy += w * (x - mx) * (y - my);
    }
    Some((mx, my, cxx, cyy, cxy))
}

/// Weighted Pearson correlation of `(x, y)` (NaN for zero total weight).
pub fn pearson(xy: impl Iterator<Item = (f64, f64, f64)> + Clone) -> f64 {
    moments(xy).map_or(f64::NAN, |(_, _, cxx, cyy, cxy)| cxy / (cxx * cyy).sqrt())
}

/// Weighted least squares `y = a x + b` (NaN for zero total weight).
pub fn affine_fit(xy: impl Iterator<Item = (f64, f64, f64)> + Clone) -> (f64, f64) {
    moments(xy).map_or((f64::NAN, f64::NAN), |(mx, my, cxx, _, cxy)| {
        let a = cxy / cxx;
        (a, my - a * mx)
    })
}

/// The paper's `f` in f64 (the kernel's [`Extrapolation`] is f32; the fit needs smooth f64).
pub fn f64_extrapolate(x: f64, a: f64, b: f64, p: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let x0 = p * b / (a * (1.0 - p));
    if x > x0 {
        a * x + b
    } else {
        b / (1.0 - p) * (x / x0).powf(p)
    }
}

/// Minimises `f` over `R³` by Nelder–Mead from `start` with initial steps `step`.
pub fn nelder_mead(f: impl Fn([f64; 3]) -> f64, start: [f64; 3], step: [f64; 3]) -> [f64; 3] {
    let mut s: Vec<([f64; 3], f64)> = (0..4)
        .map(|k| {
            let mut v = start;
            if k > 0 {
                v[k - 1] += step[k - 1];
            }
            (v, f(v))
        })
        .collect();
    for _ in 0..600 {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (s[3].1 - s[0].1).abs() <= 1e-12 * s[0].1.abs().max(1e-300) {
            break;
        }
        let mut c = [0.0; 3];
        for v in &s[..3] {
            for (ck, vk) in c.iter_mut().zip(v.0) {
                *ck += vk / 3.0;
            }
        }
        let at = |t: f64| {
            let mut v = [0.0; 3];
            for k in 0..3 {
                v[k] = c[k] + t * (s[3].0[k] - c[k]);
            }
            v
        };
        let r = at(-1.0);
        let fr = f(r);
        if fr < s[0].1 {
            let e = at(-2.0);
            let fe = f(e);
            s[3] = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < s[2].1 {
            s[3] = (r, fr);
        } else {
            let k = at(0.5);
            let fk = f(k);
            if fk < s[3].1 {
                s[3] = (k, fk);
            } else {
                let best = s[0].0;
                for v in s.iter_mut().skip(1) {
                    for (vk, bk) in v.0.iter_mut().zip(best) {
                        *vk = bk + 0.5 * (*vk - bk);
                    }
                    v.1 = f(v.0);
                }
            }
        }
    }
    s.sort_by(|a, b| a.1.total_cmp(&b.1));
    s[0].0
}

/// Fits `(a, b, p)` of `f` by the energy-weighted relative least squares of the module docs.
/// Parameters are searched as `(ln a, ln b, logit p)`, so the fit is always in the paper's
/// domain `a, b > 0`, `0 < p < 1`, and bounded (`a ≤ 1e4`, `b ≤ 1e4`).
pub fn fit_f(pts: &[Point]) -> (f64, f64, f64) {
    let energy = |p: &Point| p.m * p.y;
    let (a0, b0) = affine_fit(pts.iter().map(|p| (p.x, p.y, energy(p))));
    let mean_y = pts.iter().map(|p| p.y * energy(p)).sum::<f64>()
        / pts.iter().map(energy).sum::<f64>().max(1e-300);
    let a0 = if a0 > 0.0 { a0 } else { 1.0 };
    let b0 = if b0 > 0.0 {
        b0
    } else {
        1e-3 * mean_y.max(1e-12)
    };
    let cost = |v: [f64; 3]| {
        // Bounded search: a ∈ [1e−6, 1e4], b ∈ [1e−12, 1e4] (radiances of a unit beam are far
        // inside), so a flat cost can never drift to an overflowing coefficient.
        if !(-13.8..=9.2).contains(&v[0]) || !(-27.6..=9.2).contains(&v[1]) || !v[2].is_finite() {
            return f64::INFINITY;
        }
        let (a, b, p) = (v[0].exp(), v[1].exp(), 1.0 / (1.0 + (-v[2]).exp()));
        pts.iter()
            .map(|q| {
                let e = f64_extrapolate(q.x, a, b, p) / q.y - 1.0;
                energy(q) * e * e
            })
            .sum::<f64>()
    };
    let v = nelder_mead(cost, [a0.ln(), b0.ln(), 0.0], [0.2, 0.5, 1.0]);
    let v = nelder_mead(cost, v, [0.05, 0.2, 0.3]);
    (v[0].exp(), v[1].exp(), 1.0 / (1.0 + (-v[2]).exp()))
}

/// The energy-weighted error pure Monte Carlo noise would give: `√(2/π) Σ m σ_y / Σ m y`
/// (the mean absolute value of a normal error is `√(2/π) σ`).
pub fn noise_floor(pts: &[Point]) -> f64 {
    let den: f64 = pts.iter().map(|p| p.m * p.y).sum();
    (2.0 / std::f64::consts::PI).sqrt() * pts.iter().map(|p| p.m * p.sy).sum::<f64>() / den
}

/// Energy-weighted mean relative error of a prediction: `Σ m |pred(x) − y| / Σ m y`.
pub fn energy_rel_error(pts: &[Point], pred: impl Fn(f64) -> f64) -> f64 {
    let num: f64 = pts.iter().map(|p| p.m * (pred(p.x) - p.y).abs()).sum();
    let den: f64 = pts.iter().map(|p| p.m * p.y).sum();
    num / den
}

/// Everything reported for one angle and one choice of `y`.
#[derive(Clone, Copy, Debug)]
pub struct Analysis {
    /// Bins in the grid.
    pub bins: usize,
    /// Bins that count.
    pub used: usize,
    /// Share of the grid's energy `Σ m y` (all bins with `y > 0`) in the counted bins.
    pub energy_share: f64,
    /// Equal-weight `r` and its bootstrap spread.
    pub r_equal: (f64, f64),
    /// Energy-weighted `r` and its bootstrap spread.
    pub r_energy: (f64, f64),
    /// Affine fit, equal weights.
    pub affine_equal: (f64, f64),
    /// Affine fit, energy weights.
    pub affine_energy: (f64, f64),
    /// `(a, b, p)` of `f`.
    pub f: (f64, f64, f64),
    /// Energy-weighted mean relative error of `f` (f64) over the counted bins.
    pub f_error: f64,
    /// The same for the kernel's f32 `extrapolate` with these coefficients.
    pub f_error_kernel: f64,
    /// The same for the energy-weighted affine fit (clamped at 0).
    pub affine_error: f64,
    /// The error pure Monte Carlo noise would give.
    pub noise_floor: f64,
}

fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u =
        |r: &mut Xoshiro256PlusPlus| ((r.next_u64() >> 11) as f64 + 0.5) / 9_007_199_254_740_992.0;
    let (a, b) = (u(rng), u(rng));
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

/// Analyses one angle's bins for one `y`.
pub fn analyse(bins: &[Bin], which: Multiple, seed: u64) -> Analysis {
    let pts = points(bins, which);
    let total_energy: f64 = bins.iter().map(|b| b.measure * b.y(which).0.max(0.0)).sum();
    let used_energy: f64 = pts.iter().map(|p| p.m * p.y).sum();
    let eq = |p: &Point| (p.x, p.y, 1.0);
    let en = |p: &Point| (p.x, p.y, p.m * p.y);
    let r_eq = pearson(pts.iter().map(eq));
    let r_en = pearson(pts.iter().map(en));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let (mut s_eq, mut s_en) = (Vec::new(), Vec::new());
    for _ in 0..30 {
        let redrawn: Vec<Point> = pts
            .iter()
            .map(|p| Point {
                x: p.x + p.sx * normal(&mut rng),
                y: p.y + p.sy * normal(&mut rng),
                ..*p
            })
            .collect();
        s_eq.push(pearson(redrawn.iter().map(eq)));
        // Energy weights stay those of the observed bins: the weighting is part of the
        // estimator, not of the noise.
        s_en.push(pearson(
            redrawn.iter().zip(&pts).map(|(q, p)| (q.x, q.y, p.m * p.y)),
        ));
    }
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let (a, b, p) = if pts.len() >= 3 {
        fit_f(&pts)
    } else {
        (f64::NAN, f64::NAN, f64::NAN)
    };
    let affine_energy = affine_fit(pts.iter().map(en));
    let k = Extrapolation::new(a as f32, b as f32, p as f32);
    Analysis {
        bins: bins.len(),
        used: pts.len(),
        energy_share: used_energy / total_energy,
        r_equal: (r_eq, sd(&s_eq)),
        r_energy: (r_en, sd(&s_en)),
        affine_equal: affine_fit(pts.iter().map(eq)),
        affine_energy,
        f: (a, b, p),
        f_error: energy_rel_error(&pts, |x| f64_extrapolate(x, a, b, p)),
        f_error_kernel: energy_rel_error(&pts, |x| k.eval(x as f32) as f64),
        affine_error: energy_rel_error(&pts, |x| (affine_energy.0 * x + affine_energy.1).max(0.0)),
        noise_floor: noise_floor(&pts),
    }
}
