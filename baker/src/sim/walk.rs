//! The random walk of one photon in the half-space, and its tallies.
//!
//! Lengths in mean free paths (`σt = 1`). The medium is `z < 0`; the beam enters at the origin.
//! A photon carries a weight: the entry Fresnel transmission at the start, times `α` at every
//! collision (implicit capture), times the Fresnel reflectance at every internal reflection.
//!
//! Tallies, all per unit incident power:
//! - **analog**: at each surface hit after `k` collisions, the transmitted weight `w(1 − F)` is
//!   reflectance of order `k` (the reflected part goes on).
//! - **nee**: at each collision `k`, the next-event estimate to a surface point `xo`: the flux per
//!   unit area leaving at `xo` if this were the last scattering,
//!   `w α p(ωp·d̂) e^{−|d|} T(θ') cos θ' / |d|²` (`d = xo − xp`, `θ'` the angle of `d̂` with the
//!   normal inside). The detectors use it at points jittered over their disks; the integrated
//!   tally uses it at one surface point per collision drawn through an HG-sampled direction,
//!   divided by that point's area density, which estimates the whole-surface integral: the
//!   probability of leaving right after collision `k`.
//! - **truncated**: `α w` at the first collision beyond `max_order` — energy still inside,
//!   reported, not dropped.
//! - **image** (optional, [`ImageDetector`]): an orthographic camera's pixels on the surface. At
//!   each collision the next-event estimate along the one inside direction `ω′` that leaves
//!   towards the camera: from `p` the ray meets the surface after `s = −p_z/ω′_z` at `xo`, and
//!   the collision's intensity `w α p(ωp·ω′) e^{−s}` spread over the pixel of `xo` is its
//!   radiance there, `/(μ′ A_pixel)` inside and `· T(μ′)/η²` outside: the pixel's mean
//!   radiance towards the camera per unit incident power.

use super::grid::{DirectionBins, Grid};
use crate::optics64 as o;
use crate::radial;
use glam::DVec3;
use rand_core::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// A homogeneous material in mean-free-path units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Single-scattering albedo `σs/σt`, in `[0, 1]`.
    pub albedo: f64,
    /// Henyey–Greenstein mean cosine, in `(−1, 1)`.
    pub g: f64,
    /// `n_inside / n_outside`, positive.
    pub eta: f64,
}

/// Everything one walk needs, precomputed once per incidence angle.
pub struct Walker<'a> {
    m: Material,
    grid: Option<&'a Grid>,
    bins: Option<DirectionBins>,
    rings: Vec<Ring>,
    classes: usize,
    max_order: u32,
    /// Connections longer than this are skipped (`−ln skip_attenuation`).
    d_max: f64,
    roulette_below: f64,
    t_in: f64,
    dir_in: DVec3,
    image: Option<ImageDetector>,
}

/// An orthographic image of the surface `z = 0` (module docs): `n × n` square pixels of side
/// `pixel` (mean free paths), the first row at `y = y_top` going down in `y`, the first column
/// at `x = x_left` going right; pixel `(row, col)` is `image[class·n² + row·n + col]` of the
/// tally.
#[derive(Clone, Copy, Debug)]
pub struct ImageDetector {
    /// Unit propagation direction inside that leaves towards the camera (`z > 0`).
    inside: DVec3,
    /// `T(μ′)/(η² μ′ A_pixel)`.
    factor: f64,
    x_left: f64,
    y_top: f64,
    pixel: f64,
    n: usize,
}

impl ImageDetector {
    /// The image seen by an orthographic camera in direction `to_camera` (outside, unit,
    /// `z > 0`) for a medium of index `eta`; `None` if no light can leave that way (it could
    /// not be refracted in).
    pub fn new(
        to_camera: DVec3,
        eta: f64,
        x_left: f64,
        y_top: f64,
        pixel: f64,
        n: usize,
    ) -> Option<Self> {
        let down = o::refract(-to_camera.normalize(), DVec3::Z, eta)?;
        let inside = -down.normalize();
        let mu = inside.z;
        if !(mu > 0.0 && pixel > 0.0 && n > 0) {
            return None;
        }
        let t = 1.0 - o::fresnel_dielectric(mu, 1.0 / eta);
        Some(Self {
            inside,
            factor: t / (eta * eta * mu * pixel * pixel),
            x_left,
            y_top,
            pixel,
            n,
        })
    }

    /// Pixels per class (`n²`).
    pub fn pixels(&self) -> usize {
        self.n * self.n
    }

    /// The unit direction inside that leaves towards the camera.
    pub fn inside(&self) -> DVec3 {
        self.inside
    }

    /// The pixel `xo` falls in (`row · n + col`), if any.
    pub fn pixel_of(&self, x: f64, y: f64) -> Option<usize> {
        let col = ((x - self.x_left) / self.pixel).floor();
        let row = ((self.y_top - y) / self.pixel).floor();
        let n = self.n as f64;
        ((0.0..n).contains(&col) && (0.0..n).contains(&row))
            .then(|| row as usize * self.n + col as usize)
    }

    /// The exit point of a collision at `p` and the radiance it adds there per unit `w α p`.
    pub fn exit(&self, p: DVec3) -> (DVec3, f64) {
        let s = -p.z / self.inside.z;
        (p + self.inside * s, (-s).exp() * self.factor)
    }

    fn add(&self, p: DVec3, dir: DVec3, w_alpha: f64, g: f64, class: usize, image: &mut [f64]) {
        let (xo, per) = self.exit(p);
        if let Some(k) = self.pixel_of(xo.x, xo.y) {
            let v = w_alpha * o::henyey_greenstein(dir.dot(self.inside), g) * per;
            if let Some(slot) = image.get_mut(class * self.pixels() + k) {
                *slot += v;
            }
        }
    }
}

/// The detectors at one distance `r`: disks of radius `eps` centred at `(cx[i], cy[i])`.
struct Ring {
    r: f64,
    eps: f64,
    cx: Vec<f64>,
    cy: Vec<f64>,
}

/// Sums over the photons of one chunk.
#[derive(Clone, Debug)]
pub struct ChunkTally {
    /// Detector bins, `class × grid.bins()`: Σ flux per unit area.
    pub bins: Vec<f64>,
    /// Per class and estimator: Σ and Σ² over photons of each photon's reflectance.
    pub analog: Vec<[f64; 2]>,
    /// As `analog`, for the integrated next-event tally.
    pub nee: Vec<[f64; 2]>,
    /// Σ and Σ² of all orders, analog then nee.
    pub all: [[f64; 2]; 2],
    /// Σ and Σ² of orders ≥ 3, analog then nee.
    pub ge3: [[f64; 2]; 2],
    /// Σ and Σ² of the truncated energy.
    pub truncated: [f64; 2],
    /// Analog escapes per class and radial bin (`crate::radial`), `class × 49`.
    pub profile: Vec<f64>,
    /// Analog escapes per class and azimuthal cell (`crate::radial`), `class × 30`.
    pub azimuth: Vec<f64>,
    /// Analog escapes per class and exit-direction cell (`crate::radial`), `class × 60`.
    pub direction: Vec<f64>,
    /// Photons walked.
    pub photons: u64,
    /// Collisions.
    pub collisions: u64,
    /// Detector connections evaluated (after skipping).
    pub connections: u64,
    /// The [`ImageDetector`]'s pixels, `class × pixels` (empty without one): Σ radiance.
    pub image: Vec<f64>,
}

impl ChunkTally {
    /// Zero tallies for `classes` order classes and `bins` bins per class.
    pub fn new(classes: usize, bins: usize) -> ChunkTally {
        ChunkTally {
            bins: vec![0.0; classes * bins],
            analog: vec![[0.0; 2]; classes],
            nee: vec![[0.0; 2]; classes],
            all: [[0.0; 2]; 2],
            ge3: [[0.0; 2]; 2],
            truncated: [0.0; 2],
            profile: vec![0.0; classes * (radial::RADIAL_BINS + 1)],
            azimuth: vec![0.0; classes * radial::AZIMUTH_CELLS],
            direction: vec![0.0; classes * radial::DIRECTION_CELLS],
            photons: 0,
            collisions: 0,
            connections: 0,
            image: Vec::new(),
        }
    }
}

#[inline]
pub(crate) fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// A free path `−ln ξ`, `ξ ∈ (0, 1]`.
#[inline]
pub(crate) fn free_path(rng: &mut Xoshiro256PlusPlus) -> f64 {
    -(1.0 - uniform(rng)).ln()
}

/// Unit vector scattered from `dir` by HG.
#[inline]
pub(crate) fn scatter(dir: DVec3, g: f64, rng: &mut Xoshiro256PlusPlus) -> DVec3 {
    let mu = o::sample_henyey_greenstein(g, uniform(rng));
    let sin = (1.0 - mu * mu).max(0.0).sqrt();
    let (sp, cp) = (2.0 * std::f64::consts::PI * uniform(rng)).sin_cos();
    let (t, b) = o::basis(dir);
    (t * (sin * cp) + b * (sin * sp) + dir * mu).normalize()
}

impl<'a> Walker<'a> {
    /// Set up the walk of a beam at `theta_i_deg` from the normal.
    pub fn new(
        m: Material,
        theta_i_deg: f64,
        grid: Option<&'a Grid>,
        classes: usize,
        max_order: u32,
        skip_attenuation: f64,
    ) -> Walker<'a> {
        let th = theta_i_deg.to_radians();
        let d = DVec3::new(th.sin(), 0.0, -th.cos());
        // For η < 1 a grazing beam can be totally reflected: nothing enters, every tally is 0.
        let (dir_in, t_in) = match o::refract(d, DVec3::Z, m.eta) {
            Some(t) => (t, 1.0 - o::fresnel_dielectric(th.cos(), m.eta)),
            None => (-DVec3::Z, 0.0),
        };
        let rings = grid
            .map(|gr| {
                gr.r.iter()
                    .map(|&r| Ring {
                        r,
                        eps: gr.detector_radius(r),
                        cx: gr
                            .theta_s_deg
                            .iter()
                            .map(|t| r * t.to_radians().cos())
                            .collect(),
                        cy: gr
                            .theta_s_deg
                            .iter()
                            .map(|t| r * t.to_radians().sin())
                            .collect(),
                    })
                    .collect()
            })
            .unwrap_or_default();
        Walker {
            m,
            grid,
            bins: grid.map(DirectionBins::new),
            rings,
            classes,
            max_order,
            d_max: if skip_attenuation > 0.0 {
                -skip_attenuation.ln()
            } else {
                f64::INFINITY
            },
            roulette_below: 1e-3 * t_in,
            t_in,
            dir_in: dir_in.normalize(),
            image: None,
        }
    }

    /// The walk with an image detector (module docs); the tally's `image` is sized for it by
    /// [`Walker::run`].
    pub fn with_image(mut self, image: ImageDetector) -> Self {
        self.image = Some(image);
        self
    }

    /// Entry Fresnel transmission `T(θi)`.
    pub fn transmission(&self) -> f64 {
        self.t_in
    }

    /// The flux per unit area leaving at a surface point from a collision `d = xo − p` below it
    /// (photon arriving along `dir`, weight `w·α` after scattering), if it escapes straight
    /// there, with `sin² θo` outside; `None` if it reflects totally. `dist2 = |d|²`, which the
    /// callers have already formed.
    #[inline]
    fn point_nee(&self, d: DVec3, dist2: f64, dir: DVec3, w_alpha: f64) -> Option<(f64, f64)> {
        let dist = dist2.sqrt();
        let cos_in = d.z / dist;
        let sin2_out = self.m.eta * self.m.eta * (1.0 - cos_in * cos_in);
        if sin2_out >= 1.0 {
            return None;
        }
        let t = 1.0 - o::fresnel_dielectric(cos_in, 1.0 / self.m.eta);
        let ph = o::henyey_greenstein(dir.dot(d) / dist, self.m.g);
        Some((w_alpha * ph * (-dist).exp() * t * cos_in / dist2, sin2_out))
    }

    /// Connect a collision to every detector (and its mirror image about the plane of
    /// incidence, each with half weight).
    fn connect(
        &self,
        p: DVec3,
        dir: DVec3,
        w_alpha: f64,
        class: usize,
        tally: &mut ChunkTally,
        rng: &mut Xoshiro256PlusPlus,
    ) {
        let (Some(grid), Some(bins)) = (self.grid, self.bins.as_ref()) else {
            return;
        };
        // One jitter per collision, shared by all detectors: each detector's estimate is still an
        // unbiased estimate of its own disk average. Drawn before any skipping, so runs that
        // differ only in the skip threshold walk the same photons (the bench measures the
        // threshold's bias as a paired difference).
        let (jx, jy) = loop {
            let (a, b) = (2.0 * uniform(rng) - 1.0, 2.0 * uniform(rng) - 1.0);
            if a * a + b * b <= 1.0 {
                break (a, b);
            }
        };
        let h = -p.z;
        if h > self.d_max {
            return;
        }
        let base = class * grid.bins();
        for mirror in [false, true] {
            let (p, dir) = if mirror {
                (DVec3::new(p.x, -p.y, p.z), DVec3::new(dir.x, -dir.y, dir.z))
            } else {
                (p, dir)
            };
            let rho = p.x.hypot(p.y);
            for (ir, ring) in self.rings.iter().enumerate() {
                let (r, eps) = (ring.r, ring.eps);
                let gap = (rho - r).abs() - eps;
                if gap > 0.0 && gap * gap + h * h > self.d_max * self.d_max {
                    continue;
                }
                for (is, (&cx, &cy)) in ring.cx.iter().zip(&ring.cy).enumerate() {
                    let d = DVec3::new(cx + eps * jx, cy + eps * jy, 0.0) - p;
                    let dist2 = d.length_squared();
                    if dist2 > self.d_max * self.d_max {
                        continue;
                    }
                    tally.connections += 1;
                    if let Some((v, sin2)) = self.point_nee(d, dist2, dir, 0.5 * w_alpha) {
                        let idx = grid.index(ir, is, bins.theta(sin2), bins.phi(d.x, d.y));
                        tally.bins[base + idx] += v;
                    }
                }
            }
        }
    }

    /// The integrated next-event tally: one surface point per collision, reached along an
    /// HG-sampled direction, weighted by the inverse of its area density.
    fn integrated(&self, p: DVec3, dir: DVec3, w_alpha: f64, rng: &mut Xoshiro256PlusPlus) -> f64 {
        let w = scatter(dir, self.m.g, rng);
        if w.z <= 0.0 {
            return 0.0;
        }
        let dist = -p.z / w.z;
        let xo = DVec3::new(p.x + dist * w.x, p.y + dist * w.y, 0.0);
        let pdf_area = o::henyey_greenstein(dir.dot(w), self.m.g) * w.z / (dist * dist);
        let d = xo - p;
        match self.point_nee(d, d.length_squared(), dir, w_alpha) {
            Some((v, _)) if pdf_area > 0.0 => v / pdf_area,
            _ => 0.0,
        }
    }

    /// Walk `n` photons into `tally`.
    pub fn run(&self, n: u64, rng: &mut Xoshiro256PlusPlus, tally: &mut ChunkTally) {
        let k = self.classes;
        let mut pa = vec![0.0f64; k];
        let mut pn = vec![0.0f64; k];
        let inv_eta = 1.0 / self.m.eta;
        if let Some(im) = &self.image {
            tally.image.resize(k * im.pixels(), 0.0);
        }
        for _ in 0..n {
            pa.iter_mut().for_each(|x| *x = 0.0);
            pn.iter_mut().for_each(|x| *x = 0.0);
            let mut truncated = 0.0;
            let mut pos = DVec3::ZERO;
            let mut dir = self.dir_in;
            let mut w = self.t_in;
            let mut order: u32 = 0;
            loop {
                let t = free_path(rng);
                if dir.z > 0.0 {
                    let s = -pos.z / dir.z;
                    if t >= s {
                        // Reaches the surface from inside.
                        let f = o::fresnel_dielectric(dir.z, inv_eta);
                        let class = (order as usize).clamp(1, k) - 1;
                        pa[class] += w * (1.0 - f);
                        pos = DVec3::new(pos.x + s * dir.x, pos.y + s * dir.y, 0.0);
                        if f < 1.0 {
                            let e = w * (1.0 - f);
                            let rb = radial::radial_bin(pos.x.hypot(pos.y));
                            tally.profile[class * (radial::RADIAL_BINS + 1) + rb] += e;
                            let ab = radial::azimuth_cell(pos.x, pos.y);
                            tally.azimuth[class * radial::AZIMUTH_CELLS + ab] += e;
                            // Outside: the horizontal part η times the inside one (Snell).
                            let eta = self.m.eta;
                            let mu_o = (1.0 - eta * eta * (1.0 - dir.z * dir.z)).max(0.0).sqrt();
                            let dc = radial::direction_cell(
                                pos.x,
                                pos.y,
                                eta * dir.x,
                                eta * dir.y,
                                mu_o,
                            );
                            tally.direction[class * radial::DIRECTION_CELLS + dc] += e;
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
                tally.collisions += 1;
                let w_alpha = w * self.m.albedo;
                if order > self.max_order {
                    truncated += w_alpha;
                    break;
                }
                let class = (order as usize).min(k) - 1;
                pn[class] += self.integrated(pos, dir, w_alpha, rng);
                self.connect(pos, dir, w_alpha, class, tally, rng);
                if let Some(im) = &self.image {
                    im.add(pos, dir, w_alpha, self.m.g, class, &mut tally.image);
                }
                w = w_alpha;
                if w <= 0.0 {
                    break;
                }
                dir = scatter(dir, self.m.g, rng);
                if w < self.roulette_below {
                    // Unbiased roulette: survive with probability w / threshold at the threshold.
                    if uniform(rng) * self.roulette_below < w {
                        w = self.roulette_below;
                    } else {
                        break;
                    }
                }
            }
            for c in 0..k {
                add(&mut tally.analog[c], pa[c]);
                add(&mut tally.nee[c], pn[c]);
            }
            let (ga, gn): (f64, f64) = (pa[2..].iter().sum(), pn[2..].iter().sum());
            add(&mut tally.ge3[0], ga);
            add(&mut tally.ge3[1], gn);
            add(&mut tally.all[0], pa[0] + pa[1] + ga);
            add(&mut tally.all[1], pn[0] + pn[1] + gn);
            add(&mut tally.truncated, truncated);
            tally.photons += 1;
        }
    }
}

#[inline]
fn add(s: &mut [f64; 2], x: f64) {
    s[0] += x;
    s[1] += x * x;
}
