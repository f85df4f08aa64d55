//! `baker bench-kernel`: the cost of one RGB evaluation of the kernel against the dipoles a
//! renderer would otherwise use, measured side by side in one process.
//!
//! A command rather than a `cargo bench` harness, because what the speed goal is stated in is a
//! *ratio* measured in the same run (these machines' clocks drift by tens of percent between
//! runs): every round times every model once over the same queries, the ratio to the `f32`
//! classical dipole is taken within each round, and the table reports medians over the rounds,
//! so a slow moment of the machine hits the kernel and its reference alike. It needs no
//! dev-dependency and prints docs/speed.md's table as it stands.
//!
//! Queries: the paper's Figure 1 material (`σt` = 0.164, 0.26, 1.192 per mm, `α` = 0.95,
//! `g` = 0.3, `η` = 1.3) at [`QUERIES`] fixed pseudo-random geometries within 4 mm of the entry
//! point, incidence up to 80°, exit up to 86°. *Per call*: `evaluate` once per geometry in a
//! loop (through one indirect call, as for the dipoles); *batch*: `evaluate_many` over all of
//! them (the dipoles: the same loop writing an output slice).

use crate::dipole::{BetterDipole, ClassicalDipole, Medium};
use std::hint::black_box;
use std::time::Instant;
use translucent::baked::Grid;
use translucent::{
    DoubleModel, Evaluation, Geometry, Material, Options, Prepared, Scene, Vec3,
    default_coefficients, default_density, default_profiles,
};

/// Geometries per round.
pub const QUERIES: usize = 4096;

/// The Figure 1 material of the queries.
pub const MATERIAL: Material = Material {
    sigma_t: [0.164, 0.26, 1.192],
    albedo: [0.95; 3],
    g: 0.3,
    eta: 1.3,
};

/// The scene blob of the same material (`tables/scenes/one.blob`, positions in mm).
static ONE_BLOB: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../kernel/tables/scenes/one.blob"
));

/// What is timed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// The kernel with default options at this many samples (double + the profile model).
    Kernel(u32),
    /// The kernel at 8 samples, double scattering only.
    DoubleOnly,
    /// The kernel at 8 samples in the paper's mode (`Options::paper`: the density table and one
    /// lobe without internally reflected flights, the extrapolation for orders ≥ 3).
    Paper,
    /// The kernel at 8 samples with the paper's double-scattering model (`DoubleModel::Table`,
    /// the default before the quadrature model) and the default multiple term.
    Table,
    /// The kernel at 8 samples prepared from the scene blob (one `g` slice, one profile node).
    Scene,
    /// The same material held by `translucent::owned` (a `SharedScene` of the blob's bytes):
    /// `OwnedPrepared::evaluate` per call puts the borrowing value back each time.
    Owned,
    /// The kernel at 8 samples with a profile table given at run time (`--profiles`: an older
    /// or another bake, timed in the same run as the default).
    OtherProfiles,
    /// The material baked on this grid (`translucent::baked`, default options): one table
    /// lookup.
    Baked(Grid),
    /// The same table over the same queries in a coherent order ([`coherent`]: sorted by
    /// incidence, then exit angle, then distance, as neighbouring pixels of one light ask).
    BakedCoherent(Grid),
    /// The first grid's table written as a file and looked up in its bytes in place
    /// (`Baked::from_file`: little-endian codes, no alignment).
    BakedFile,
    /// The classical dipole in `f32` with the kernel's `f32` Fresnel: the reference.
    Classical32,
    /// The better dipole in `f32`.
    Better32,
    /// The baker's `f64` classical dipole.
    Classical64,
    /// The baker's `f64` better dipole.
    Better64,
}

impl Model {
    /// A row label.
    pub fn label(&self) -> String {
        match self {
            Model::Kernel(n) => format!("kernel, {n} samples (default: double + profile)"),
            Model::DoubleOnly => "kernel, 8 samples, double only".into(),
            Model::Paper => "kernel, 8 samples, paper mode (extrapolation f(L₂))".into(),
            Model::Table => "kernel, 8 samples, table double model (density table and lobe)".into(),
            Model::Scene => "kernel, 8 samples, from the scene blob one.blob".into(),
            Model::Owned => "kernel, 8 samples, the same blob held owned (OwnedPrepared)".into(),
            Model::OtherProfiles => "kernel, 8 samples, the --profiles table".into(),
            Model::Baked(g) => format!(
                "kernel, baked table (translucent::baked, {} grid, {} KiB, from 8 samples)",
                g.name(),
                g.len() * 2 / 1024
            ),
            Model::BakedCoherent(g) => format!(
                "kernel, the same {} table, the queries sorted by θi, θo and r (coherent)",
                g.name()
            ),
            Model::BakedFile => {
                "kernel, the same baked table in a file's bytes (Baked::from_file)".into()
            }
            Model::Classical32 => "classical dipole, f32 (reference)".into(),
            Model::Better32 => "better dipole, f32".into(),
            Model::Classical64 => "classical dipole, f64 (baker)".into(),
            Model::Better64 => "better dipole, f64 (baker)".into(),
        }
    }

    /// Double-scattering samples per evaluation (kernel rows).
    pub fn samples(&self) -> Option<u32> {
        match self {
            Model::Kernel(n) => Some(*n),
            Model::DoubleOnly
            | Model::Paper
            | Model::Table
            | Model::Scene
            | Model::Owned
            | Model::OtherProfiles => Some(8),
            _ => None,
        }
    }
}

/// One model's figures: medians over the rounds.
#[derive(Clone, Debug)]
pub struct Row {
    /// What was timed.
    pub model: Model,
    /// ns per RGB evaluation, one call per geometry.
    pub per_call: f64,
    /// ns per RGB evaluation in a batch.
    pub batch: f64,
    /// Median over the rounds of (batch ns / the `f32` classical dipole's batch ns in the same
    /// round).
    pub ratio: f64,
}

/// All rows of one run.
#[derive(Clone, Debug)]
pub struct Bench {
    /// One row per model, in the order timed.
    pub rows: Vec<Row>,
    /// Rounds measured.
    pub rounds: usize,
    /// The default 8 samples' four-lane integrand evaluations of double scattering per RGB
    /// evaluation of the material timed (`Prepared::double_evaluations`).
    pub double_evaluations: u32,
}

impl Bench {
    /// The row of `model`, if it was timed.
    pub fn get(&self, model: Model) -> Option<&Row> {
        self.rows.iter().find(|r| r.model == model)
    }
}

/// The fixed queries (an LCG, so the set never changes with a dependency).
pub fn geometries() -> Vec<Geometry> {
    let mut state = 12345u64;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..QUERIES)
        .map(|_| {
            let (r, phi) = (4.0 * rnd(), std::f32::consts::TAU * rnd());
            let ti = 1.4 * rnd();
            let (to, po) = (1.5 * rnd(), std::f32::consts::TAU * rnd());
            Geometry {
                xi: Vec3::ZERO,
                wi: Vec3::new(ti.sin(), 0.0, -ti.cos()),
                xo: Vec3::new(r * phi.cos(), r * phi.sin(), 0.0),
                wo: Vec3::new(to.sin() * po.cos(), to.sin() * po.sin(), to.cos()),
                n: Vec3::Z,
            }
        })
        .collect()
}

/// `geos` in a coherent order: sorted by incidence angle in 16 bins, then exit angle in 16
/// bins, then distance — what neighbouring pixels lit by one light ask of a table, against the
/// random order's cache misses (a table lookup's cost depends on the order; the dipoles' does
/// not).
pub fn coherent(geos: &[Geometry]) -> Vec<Geometry> {
    let bin = |cos: f32, max: f32| (cos.clamp(-1.0, 1.0).acos() / max * 16.0) as u32;
    let mut out = geos.to_vec();
    // Each key once; a distance is never negative, so its bits order as its value.
    out.sort_by_cached_key(|g| {
        (
            bin(-g.wi.dot(g.n), 1.4),
            bin(g.wo.dot(g.n), 1.5),
            (g.xo - g.xi).length().to_bits(),
        )
    });
    out
}

type PerCall<'a> = Box<dyn Fn(&Geometry) -> f32 + 'a>;
/// A batch over the queries; its output buffer is allocated once, outside the timed calls.
type Batch<'a> = Box<dyn FnMut(&[Geometry]) -> f32 + 'a>;

fn kernel_fns<'a>(p: &'a Prepared<'a>, o: Options) -> (PerCall<'a>, Batch<'a>) {
    evaluation_fns(
        move |g| p.evaluate(g, &o),
        move |gs, out| p.evaluate_many(gs, &o, out),
        orders_ge2_sum,
    )
}

/// The three channels' orders ≥ 2 of an evaluation, summed.
fn orders_ge2_sum(e: &Evaluation) -> f32 {
    e.orders_ge2().iter().sum()
}

/// The timed calls of an evaluation `one` per geometry and `many` over a slice, each result
/// reduced to one number by `total` (so that nothing is optimised away).
fn evaluation_fns<'a, T: Clone + Default + 'a>(
    one: impl Fn(&Geometry) -> T + 'a,
    many: impl Fn(&[Geometry], &mut [T]) -> usize + 'a,
    total: impl Fn(&T) -> f32 + Copy + 'a,
) -> (PerCall<'a>, Batch<'a>) {
    let per_call: PerCall<'a> = Box::new(move |g| total(&one(g)));
    let mut out = vec![T::default(); QUERIES];
    let batch: Batch<'a> = Box::new(move |gs| {
        out.resize(gs.len(), T::default());
        many(gs, &mut out);
        out.iter().map(total).sum()
    });
    (per_call, batch)
}

fn baked_fns<'a>(b: &'a translucent::baked::Baked<'a>) -> (PerCall<'a>, Batch<'a>) {
    evaluation_fns(
        move |g| b.evaluate(g),
        move |gs, out| b.evaluate_many(gs, out),
        |v: &[f32; 3]| v.iter().sum(),
    )
}

fn dipole_fns<'a>(f: impl Fn(usize, f32, f32, f32) -> f32 + Copy + 'a) -> (PerCall<'a>, Batch<'a>) {
    let rgb = move |g: &Geometry| -> [f32; 3] {
        let r = (g.xo - g.xi).length();
        let (ci, co) = (-g.wi.z, g.wo.z);
        [f(0, r, ci, co), f(1, r, ci, co), f(2, r, ci, co)]
    };
    let per_call: PerCall<'a> = Box::new(move |g| rgb(g).iter().sum());
    let mut out = vec![[0.0f32; 3]; QUERIES];
    let batch: Batch<'a> = Box::new(move |gs| {
        out.resize(gs.len(), [0.0; 3]);
        for (g, o) in gs.iter().zip(out.iter_mut()) {
            *o = rgb(black_box(g));
        }
        out.iter().map(|v| v.iter().sum::<f32>()).sum()
    });
    (per_call, batch)
}

/// Times `samples` sample counts of the kernel and the other models over `rounds` rounds (and
/// the kernel with `other_profiles`, a profile table's bytes, if given; the material baked on
/// each of `grids`, the first also from a file's bytes); `progress(done, rounds)` after each
/// round.
pub fn run(
    samples: &[u32],
    rounds: usize,
    other_profiles: Option<&[u8]>,
    grids: &[Grid],
    mut progress: impl FnMut(usize, usize),
) -> Result<Bench, String> {
    let rounds = rounds.max(1);
    let grids = if grids.is_empty() {
        &[Grid::Compact][..]
    } else {
        grids
    };
    let density = default_density();
    let coeffs = default_coefficients();
    let p = Prepared::new(&MATERIAL, &density, &coeffs, &default_profiles());
    let scene = Scene::try_from_bytes(ONE_BLOB).ok();
    let from_scene = scene.as_ref().and_then(|s| s.prepare(0).ok());
    let owned = translucent::owned::SharedScene::new(ONE_BLOB.to_vec())
        .and_then(|s| s.prepare(0))
        .ok();
    let other = other_profiles
        .map(|b| {
            translucent::ProfileTable::try_from_bytes(b)
                .map(|t| Prepared::new(&MATERIAL, &density, &coeffs, &t))
                .map_err(|e| format!("--profiles: {e}"))
        })
        .transpose()?;
    let media: Vec<Medium> = MATERIAL
        .sigma_t
        .iter()
        .map(|&s| Medium {
            sigma_t: f64::from(s),
            albedo: f64::from(MATERIAL.albedo[0]),
            g: f64::from(MATERIAL.g),
            eta: f64::from(MATERIAL.eta),
        })
        .collect();
    let cd: Vec<ClassicalDipole> = media.iter().map(ClassicalDipole::new).collect();
    let bd: Vec<BetterDipole> = media.iter().map(BetterDipole::new).collect();
    let cd32: Vec<_> = cd.iter().map(ClassicalDipole::to_f32).collect();
    let bd32: Vec<_> = bd.iter().map(BetterDipole::to_f32).collect();
    let eight = Options {
        samples: 8,
        ..Default::default()
    };
    let r_max = translucent::baked::default_r_max(&p);
    let tables: Vec<Vec<u16>> = grids
        .iter()
        .map(|&grid| {
            crate::baked::bake(
                &p,
                &eight,
                grid,
                r_max,
                crate::parallel::default_threads(),
                |_, _| {},
            )
        })
        .collect();
    let baked = tables
        .iter()
        .map(|t| {
            translucent::baked::Baked::new(t, r_max, MATERIAL.sigma_t, MATERIAL.g, MATERIAL.eta)
                .map_err(|e| format!("baked table: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let info = translucent::baked::FileInfo {
        grid: grids[0],
        material: MATERIAL,
        r_max,
        samples: 8,
    };
    let mut file = vec![0u8; info.grid.file_len()];
    translucent::baked::write_file(&tables[0], &info, &mut file)
        .map_err(|e| format!("baked file: {e}"))?;
    let (from_file, _) =
        translucent::baked::Baked::from_file(&file).map_err(|e| format!("baked file: {e}"))?;
    let from_file = &from_file;
    let mut models: Vec<(Model, PerCall, Batch)> = Vec::new();
    for &n in samples {
        let o = Options {
            samples: n,
            ..Default::default()
        };
        let (a, b) = kernel_fns(&p, o);
        models.push((Model::Kernel(n), a, b));
    }
    let (a, b) = kernel_fns(
        &p,
        Options {
            multiple: false,
            ..eight
        },
    );
    models.push((Model::DoubleOnly, a, b));
    let (a, b) = kernel_fns(
        &p,
        Options {
            samples: 8,
            ..Options::paper()
        },
    );
    models.push((Model::Paper, a, b));
    let (a, b) = kernel_fns(
        &p,
        Options {
            double_model: DoubleModel::Table,
            ..eight
        },
    );
    models.push((Model::Table, a, b));
    if let Some(ps) = &from_scene {
        let (a, b) = kernel_fns(ps, eight);
        models.push((Model::Scene, a, b));
    }
    if let Some(own) = &owned {
        let (a, b) = evaluation_fns(
            move |g| own.evaluate(g, &eight),
            move |gs, out| own.evaluate_many(gs, &eight, out),
            orders_ge2_sum,
        );
        models.push((Model::Owned, a, b));
    }
    if let Some(po) = &other {
        let (a, b) = kernel_fns(po, eight);
        models.push((Model::OtherProfiles, a, b));
    }
    for b in &baked {
        let grid = b.grid();
        let (a, c) = baked_fns(b);
        models.push((Model::Baked(grid), a, c));
        let (a, c) = baked_fns(b);
        models.push((Model::BakedCoherent(grid), a, c));
    }
    let (a, b) = baked_fns(from_file);
    models.push((Model::BakedFile, a, b));
    let (cd32, bd32, cd, bd) = (&cd32, &bd32, &cd, &bd);
    let (a, b) = dipole_fns(move |c, r, ci, co| cd32[c].bssrdf(r, ci, co));
    models.push((Model::Classical32, a, b));
    let (a, b) = dipole_fns(move |c, r, ci, co| bd32[c].bssrdf(r, ci, co));
    models.push((Model::Better32, a, b));
    let (a, b) = dipole_fns(move |c, r, ci, co| {
        cd[c].bssrdf(f64::from(r), f64::from(ci), f64::from(co)) as f32
    });
    models.push((Model::Classical64, a, b));
    let (a, b) = dipole_fns(move |c, r, ci, co| {
        bd[c].bssrdf(f64::from(r), f64::from(ci), f64::from(co)) as f32
    });
    models.push((Model::Better64, a, b));
    let reference = models
        .iter()
        .position(|m| m.0 == Model::Classical32)
        .unwrap_or(0);

    let geos = geometries();
    let sorted = coherent(&geos);
    let n = geos.len() as f64;
    // [model][round] of (per call, batch) ns.
    let mut times = vec![Vec::with_capacity(rounds); models.len()];
    for round in 0..rounds {
        for (k, (model, per_call, batch)) in models.iter_mut().enumerate() {
            let geos = if matches!(model, Model::BakedCoherent(_)) {
                &sorted
            } else {
                &geos
            };
            // One untimed pass first: the other models ran since, and each is timed with its
            // tables and code as warm as a renderer shading it would keep them.
            black_box(batch(black_box(geos)));
            let t = Instant::now();
            black_box(batch(black_box(geos)));
            let b = t.elapsed().as_secs_f64() * 1e9 / n;
            let t = Instant::now();
            let mut acc = 0.0f32;
            for g in geos {
                acc += per_call(black_box(g));
            }
            black_box(acc);
            let s = t.elapsed().as_secs_f64() * 1e9 / n;
            times[k].push((s, b));
        }
        progress(round + 1, rounds);
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let rows = models
        .iter()
        .enumerate()
        .map(|(k, (model, _, _))| Row {
            model: *model,
            per_call: median(times[k].iter().map(|t| t.0).collect()),
            batch: median(times[k].iter().map(|t| t.1).collect()),
            ratio: median(
                times[k]
                    .iter()
                    .zip(&times[reference])
                    .map(|(t, r)| t.1 / r.1)
                    .collect(),
            ),
        })
        .collect();
    Ok(Bench {
        rows,
        rounds,
        double_evaluations: p.double_evaluations(&eight),
    })
}

/// The speed goal: one RGB evaluation at the default quality (8 samples) in at most this many
/// times the `f32` classical dipole's time.
pub const GOAL_RATIO: f64 = 2.0;

/// The run as a markdown section (docs/speed.md's table), with the goal line.
pub fn table(b: &Bench) -> String {
    use std::fmt::Write;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "ns per RGB evaluation, Figure 1 material, {QUERIES} fixed geometries, medians of {} \
         rounds in one run (`baker bench-kernel`); ratio = batch time over the f32 classical \
         dipole's in the same round (median over rounds).\n\n\
         | model | per call | batch | ns per sample-channel (batch) | batch / f32 classical dipole |\n|---|---|---|---|---|",
        b.rounds
    );
    for r in &b.rows {
        let per_sample = r.model.samples().map_or("–".to_string(), |n| {
            format!("{:.0}", r.batch / (3.0 * f64::from(n)))
        });
        let _ = writeln!(
            md,
            "| {} | {:.0} | {:.0} | {per_sample} | {:.1}× |",
            r.model.label(),
            r.per_call,
            r.batch,
            r.ratio
        );
    }
    if let Some(d) = b.get(Model::DoubleOnly) {
        let n = b.double_evaluations;
        let _ = writeln!(
            md,
            "\nWork: double scattering at the default 8 samples evaluates its integrand {n} times \
             per RGB evaluation, four lanes each (`Prepared::double_evaluations`: {} per \
             channel); the double-only row's batch time is {:.1} ns per four-lane evaluation.",
            n / 3,
            d.batch / f64::from(n.max(1))
        );
    }
    if let Some(k8) = b.get(Model::Kernel(8)) {
        let _ = writeln!(
            md,
            "\nGoal: the default quality (8 samples) in at most {GOAL_RATIO}× the f32 classical \
             dipole: {:.1}× — {}.",
            k8.ratio,
            if k8.ratio <= GOAL_RATIO {
                "met"
            } else {
                "missed"
            }
        );
    }
    for bk in b.rows.iter().filter(|r| matches!(r.model, Model::Baked(_))) {
        let Model::Baked(grid) = bk.model else {
            continue;
        };
        let coherent = b
            .get(Model::BakedCoherent(grid))
            .map_or(String::new(), |c| {
                format!(
                    " ({:.1}× with the same queries in coherent order, `bench::coherent`)",
                    c.ratio
                )
            });
        let _ = writeln!(
            md,
            "\nThe same material baked on the {} grid (`translucent::baked`, one lookup in a {} \
             KiB table baked from the default 8 samples; its accuracy is `baker \
             baked-accuracy`'s, not the default's): {:.1}× the f32 classical dipole — {}{coherent}.",
            grid.name(),
            grid.len() * 2 / 1024,
            bk.ratio,
            if bk.ratio <= GOAL_RATIO {
                "within the goal's time"
            } else {
                "beyond the goal's time"
            }
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `f32` dipoles timed are the baker's `f64` ones, to `f32` rounding.
    #[test]
    fn f32_dipoles_match_the_f64_ones() {
        for (sigma_t, albedo, g, eta) in [(1.0, 0.95, 0.3, 1.3), (0.26, 0.999, 0.8, 1.5)] {
            let m = Medium {
                sigma_t,
                albedo,
                g,
                eta,
            };
            let (c, b) = (ClassicalDipole::new(&m), BetterDipole::new(&m));
            let (c32, b32) = (c.to_f32(), b.to_f32());
            for (r, ci, co) in [
                (0.05, 1.0, 1.0),
                (0.7, 0.5, 0.9),
                (3.0, 0.2, 0.6),
                (12.0, 0.9, 0.3),
            ] {
                let want = c.bssrdf(r, ci, co);
                let got = f64::from(c32.bssrdf(r as f32, ci as f32, co as f32));
                assert!(
                    (got / want - 1.0).abs() < 1e-4,
                    "classical {r} {ci} {co}: {got} vs {want}"
                );
                let want = b.bssrdf(r, ci, co);
                let got = f64::from(b32.bssrdf(r as f32, ci as f32, co as f32));
                assert!(
                    (got / want - 1.0).abs() < 1e-4,
                    "better {r} {ci} {co}: {got} vs {want}"
                );
            }
        }
    }

    /// The coherent order holds the same queries, their incidence angles in order.
    #[test]
    fn the_coherent_order_is_a_sorted_permutation() {
        let geos = geometries();
        let sorted = coherent(&geos);
        assert_eq!(sorted.len(), geos.len());
        let key = |g: &Geometry| (g.wi.z.to_bits(), g.wo.x.to_bits(), g.xo.x.to_bits());
        let mut a: Vec<_> = geos.iter().map(key).collect();
        let mut b: Vec<_> = sorted.iter().map(key).collect();
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b);
        // -wi.z is cos θi: falling cosines, rising angles, bin by bin.
        let bins: Vec<u32> = sorted
            .iter()
            .map(|g| ((-g.wi.z).acos() / 1.4 * 16.0) as u32)
            .collect();
        assert!(bins.windows(2).all(|w| w[0] <= w[1]));
        assert_ne!(bins.first(), bins.last());
    }

    /// One round times every model, the reference's ratio is 1, and the table names the goal.
    #[test]
    fn one_round_times_every_model() {
        let b = run(&[1, 8], 1, None, &[Grid::Compact], |_, _| {}).expect("no table given");
        // Two sample counts, double only, paper, table model, scene, owned, baked (from a buffer
        // in random and in coherent order, and from a file's bytes), four dipoles.
        assert_eq!(b.rows.len(), 2 + 8 + 4);
        for r in &b.rows {
            assert!(r.per_call > 0.0 && r.batch > 0.0 && r.ratio > 0.0, "{r:?}");
        }
        assert_eq!(b.get(Model::Classical32).map(|r| r.ratio), Some(1.0));
        assert!(b.get(Model::Scene).is_some() && b.get(Model::Table).is_some());
        assert!(b.get(Model::Owned).is_some() && b.get(Model::Baked(Grid::Compact)).is_some());
        assert!(b.get(Model::BakedFile).is_some());
        assert!(b.get(Model::BakedCoherent(Grid::Compact)).is_some());
        assert!(table(&b).contains("with the same queries in coherent order"));
        assert!(table(&b).contains("Goal: the default quality (8 samples)"));
        assert!(table(&b).contains("The same material baked"));
    }
}
