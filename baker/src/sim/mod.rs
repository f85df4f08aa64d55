//! `baker simulate`: the Monte Carlo experiment of the paper's §3.2 with every scattering order
//! kept apart (see `walk` for the physics and estimators, `grid` for the sample grid, `file` for
//! the output format).
//!
//! Parallel and reproducible: the photons of each incidence angle are cut into chunks of a size
//! that depends only on the photon count; chunk `c` of angle `i` draws from the xoshiro256++
//! stream `seed_from_u64(seed)` long-jumped `i` times and jumped `c` times; chunk tallies are
//! merged in chunk order. The bytes written are therefore the same for any thread count.
//! Standard errors of the bins are batch means over the chunks; those of the reflectances use
//! each photon's own contribution.

pub mod file;
pub mod grid;
pub mod walk;

use crate::radial;
use grid::Grid;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;
pub use walk::Material;
use walk::{ChunkTally, Walker};

/// A full simulation request.
#[derive(Clone, Debug)]
pub struct Config {
    /// The material.
    pub material: Material,
    /// Incidence angles, degrees from the normal, each in `[0, 90)`.
    pub theta_i_deg: Vec<f64>,
    /// The detector grid; `None` tallies only the reflectances.
    pub grid: Option<Grid>,
    /// Photons requested per incidence angle (rounded up to whole chunks).
    pub photons: u64,
    /// Seed of all streams.
    pub seed: u64,
    /// Order classes kept apart: `1, 2, …, orders − 1` and `orders+` (so 3 gives 1, 2, 3+);
    /// at least 3.
    pub orders: usize,
    /// Collisions followed at most; the energy scattered beyond is reported as truncated.
    pub max_order: u32,
    /// Detector connections whose attenuation `e^{−|d|}` is below this are skipped (0: none).
    pub skip_attenuation: f64,
    /// Worker threads.
    pub threads: usize,
}

impl Config {
    /// The run the study, the coefficient bake and the report share: order classes `1, 2, 3+`,
    /// at most 10 000 collisions, connections with `e^{−|d|} < 1e−6` skipped.
    pub fn three_classes(
        material: Material,
        theta_i_deg: &[f64],
        grid: Grid,
        photons: u64,
        seed: u64,
        threads: usize,
    ) -> Self {
        Self {
            material,
            theta_i_deg: theta_i_deg.to_vec(),
            grid: Some(grid),
            photons,
            seed,
            orders: 3,
            max_order: 10_000,
            skip_attenuation: 1e-6,
            threads,
        }
    }

    /// The analog totals and profiles of one incidence angle without a detector grid, every
    /// walk followed to the end (up to 10⁶ collisions): what the energy closure and the
    /// effective albedo compare with.
    pub fn totals(
        material: Material,
        theta_i_deg: f64,
        photons: u64,
        seed: u64,
        threads: usize,
    ) -> Self {
        Self {
            material,
            theta_i_deg: vec![theta_i_deg],
            grid: None,
            photons,
            seed,
            orders: 3,
            max_order: 1_000_000,
            skip_attenuation: 0.0,
            threads,
        }
    }

    /// Check every field; the message names the bad one.
    pub fn validate(&self) -> Result<(), String> {
        let m = &self.material;
        if !(0.0..=1.0).contains(&m.albedo) {
            return Err(format!("albedo must be in [0, 1], got {}", m.albedo));
        }
        if !(m.g > -1.0 && m.g < 1.0) {
            return Err(format!("g must be in (-1, 1), got {}", m.g));
        }
        if !(m.eta > 0.0 && m.eta.is_finite()) {
            return Err(format!("eta must be positive and finite, got {}", m.eta));
        }
        if self.theta_i_deg.is_empty() || self.theta_i_deg.iter().any(|t| !(0.0..90.0).contains(t))
        {
            return Err("theta-i must list angles in [0, 90) degrees".into());
        }
        if self.photons == 0 {
            return Err("photons must be positive".into());
        }
        if self.orders < 3 {
            return Err("orders must be at least 3 (classes 1, 2 and 3+)".into());
        }
        if self.max_order < self.orders as u32 {
            return Err("max-order must be at least orders".into());
        }
        if !(0.0..1.0).contains(&self.skip_attenuation) {
            return Err("skip-attenuation must be in [0, 1)".into());
        }
        if self.threads == 0 {
            return Err("threads must be positive".into());
        }
        if let Some(g) = &self.grid {
            g.validate()?;
        }
        Ok(())
    }

    /// Photons per chunk: about 64 chunks, between 16 and 16384 photons each.
    pub fn chunk_size(&self) -> u64 {
        self.photons.div_ceil(64).clamp(16, 16_384)
    }

    /// Chunks per incidence angle.
    pub fn chunks(&self) -> u64 {
        self.photons.div_ceil(self.chunk_size())
    }

    /// Photons actually walked per incidence angle.
    pub fn photons_used(&self) -> u64 {
        self.chunks() * self.chunk_size()
    }

    /// Labels of the order classes: "1", "2", …, "K+".
    pub fn class_labels(&self) -> Vec<String> {
        (1..=self.orders)
            .map(|k| {
                if k == self.orders {
                    format!("{k}+")
                } else {
                    k.to_string()
                }
            })
            .collect()
    }
}

/// A reflectance with its standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Mean per unit incident power.
    pub value: f64,
    /// Standard error of the mean.
    pub stderr: f64,
}

impl Estimate {
    fn from_sums(s: [f64; 2], n: u64) -> Estimate {
        let n = n as f64;
        let mean = s[0] / n;
        let var = ((s[1] / n - mean * mean) * n / (n - 1.0)).max(0.0);
        Estimate {
            value: mean,
            stderr: (var / n).sqrt(),
        }
    }
}

/// Results for one incidence angle.
#[derive(Clone, Debug)]
pub struct AngleResult {
    /// Incidence angle, degrees.
    pub theta_i_deg: f64,
    /// Entry Fresnel transmission.
    pub transmission: f64,
    /// Reflectance per order class, analog estimator.
    pub analog: Vec<Estimate>,
    /// Reflectance per order class, integrated next-event estimator.
    pub nee: Vec<Estimate>,
    /// All orders, analog and nee.
    pub all: [Estimate; 2],
    /// Orders ≥ 3, analog and nee.
    pub ge3: [Estimate; 2],
    /// Energy scattered beyond `max_order`.
    pub truncated: Estimate,
    /// BSSRDF per bin, `class × grid.bins()`, 1/(mfp²·sr) per unit incident power.
    pub bssrdf: Vec<f64>,
    /// Standard error of each bin (batch means over chunks).
    pub bssrdf_stderr: Vec<f64>,
    /// Analog escapes per class and radial bin (`crate::radial`: 48 bins and one beyond
    /// 1000 mfp), `class × 49`, per unit incident power, with batch-means standard errors.
    pub profile: Vec<Estimate>,
    /// Analog escapes per class and azimuthal cell (`crate::radial`), `class × 30`.
    pub azimuth: Vec<Estimate>,
    /// Analog escapes per class and exit-direction cell (`crate::radial`), `class × 60`.
    pub direction: Vec<Estimate>,
    /// Collisions walked.
    pub collisions: u64,
    /// Detector connections evaluated.
    pub connections: u64,
}

/// The whole run.
#[derive(Clone, Debug)]
pub struct Output {
    /// The request.
    pub config: Config,
    /// One per incidence angle, in the order requested.
    pub angles: Vec<AngleResult>,
    /// Wall time, seconds.
    pub seconds: f64,
}

struct Merge {
    next: u64,
    pending: BTreeMap<u64, ChunkTally>,
    bins_sum: Vec<f64>,
    bins_sq: Vec<f64>,
    /// Σ over chunks of each chunk's profile, azimuth and direction sums, and of their squares.
    escapes_sum: Vec<f64>,
    escapes_sq: Vec<f64>,
    acc: ChunkTally,
}

/// Run the simulation. `progress` is called on the merging thread with (chunks done, chunks
/// in all, seconds elapsed) whenever a chunk is merged.
pub fn run(cfg: &Config, mut progress: impl FnMut(u64, u64, f64)) -> Result<Output, String> {
    cfg.validate()?;
    let start = Instant::now();
    let classes = cfg.orders;
    let nbins = cfg.grid.as_ref().map_or(0, Grid::bins);
    let walkers: Vec<Walker> = cfg
        .theta_i_deg
        .iter()
        .map(|&t| {
            Walker::new(
                cfg.material,
                t,
                cfg.grid.as_ref(),
                classes,
                cfg.max_order,
                cfg.skip_attenuation,
            )
        })
        .collect();
    let chunks = cfg.chunks();
    let chunk = cfg.chunk_size();
    let mut rngs: Vec<Xoshiro256PlusPlus> = Vec::with_capacity(walkers.len() * chunks as usize);
    let mut angle_base = Xoshiro256PlusPlus::seed_from_u64(cfg.seed);
    for _ in &walkers {
        let mut r = angle_base.clone();
        for _ in 0..chunks {
            rngs.push(r.clone());
            r.jump();
        }
        angle_base.long_jump();
    }
    let total = rngs.len();
    let next = AtomicUsize::new(0);
    let mut merges: Vec<Merge> = walkers
        .iter()
        .map(|_| Merge {
            next: 0,
            pending: BTreeMap::new(),
            bins_sum: vec![0.0; classes * nbins],
            bins_sq: vec![0.0; classes * nbins],
            escapes_sum: vec![0.0; classes * ESCAPE_CELLS],
            escapes_sq: vec![0.0; classes * ESCAPE_CELLS],
            acc: ChunkTally::new(classes, 0),
        })
        .collect();
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel::<(usize, u64, ChunkTally)>();
        for _ in 0..cfg.threads.min(total) {
            let tx = tx.clone();
            let (walkers, rngs, next) = (&walkers, &rngs, &next);
            s.spawn(move || {
                loop {
                    let job = next.fetch_add(1, Ordering::Relaxed);
                    if job >= total {
                        break;
                    }
                    let (angle, c) = (job / chunks as usize, job as u64 % chunks);
                    let mut rng = rngs[job].clone();
                    let mut t = ChunkTally::new(classes, nbins);
                    walkers[angle].run(chunk, &mut rng, &mut t);
                    if tx.send((angle, c, t)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut done = 0u64;
        for (angle, c, t) in rx {
            let m = &mut merges[angle];
            m.pending.insert(c, t);
            while let Some(t) = m.pending.remove(&m.next) {
                merge_chunk(m, t);
                m.next += 1;
                done += 1;
                progress(done, total as u64, start.elapsed().as_secs_f64());
            }
        }
    });
    let n = cfg.photons_used();
    let angles = cfg
        .theta_i_deg
        .iter()
        .zip(walkers.iter().zip(merges))
        .map(|(&theta, (w, m))| {
            let (bssrdf, bssrdf_stderr) = bin_estimates(cfg, &m, chunks, chunk);
            let escapes = escape_estimates(&m, chunks, chunk);
            let split = classes * (radial::RADIAL_BINS + 1);
            let split2 = split + classes * radial::AZIMUTH_CELLS;
            AngleResult {
                theta_i_deg: theta,
                transmission: w.transmission(),
                analog: m
                    .acc
                    .analog
                    .iter()
                    .map(|&s| Estimate::from_sums(s, n))
                    .collect(),
                nee: m
                    .acc
                    .nee
                    .iter()
                    .map(|&s| Estimate::from_sums(s, n))
                    .collect(),
                all: [
                    Estimate::from_sums(m.acc.all[0], n),
                    Estimate::from_sums(m.acc.all[1], n),
                ],
                ge3: [
                    Estimate::from_sums(m.acc.ge3[0], n),
                    Estimate::from_sums(m.acc.ge3[1], n),
                ],
                truncated: Estimate::from_sums(m.acc.truncated, n),
                bssrdf,
                bssrdf_stderr,
                profile: escapes[..split].to_vec(),
                azimuth: escapes[split..split2].to_vec(),
                direction: escapes[split2..].to_vec(),
                collisions: m.acc.collisions,
                connections: m.acc.connections,
            }
        })
        .collect();
    Ok(Output {
        config: cfg.clone(),
        angles,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Escape cells per class: the radial bins, the azimuthal cells and the exit-direction cells.
const ESCAPE_CELLS: usize =
    radial::RADIAL_BINS + 1 + radial::AZIMUTH_CELLS + radial::DIRECTION_CELLS;

/// Batch means over chunks of the escape tallies (profile, azimuth, direction), per unit
/// power.
fn escape_estimates(m: &Merge, chunks: u64, chunk: u64) -> Vec<Estimate> {
    let (b, n) = (chunks as f64, chunk as f64);
    m.escapes_sum
        .iter()
        .zip(&m.escapes_sq)
        .map(|(&s, &q)| {
            let mean = s / (n * b);
            let var = if chunks > 1 {
                ((q / (n * n) - b * mean * mean) / (b * (b - 1.0))).max(0.0)
            } else {
                f64::NAN
            };
            Estimate {
                value: mean,
                stderr: var.sqrt(),
            }
        })
        .collect()
}

fn merge_chunk(m: &mut Merge, t: ChunkTally) {
    for (i, &v) in t
        .profile
        .iter()
        .chain(&t.azimuth)
        .chain(&t.direction)
        .enumerate()
    {
        m.escapes_sum[i] += v;
        m.escapes_sq[i] += v * v;
    }
    for ((s, q), &v) in m.bins_sum.iter_mut().zip(m.bins_sq.iter_mut()).zip(&t.bins) {
        *s += v;
        *q += v * v;
    }
    let a = &mut m.acc;
    for (x, y) in a
        .analog
        .iter_mut()
        .zip(&t.analog)
        .chain(a.nee.iter_mut().zip(&t.nee))
    {
        x[0] += y[0];
        x[1] += y[1];
    }
    let mine = a
        .all
        .iter_mut()
        .chain(a.ge3.iter_mut())
        .chain(std::iter::once(&mut a.truncated));
    let theirs = t
        .all
        .iter()
        .chain(t.ge3.iter())
        .chain(std::iter::once(&t.truncated));
    for (x, y) in mine.zip(theirs) {
        x[0] += y[0];
        x[1] += y[1];
    }
    a.photons += t.photons;
    a.collisions += t.collisions;
    a.connections += t.connections;
}

/// Bin means and batch-means standard errors, divided by photons and by the bucket's projected
/// solid angle.
fn bin_estimates(cfg: &Config, m: &Merge, chunks: u64, chunk: u64) -> (Vec<f64>, Vec<f64>) {
    let Some(grid) = &cfg.grid else {
        return (Vec::new(), Vec::new());
    };
    let b = chunks as f64;
    let n = chunk as f64;
    let per_dir = grid.directions();
    let mut mean = Vec::with_capacity(m.bins_sum.len());
    let mut se = Vec::with_capacity(m.bins_sum.len());
    for (i, (&s, &q)) in m.bins_sum.iter().zip(&m.bins_sq).enumerate() {
        let omega = grid.projected_solid_angle((i % per_dir) / grid.phi_o_bins);
        // Batch means X_c = S_c / n: mean = ΣX/B, var(mean) = (ΣX² − B·mean²)/(B(B − 1)).
        let xm = s / (n * b);
        let var = if chunks > 1 {
            ((q / (n * n) - b * xm * xm) / (b * (b - 1.0))).max(0.0)
        } else {
            f64::NAN
        };
        mean.push(xm / omega);
        se.push(var.sqrt() / omega);
    }
    (mean, se)
}
