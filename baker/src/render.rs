//! The beam experiment of the paper's Figure 7, rendered (`baker render-beam`): an orthographic
//! camera looks at the flat surface of a half-space around the entry point of a thin collimated
//! beam of unit power; each pixel is the mean radiance its patch of surface sends towards the
//! camera, per channel.
//!
//! Images per model and component — single + double scattering, orders ≥ 2, all orders:
//! - **reference**: the simulator ([`crate::sim::walk`]) with an [`ImageDetector`]: at every
//!   collision the next-event estimate along the one direction that leaves towards the camera,
//!   into the pixel it exits through — the pixel's mean radiance, every order apart; its noise
//!   is the spread of independent batches;
//! - **kernel** (default options, and the paper's method `Options::paper()`): `evaluate` at
//!   `supersample²` stratified points per pixel, averaged;
//! - **baked table** ([`BeamOptions::baked`]): the material baked from the default options into
//!   `translucent::baked` on each grid asked for and looked up at the same points (orders ≥ 2
//!   only);
//! - **classical and better dipoles** (orders ≥ 2 only: they do not separate orders);
//! - **single scattering**, shared by every model: exact, by quadrature along the refracted
//!   beam (each depth's collision density and its next-event estimate, the reference's own
//!   formula without noise); the reference's own single-scattering image is compared with it.
//!
//! Lengths in scene units, `σt` per unit; radiance in 1/(unit²·sr) per unit incident power.
//! Output: one PNG of panels with a shared exposure and a false-colour panel of the relative
//! difference of each model's total from the reference's, and a markdown summary with every
//! image's energy-weighted error and its render time ([`Beam::summary`]).

use crate::dipole::{BetterDipole, ClassicalDipole, Medium};
use crate::optics64 as o;
use crate::progress::Progress;
use crate::sim::walk::{ChunkTally, ImageDetector, Material as SimMaterial, Walker};
use glam::DVec3;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;
use translucent::baked::{Baked, Grid};
use translucent::{
    Geometry, Material, Options, Prepared, Vec3, default_coefficients, default_density,
    default_profiles,
};

/// What to render.
#[derive(Clone, Debug, PartialEq)]
pub struct BeamOptions {
    /// `σt` per channel, 1/scene-unit.
    pub sigma_t: [f64; 3],
    /// Single-scattering albedo per channel.
    pub albedo: [f64; 3],
    /// Henyey–Greenstein `g`.
    pub g: f64,
    /// `η = n_inside / n_outside`.
    pub eta: f64,
    /// The beam's angle from the normal, degrees (it travels towards `+x`).
    pub theta_i_deg: f64,
    /// The camera's angle from the normal in the plane of incidence, degrees (positive: on the
    /// `+x` side, downstream of the beam).
    pub camera_deg: f64,
    /// Half the side of the square of surface seen, scene units, centred on the entry point.
    pub half_width: f64,
    /// Pixels per side.
    pub pixels: usize,
    /// Stratified points per pixel side for the models.
    pub supersample: usize,
    /// Photons per channel for the reference.
    pub photons: u64,
    /// Independent batches of the reference (its noise is their spread).
    pub batches: usize,
    /// Worker threads.
    pub threads: usize,
    /// Seed of the reference.
    pub seed: u64,
    /// The material also baked into a lookup table (`translucent::baked`, baked from the
    /// default options before its images: seconds on 2 cores for the compact grid, a minute
    /// or two for the fine one), a row per grid; none if empty.
    pub baked: Vec<Grid>,
}

impl BeamOptions {
    /// The paper's Figure 7: beam at 60°, σt = 1, α = (0.07, 0.53, 0.52), g = 0, η = 1,
    /// camera along the normal, 8 × 8 mean free paths at 120 × 120 pixels (the panels of four
    /// columns stay under 512 pixels wide), 20 million photons per channel.
    pub fn figure7(threads: usize) -> Self {
        Self {
            sigma_t: [1.0; 3],
            albedo: [0.07, 0.53, 0.52],
            g: 0.0,
            eta: 1.0,
            theta_i_deg: 60.0,
            camera_deg: 0.0,
            half_width: 4.0,
            pixels: 120,
            supersample: 3,
            photons: 20_000_000,
            batches: 20,
            threads,
            seed: 7,
            baked: vec![Grid::Compact],
        }
    }

    /// A small, fast variant of `self` (48 pixels, 2² points per pixel, 400 000 photons).
    pub fn quick(mut self) -> Self {
        self.pixels = 48;
        self.supersample = 2;
        self.photons = 400_000;
        self.batches = 8;
        self
    }

    /// A named preset: `fig7` (default), `fig1` (σt = 0.164, 0.26, 1.192 per mm, α 0.95,
    /// g 0.3, η 1.3; 20 mm across), `fig8` (α 0.6, g 0.5, η 1.3, σt = 1).
    pub fn preset(name: &str, threads: usize) -> Option<Self> {
        let base = Self::figure7(threads);
        match name {
            "fig7" => Some(base),
            "fig1" => Some(Self {
                sigma_t: [0.164, 0.26, 1.192],
                albedo: [0.95; 3],
                g: 0.3,
                eta: 1.3,
                half_width: 10.0,
                ..base
            }),
            "fig8" => Some(Self {
                albedo: [0.6; 3],
                g: 0.5,
                eta: 1.3,
                ..base
            }),
            _ => None,
        }
    }

    fn pixel(&self) -> f64 {
        2.0 * self.half_width / self.pixels as f64
    }

    /// The centre of pixel `(row, col)`, scene units.
    fn centre(&self, row: usize, col: usize) -> (f64, f64) {
        let p = self.pixel();
        (
            -self.half_width + (col as f64 + 0.5) * p,
            self.half_width - (row as f64 + 0.5) * p,
        )
    }

    /// Channel `c`'s image detector, in that channel's mean free paths (`None` if no light
    /// can leave towards the camera).
    fn detector(&self, c: usize) -> Option<ImageDetector> {
        let st = self.sigma_t.get(c)?;
        let half = self.half_width * st;
        ImageDetector::new(
            self.to_camera(),
            self.eta,
            -half,
            half,
            self.pixel() * st,
            self.pixels,
        )
    }

    fn to_camera(&self) -> DVec3 {
        let t = self.camera_deg.to_radians();
        DVec3::new(t.sin(), 0.0, t.cos())
    }

    fn beam(&self) -> DVec3 {
        let t = self.theta_i_deg.to_radians();
        DVec3::new(t.sin(), 0.0, -t.cos())
    }

    fn check(&self) -> Result<(), String> {
        let ok = self.sigma_t.iter().all(|s| s.is_finite() && *s > 0.0)
            && self.albedo.iter().all(|a| (0.0..=1.0).contains(a))
            && self.g.abs() < 1.0
            && self.eta.is_finite()
            && self.eta > 0.0
            && (0.0..90.0).contains(&self.theta_i_deg)
            && self.camera_deg.abs() < 90.0
            && self.half_width.is_finite()
            && self.half_width > 0.0
            && self.pixels > 0
            && self.supersample > 0
            && self.batches > 1
            && self.photons >= self.batches as u64;
        if ok {
            Ok(())
        } else {
            Err(format!(
                "render-beam: parameters outside their domain: {self:?}"
            ))
        }
    }
}

/// One image: `pixels²` RGB values, row-major from the top-left, radiance per unit power.
pub type Image = Vec<[f64; 3]>;

/// A model's images and what they cost.
#[derive(Clone, Debug)]
pub struct ModelImages {
    /// Name.
    pub name: String,
    /// Double scattering (with the shared exact single scattering added for display), or `None`
    /// for a model that does not separate it.
    pub single_double: Option<Image>,
    /// Orders ≥ 2.
    pub ge2: Image,
    /// All orders (orders ≥ 2 plus the shared single scattering).
    pub all: Image,
    /// Seconds to compute its images.
    pub seconds: f64,
    /// Seconds to prepare the model before its images (the baked table's bake), if any.
    pub prepare_seconds: Option<f64>,
}

/// Everything `render-beam` computes.
#[derive(Clone, Debug)]
pub struct Beam {
    /// What was rendered.
    pub options: BeamOptions,
    /// Exact single scattering (shared).
    pub single: Image,
    /// The reference's own single-scattering image (against `single`: a check of the detector).
    pub reference_single: Image,
    /// The reference's standard error per pixel of orders ≥ 2 and of all orders.
    pub noise: [Image; 2],
    /// The standard error of the reference's single-scattering total per channel.
    pub single_stderr: [f64; 3],
    /// Reference first, then the kernel (default), the baked tables (if asked for), the kernel
    /// (paper's method), the dipoles.
    pub models: Vec<ModelImages>,
}

/// The reference: per channel, batches of the simulator with an image detector; the mean image
/// per order class `[1, 2, ≥3]` and the standard error of orders ≥ 2 and of all orders.
/// Also the standard error of the single-scattering image's total per channel (pixel area
/// included), from the batches' totals.
type Reference = ([Image; 3], [Image; 2], [f64; 3]);

fn reference(o: &BeamOptions, progress: &mut Progress) -> Result<Reference, String> {
    let n = o.pixels;
    let np = n * n;
    let beam_deg = o.theta_i_deg;
    let mut mean = [vec![[0.0; 3]; np], vec![[0.0; 3]; np], vec![[0.0; 3]; np]];
    let mut noise = [vec![[0.0; 3]; np], vec![[0.0; 3]; np]];
    let jobs = 3 * o.batches;
    let per_batch = o.photons / o.batches as u64;
    let results = crate::parallel::map(
        jobs,
        o.threads,
        |job| {
            let (c, b) = (job / o.batches, job % o.batches);
            let st = o.sigma_t[c];
            let m = SimMaterial {
                albedo: o.albedo[c],
                g: o.g,
                eta: o.eta,
            };
            let image = o.detector(c)?;
            let walker = Walker::new(m, beam_deg, None, 3, 1_000_000, 0.0).with_image(image);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(
                o.seed ^ ((c as u64) << 32) ^ (b as u64).wrapping_mul(0x9e37_79b9),
            );
            let mut t = ChunkTally::new(3, 0);
            walker.run(per_batch, &mut rng, &mut t);
            // Per unit power and in 1/unit² (radiance scales with σt²).
            let scale = st * st / per_batch as f64;
            Some(t.image.iter().map(|v| v * scale).collect::<Vec<f64>>())
        },
        |done, total| progress.step(done as u64, total as u64, "reference batches"),
    );
    let batches = o.batches as f64;
    let mut sq = [vec![[0.0; 3]; np], vec![[0.0; 3]; np]];
    let (mut single_sum, mut single_sq) = ([0.0; 3], [0.0; 3]);
    let area = o.pixel() * o.pixel();
    for (job, r) in results.into_iter().enumerate() {
        let c = job / o.batches;
        let r = r.ok_or("render-beam: no light leaves towards the camera")?;
        let t: f64 = r[..np].iter().sum::<f64>() * area;
        single_sum[c] += t / batches;
        single_sq[c] += t * t / batches;
        for k in 0..np {
            let (s1, s2, s3) = (r[k], r[np + k], r[2 * np + k]);
            mean[0][k][c] += s1 / batches;
            mean[1][k][c] += s2 / batches;
            mean[2][k][c] += s3 / batches;
            for (q, v) in sq.iter_mut().zip([s2 + s3, s1 + s2 + s3]) {
                q[k][c] += v * v / batches;
            }
        }
    }
    for (i, q) in sq.iter().enumerate() {
        for k in 0..np {
            for c in 0..3 {
                let m = if i == 0 {
                    mean[1][k][c] + mean[2][k][c]
                } else {
                    mean[0][k][c] + mean[1][k][c] + mean[2][k][c]
                };
                noise[i][k][c] = ((q[k][c] - m * m).max(0.0) / (batches - 1.0)).sqrt();
            }
        }
    }
    let single_stderr = [0, 1, 2].map(|c| {
        ((single_sq[c] - single_sum[c] * single_sum[c]).max(0.0) / (batches - 1.0)).sqrt()
    });
    Ok((mean, noise, single_stderr))
}

/// Exact single scattering of the pencil beam per pixel: collisions along the refracted beam at
/// depth `t` (density `T(θi) e^{−t}` per mean free path), each sending `α p e^{−s} T/(η² μ′)`
/// through the pixel its exit point falls in, by the midpoint rule over `t ∈ [0, 40]` mfp in
/// steps fine enough that every pixel the line crosses gets many.
fn single(o: &BeamOptions) -> Image {
    let n = o.pixels;
    let mut img = vec![[0.0; 3]; n * n];
    let Some(dir) = o::refract(o.beam(), DVec3::Z, o.eta) else {
        return img;
    };
    let t_in = 1.0 - o::fresnel_dielectric(o.beam().z.abs(), o.eta);
    for c in 0..3 {
        let st = o.sigma_t[c];
        let Some(image) = o.detector(c) else {
            return img;
        };
        let phase = o::henyey_greenstein(dir.dot(image.inside()), o.g);
        let steps = 400 * n;
        let dt = 40.0 / steps as f64;
        for i in 0..steps {
            let t = (i as f64 + 0.5) * dt;
            let (xo, per) = image.exit(dir * t);
            if let Some(k) = image.pixel_of(xo.x, xo.y) {
                img[k][c] += t_in * (-t).exp() * dt * o.albedo[c] * phase * per * st * st;
            }
        }
    }
    img
}

/// A model evaluated at `supersample²` stratified points per pixel: `f(x, y)` per channel.
fn per_pixel(o: &BeamOptions, f: &(impl Fn(f64, f64) -> [[f64; 3]; 2] + Sync)) -> [Image; 2] {
    let n = o.pixels;
    let s = o.supersample;
    let rows = crate::parallel::map(
        n,
        o.threads,
        |row| {
            let mut out = vec![[[0.0; 3]; 2]; n];
            for (col, px) in out.iter_mut().enumerate() {
                let (cx, cy) = o.centre(row, col);
                for a in 0..s {
                    for b in 0..s {
                        let x = cx + ((a as f64 + 0.5) / s as f64 - 0.5) * o.pixel();
                        let y = cy + ((b as f64 + 0.5) / s as f64 - 0.5) * o.pixel();
                        let v = f(x, y);
                        for k in 0..2 {
                            for c in 0..3 {
                                px[k][c] += v[k][c] / (s * s) as f64;
                            }
                        }
                    }
                }
            }
            out
        },
        |_, _| {},
    );
    let mut a = vec![[0.0; 3]; n * n];
    let mut b = vec![[0.0; 3]; n * n];
    for (row, r) in rows.into_iter().enumerate() {
        for (col, v) in r.into_iter().enumerate() {
            a[row * n + col] = v[0];
            b[row * n + col] = v[1];
        }
    }
    [a, b]
}

fn add(a: &Image, b: &Image) -> Image {
    a.iter()
        .zip(b)
        .map(|(x, y)| [x[0] + y[0], x[1] + y[1], x[2] + y[2]])
        .collect()
}

/// The kernel with `opts`: `[double, orders ≥ 2]`.
fn kernel(o: &BeamOptions, p: &Prepared<'_>, opts: &Options) -> [Image; 2] {
    let at = geometry(o);
    per_pixel(o, &|x, y| {
        let e = p.evaluate(&at(x, y), opts);
        let d = e.double.map(f64::from);
        let t = e.orders_ge2().map(f64::from);
        [d, t]
    })
}

/// The kernel's geometry of the beam at the exit point `(x, y)` (scene units) on the surface.
fn geometry(o: &BeamOptions) -> impl Fn(f64, f64) -> Geometry {
    let (wi, wo) = (o.beam().as_vec3(), o.to_camera().as_vec3());
    move |x, y| Geometry {
        xi: Vec3::ZERO,
        wi,
        xo: Vec3::new(x as f32, y as f32, 0.0),
        wo,
        n: Vec3::Z,
    }
}

/// The material baked from the default options into a `translucent::baked` table on `grid`
/// (its `default_r_max`, on `o.threads` threads) and looked up at the same points as the
/// kernel: orders ≥ 2 only (the table does not separate double scattering).
fn baked(
    o: &BeamOptions,
    p: &Prepared<'_>,
    m: &Material,
    single: &Image,
    grid: Grid,
) -> Result<ModelImages, String> {
    let t = Instant::now();
    let r_max = translucent::baked::default_r_max(p);
    let table = crate::baked::bake(p, &Options::default(), grid, r_max, o.threads, |_, _| {});
    let b = Baked::new(&table, r_max, m.sigma_t, m.g, m.eta)
        .map_err(|e| format!("render-beam: baked table: {e}"))?;
    let prepare = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let at = geometry(o);
    let [ge2, _] = per_pixel(o, &|x, y| {
        let v = b.evaluate(&at(x, y)).map(f64::from);
        [v, v]
    });
    Ok(ModelImages {
        name: baked_name(grid),
        single_double: None,
        all: add(single, &ge2),
        ge2,
        seconds: t.elapsed().as_secs_f64(),
        prepare_seconds: Some(prepare),
    })
}

/// The baked table's row name: `kernel (baked table)` on the default grid, with the grid's
/// name on another.
fn baked_name(grid: Grid) -> String {
    if grid == Grid::default() {
        "kernel (baked table)".into()
    } else {
        format!("kernel (baked table, {} grid)", grid.name())
    }
}

/// Renders everything (module docs).
pub fn render_beam(o: &BeamOptions, progress: &mut Progress) -> Result<Beam, String> {
    o.check()?;
    let t0 = Instant::now();
    let (classes, noise, single_stderr) = reference(o, progress)?;
    let reference_seconds = t0.elapsed().as_secs_f64();
    let single = single(o);
    let ref_ge2 = add(&classes[1], &classes[2]);
    let mut models = vec![ModelImages {
        name: "reference (simulator)".into(),
        single_double: Some(add(&single, &classes[1])),
        all: add(&single, &ref_ge2),
        ge2: ref_ge2,
        seconds: reference_seconds,
        prepare_seconds: None,
    }];
    let m = Material {
        sigma_t: o.sigma_t.map(|x| x as f32),
        albedo: o.albedo.map(|x| x as f32),
        g: o.g as f32,
        eta: o.eta as f32,
    };
    let p = Prepared::try_new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
    .map_err(|e| format!("render-beam: {e}"))?;
    let with_kernel = |name: &str, opts: &Options, progress: &mut Progress| {
        progress.message(&format!("render-beam: {name}"));
        let t = Instant::now();
        let [d, ge2] = kernel(o, &p, opts);
        ModelImages {
            name: name.into(),
            single_double: Some(add(&single, &d)),
            all: add(&single, &ge2),
            ge2,
            seconds: t.elapsed().as_secs_f64(),
            prepare_seconds: None,
        }
    };
    models.push(with_kernel(
        "kernel (default)",
        &Options::default(),
        progress,
    ));
    for &grid in &o.baked {
        progress.message(&format!("render-beam: {}: bake", baked_name(grid)));
        models.push(baked(o, &p, &m, &single, grid)?);
    }
    models.push(with_kernel(
        "kernel (paper's method)",
        &Options::paper(),
        progress,
    ));
    let beam = o.beam();
    let (cos_i, cos_o) = (-beam.z, o.to_camera().z);
    let media = [0, 1, 2].map(|c| Medium {
        sigma_t: o.sigma_t[c],
        albedo: o.albedo[c],
        g: o.g,
        eta: o.eta,
    });
    let classical = media.map(|m| ClassicalDipole::new(&m));
    let better = media.map(|m| BetterDipole::new(&m));
    for (name, which) in [("classical dipole", 0), ("better dipole", 1)] {
        let t = Instant::now();
        let [ge2, _] = per_pixel(o, &|x, y| {
            let r = x.hypot(y);
            let v = [0, 1, 2].map(|c| {
                if which == 0 {
                    classical[c].bssrdf(r, cos_i, cos_o)
                } else {
                    better[c].bssrdf(r, cos_i, cos_o)
                }
            });
            [v, v]
        });
        models.push(ModelImages {
            name: name.into(),
            single_double: None,
            all: add(&single, &ge2),
            ge2,
            seconds: t.elapsed().as_secs_f64(),
            prepare_seconds: None,
        });
    }
    Ok(Beam {
        options: o.clone(),
        single,
        reference_single: classes[0].clone(),
        noise,
        single_stderr,
        models,
    })
}

/// `Σ |model − reference| / Σ reference` over every pixel and channel.
pub fn energy_error(model: &Image, reference: &Image) -> f64 {
    energy_error_where(model, reference, None)
}

/// [`energy_error`] over the pixels where `mask` holds (every pixel for `None`).
pub fn energy_error_where(model: &Image, reference: &Image, mask: Option<&[bool]>) -> f64 {
    let (mut e, mut r) = (0.0, 0.0);
    for (k, (m, f)) in model.iter().zip(reference).enumerate() {
        if mask.is_none_or(|m| m.get(k) == Some(&true)) {
            for c in 0..3 {
                e += (m[c] - f[c]).abs();
                r += f[c];
            }
        }
    }
    if r > 0.0 { e / r } else { f64::NAN }
}

/// The same figure for pure noise of standard error `sigma`: `Σ √(2/π) σ / Σ reference`.
pub fn noise_error(sigma: &Image, reference: &Image) -> f64 {
    noise_error_where(sigma, reference, None)
}

/// [`noise_error`] over the pixels where `mask` holds (every pixel for `None`).
pub fn noise_error_where(sigma: &Image, reference: &Image, mask: Option<&[bool]>) -> f64 {
    let k = (2.0 / std::f64::consts::PI).sqrt();
    let (mut s, mut r) = (0.0, 0.0);
    for (i, (e, f)) in sigma.iter().zip(reference).enumerate() {
        if mask.is_none_or(|m| m.get(i) == Some(&true)) {
            s += k * (e[0] + e[1] + e[2]);
            r += f[0] + f[1] + f[2];
        }
    }
    if r > 0.0 { s / r } else { f64::NAN }
}

/// The total over the image, per channel (radiance × pixel area summed).
pub fn total(img: &Image, pixel: f64) -> [f64; 3] {
    let mut t = [0.0; 3];
    for v in img {
        for c in 0..3 {
            t[c] += v[c] * pixel * pixel;
        }
    }
    t
}

/// sRGB encoding of a linear value in `[0, 1]`.
pub(crate) fn srgb(x: f64) -> u8 {
    let x = x.clamp(0.0, 1.0);
    let v = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (v * 255.0 + 0.5) as u8
}

/// Blue–white–red for `t ∈ [−1, 1]`.
pub(crate) fn diverging(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let (r, g, b) = if t < 0.0 {
        (1.0 + t, 1.0 + t, 1.0)
    } else {
        (1.0, 1.0 - t, 1.0 - t)
    };
    [r, g, b].map(|v| (v * 255.0 + 0.5) as u8)
}

/// The diverging colour bar, `width × height` pixels from `(x0, y0)`, blue at the left.
pub(crate) fn colour_bar(
    put: &mut impl FnMut(usize, usize, [u8; 3]),
    (x0, y0): (usize, usize),
    width: usize,
    height: usize,
) {
    for x in 0..width {
        let c = diverging(2.0 * (x as f64 + 0.5) / width as f64 - 1.0);
        for y in 0..height {
            put(x0 + x, y0 + y, c);
        }
    }
}

/// An 8-bit RGB PNG of `w × h` pixels, row-major.
pub(crate) fn rgb_png(w: usize, h: usize, px: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(px).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Relative difference shown at full colour.
pub const DIFF_RANGE: f64 = 0.5;

impl Beam {
    /// The exposure: 1 / the 99th percentile of the reference's total image (all channels).
    fn exposure(&self) -> f64 {
        let mut v: Vec<f64> = self.models[0].all.iter().flatten().copied().collect();
        v.sort_by(f64::total_cmp);
        let p = v.get(v.len() * 99 / 100).copied().unwrap_or(1.0);
        if p > 0.0 { 1.0 / p } else { 1.0 }
    }

    /// The panels as one PNG: a row per model (reference, kernel, the baked table if rendered,
    /// kernel in the paper's method, classical dipole, better dipole), columns single +
    /// double, orders ≥ 2, all orders (shared exposure, linear, sRGB), and the relative
    /// difference of all orders from the reference (blue −50 % … white 0 … red +50 %); a
    /// colour bar under the last column.
    /// A model without a single + double image leaves that panel dark grey.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        let n = self.options.pixels;
        let gap = 4;
        let cols = 4;
        let rows = self.models.len();
        let bar = 12;
        let w = cols * n + (cols + 1) * gap;
        let h = rows * n + (rows + 1) * gap + bar + gap;
        let mut px = vec![255u8; w * h * 3];
        let mut put = |x: usize, y: usize, c: [u8; 3]| {
            if x < w && y < h {
                let i = (y * w + x) * 3;
                px[i..i + 3].copy_from_slice(&c);
            }
        };
        let e = self.exposure();
        let reference = &self.models[0].all;
        for (r, m) in self.models.iter().enumerate() {
            let y0 = gap + r * (n + gap);
            for col in 0..cols {
                let x0 = gap + col * (n + gap);
                for k in 0..n * n {
                    let (row, cc) = (k / n, k % n);
                    let c = match col {
                        0 => match &m.single_double {
                            Some(img) => img[k].map(|v| srgb(v * e)),
                            None => [60, 60, 60],
                        },
                        1 => m.ge2[k].map(|v| srgb(v * e)),
                        2 => m.all[k].map(|v| srgb(v * e)),
                        _ => {
                            let (a, b): (f64, f64) =
                                (m.all[k].iter().sum(), reference[k].iter().sum());
                            diverging(if b > 0.0 {
                                (a / b - 1.0) / DIFF_RANGE
                            } else {
                                0.0
                            })
                        }
                    };
                    put(x0 + cc, y0 + row, c);
                }
            }
        }
        colour_bar(
            &mut put,
            (gap + 3 * (n + gap), gap + rows * (n + gap)),
            n,
            bar,
        );
        rgb_png(w, h, &px)
    }

    /// The markdown summary: the setting, the panel layout, and per model and image the
    /// energy-weighted error against the reference (beside the reference's noise) and the
    /// render time.
    pub fn summary(&self, command: &str, image: &str) -> String {
        let o = &self.options;
        let refm = &self.models[0];
        let pixel = o.pixel();
        let mut md = format!(
            "# The beam experiment (the paper's Figure 7)\n\nProduced by `{command}`. A thin \
             collimated beam of unit power enters at the origin {}° from the normal; an \
             orthographic camera {}° from the normal looks at {} × {} scene units of surface \
             ({} × {} pixels; the models at {}² stratified points per pixel). σt = ({}, {}, {}) \
             per unit, α = ({}, {}, {}), g = {}, η = {}. Reference: the simulator, {} photons per \
             channel in {} batches, with an image detector (next-event estimate towards the \
             camera into the pixel of exit); its noise is the batches' spread.\n\n\
             ![panels]({image})\n\n\
             Rows: {}. Columns: single + double scattering, orders ≥ 2, all orders (one \
             exposure for every panel, linear, sRGB), and the relative difference of all orders \
             from the reference (blue −{p:.0} % … white … red +{p:.0} %, the bar below). \
             Single scattering is exact for every model (quadrature along the beam); the \
             dipoles do not separate double scattering (dark panel).\n\n",
            o.theta_i_deg,
            o.camera_deg,
            2.0 * o.half_width,
            2.0 * o.half_width,
            o.pixels,
            o.pixels,
            o.supersample,
            o.sigma_t[0],
            o.sigma_t[1],
            o.sigma_t[2],
            o.albedo[0],
            o.albedo[1],
            o.albedo[2],
            o.g,
            o.eta,
            o.photons,
            o.batches,
            self.models
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            p = 100.0 * DIFF_RANGE,
        );
        let single_check: Vec<String> = (0..3)
            .map(|c| {
                let (a, b) = (
                    total(&self.reference_single, pixel)[c],
                    total(&self.single, pixel)[c],
                );
                format!("{:.4} ± {:.4}", a / b, self.single_stderr[c] / b)
            })
            .collect();
        md += &format!(
            "Check of the detector: the reference's own single-scattering image over the exact \
             one, summed over the image, per channel: {}.\n\n\
             | model | single + double: error | orders ≥ 2: error | all orders: error | orders ≥ 2: error against the kernel (default) | energy in the image, all orders / reference (R, G, B) | seconds |\n|---|---|---|---|---|---|---|\n",
            single_check.join(", ")
        );
        let noise = [
            noise_error(&self.noise[0], &refm.ge2),
            noise_error(&self.noise[1], &refm.all),
        ];
        let ref_total = total(&refm.all, pixel);
        let default = self.models.iter().find(|m| m.name == "kernel (default)");
        for m in &self.models {
            let sd = match (&m.single_double, &refm.single_double) {
                (Some(a), Some(b)) if !std::ptr::eq(m, refm) => {
                    format!("{:.3}", energy_error(a, b))
                }
                _ => "–".into(),
            };
            let (e2, ea) = if std::ptr::eq(m, refm) {
                (
                    format!("noise {:.3}", noise[0]),
                    format!("noise {:.3}", noise[1]),
                )
            } else {
                (
                    format!("{:.3}", energy_error(&m.ge2, &refm.ge2)),
                    format!("{:.3}", energy_error(&m.all, &refm.all)),
                )
            };
            let vs_default = match default {
                Some(d) if !std::ptr::eq(m, d) && !std::ptr::eq(m, refm) => {
                    format!("{:.3}", energy_error(&m.ge2, &d.ge2))
                }
                _ => "–".into(),
            };
            let seconds = match m.prepare_seconds {
                Some(p) => format!("{:.1} (bake {p:.1})", m.seconds),
                None => format!("{:.1}", m.seconds),
            };
            let t = total(&m.all, pixel);
            md += &format!(
                "| {} | {sd} | {e2} | {ea} | {vs_default} | {:.3}, {:.3}, {:.3} | {seconds} |\n",
                m.name,
                t[0] / ref_total[0],
                t[1] / ref_total[1],
                t[2] / ref_total[2],
            );
        }
        md += "\nError: `Σ |model − reference| / Σ reference` over every pixel and channel; \
               the reference's row gives the same figure for its own noise (`Σ √(2/π) σ / Σ \
               reference`), below which a model's error measures the reference, not the model; \
               against the kernel (default) the same sum with its images in place of the \
               reference's (no noise in either).\n";
        if self.models.iter().any(|m| m.prepare_seconds.is_some()) {
            md += "\nThe baked table (`translucent::baked`, baked from the default options at \
                   its `default_r_max`) gives orders ≥ 2 only; its seconds are the lookups', \
                   the bake's in brackets.\n";
        }
        md
    }
}
