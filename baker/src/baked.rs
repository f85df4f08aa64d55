//! `baker baked-accuracy`: materials baked into `translucent::baked` tables, measured against
//! the evaluation they were baked from, the exact double scattering and the simulator.

use crate::double_accuracy::{Case, kernel_geometry};
use crate::energy::{self, Resolution};
use crate::radial;
use translucent::baked::{self, Baked, Grid};
use translucent::{Geometry, Options, Prepared, Vec3};

/// Angle nodes per job of [`bake`].
const NODES_PER_JOB: usize = 8;

/// The whole table of `p` with `opts` on `grid` on `threads` threads: the nodes
/// (`translucent::baked::bake`) and the cells' centres (`baked::bake_centres`) in jobs of
/// [`NODES_PER_JOB`] angle nodes or cells, then `baked::fit`; `progress(done, total)` after
/// each job. The same values for any thread count.
pub fn bake(
    p: &Prepared<'_>,
    opts: &Options,
    grid: Grid,
    r_max: f32,
    threads: usize,
    progress: impl FnMut(usize, usize),
) -> Vec<u16> {
    let (angle_nodes, angle_cells) = (grid.angle_nodes(), grid.angle_cells());
    let node_jobs = angle_nodes.div_ceil(NODES_PER_JOB);
    let centre_jobs = angle_cells.div_ceil(NODES_PER_JOB);
    let parts = crate::parallel::map(
        node_jobs + centre_jobs,
        threads,
        |j| {
            if j < node_jobs {
                let first = j * NODES_PER_JOB;
                let nodes = NODES_PER_JOB.min(angle_nodes - first);
                let mut out = vec![0u16; nodes * grid.node_len()];
                baked::bake(p, opts, grid, r_max, first, &mut out);
                out
            } else {
                let first = (j - node_jobs) * NODES_PER_JOB;
                let cells = NODES_PER_JOB.min(angle_cells - first);
                let mut out = vec![0u16; cells * grid.centre_node_len()];
                baked::bake_centres(p, opts, grid, r_max, first, &mut out);
                out
            }
        },
        progress,
    );
    let (nodes, centres) = parts.split_at(node_jobs);
    let mut all: Vec<u16> = nodes.concat();
    let centres: Vec<u16> = centres.concat();
    let mut scratch = vec![0.0f32; grid.fit_scratch_len()];
    baked::fit(&mut all, &centres, &mut scratch).expect("a whole table and its centres");
    all
}

/// Pointwise agreement of a model with a reference over cases: median and worst `|m/r − 1|`
/// over the cases where the reference is at least `1e−3` of its largest value, the
/// reference-weighted mean `Σ|m − r| / Σ r` over all, and the count compared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agreement {
    /// Median `|m/r − 1|`.
    pub median: f64,
    /// Worst `|m/r − 1|`.
    pub worst: f64,
    /// `Σ|m − r| / Σ r`.
    pub weighted: f64,
    /// Cases in the median and worst.
    pub counted: usize,
}

/// [`Agreement`] of `pairs` `(model, reference)`.
pub fn agreement(pairs: &[(f64, f64)]) -> Agreement {
    let top = pairs.iter().map(|p| p.1).fold(0.0, f64::max);
    let mut rel: Vec<f64> = pairs
        .iter()
        .filter(|p| p.1 >= 1e-3 * top && p.1 > 0.0)
        .map(|p| (p.0 / p.1 - 1.0).abs())
        .collect();
    rel.sort_by(f64::total_cmp);
    let (num, den) = pairs
        .iter()
        .fold((0.0, 0.0), |(n, d), p| (n + (p.0 - p.1).abs(), d + p.1));
    Agreement {
        median: rel.get(rel.len() / 2).copied().unwrap_or(f64::NAN),
        worst: rel.last().copied().unwrap_or(f64::NAN),
        weighted: if den > 0.0 { num / den } else { f64::NAN },
        counted: rel.len(),
    }
}

/// [`agreement`] of the pairs whose key is below `split` and of the others, and the share of
/// the whole `Σ|m − r|` that the first carry: where a model's error lives (`baker
/// baked-accuracy` splits its cases by the refracted rays' miss distance).
pub fn split_agreement(
    pairs: &[(f64, f64)],
    keys: &[f64],
    split: f64,
) -> (Agreement, Agreement, f64) {
    let (mut near, mut far) = (Vec::new(), Vec::new());
    for (&p, &k) in pairs.iter().zip(keys) {
        if k < split { near.push(p) } else { far.push(p) }
    }
    let err = |ps: &[(f64, f64)]| ps.iter().map(|p| (p.0 - p.1).abs()).sum::<f64>();
    let (en, ef) = (err(&near), err(&far));
    let share = if en + ef > 0.0 {
        en / (en + ef)
    } else {
        f64::NAN
    };
    (agreement(&near), agreement(&far), share)
}

/// The indices of the `n` pairs with the largest `|m − r|`, largest first, each with its share
/// of the whole `Σ|m − r|`.
pub fn largest_errors(pairs: &[(f64, f64)], n: usize) -> Vec<(usize, f64)> {
    let err: Vec<f64> = pairs.iter().map(|p| (p.0 - p.1).abs()).collect();
    let all: f64 = err.iter().sum();
    let mut order: Vec<usize> = (0..pairs.len()).collect();
    order.sort_by(|&a, &b| err[b].total_cmp(&err[a]));
    order
        .into_iter()
        .take(n)
        .map(|i| (i, if all > 0.0 { err[i] / all } else { f64::NAN }))
        .collect()
}

/// `cases` with the material `(α, g, η)` put in place of each case's own.
pub fn with_material(cases: &[Case], albedo: f64, g: f64, eta: f64) -> Vec<Case> {
    cases
        .iter()
        .map(|c| Case {
            albedo,
            g,
            eta,
            ..*c
        })
        .collect()
}

/// Channel 0 of the table at a case's geometry (`σt = 1`).
pub fn baked_at(b: &Baked<'_>, c: &Case) -> f64 {
    b.evaluate(&kernel_geometry(c))[0].into()
}

/// Integrals over the whole surface (every radial bin of `crate::radial` and the one beyond,
/// as `baker energy` integrates the kernel) and the outgoing hemisphere, for light entering at
/// `theta_i_deg`, of a model `f(geometry) → [v₀, …]` with `σt = 1`, on `threads` threads: with
/// a BSSRDF, the energy leaving per unit incident power.
pub fn surface_integrals<const N: usize>(
    theta_i_deg: f64,
    threads: usize,
    f: impl Fn(&Geometry) -> [f64; N] + Sync,
) -> [f64; N] {
    let wi = crate::compare::incident(theta_i_deg);
    let res = Resolution::BASE;
    let bins: Vec<[f64; N]> = crate::parallel::map(
        radial::RADIAL_BINS + 1,
        threads,
        |k| {
            let (lo, hi, n) = energy::radial_bin(k, res);
            energy::region_of(
                lo,
                hi,
                0.0,
                std::f64::consts::PI,
                Resolution { r: n, ..res },
                |xo, wo| {
                    f(&Geometry {
                        xi: Vec3::ZERO,
                        wi,
                        xo,
                        wo,
                        n: Vec3::Z,
                    })
                },
            )
        },
        |_, _| {},
    );
    bins.iter().fold([0.0; N], |mut a, b| {
        for (x, y) in a.iter_mut().zip(b) {
            *x += y;
        }
        a
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_counts_what_it_says() {
        let a = agreement(&[(1.1, 1.0), (0.9, 1.0), (1.0, 1.0), (5.0, 1e-9)]);
        assert_eq!(a.counted, 3);
        assert!((a.median - 0.1).abs() < 1e-12 && (a.worst - 0.1).abs() < 1e-12);
        assert!((a.weighted - (0.2 + 5.0) / (3.0 + 1e-9)).abs() < 1e-9);
    }

    #[test]
    fn the_split_and_the_largest_errors_say_where_the_error_is() {
        let pairs = [(1.5, 1.0), (1.1, 1.0), (2.0, 2.0), (0.7, 1.0)];
        let keys = [0.01, 0.02, 1.0, 3.0];
        let (near, far, share) = split_agreement(&pairs, &keys, 0.1);
        assert_eq!((near.counted, far.counted), (2, 2));
        assert!((near.worst - 0.5).abs() < 1e-12 && (far.worst - 0.3).abs() < 1e-12);
        // |errors| 0.5, 0.1, 0, 0.3: the first two carry 0.6 of 0.9.
        assert!((share - 0.6 / 0.9).abs() < 1e-12);
        let top = largest_errors(&pairs, 2);
        assert_eq!(top.iter().map(|t| t.0).collect::<Vec<_>>(), [0, 3]);
        assert!((top[0].1 - 0.5 / 0.9).abs() < 1e-12 && (top[1].1 - 0.3 / 0.9).abs() < 1e-12);
        assert!(split_agreement(&[], &[], 0.1).2.is_nan() && largest_errors(&[], 3).is_empty());
    }
}
