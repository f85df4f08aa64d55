//! `baker report`: the kernel's BSSRDF and the two dipoles against the simulator, per
//! component, and their evaluation time, in one run.
//!
//! Metric (every figure): the energy-weighted relative error over the sample grid,
//! `E = Σ m |model − ref| / Σ m ref`, `m` = detector area × projected solid angle of the bin
//! (`baker::correlation`), over every bin of the grid (12 r × 7 θs × 9 θo × 24 φo); beside it
//! the noise floor `√(2/π) Σ m σ / Σ m ref` that the reference's own Monte Carlo error gives,
//! and the error of the integrated reflectance `|Σ m model − Σ m ref| / Σ m ref` over the grid.
//! Components: double (kernel only; the dipoles do not separate orders), multiple = orders ≥ 2,
//! total = single scattering from the reference + the model's orders ≥ 2.
//! Models are averaged over each bin's detector disk and direction bucket (`baker::compare`).

use crate::bench::{Bench, Model};
use crate::coefficients::fit_sample_grid;
use crate::compare;
use crate::correlation;
use crate::dipole::{BetterDipole, ClassicalDipole, Medium};
use crate::plot::{PALETTE, Plot, Series, Style};
use crate::sim::{self, Material, file::write_atomic, grid::Grid};
use crate::{energy, radial};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;
use translucent::{MultipleModel, Options as KOptions, Prepared};

/// One material case (reduced units: `σt` only scales lengths, so an RGB material whose
/// channels share `α` is one case).
#[derive(Clone, Debug)]
pub struct Case {
    /// Name in the tables.
    pub name: String,
    /// Class for the plots.
    pub class: &'static str,
    /// Material.
    pub material: Material,
    /// Incidence angles.
    pub theta_i: Vec<f64>,
}

/// The cases: the paper's three materials (Figure 7 per channel) and a spread over
/// `g ∈ [−0.5, 0.95]`, `α ∈ [0.3, 0.999]`, `η ∈ [1, 1.5]`.
pub fn cases(quick: bool) -> Vec<Case> {
    let m = |albedo, g, eta| Material { albedo, g, eta };
    let th: Vec<f64> = if quick {
        vec![0.0, 60.0]
    } else {
        vec![0.0, 45.0, 70.0, 88.0]
    };
    let mut v = vec![
        (
            "paper Fig. 1 (σt = 0.164, 0.26, 1.192)",
            "paper",
            m(0.95, 0.3, 1.3),
        ),
        ("paper Fig. 7, red (α = 0.07)", "paper", m(0.07, 0.0, 1.0)),
        ("paper Fig. 7, green (α = 0.53)", "paper", m(0.53, 0.0, 1.0)),
        ("paper Fig. 7, blue (α = 0.52)", "paper", m(0.52, 0.0, 1.0)),
        ("paper Fig. 8", "paper", m(0.6, 0.5, 1.3)),
        (
            "isotropic, high albedo",
            "isotropic/backward",
            m(0.99, 0.0, 1.0),
        ),
        ("backward g = −0.5", "isotropic/backward", m(0.9, -0.5, 1.0)),
        ("low albedo", "isotropic/backward", m(0.3, 0.0, 1.2)),
        ("forward g = 0.8, η = 1.4", "forward", m(0.95, 0.8, 1.4)),
        (
            "forward g = 0.95, α = 0.999, η = 1.5",
            "forward",
            m(0.999, 0.95, 1.5),
        ),
        (
            "skin-like g = 0.8, α = 0.99, η = 1.4",
            "forward",
            m(0.99, 0.8, 1.4),
        ),
    ];
    if quick {
        v.truncate(5);
        v.push(("forward g = 0.8, η = 1.4", "forward", m(0.95, 0.8, 1.4)));
    }
    v.into_iter()
        .map(|(n, c, mat)| Case {
            name: n.into(),
            class: c,
            material: mat,
            theta_i: th.clone(),
        })
        .collect()
}

/// Errors of one model component on one case/angle.
#[derive(Clone, Copy, Debug, Default)]
pub struct Err3 {
    /// Energy-weighted relative error.
    pub e: f64,
    /// Relative error of the integrated reflectance over the grid.
    pub integrated: f64,
}

pub(crate) fn err(m: &[f64], model: &[f64], reference: &[f64]) -> Err3 {
    let (mut num, mut den, mut sm, mut sr) = (0.0, 0.0, 0.0, 0.0);
    for ((w, a), b) in m.iter().zip(model).zip(reference) {
        num += w * (a - b).abs();
        den += w * b;
        sm += w * a;
        sr += w * b;
    }
    Err3 {
        e: num / den,
        integrated: (sm - sr).abs() / sr,
    }
}

pub(crate) fn noise(m: &[f64], sd: &[f64], reference: &[f64]) -> f64 {
    let den: f64 = m.iter().zip(reference).map(|(w, r)| w * r).sum();
    (2.0 / std::f64::consts::PI).sqrt() * m.iter().zip(sd).map(|(w, s)| w * s).sum::<f64>() / den
}

/// One row of the error table.
#[derive(Clone, Debug)]
pub struct Row {
    /// Case name.
    pub case: String,
    /// Class.
    pub class: &'static str,
    /// Incidence angle.
    pub theta_i: f64,
    /// Noise floors: double, ≥ 2, total.
    pub noise: [f64; 3],
    /// Kernel per sample count: (n, double, ≥ 2, total).
    pub kernel: Vec<(u32, Err3, Err3, Err3)>,
    /// Kernel at 8 samples with the paper's double scattering (the density table and one lobe,
    /// no internally reflected flights) and the default multiple term: double, ≥ 2.
    pub paper_double: (Err3, Err3),
    /// Double scattering against the exact reference ([`exact_double_errors`], noise-free):
    /// the default kernel (quadrature model) and the paper's model.
    pub exact_double: (Err3, Err3),
    /// Classical dipole: ≥ 2, total.
    pub classical: (Err3, Err3),
    /// Better dipole: ≥ 2, total.
    pub better: (Err3, Err3),
    /// Plain MC: (seconds for the whole grid, photons, error ≥ 2).
    pub mc: Vec<(f64, u64, f64)>,
    /// Kernel ≥ 2 at 8 samples with the paper's extrapolation for orders ≥ 3.
    pub paper: Err3,
    /// Kernel ≥ 2 at 8 samples, profile model without the exit tilt.
    pub no_tilt: Err3,
    /// Exit directions of orders ≥ 3 against the simulator's (`energy::direction_distance`):
    /// profile model, without the tilt, the reference's noise.
    pub directions: [f64; 3],
    /// Integrated energy and radial profiles.
    pub energy: Energy,
}

/// Integrated exit energy and radial profiles of one case and angle (`crate::energy`,
/// `crate::radial`), per unit incident power.
#[derive(Clone, Debug)]
pub struct Energy {
    /// The simulator's analog R₂ and R≥3.
    pub r2: sim::Estimate,
    /// See `r2`.
    pub r3: sim::Estimate,
    /// The simulator's analog escapes per radial bin: `[double, ≥ 3]`.
    pub sim: Vec<[f64; 2]>,
    /// The kernel (8 samples), profile model: per radial bin `[double, multiple]`.
    pub profile: Vec<[f64; 2]>,
    /// The kernel, paper model.
    pub paper: Vec<[f64; 2]>,
    /// Classical dipole per radial bin.
    pub classical: Vec<f64>,
    /// Better dipole per radial bin.
    pub better: Vec<f64>,
}

impl Energy {
    fn sum(v: &[[f64; 2]], c: usize) -> f64 {
        v.iter().map(|x| x[c]).sum()
    }
}

/// Report size.
#[derive(Clone, Debug)]
pub struct Options {
    /// Short run.
    pub quick: bool,
    /// Reference photons per angle.
    pub photons: u64,
    /// Kernel sample counts.
    pub samples: Vec<u32>,
    /// Threads.
    pub threads: usize,
    /// Only the cases of this class (`paper`, `isotropic/backward`, `forward`).
    pub class: Option<String>,
    /// Incidence angles instead of the default ones, degrees.
    pub theta_i: Option<Vec<f64>>,
}

impl Options {
    /// Defaults for `quick` or the full report.
    pub fn new(quick: bool, threads: usize) -> Self {
        Self {
            quick,
            photons: if quick { 20_000 } else { 100_000 },
            samples: vec![2, 4, 8, 16],
            threads,
            class: None,
            theta_i: None,
        }
    }

    /// The command-line arguments that reproduce these options (for the report's header).
    pub fn args(&self) -> String {
        let mut a = String::new();
        if self.quick {
            a += " --quick";
        }
        if self.photons != Self::new(self.quick, 1).photons {
            a += &format!(" --photons {}", self.photons);
        }
        if let Some(c) = &self.class {
            a += &format!(" --class {c}");
        }
        if let Some(t) = &self.theta_i {
            let t: Vec<String> = t.iter().map(|x| x.to_string()).collect();
            a += &format!(" --theta-i {}", t.join(","));
        }
        a
    }

    /// The cases these options select.
    pub fn cases(&self) -> Vec<Case> {
        cases(self.quick)
            .into_iter()
            .filter(|c| self.class.as_ref().is_none_or(|k| c.class == k.as_str()))
            .map(|mut c| {
                if let Some(t) = &self.theta_i {
                    c.theta_i = t.clone();
                }
                c
            })
            .collect()
    }
}

pub(crate) fn simulate(
    m: Material,
    theta_i: &[f64],
    photons: u64,
    seed: u64,
    threads: usize,
) -> Result<(sim::Output, Grid), String> {
    let grid = fit_sample_grid();
    let cfg = sim::Config::three_classes(m, theta_i, grid.clone(), photons, seed, threads);
    Ok((sim::run(&cfg, |_, _, _| {})?, grid))
}

pub(crate) fn measures(grid: &Grid, a: &sim::AngleResult) -> Vec<f64> {
    correlation::bins(grid, a)
        .iter()
        .map(|b| b.measure)
        .collect()
}

/// Double scattering of the kernel (8 samples; the default quadrature model, and the paper's:
/// density table and lobe without internally reflected flights) against the exact reference
/// ([`crate::exact`]) on the report's grid, noise-free: both at one point per bin — the
/// detector centre, the bucket's centre in `θo` and a quarter bucket off its centre in `φo`
/// (bucket centres include the plane of incidence, where in-plane detectors meet the singular
/// set) — weighted by the bins' measures `m`.
pub fn exact_double_errors(
    p: &Prepared<'_>,
    mat: sim::Material,
    grid: &Grid,
    theta_i_deg: f64,
    m: &[f64],
    threads: usize,
) -> (Err3, Err3) {
    use crate::double_accuracy::{Case, kernel_geometry};
    use crate::exact::{Tolerance, double};
    let dt = 90.0 / grid.theta_o_bins as f64;
    let dp = 360.0 / grid.phi_o_bins as f64;
    let (with, without) = (
        KOptions {
            multiple: false,
            ..Default::default()
        },
        KOptions {
            multiple: false,
            ..KOptions::paper()
        },
    );
    // One job per detector; its values in bin order (direction buckets are the fastest index
    // of `Grid::index`, so the detectors' runs concatenate to the grid's order).
    let per_detector = crate::parallel::map(
        grid.r.len() * grid.theta_s_deg.len(),
        threads,
        |d| {
            let (ir, is) = (d / grid.theta_s_deg.len(), d % grid.theta_s_deg.len());
            let mut local = Vec::with_capacity(grid.directions());
            for it in 0..grid.theta_o_bins {
                for ip in 0..grid.phi_o_bins {
                    let case = Case {
                        albedo: mat.albedo,
                        g: mat.g,
                        eta: mat.eta,
                        theta_i: theta_i_deg,
                        r: grid.r[ir],
                        theta_s: grid.theta_s_deg[is],
                        theta_o: (it as f64 + 0.5) * dt,
                        phi_o: (ip as f64 + 0.25) * dp,
                    };
                    let e = double(&case.channel(), &case.geometry(), Tolerance::ENERGY);
                    let geo = kernel_geometry(&case);
                    let k1 = p.evaluate_channel(&geo, &with, 0).0 as f64;
                    let k0 = p.evaluate_channel(&geo, &without, 0).0 as f64;
                    local.push([e.total(), k1, k0]);
                }
            }
            local
        },
        |_, _| {},
    );
    let v: Vec<[f64; 3]> = per_detector.concat();
    let col = |c: usize| -> Vec<f64> { v.iter().map(|x| x[c]).collect() };
    let exact = col(0);
    (err(m, &col(1), &exact), err(m, &col(2), &exact))
}

/// Runs the error study.
pub fn errors(o: &Options, progress: &mut crate::progress::Progress) -> Result<Vec<Row>, String> {
    let cases = o.cases();
    let o_threads = o.threads;
    let mut rows = Vec::new();
    for (ci, c) in cases.iter().enumerate() {
        let (out, grid) = simulate(c.material, &c.theta_i, o.photons, 11 + ci as u64, o.threads)?;
        let n = grid.bins();
        let prepared = compare::grey_unit(c.material.albedo, c.material.g, c.material.eta);
        let medium = Medium {
            sigma_t: 1.0,
            albedo: c.material.albedo,
            g: c.material.g,
            eta: c.material.eta,
        };
        let (cd, bd) = (ClassicalDipole::new(&medium), BetterDipole::new(&medium));
        // Plain MC at lower photon counts, θi = 0 only, against this reference.
        let mut mc_runs = Vec::new();
        if !o.quick || ci == 0 {
            for div in [64u64, 16, 4] {
                let t = Instant::now();
                let (small, _) = simulate(
                    c.material,
                    &c.theta_i[..1],
                    o.photons / div,
                    1000 + ci as u64,
                    o.threads,
                )?;
                mc_runs.push((t.elapsed().as_secs_f64(), o.photons / div, small));
            }
        }
        for (k, a) in out.angles.iter().enumerate() {
            let m = measures(&grid, a);
            let l1 = &a.bssrdf[..n];
            let l2 = &a.bssrdf[n..2 * n];
            let l3 = &a.bssrdf[2 * n..3 * n];
            let s2 = &a.bssrdf_stderr[n..2 * n];
            let s3 = &a.bssrdf_stderr[2 * n..3 * n];
            let s1 = &a.bssrdf_stderr[..n];
            let ge2: Vec<f64> = l2.iter().zip(l3).map(|(a, b)| a + b).collect();
            let total: Vec<f64> = ge2.iter().zip(l1).map(|(a, b)| a + b).collect();
            let sd_ge2: Vec<f64> = s2.iter().zip(s3).map(|(a, b)| a.hypot(*b)).collect();
            let sd_total: Vec<f64> = sd_ge2.iter().zip(s1).map(|(a, b)| a.hypot(*b)).collect();
            let with_single =
                |v: &[f64]| -> Vec<f64> { v.iter().zip(l1).map(|(a, b)| a + b).collect() };
            // The kernel on the grid with options `o`: (double, orders ≥ 2) per bin.
            let on_grid = |o: &KOptions| -> (Vec<f64>, Vec<f64>) {
                let kb = compare::kernel_bins(&prepared, &grid, a.theta_i_deg, o);
                (
                    kb.iter().map(|v| v[0]).collect(),
                    kb.iter().map(|v| v[0] + v[1]).collect(),
                )
            };
            let mut kernel = Vec::new();
            for &ns in &o.samples {
                let (kd, k2) = on_grid(&KOptions {
                    samples: ns,
                    multiple: true,
                    ..Default::default()
                });
                kernel.push((
                    ns,
                    err(&m, &kd, l2),
                    err(&m, &k2, &ge2),
                    err(&m, &with_single(&k2), &total),
                ));
            }
            let paper_double = {
                let (kd, k2) = on_grid(&KOptions {
                    multiple_model: MultipleModel::Profile,
                    ..KOptions::paper()
                });
                (err(&m, &kd, l2), err(&m, &k2, &ge2))
            };
            let paper = err(&m, &on_grid(&KOptions::paper()).1, &ge2);
            let no_tilt = err(
                &m,
                &on_grid(&KOptions {
                    exit_tilt: false,
                    ..Default::default()
                })
                .1,
                &ge2,
            );
            let directions =
                energy::exit_direction_distances(&prepared, a.theta_i_deg, a, o_threads);
            let cos_i = a.theta_i_deg.to_radians().cos();
            let radial = |model| {
                // The paper mode is the paper's whole model (`Options::paper`).
                let o = match model {
                    MultipleModel::Profile => KOptions::default(),
                    MultipleModel::Paper => KOptions::paper(),
                };
                energy::kernel_profile(
                    &prepared,
                    a.theta_i_deg,
                    &o,
                    energy::Resolution::BASE,
                    false,
                    o_threads,
                )
                .radial
            };
            let per = radial::RADIAL_BINS + 1;
            let energy = Energy {
                r2: a.analog[1],
                r3: a.ge3[0],
                sim: (0..per)
                    .map(|b| [a.profile[per + b].value, a.profile[2 * per + b].value])
                    .collect(),
                profile: radial(MultipleModel::Profile),
                paper: radial(MultipleModel::Paper),
                classical: energy::symmetric_profile(|r, mu| cd.bssrdf(r, cos_i, mu)),
                better: energy::symmetric_profile(|r, mu| bd.bssrdf(r, cos_i, mu)),
            };
            let dip = |f: &dyn Fn(f64, f64) -> f64| -> Vec<f64> {
                compare::bin_average(&grid, |xo, wo| {
                    let r = (xo.x as f64).hypot(xo.y as f64);
                    [f(r, wo.z as f64), 0.0]
                })
                .iter()
                .map(|v| v[0])
                .collect()
            };
            let cl = dip(&|r, co| cd.bssrdf(r, cos_i, co));
            let be = dip(&|r, co| bd.bssrdf(r, cos_i, co));
            let mut mc = Vec::new();
            if k == 0 {
                for (secs, photons, small) in &mc_runs {
                    let sm = &small.angles[0].bssrdf;
                    let s_ge2: Vec<f64> = (0..n).map(|i| sm[n + i] + sm[2 * n + i]).collect();
                    mc.push((*secs, *photons, err(&m, &s_ge2, &ge2).e));
                }
            }
            rows.push(Row {
                case: c.name.clone(),
                class: c.class,
                theta_i: a.theta_i_deg,
                noise: [
                    noise(&m, s2, l2),
                    noise(&m, &sd_ge2, &ge2),
                    noise(&m, &sd_total, &total),
                ],
                kernel,
                paper_double,
                exact_double: exact_double_errors(
                    &prepared,
                    c.material,
                    &grid,
                    a.theta_i_deg,
                    &m,
                    o_threads,
                ),
                classical: (err(&m, &cl, &ge2), err(&m, &with_single(&cl), &total)),
                better: (err(&m, &be, &ge2), err(&m, &with_single(&be), &total)),
                mc,
                paper,
                no_tilt,
                directions,
                energy,
            });
        }
        progress.step(ci as u64 + 1, cases.len() as u64, &c.name);
    }
    Ok(rows)
}

/// Rounds of `bench-kernel` timed by the report.
const TIMING_ROUNDS: usize = 5;

/// The timing as a markdown section.
pub fn timing_table(timing: &Bench) -> String {
    format!(
        "\n## Evaluation time (`baker bench-kernel`, its rounds run here)\n\n{}",
        crate::bench::table(timing)
    )
}

/// The energy closure table, the per-bin error of orders ≥ 2 with either multiple-scattering
/// model, and one radial-profile plot per class (`radial-<class>.svg`: its first case at the
/// first angle).
fn energy_section(rows: &[Row], out: &Path) -> Result<String, String> {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\n## Energy closure (integrated over the surface and the hemisphere)\n\nKernel (8 samples, default tables) and dipoles integrated over each radial bin and the outgoing hemisphere (`baker::energy`, base resolution: its own error is printed by `baker profile`, below 1e−3), against the simulator's analog escapes of the same run. Profile = the default multiple-scattering model, paper = the paper's extrapolation `f(L₂)`; the dipoles model orders ≥ 2 (they do not separate orders). Beside it the per-bin directional error of orders ≥ 2 on the sample grid with either model (and the profile model without its exit tilt), and the exit directions of orders ≥ 3 against the simulator's analog escapes (`energy::direction_distance`: per radius band the total-variation distance between the two distributions over 3 θo bands × 4 sectors of the exit azimuth from the outward direction, weighted by the band's energy; noise = the same figure for the reference's standard errors).\n\n| case | θi | R₂ true | R≥3 true | R₂ kernel / true | R≥3 profile / true | R≥3 paper / true | R≥2 profile / true | R≥2 paper / true | classical / R≥2 | better / R≥2 | per-bin error ≥2: profile | no tilt | paper | noise | exit directions ≥3: profile | no tilt | noise |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let e = &r.energy;
        let k8 = r.kernel.iter().find(|k| k.0 == 8).unwrap_or(&r.kernel[0]);
        let r23 = e.r2.value + e.r3.value;
        let (pd, pm) = (Energy::sum(&e.profile, 0), Energy::sum(&e.profile, 1));
        let qm = Energy::sum(&e.paper, 1);
        let _ = writeln!(
            md,
            "| {} | {} | {:.4} ± {:.4} | {:.4} ± {:.4} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.4} | {:.4} | {:.4} |",
            r.case,
            r.theta_i,
            e.r2.value,
            e.r2.stderr,
            e.r3.value,
            e.r3.stderr,
            pd / e.r2.value,
            pm / e.r3.value,
            qm / e.r3.value,
            (pd + pm) / r23,
            (pd + qm) / r23,
            e.classical.iter().sum::<f64>() / r23,
            e.better.iter().sum::<f64>() / r23,
            k8.2.e,
            r.no_tilt.e,
            r.paper.e,
            r.noise[1],
            r.directions[0],
            r.directions[1],
            r.directions[2]
        );
    }
    let mut classes: Vec<&'static str> = rows.iter().map(|r| r.class).collect();
    classes.sort();
    classes.dedup();
    for class in classes {
        let Some(r) = rows.iter().find(|r| r.class == class) else {
            continue;
        };
        let e = &r.energy;
        // Energy per unit ln r of orders ≥ 2 at each bin's geometric centre.
        let series = |label: &str, color, style, v: Vec<f64>| Series {
            label: label.into(),
            color,
            style,
            points: (0..radial::RADIAL_BINS)
                .map(|k| {
                    let (lo, hi) = radial::radial_edges(k);
                    let lo = if lo == 0.0 {
                        hi / 10f64.powf(0.125)
                    } else {
                        lo
                    };
                    ((lo * hi).sqrt(), v[k] / (hi / lo).ln())
                })
                .collect(),
            errors: Vec::new(),
        };
        let sum2 = |v: &[[f64; 2]]| v.iter().map(|x| x[0] + x[1]).collect::<Vec<f64>>();
        let sim = series("simulator", [0, 0, 0], Style::Points(3), sum2(&e.sim));
        // Eight decades below the simulator's peak: the far tails of the dipoles and the
        // kernel's stored floor (e^−60) would otherwise take the whole axis.
        let peak = sim.points.iter().map(|p| p.1).fold(0.0, f64::max);
        let plot = Plot {
            title: format!("{}: exit energy of orders >= 2, θi = {}", r.case, r.theta_i),
            x_label: "r (mean free paths)".into(),
            y_label: "energy per unit ln r".into(),
            x_log: true,
            y_log: true,
            x_range: Some((1e-3, 1e3)),
            y_range: (peak > 0.0).then_some((peak * 1e-8, peak * 3.0)),
            series: vec![
                sim,
                series(
                    "kernel (profile)",
                    PALETTE[0],
                    Style::Line,
                    sum2(&e.profile),
                ),
                series("kernel (paper)", PALETTE[1], Style::Line, sum2(&e.paper)),
                series(
                    "classical dipole",
                    PALETTE[2],
                    Style::Line,
                    e.classical.clone(),
                ),
                series("better dipole", PALETTE[3], Style::Line, e.better.clone()),
            ],
        };
        let name = format!("radial-{}.svg", class.replace('/', "-"));
        write_atomic(&out.join(&name), plot.svg(1000, 560)?.as_bytes())
            .map_err(|e| e.to_string())?;
        let _ = writeln!(md, "\n![{class}]({name})");
    }
    Ok(md)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n.max(1) as f64
}

/// Runs everything, writes `report.md`, `errors.csv` and `error-vs-time-<class>.svg` into `out`,
/// and returns the markdown.
pub fn run(
    o: &Options,
    out: &Path,
    progress: &mut crate::progress::Progress,
) -> Result<String, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let start = Instant::now();
    let rows = errors(o, progress)?;
    let timing = crate::bench::run(
        &o.samples,
        TIMING_ROUNDS,
        None,
        &[translucent::baked::Grid::Compact],
        |_, _| {},
    )?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# BSSRDF error against run time\n\nProduced by `cargo run --release -p baker -- report{}` in {:.0} s on {} threads, \
         embedded default tables. Reference: `baker simulate`, {} photons per angle, on 12 r × 7 θs × 9 θo × 24 φo bins. \
         Metric: energy-weighted relative error over every bin, `Σ m |model − ref| / Σ m ref` (m = detector area × projected \
         solid angle); noise = the same figure for the reference's own Monte Carlo error; ∫ = relative error of the \
         integrated reflectance over the grid. Kernel at 8 samples unless stated. \
         *kernel double vs exact*: the same metric against the exact double scattering \
         (`baker::exact`, internal reflection included) at one point per bin, noise-free.\n",
        o.args(),
        start.elapsed().as_secs_f64(),
        o.threads,
        o.photons
    );
    let _ = writeln!(
        md,
        "| case | θi | noise ≥2 | kernel double (noise) | kernel double vs exact | kernel ≥2 | classical dipole ≥2 | better dipole ≥2 | kernel total | classical total | better total | ∫ kernel ≥2 | ∫ classical ≥2 | ∫ better ≥2 |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut csv = String::from(
        "case,class,theta_i,noise_double,noise_ge2,noise_total,model,samples,double,ge2,total,integrated_ge2\n",
    );
    for r in &rows {
        let k8 = r.kernel.iter().find(|k| k.0 == 8).unwrap_or(&r.kernel[0]);
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} ({:.3}) | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.case,
            r.theta_i,
            r.noise[1],
            k8.1.e,
            r.noise[0],
            r.exact_double.0.e,
            k8.2.e,
            r.classical.0.e,
            r.better.0.e,
            k8.3.e,
            r.classical.1.e,
            r.better.1.e,
            k8.2.integrated,
            r.classical.0.integrated,
            r.better.0.integrated
        );
        for k in &r.kernel {
            let _ = writeln!(
                csv,
                "\"{}\",{},{},{:.5},{:.5},{:.5},kernel,{},{:.5},{:.5},{:.5},{:.5}",
                r.case,
                r.class,
                r.theta_i,
                r.noise[0],
                r.noise[1],
                r.noise[2],
                k.0,
                k.1.e,
                k.2.e,
                k.3.e,
                k.2.integrated
            );
        }
        for (name, (a, b)) in [("classical", r.classical), ("better", r.better)] {
            let _ = writeln!(
                csv,
                "\"{}\",{},{},{:.5},{:.5},{:.5},{name},0,,{:.5},{:.5},{:.5}",
                r.case,
                r.class,
                r.theta_i,
                r.noise[0],
                r.noise[1],
                r.noise[2],
                a.e,
                b.e,
                a.integrated
            );
        }
    }
    write_atomic(&out.join("errors.csv"), csv.as_bytes()).map_err(|e| e.to_string())?;
    let _ = writeln!(
        md,
        "\n## Double scattering: the default (quadrature model) against the paper's (density table and one lobe, no internally reflected flights; kernel, 8 samples, default multiple term)\n\n\
         Against the simulator's bins (noisy: its own noise floor in the noise column) and, noise-free, \
         against the exact double scattering of `baker::exact` at one point per bin \
         (`report::exact_double_errors`); ∫ = error of the integral over the grid.\n\n\
         | case | θi | double paper's | double default | ≥2 paper's | ≥2 default | noise double | exact: double paper's | exact: double default | exact: ∫ paper's | exact: ∫ default |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &rows {
        let k8 = r.kernel.iter().find(|k| k.0 == 8).unwrap_or(&r.kernel[0]);
        let (d, g2) = r.paper_double;
        let (ew, eo) = r.exact_double;
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.case,
            r.theta_i,
            d.e,
            k8.1.e,
            g2.e,
            k8.2.e,
            r.noise[0],
            eo.e,
            ew.e,
            eo.integrated,
            ew.integrated
        );
    }
    md.push_str(&energy_section(&rows, out)?);
    md.push_str(&timing_table(&timing));
    // Per class: mean errors against time, and the plots.
    let mut classes: Vec<&'static str> = rows.iter().map(|r| r.class).collect();
    classes.sort();
    classes.dedup();
    let _ = writeln!(
        md,
        "\n## Error against time per material class (mean over its cases and angles; orders ≥ 2)\n\n\
         | class | model | ns per RGB evaluation | mean error ≥2 | mean error total | mean noise ≥2 |\n|---|---|---|---|---|---|"
    );
    let mut goal = String::new();
    let batch = |m: Model| timing.get(m).map_or(f64::NAN, |r| r.batch);
    for class in &classes {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.class == *class).collect();
        let noise = mean(rs.iter().map(|r| r.noise[1]));
        let mut plot = Plot {
            title: format!("{class}: error of orders >= 2 against evaluation time"),
            x_label: "ns per RGB evaluation (Monte Carlo: seconds per grid)".into(),
            y_label: "energy-weighted relative error".into(),
            x_log: true,
            y_log: true,
            x_range: None,
            y_range: None,
            series: Vec::new(),
        };
        let mut kpts = Vec::new();
        for (i, &n) in o.samples.iter().enumerate() {
            let b = batch(Model::Kernel(n));
            let e2 = mean(rs.iter().map(|r| r.kernel[i].2.e));
            let et = mean(rs.iter().map(|r| r.kernel[i].3.e));
            let _ = writeln!(
                md,
                "| {class} | kernel {n} samples | {b:.0} | {e2:.3} | {et:.3} | {noise:.3} |"
            );
            kpts.push((b, e2));
        }
        let ep = mean(rs.iter().map(|r| r.paper.e));
        let _ = writeln!(
            md,
            "| {class} | kernel 8 samples, paper's extrapolation | {:.0} | {ep:.3} | – | {noise:.3} |",
            batch(Model::Paper)
        );
        let en = mean(rs.iter().map(|r| r.no_tilt.e));
        let _ = writeln!(
            md,
            "| {class} | kernel 8 samples, profile without the exit tilt (not timed) | – | {en:.3} | – | {noise:.3} |"
        );
        let ec = mean(rs.iter().map(|r| r.classical.0.e));
        let ect = mean(rs.iter().map(|r| r.classical.1.e));
        let eb = mean(rs.iter().map(|r| r.better.0.e));
        let ebt = mean(rs.iter().map(|r| r.better.1.e));
        let _ = writeln!(
            md,
            "| {class} | classical dipole | {:.0} | {ec:.3} | {ect:.3} | {noise:.3} |",
            batch(Model::Classical32)
        );
        let _ = writeln!(
            md,
            "| {class} | better dipole | {:.0} | {eb:.3} | {ebt:.3} | {noise:.3} |",
            batch(Model::Better32)
        );
        let k8 = o.samples.iter().position(|&n| n == 8).unwrap_or(0);
        let ratio8 = timing
            .get(Model::Kernel(o.samples[k8]))
            .map_or(f64::NAN, |r| r.ratio);
        let e8 = mean(rs.iter().map(|r| r.kernel[k8].2.e));
        let _ = writeln!(
            goal,
            "- {class}: kernel (8 samples) ≥2 error {e8:.3} vs classical dipole {ec:.3} ({:.2}× lower; goal 3×) at {:.1}× its time (goal ≤ 3×): {}",
            ec / e8,
            ratio8,
            if ec / e8 >= 3.0 && ratio8 <= 3.0 {
                "reached"
            } else {
                "not reached"
            }
        );
        plot.series.push(Series {
            label: "kernel (2, 4, 8, 16 samples)".into(),
            color: PALETTE[0],
            style: Style::Line,
            points: kpts,
            errors: Vec::new(),
        });
        plot.series.push(Series {
            label: "classical dipole".into(),
            color: PALETTE[1],
            style: Style::Points(4),
            points: vec![(batch(Model::Classical32), ec)],
            errors: Vec::new(),
        });
        plot.series.push(Series {
            label: "better dipole".into(),
            color: PALETTE[2],
            style: Style::Points(4),
            points: vec![(batch(Model::Better32), eb)],
            errors: Vec::new(),
        });
        let mc: Vec<(f64, f64)> = rs
            .iter()
            .filter(|r| !r.mc.is_empty())
            .flat_map(|r| r.mc.iter().map(|&(s, _, e)| (s * 1e9, e)))
            .collect();
        if !mc.is_empty() {
            plot.series.push(Series {
                label: "plain Monte Carlo (whole grid; x = ns for the grid)".into(),
                color: PALETTE[3],
                style: Style::Points(3),
                points: mc,
                errors: Vec::new(),
            });
        }
        plot.series.push(Series {
            label: "reference noise floor".into(),
            color: [150, 150, 150],
            style: Style::Line,
            points: vec![(10.0, noise), (1e11, noise)],
            errors: Vec::new(),
        });
        let name = format!("error-vs-time-{}.svg", class.replace('/', "-"));
        let svg = plot.svg(980, 520)?;
        write_atomic(&out.join(&name), svg.as_bytes()).map_err(|e| e.to_string())?;
    }
    let _ = writeln!(
        md,
        "\n## The goal: orders ≥ 2 error 3× lower than the classical dipole's at ≤ 3× its time\n\n{goal}"
    );
    let _ = writeln!(
        md,
        "\n## Plain Monte Carlo: time to an error level (θi = 0, orders ≥ 2, against the reference)\n\n\
         | case | photons | seconds for the whole grid | error ≥2 |\n|---|---|---|---|"
    );
    for r in rows.iter().filter(|r| !r.mc.is_empty()) {
        for (s, p, e) in &r.mc {
            let _ = writeln!(md, "| {} | {p} | {s:.2} | {e:.3} |", r.case);
        }
    }
    let _ = writeln!(
        md,
        "\nAll kernel sample counts per case are in `errors.csv`; the error-against-time plots are `error-vs-time-*.svg`."
    );
    write_atomic(&out.join("report.md"), md.as_bytes()).map_err(|e| e.to_string())?;
    Ok(md)
}
