//! The kernel's double scattering against the exact reference ([`crate::exact`]) at seeded
//! random geometries (`baker double-accuracy`): per point the ratio kernel / exact, summarised by
//! class of `g` and of `η`, for several kernel options side by side.
//!
//! The geometries are off the singular set: the refracted outgoing ray misses the refracted
//! incident ray by at least [`MIN_MISS`] mean free paths (on the set the value is infinite; near
//! it, it is dominated by a logarithm that no tabulated model resolves).

use crate::exact::{self, Double, Tolerance};
use crate::optics64 as o;
use crate::reference64::{Channel64, Geometry64};
use glam::DVec3;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use translucent::{DoubleModel, Geometry, Options, Prepared, Vec3};

/// Smallest distance (mean free paths) between the refracted incident and outgoing rays.
pub const MIN_MISS: f64 = 0.02;

/// One material and geometry, in the conventions of `baker simulate` (`σt = 1`, beam's
/// horizontal component along `+x`, angles in degrees, `θs` and `φo` from `+x`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    /// Single-scattering albedo.
    pub albedo: f64,
    /// HG mean cosine.
    pub g: f64,
    /// Relative index.
    pub eta: f64,
    /// Incidence angle.
    pub theta_i: f64,
    /// Exit distance, mean free paths.
    pub r: f64,
    /// Exit azimuth.
    pub theta_s: f64,
    /// Outgoing angle.
    pub theta_o: f64,
    /// Outgoing azimuth.
    pub phi_o: f64,
}

impl Case {
    /// The f64 geometry (entry at the origin, normal `+z`).
    pub fn geometry(&self) -> Geometry64 {
        let (ti, ts, to, po) = (
            self.theta_i.to_radians(),
            self.theta_s.to_radians(),
            self.theta_o.to_radians(),
            self.phi_o.to_radians(),
        );
        Geometry64 {
            xi: DVec3::ZERO,
            wi: DVec3::new(ti.sin(), 0.0, -ti.cos()),
            xo: DVec3::new(self.r * ts.cos(), self.r * ts.sin(), 0.0),
            wo: DVec3::new(to.sin() * po.cos(), to.sin() * po.sin(), to.cos()),
            n: DVec3::Z,
        }
    }

    /// The channel (`σt = 1`).
    pub fn channel(&self) -> Channel64 {
        Channel64 {
            sigma_t: 1.0,
            albedo: self.albedo,
            g: self.g,
            eta: self.eta,
        }
    }

    /// Distance between the refracted incident ray (from the entry point) and the refracted
    /// outgoing ray (from the exit point into the medium), both half-lines.
    pub fn miss(&self) -> f64 {
        let geo = self.geometry();
        let (Some(a), Some(down)) = (
            o::refract(geo.wi, geo.n, self.eta),
            o::refract(-geo.wo, geo.n, self.eta),
        ) else {
            return f64::INFINITY;
        };
        let (a, down) = (a.normalize(), down.normalize());
        // Closest points of the two half-lines t·a and d + s·down, t, s ≥ 0 (a dense search:
        // the distance is convex in (t, s), and this runs once per case).
        let d = geo.xo;
        let dist = |s: f64| {
            let p = d + down * s;
            let t = p.dot(a).max(0.0);
            (p - a * t).length()
        };
        let (mut lo, mut hi) = (0.0f64, 100.0f64);
        for _ in 0..200 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if dist(m1) < dist(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        dist(0.5 * (lo + hi))
    }
}

/// `n` cases from `seed`: `g ∈ [−0.5, 0.95]` (an eighth at exactly 0), `α ∈ [0.3, 0.999]`, `η ∈ [1, 1.5]` (a quarter at
/// exactly 1), `θi, θo ∈ [0°, 80°]` (uniform in the cosine), `r ∈ [0.05, 10]` log-uniform, `θs`
/// and `φo` uniform; cases closer than [`MIN_MISS`] to the singular set are drawn again.
pub fn cases(n: usize, seed: u64) -> Vec<Case> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut u = move || ((rng.next_u64() >> 11) as f64 + 0.5) / 9_007_199_254_740_992.0;
    let c80 = 80f64.to_radians().cos();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let mut angle = || (1.0 - u() * (1.0 - c80)).acos().to_degrees();
        let (theta_i, theta_o) = (angle(), angle());
        let eta_u = u();
        let (albedo, g_u) = (0.3 + 0.699 * u(), u());
        let c = Case {
            albedo,
            // An eighth isotropic: common in practice, and the table's lobe is zero there.
            g: if g_u < 0.125 {
                0.0
            } else {
                -0.5 + 1.45 * (g_u - 0.125) / 0.875
            },
            eta: if eta_u < 0.25 {
                1.0
            } else {
                1.0 + 0.5 * (eta_u - 0.25) / 0.75
            },
            theta_i,
            r: 0.05 * (200f64).powf(u()),
            theta_s: 180.0 * u(),
            theta_o,
            phi_o: 360.0 * u(),
        };
        if c.miss() >= MIN_MISS {
            out.push(c);
        }
    }
    out
}

/// The `cases.csv` column of each kernel variant of [`variants`], in its order.
pub const COLUMNS: [&str; 6] = [
    "kernel",
    "kernel_16",
    "kernel_table",
    "kernel_paper",
    "kernel_table_256",
    "kernel_paper_256",
];

/// How many kernel variants [`variants`] lists.
pub const VARIANTS: usize = COLUMNS.len();

/// The kernel variants compared: label and options (double scattering only).
pub fn variants() -> Vec<(&'static str, Options)> {
    let base = Options {
        multiple: false,
        ..Options::default()
    };
    let table = Options {
        double_model: DoubleModel::Table,
        ..base
    };
    let paper = Options {
        multiple: false,
        ..Options::paper()
    };
    vec![
        ("kernel (default: quadrature model, 8 samples)", base),
        (
            "kernel (default, 16 samples)",
            Options {
                samples: 16,
                ..base
            },
        ),
        ("kernel, table model (image source, 8 samples)", table),
        (
            "kernel, paper's model (table, no image source, 8 samples)",
            paper,
        ),
        (
            "kernel, table model (256 samples)",
            Options {
                samples: 256,
                ..table
            },
        ),
        (
            "kernel, paper's model (256 samples)",
            Options {
                samples: 256,
                ..paper
            },
        ),
    ]
}

/// One measured case.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// The case.
    pub case: Case,
    /// The exact value.
    pub exact: Double,
    /// The kernel's double scattering per variant of [`variants`] (up to [`VARIANTS`]).
    pub kernel: [f64; VARIANTS],
}

/// Measures every case (exact at [`Tolerance::FINE`], the kernel on the default tables) on
/// `threads` threads; rows in the order of `cases`.
pub fn measure(cases: &[Case], threads: usize, progress: impl FnMut(usize, usize)) -> Vec<Row> {
    let variants = variants();
    crate::parallel::map(
        cases.len(),
        threads,
        |i| {
            let c = &cases[i];
            let p = prepared(c);
            let geo = kernel_geometry(c);
            let mut kernel = [0.0; VARIANTS];
            for (k, (_, opts)) in kernel.iter_mut().zip(&variants) {
                *k = p.evaluate_channel(&geo, opts, 0).0.into();
            }
            Row {
                case: *c,
                exact: exact::double(&c.channel(), &c.geometry(), Tolerance::FINE),
                kernel,
            }
        },
        progress,
    )
}

/// The kernel prepared for a case on the default tables.
pub fn prepared(c: &Case) -> Prepared<'static> {
    crate::compare::grey_unit(c.albedo, c.g, c.eta)
}

/// The kernel's geometry for a case.
pub fn kernel_geometry(c: &Case) -> Geometry {
    let g = c.geometry();
    let f = |v: DVec3| Vec3::new(v.x as f32, v.y as f32, v.z as f32);
    Geometry {
        xi: f(g.xi),
        wi: f(g.wi),
        xo: f(g.xo),
        wo: f(g.wo),
        n: Vec3::Z,
    }
}

/// The `g` where the kernel's inner rule below 16 samples gives its forward peaks five nodes
/// instead of three (the kernel's `nested::inner_counts`), so that its value steps there.
pub const RULE_STEP_G: f32 = 0.7;

/// Per case (its albedo, η and geometry, `g` replaced) the default kernel's double scattering
/// with `g` = [`RULE_STEP_G`] over the same just below it (the next `f32` down): the step of
/// the value where the inner rule changes (the phase function itself changes by ~1e−7 there).
pub fn rule_step(cases: &[Case]) -> Vec<f64> {
    let opts = variants()[0].1;
    let below = f32::from_bits(RULE_STEP_G.to_bits() - 1);
    cases
        .iter()
        .map(|c| {
            let at = |g: f32| {
                let p = prepared(&Case { g: g.into(), ..*c });
                f64::from(p.evaluate_channel(&kernel_geometry(c), &opts, 0).0)
            };
            at(RULE_STEP_G) / at(below)
        })
        .collect()
}

/// Median and worst of `|ratio − 1|`, and the median ratio, over `ratios` (empty: NaNs).
pub fn spread(ratios: &[f64]) -> (f64, f64, f64) {
    if ratios.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mut dev: Vec<f64> = ratios.iter().map(|r| (r - 1.0).abs()).collect();
    dev.sort_by(f64::total_cmp);
    let mut r = ratios.to_vec();
    r.sort_by(f64::total_cmp);
    (dev[dev.len() / 2], dev[dev.len() - 1], r[r.len() / 2])
}

/// A class of cases: label and membership.
pub type Class = (&'static str, fn(&Case) -> bool);

/// The classes the summaries split by.
pub fn classes() -> [Class; 7] {
    [
        ("all", |_| true),
        ("g = 0", |c| c.g == 0.0),
        ("g < 0.3", |c| c.g < 0.3),
        ("0.3 ≤ g < 0.7", |c| (0.3..0.7).contains(&c.g)),
        ("g ≥ 0.7", |c| c.g >= 0.7),
        ("η = 1", |c| c.eta == 1.0),
        ("η > 1", |c| c.eta > 1.0),
    ]
}

const TABLE_HEAD: &str = "| model | against | class | n | median \\|err\\| | worst \\|err\\| | median ratio |\n|---|---|---|---|---|---|---|\n";

/// One line per class of `ratio(row)` (rows where it is `None` are left out).
fn class_lines(
    out: &mut String,
    label: &str,
    against: &str,
    rows: &[Row],
    ratio: impl Fn(usize, &Row) -> f64,
) {
    use std::fmt::Write as _;
    for (class, keep) in classes() {
        let ratios: Vec<f64> = rows
            .iter()
            .enumerate()
            .filter(|(_, r)| keep(&r.case))
            .map(|(i, r)| ratio(i, r))
            .collect();
        let (med, worst, median_ratio) = spread(&ratios);
        let _ = writeln!(
            out,
            "| {label} | {against} | {class} | {} | {:.1} % | {:.1} % | {median_ratio:.3} |",
            ratios.len(),
            100.0 * med,
            100.0 * worst
        );
    }
}

/// The markdown summary: per variant and class, median and worst relative error, median ratio;
/// the paper's model also against the exact direct flights alone (what it describes).
pub fn summary(rows: &[Row]) -> String {
    let mut out = format!(
        "{} geometries; exact: baker::exact (Tolerance::FINE), internal reflection included.\n\n{TABLE_HEAD}",
        rows.len()
    );
    for (k, (label, opts)) in variants().iter().enumerate() {
        class_lines(&mut out, label, "exact", rows, |_, r| {
            r.kernel[k] / r.exact.total()
        });
        if !opts.image_source {
            class_lines(
                &mut out,
                label,
                "exact, direct flights only",
                rows,
                |_, r| r.kernel[k] / r.exact.direct,
            );
        }
    }
    out
}

/// The table-free `K`-arc model ([`crate::lobes`], image source on) at every case, per `K` of
/// `ks`, on `threads` threads.
pub fn lobe_values(cases: &[Case], ks: &[usize], threads: usize) -> Vec<Vec<f64>> {
    let n = cases.len();
    let flat = crate::parallel::map(
        ks.len() * n,
        threads,
        |w| crate::lobes::double(&cases[w % n], ks[w / n], true),
        |_, _| {},
    );
    if n == 0 {
        return vec![Vec::new(); ks.len()];
    }
    flat.chunks(n).map(<[f64]>::to_vec).collect()
}

/// The summary lines of [`lobe_values`] against the exact values.
pub fn lobe_summary(rows: &[Row], ks: &[usize], values: &[Vec<f64>]) -> String {
    let mut out = format!(
        "\nThe table-free K-arc model (`baker::lobes`, f64, image source with each arc's own Fresnel angle; K = 1 is the kernel's model without its table):\n\n{TABLE_HEAD}"
    );
    for (k, v) in ks.iter().zip(values) {
        class_lines(
            &mut out,
            &format!("{k} arc(s), table-free"),
            "exact",
            rows,
            |i, r| v[i] / r.exact.total(),
        );
    }
    out
}
