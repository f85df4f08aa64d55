//! `baker study`: the paper's correlation study (its Figures 2 and 3 and the claims of NOTES
//! §6), from our simulator, with the statistics of [`crate::correlation`].
//!
//! Runs: Figure 2's material (`θi = 0, α = 0.95, g = 0.3, η = 1.3`) with more photons, and for
//! each `g` of the list the three series of Figure 3 — `α ∈ {0.5, 0.8, 0.95, 0.99}` at
//! `η = 1, θi = 0`; `θi ∈ {0, 30, 60, 80}` at `α = 0.99, η = 1`; `η ∈ {1, 1.2, 1.3, 1.5}` at
//! `α = 0.99, θi = 0` — on the paper's sample grid. Outputs in `--out`: `fig2.svg`, `fig2.csv`,
//! `fig3.csv`, `fig3{a,b,c}-{equal,energy}.svg`, `summary.md`.

use crate::correlation::{self, Analysis, Multiple};
use crate::plot::{PALETTE, Plot, Series, Style};
use crate::sim::{self, Material, file::write_atomic, grid::Grid};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Study size.
#[derive(Clone, Debug)]
pub struct Options {
    /// `g` values of Figure 3.
    pub g: Vec<f64>,
    /// Photons per angle for Figure 3.
    pub photons: u64,
    /// Photons for Figure 2.
    pub photons_fig2: u64,
    /// Worker threads.
    pub threads: usize,
    /// Seed.
    pub seed: u64,
}

impl Options {
    /// The default study (about 35 minutes on 2 cores).
    pub fn full(threads: usize) -> Self {
        Self {
            g: vec![
                -0.9, -0.7, -0.5, -0.3, -0.1, 0.0, 0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95,
            ],
            photons: 40_000,
            photons_fig2: 400_000,
            threads,
            seed: 1,
        }
    }

    /// `--quick` (about 2 minutes).
    pub fn quick(threads: usize) -> Self {
        Self {
            g: vec![-0.9, -0.5, 0.0, 0.3, 0.9],
            photons: 4_000,
            photons_fig2: 40_000,
            threads,
            seed: 1,
        }
    }
}

/// One analysed angle of one material.
#[derive(Clone, Debug)]
pub struct Row {
    /// Figure 3 series (`alpha`, `theta_i`, `eta`, or `fig2`).
    pub series: &'static str,
    /// Material.
    pub material: Material,
    /// Incidence angle, degrees.
    pub theta_i: f64,
    /// Photons simulated.
    pub photons: u64,
    /// Integrated reflectance of order 2, orders ≥ 3 (nee estimator).
    pub reflectance: [f64; 2],
    /// Analyses for `y` = orders ≥ 2 and ≥ 3.
    pub ge2: Analysis,
    /// See `ge2`.
    pub ge3: Analysis,
}

struct Job {
    series: Vec<&'static str>,
    material: Material,
    theta_i: Vec<f64>,
    photons: u64,
}

fn jobs(o: &Options) -> Vec<Job> {
    let mut jobs = vec![Job {
        series: vec!["fig2"],
        material: Material {
            albedo: 0.95,
            g: 0.3,
            eta: 1.3,
        },
        theta_i: vec![0.0],
        photons: o.photons_fig2,
    }];
    for &g in &o.g {
        let m = |albedo, eta| Material { albedo, g, eta };
        // α = 0.99, η = 1 at four angles serves all three series (θi = 0 is in each).
        jobs.push(Job {
            series: vec!["alpha+theta_i+eta", "theta_i", "theta_i", "theta_i"],
            material: m(0.99, 1.0),
            theta_i: vec![0.0, 30.0, 60.0, 80.0],
            photons: o.photons,
        });
        for albedo in [0.5, 0.8, 0.95] {
            jobs.push(Job {
                series: vec!["alpha"],
                material: m(albedo, 1.0),
                theta_i: vec![0.0],
                photons: o.photons,
            });
        }
        for eta in [1.2, 1.3, 1.5] {
            jobs.push(Job {
                series: vec!["eta"],
                material: m(0.99, eta),
                theta_i: vec![0.0],
                photons: o.photons,
            });
        }
    }
    jobs
}

/// One analysed angle: `θi`, reflectances `(R₂, R≥3)`, the bins, and the analyses for
/// `y` = orders ≥ 2 and ≥ 3.
pub type AngleAnalysis = (f64, [f64; 2], Vec<correlation::Bin>, Analysis, Analysis);

/// Simulates `m` at `theta_i` on the paper's grid and analyses every angle.
pub fn simulate_and_analyse(
    m: Material,
    theta_i: &[f64],
    photons: u64,
    seed: u64,
    threads: usize,
) -> Result<Vec<AngleAnalysis>, String> {
    let grid = Grid::paper();
    let cfg = sim::Config::three_classes(m, theta_i, grid.clone(), photons, seed, threads);
    let out = sim::run(&cfg, |_, _, _| {})?;
    Ok(out
        .angles
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let bins = correlation::bins(&grid, a);
            let s = seed.wrapping_mul(1000) + k as u64;
            let ge2 = correlation::analyse(&bins, Multiple::Ge2, s);
            let ge3 = correlation::analyse(&bins, Multiple::Ge3, s);
            (
                a.theta_i_deg,
                [a.nee[1].value, a.ge3[1].value],
                bins,
                ge2,
                ge3,
            )
        })
        .collect())
}

/// Runs the study, writes its files into `out`, and returns the rows.
pub fn run(
    o: &Options,
    out: &Path,
    progress: &mut crate::progress::Progress,
) -> Result<Vec<Row>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let start = Instant::now();
    let jobs = jobs(o);
    let total: u64 = jobs
        .iter()
        .map(|j| j.photons * j.theta_i.len() as u64)
        .sum();
    let mut done = 0u64;
    let mut rows = Vec::new();
    for (n, job) in jobs.iter().enumerate() {
        let results = simulate_and_analyse(
            job.material,
            &job.theta_i,
            job.photons,
            o.seed + n as u64,
            o.threads,
        )?;
        for (k, (theta_i, refl, bins, ge2, ge3)) in results.into_iter().enumerate() {
            if job.series[0] == "fig2" {
                write_fig2(out, &bins, &ge3, &ge2, job.material)?;
            }
            rows.push(Row {
                series: job.series[k],
                material: job.material,
                theta_i,
                photons: job.photons,
                reflectance: refl,
                ge2,
                ge3,
            });
        }
        done += job.photons * job.theta_i.len() as u64;
        progress.step(done, total, &format!("run {}/{}", n + 1, jobs.len()));
    }
    write_atomic(&out.join("fig3.csv"), csv(&rows).as_bytes())
        .map_err(|e| format!("fig3.csv: {e}"))?;
    for (panel, series, title) in [
        ("a", "alpha", "α (η = 1, θi = 0)"),
        ("b", "theta_i", "θi (α = 0.99, η = 1)"),
        ("c", "eta", "η (α = 0.99, θi = 0)"),
    ] {
        for energy in [false, true] {
            let svg = fig3(&rows, series, title, energy)?;
            let name = format!(
                "fig3{panel}-{}.svg",
                if energy { "energy" } else { "equal" }
            );
            write_atomic(&out.join(&name), svg.as_bytes()).map_err(|e| format!("{name}: {e}"))?;
        }
    }
    let md = summary(o, &rows, start.elapsed().as_secs_f64());
    write_atomic(&out.join("summary.md"), md.as_bytes()).map_err(|e| format!("summary.md: {e}"))?;
    Ok(rows)
}

fn in_series(r: &Row, series: &str) -> bool {
    r.series == series || (r.series == "alpha+theta_i+eta" && series != "fig2")
}

/// The series value of a row: α, θi or η.
fn key(r: &Row, series: &str) -> f64 {
    match series {
        "alpha" => r.material.albedo,
        "theta_i" => r.theta_i,
        _ => r.material.eta,
    }
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "series,g,albedo,eta,theta_i_deg,photons,y,bins,used,energy_share,r_equal,r_equal_sd,r_energy,r_energy_sd,a_equal,b_equal,a_energy,b_energy,f_a,f_b,f_p,f_error,f_error_kernel,affine_error,noise_floor,R2,R_ge3\n",
    );
    for r in rows {
        for (y, a) in [("ge2", &r.ge2), ("ge3", &r.ge3)] {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{y},{},{},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.6},{:.5},{:.6},{:.5},{:.6},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}",
                r.series,
                r.material.g,
                r.material.albedo,
                r.material.eta,
                r.theta_i,
                r.photons,
                a.bins,
                a.used,
                a.energy_share,
                a.r_equal.0,
                a.r_equal.1,
                a.r_energy.0,
                a.r_energy.1,
                a.affine_equal.0,
                a.affine_equal.1,
                a.affine_energy.0,
                a.affine_energy.1,
                a.f.0,
                a.f.1,
                a.f.2,
                a.f_error,
                a.f_error_kernel,
                a.affine_error,
                a.noise_floor,
                r.reflectance[0],
                r.reflectance[1]
            );
        }
    }
    s
}

fn fig3(rows: &[Row], series: &str, title: &str, energy: bool) -> Result<String, String> {
    let mut keys: Vec<f64> = rows
        .iter()
        .filter(|r| in_series(r, series))
        .map(|r| key(r, series))
        .collect();
    keys.sort_by(f64::total_cmp);
    keys.dedup();
    let mut plot = Plot {
        title: format!(
            "r(L2, L>=3) vs g for {title}, {} weights",
            if energy { "energy" } else { "equal" }
        ),
        x_label: "g".into(),
        y_label: "correlation r".into(),
        x_log: false,
        y_log: false,
        x_range: Some((-1.0, 1.0)),
        y_range: Some((-0.2, 1.02)),
        series: Vec::new(),
    };
    let name = match series {
        "alpha" => "α",
        "theta_i" => "θi",
        _ => "η",
    };
    for (c, k) in keys.iter().enumerate() {
        // (g, r, its bootstrap spread).
        let mut pts: Vec<(f64, f64, f64)> = rows
            .iter()
            .filter(|r| in_series(r, series) && key(r, series) == *k)
            .map(|r| {
                let a = &r.ge3;
                let (v, e) = if energy { a.r_energy } else { a.r_equal };
                (r.material.g, v, e)
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        plot.series.push(Series {
            label: format!("{name} = {k}"),
            color: PALETTE[c % PALETTE.len()],
            style: Style::Line,
            points: pts.iter().map(|p| (p.0, p.1)).collect(),
            errors: pts.iter().map(|p| p.2).collect(),
        });
    }
    plot.svg(820, 480)
}

/// Bins drawn per series in Figure 2's plot.
const FIG2_POINTS: usize = 3000;

/// Figure 2 alone (`study --fig2`): the same run, seed and outputs (`fig2.csv`, `fig2.svg`) as
/// the full study's first job, without Figure 3 or the summary.
pub fn fig2_only(o: &Options, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let jobs = jobs(o);
    let job = jobs.first().ok_or("study: no Figure 2 job")?;
    let results = simulate_and_analyse(job.material, &job.theta_i, job.photons, o.seed, o.threads)?;
    for (_, _, bins, ge2, ge3) in results {
        write_fig2(out, &bins, &ge3, &ge2, job.material)?;
    }
    Ok(())
}

fn write_fig2(
    out: &Path,
    bins: &[correlation::Bin],
    ge3: &Analysis,
    ge2: &Analysis,
    m: Material,
) -> Result<(), String> {
    let mut csv = String::from("r,x_L2,sx,y_ge3,sy_ge3,measure,counted_ge3\n");
    for b in bins.iter().filter(|b| b.x > 0.0 || b.y3 > 0.0) {
        let counted = b.x > 3.0 * b.sx && b.y3 > 3.0 * b.sy3;
        let _ = writeln!(
            csv,
            "{},{:e},{:e},{:e},{:e},{:e},{}",
            b.r, b.x, b.sx, b.y3, b.sy3, b.measure, counted as u8
        );
    }
    write_atomic(&out.join("fig2.csv"), csv.as_bytes()).map_err(|e| format!("fig2.csv: {e}"))?;
    let mut plot = Plot {
        title: format!(
            "Figure 2: θi = 0, α = {}, g = {}, η = {}: r = {:.4} (equal), {:.4} (energy)",
            m.albedo, m.g, m.eta, ge3.r_equal.0, ge3.r_energy.0
        ),
        x_label: "double scattering L2, 1/(mfp^2 sr) per unit power".into(),
        y_label: "multiple scattering".into(),
        x_log: true,
        y_log: true,
        x_range: None,
        y_range: None,
        series: Vec::new(),
    };
    let counted = |b: &&correlation::Bin| b.x > 3.0 * b.sx && b.y3 > 3.0 * b.sy3;
    // Every k-th counted bin is drawn (at most FIG2_POINTS per series), so the SVG stays small;
    // fig2.csv has them all.
    let n_counted = bins.iter().filter(counted).count();
    let every = n_counted.div_ceil(FIG2_POINTS).max(1);
    let thinned = || bins.iter().filter(counted).step_by(every);
    let of = if every > 1 {
        format!(", every {every}th of {n_counted}")
    } else {
        String::new()
    };
    plot.series.push(Series {
        label: format!("bins, orders >= 3 (counted{of})"),
        color: PALETTE[0],
        style: Style::Points(1),
        points: thinned().map(|b| (b.x, b.y3)).collect(),
        errors: Vec::new(),
    });
    plot.series.push(Series {
        label: format!("bins, orders >= 2 (counted{of})"),
        color: [170, 170, 170],
        style: Style::Points(1),
        points: thinned().map(|b| (b.x, b.x + b.y3)).collect(),
        errors: Vec::new(),
    });
    let (lo, hi) = bins
        .iter()
        .filter(counted)
        .fold((f64::INFINITY, 0.0f64), |(l, h), b| {
            (l.min(b.x), h.max(b.x))
        });
    for (label, a, color) in [
        ("fitted f, orders >= 3", ge3, PALETTE[1]),
        ("fitted f, orders >= 2", ge2, PALETTE[2]),
    ] {
        let (fa, fb, fp) = a.f;
        let curve: Vec<(f64, f64)> = (0..=200)
            .map(|i| {
                let x = lo * (hi / lo).powf(i as f64 / 200.0);
                (x, correlation::f64_extrapolate(x, fa, fb, fp))
            })
            .collect();
        plot.series.push(Series {
            label: format!("{label}: a={fa:.3} b={fb:.4} p={fp:.3}"),
            color,
            style: Style::Line,
            points: curve,
            errors: Vec::new(),
        });
    }
    let svg = plot.svg(1040, 640)?;
    write_atomic(&out.join("fig2.svg"), svg.as_bytes()).map_err(|e| format!("fig2.svg: {e}"))
}

fn pm(v: (f64, f64)) -> String {
    format!("{:.4} ± {:.4}", v.0, v.1)
}

fn summary(o: &Options, rows: &[Row], secs: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Correlation study: our measurements beside the paper's claims\n\n\
         Produced by `cargo run --release -p baker -- study{}` in {secs:.0} s on {} threads \
         ({} photons per angle for Figure 3, {} for Figure 2; the paper's sample grid: \
         12 r × 13 θs × 18 θo × 72 φo bins). Statistics: `baker/src/correlation.rs` — a bin \
         counts when x and y both exceed 3 standard errors; *equal* weights count each bin \
         once, *energy* weights by the light it carries (area × projected solid angle × y); \
         ± is the bootstrap spread over the bins' Monte Carlo noise (30 redraws). Radiances \
         are in 1/(mfp²·sr) per unit incident power. L2 is the next-event estimate of \
         exactly two scattering events.\n",
        if o.photons < Options::full(1).photons {
            " --quick"
        } else {
            ""
        },
        o.threads,
        o.photons,
        o.photons_fig2
    );
    if let Some(f2) = rows.iter().find(|r| r.series == "fig2") {
        let _ = writeln!(
            s,
            "## Figure 2: θi = 0, α = 0.95, g = 0.3, η = 1.3\n\n\
             Paper: r = 0.998.\n\n\
             | y | bins counted | their share of the energy | r, equal | r, energy | affine fit (equal) | affine fit (energy) | f: a, b, p | f error (energy-weighted) | noise floor |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for (y, a) in [("orders ≥ 2", &f2.ge2), ("orders ≥ 3", &f2.ge3)] {
            let _ = writeln!(
                s,
                "| {y} | {} of {} | {:.3} | {} | {} | {:.3}x + {:.4} | {:.3}x + {:.4} | {:.3}, {:.4}, {:.3} | {:.3} | {:.3} |",
                a.used,
                a.bins,
                a.energy_share,
                pm(a.r_equal),
                pm(a.r_energy),
                a.affine_equal.0,
                a.affine_equal.1,
                a.affine_energy.0,
                a.affine_energy.1,
                a.f.0,
                a.f.1,
                a.f.2,
                a.f_error,
                a.noise_floor
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## y ≈ 1.04x + 0.02 for g = 0, α = 0.99, η = 1, for all θi; \"two-event scattering \
         amounts for 96 % of multiple scattering\"\n\n\
         | θi | y | affine fit (equal) | affine fit (energy) | r, equal | r, energy | R2 / R≥2 | R2 / R≥3 |\n|---|---|---|---|---|---|---|---|"
    );
    for r in rows.iter().filter(|r| {
        in_series(r, "theta_i") && r.material.g == 0.0 && r.series != "alpha" && r.series != "eta"
    }) {
        for (y, a) in [("≥ 2", &r.ge2), ("≥ 3", &r.ge3)] {
            let [r2, r3] = r.reflectance;
            let _ = writeln!(
                s,
                "| {} | {y} | {:.3}x + {:.4} | {:.3}x + {:.4} | {} | {} | {:.3} | {:.3} |",
                r.theta_i,
                a.affine_equal.0,
                a.affine_equal.1,
                a.affine_energy.0,
                a.affine_energy.1,
                pm(a.r_equal),
                pm(a.r_energy),
                r2 / (r2 + r3),
                r2 / r3
            );
        }
    }
    let fig3: Vec<&Row> = rows.iter().filter(|r| r.series != "fig2").collect();
    let points: Vec<(f64, &str, f64, f64)> = fig3
        .iter()
        .flat_map(|r| {
            [
                (r.material.g, "ge2", r.ge2.r_equal.0, r.ge2.r_energy.0),
                (r.material.g, "ge3", r.ge3.r_equal.0, r.ge3.r_energy.0),
            ]
        })
        .collect();
    s.push_str(&r_by_g_range(&points));
    let _ = writeln!(
        s,
        "\nEvery run, y = orders ≥ 3 (all figures in `fig3.csv`, with y = orders ≥ 2 too):\n\n\
         | series | g | α | η | θi | bins counted | r, equal | r, energy | f: a, b, p | f error | noise floor |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &fig3 {
        let a = &r.ge3;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.3}, {:.4}, {:.3} | {:.3} | {:.3} |",
            r.series,
            r.material.g,
            r.material.albedo,
            r.material.eta,
            r.theta_i,
            a.used,
            pm(a.r_equal),
            pm(a.r_energy),
            a.f.0,
            a.f.1,
            a.f.2,
            a.f_error,
            a.noise_floor
        );
    }
    let _ = writeln!(
        s,
        "\n## Table sizes\n\nPaper: 128 × 256, three channels of 4 bytes: \"512 KB\", 20 tables \
         \"7.5 MB\". Arithmetic: 128 × 256 × 3 × 4 = {} bytes = 384 KiB, × 20 = {:.2} MiB \
         ({:.2} MB). Ours: `tables/density-report.md`.",
        128 * 256 * 3 * 4,
        (128 * 256 * 3 * 4 * 20) as f64 / 1048576.0,
        (128 * 256 * 3 * 4 * 20) as f64 / 1e6
    );
    s
}

/// The Figure 3 claim table: per `y` and `g` range, the lowest and median `r` (equal and energy
/// weights) and the share of runs above 0.95. `points` are `(g, y, r_equal, r_energy)` with `y`
/// `ge2` or `ge3` (the `fig3.csv` columns).
pub fn r_by_g_range(points: &[(f64, &str, f64, f64)]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n## r > 0.95 for g > −0.5, and no correlation for g < −0.5 (Figure 3)\n\n\
         Over every run of Figure 3 (all α, θi, η series) with g in the range:\n\n\
         | y | g range | runs | lowest r, equal | lowest r, energy | median r, equal | median r, energy | share with r > 0.95 (equal) |\n|---|---|---|---|---|---|---|---|"
    );
    for (y, label) in [("ge2", "orders ≥ 2"), ("ge3", "orders ≥ 3")] {
        for (range, lo, hi) in [
            ("g > −0.5", -0.5 + 1e-9, 1.0),
            ("g = −0.5", -0.5 - 1e-9, -0.5 + 1e-9),
            ("g < −0.5", -1.0, -0.5 - 1e-9),
        ] {
            let sel: Vec<&(f64, &str, f64, f64)> = points
                .iter()
                .filter(|p| p.1 == y && p.0 > lo && p.0 < hi)
                .collect();
            if sel.is_empty() {
                continue;
            }
            let mut eq: Vec<f64> = sel.iter().map(|p| p.2).collect();
            let mut en: Vec<f64> = sel.iter().map(|p| p.3).collect();
            eq.sort_by(f64::total_cmp);
            en.sort_by(f64::total_cmp);
            let above = eq.iter().filter(|&&r| r > 0.95).count();
            let _ = writeln!(
                s,
                "| {label} | {range} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {}/{} |",
                sel.len(),
                eq[0],
                en[0],
                eq[eq.len() / 2],
                en[en.len() / 2],
                above,
                sel.len()
            );
        }
    }
    s
}

/// [`r_by_g_range`] from a study's `fig3.csv`.
pub fn r_by_g_range_from_csv(csv: &str) -> Result<String, String> {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().ok_or("empty fig3.csv")?.split(',').collect();
    let col = |name: &str| {
        head.iter()
            .position(|h| *h == name)
            .ok_or(format!("fig3.csv has no column {name}"))
    };
    let (cs, cg, cy, ceq, cen) = (
        col("series")?,
        col("g")?,
        col("y")?,
        col("r_equal")?,
        col("r_energy")?,
    );
    let mut points = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let bad = || format!("fig3.csv line {}: malformed", n + 2);
        if f.len() < head.len() {
            return Err(bad());
        }
        if f[cs] == "fig2" {
            continue;
        }
        let num = |i: usize| f[i].parse::<f64>().map_err(|_| bad());
        let y = if f[cy] == "ge2" { "ge2" } else { "ge3" };
        points.push((num(cg)?, y, num(ceq)?, num(cen)?));
    }
    Ok(r_by_g_range(&points))
}
