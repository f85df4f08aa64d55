//! Objects rendered with the kernel as a renderer would use it, beside the dipoles and a
//! volumetric path-traced reference (`baker render`; the paper's Figures 1, 8 and 9).
//!
//! A scene is one homogeneous object — a sphere, or a slab with a groove cut into its top,
//! whose floor leaves a part much thinner than the rest — under a directional light
//! (irradiance `E = 1` across its direction) and a dim constant environment (radiance
//! [`ENVIRONMENT`] by default), seen by an orthographic camera. Lengths in scene units, `σt` per unit.
//! Every pixel is the mean radiance its camera rays bring back, per channel:
//!
//! - **specular reflection** `F(θ) L_env` at the hit (the light's mirror image is a delta,
//!   seen by no pixel). In every render the object does not light itself: light leaving it is
//!   not traced back in, so a ray from its surface that meets it again sees black (the groove's
//!   walls hide part of the environment from its floor, for every model alike);
//! - **kernel** (default options, and the paper's method): unscattered transmission along the
//!   refracted camera ray and its internal reflections (exact: attenuation and Fresnel at each
//!   crossing, out to the environment); single scattering by the kernel's closed form
//!   [`Prepared::single_scattering`] with the light's shadow test at the hit, plus one
//!   cosine-sampled environment direction; orders ≥ 2 by probe sampling around the hit
//!   ([`Prepared::probe_sampler`]: one probe per camera ray, a hit chosen uniformly among the
//!   segment's intersections with the object, the sampler's pdf per unit area), lit by the
//!   light (with its shadow ray) and by one cosine-sampled environment direction (with its
//!   visibility), each pair mapped onto the flat model by [`Geometry::from_two_normals`];
//! - **classical and better dipoles**: the same samples and machinery with the dipole's
//!   `S(r, θi, θo)` (orders ≥ 2; single scattering and transmission as for the kernel);
//! - **reference**: brute-force volumetric path tracing inside the object, one channel at a
//!   time — the refracted camera ray, free flights by `σt`, Henyey–Greenstein scattering, Fresnel
//!   reflection or escape (to the environment) at every boundary crossing, and at every
//!   collision the light's exact contribution through the curved or flat boundary: the entry
//!   points whose refracted ray passes through the collision (on a sphere the light's problem
//!   is symmetric about the axis through the centre along the light, so they lie in one
//!   meridian plane and are the roots of the ray's distance from the point, found by a scan and
//!   regula falsi; on the slab, whose faces are axis-aligned, the light's path traced back from
//!   the collision along each lit face's refracted direction and its mirror images), each with
//!   its Fresnel transmission, attenuation and the spreading of the refracted ray tube
//!   (`E⊥ = E T |b| |db| / (ρ |dw|)` on the sphere, `E T cos θ / cos θ'` on a face), inside
//!   visibility and the light's shadow outside — also after specular internal reflections
//!   before the first scattering ([`REFLECTIONS`] on the slab, where the walls reflect totally;
//!   [`SPHERE_REFLECTIONS`] on the sphere, where a second one changes the image by 0.1 %). Its
//!   noise is the pixels' standard errors. Checked where the kernel's flat model is exact (a
//!   thick flat slab, a large sphere: the two agree within their noise and the kernel's
//!   closure) and by reciprocity (camera and light exchanged, the object's total is the same:
//!   its light side is computed, its camera side sampled), `tests/tests/objects.rs`.
//!
//! Each model's error against the reference is `Σ |model − reference| / Σ reference` over the
//! object's pixels; beside it the reference's own noise, the same figure for its standard
//! errors. On the slab the pixels of the groove's floor (where the object is thinnest) are
//! also counted apart: the flat-surface assumption of every BSSRDF shows there.

use crate::dipole::{BetterDipole, ClassicalDipole, Medium};
use crate::optics64 as o;
use crate::progress::Progress;
use crate::render::{colour_bar, diverging, energy_error_where, noise_error_where, rgb_png, srgb};
use glam::DVec3;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::{FRAC_PI_2, PI};
use std::time::Instant;
use translucent::sampling::ProbeSampler;
use translucent::{
    Geometry, Material, Options, Prepared, default_coefficients, default_density, default_profiles,
};

/// Radiance of the dim constant environment of [`ObjectOptions::paper`] (the light's
/// irradiance is 1).
pub const ENVIRONMENT: f64 = 0.08;

/// The light's propagation direction (unit) and the environment's radiance.
#[derive(Clone, Copy, Debug)]
struct Lighting {
    wl: DVec3,
    env: f64,
}

/// The object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A sphere of this radius centred at the origin.
    Sphere {
        /// Radius, scene units.
        radius: f64,
    },
    /// The box `|x|, |y| ≤ half_width`, `|z| ≤ half_thickness`, minus a groove along `y`:
    /// `|x| < groove_half_width`, `z > half_thickness − groove_depth`.
    GroovedSlab {
        /// Half the side of the square top.
        half_width: f64,
        /// Half the thickness.
        half_thickness: f64,
        /// Half the width of the groove.
        groove_half_width: f64,
        /// Depth of the groove (the floor leaves `2 half_thickness − groove_depth`).
        groove_depth: f64,
    },
}

/// A boundary crossing: distance along the ray and the solid's outward normal there.
#[derive(Clone, Copy, Debug)]
struct Hit {
    t: f64,
    n: DVec3,
}

/// The light's path to a point inside: distance inside from the entry point, the irradiance
/// across the refracted tube per unit `E` (Fresnel transmission included), the propagation
/// direction inside.
#[derive(Clone, Copy, Debug)]
struct LightPath {
    s: f64,
    e: f64,
    dir: DVec3,
}

/// `(t0, outward normal of the entry face, t1, of the exit face)` of a ray through an
/// axis-aligned box, if it meets it.
fn box_span(lo: DVec3, hi: DVec3, o: DVec3, d: DVec3) -> Option<(f64, DVec3, f64, DVec3)> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut n0, mut n1) = (DVec3::ZERO, DVec3::ZERO);
    for i in 0..3 {
        let e = DVec3::AXES[i];
        if d[i] == 0.0 {
            if o[i] < lo[i] || o[i] > hi[i] {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo[i] - o[i]) / d[i], (hi[i] - o[i]) / d[i]);
        let s = d[i].signum();
        let (near, far) = if a < b { (a, b) } else { (b, a) };
        if near > t0 {
            t0 = near;
            n0 = -s * e;
        }
        if far < t1 {
            t1 = far;
            n1 = s * e;
        }
    }
    (t0 <= t1).then_some((t0, n0, t1, n1))
}

impl Shape {
    fn groove_boxes(&self) -> Option<(DVec3, DVec3, DVec3, DVec3)> {
        match *self {
            Shape::GroovedSlab {
                half_width: w,
                half_thickness: h,
                groove_half_width: gw,
                groove_depth: gd,
            } => Some((
                DVec3::new(-w, -w, -h),
                DVec3::new(w, w, h),
                DVec3::new(-gw, -w - 1.0, h - gd),
                DVec3::new(gw, w + 1.0, h + 1.0),
            )),
            Shape::Sphere { .. } => None,
        }
    }

    /// Length scale (for the tolerances).
    fn scale(&self) -> f64 {
        match *self {
            Shape::Sphere { radius } => radius,
            Shape::GroovedSlab { half_width, .. } => half_width,
        }
    }

    /// Every boundary crossing of the ray `o + t d` (`d` unit), in order.
    fn crossings(&self, o: DVec3, d: DVec3, out: &mut Vec<Hit>) {
        out.clear();
        match *self {
            Shape::Sphere { radius } => {
                let b = o.dot(d);
                let c = o.length_squared() - radius * radius;
                let disc = b * b - c;
                if disc <= 0.0 {
                    return;
                }
                let q = disc.sqrt();
                for t in [-b - q, -b + q] {
                    out.push(Hit {
                        t,
                        n: (o + d * t) / radius,
                    });
                }
            }
            Shape::GroovedSlab { .. } => {
                let Some((alo, ahi, blo, bhi)) = self.groove_boxes() else {
                    return;
                };
                let Some((a0, na0, a1, na1)) = box_span(alo, ahi, o, d) else {
                    return;
                };
                match box_span(blo, bhi, o, d) {
                    Some((b0, nb0, b1, nb1)) if b0 < a1 && b1 > a0 => {
                        // A minus B: the part before B, the part after it.
                        if b0 > a0 {
                            out.push(Hit { t: a0, n: na0 });
                            out.push(Hit { t: b0, n: -nb0 });
                        }
                        if b1 < a1 {
                            out.push(Hit { t: b1, n: -nb1 });
                            out.push(Hit { t: a1, n: na1 });
                        }
                    }
                    _ => {
                        out.push(Hit { t: a0, n: na0 });
                        out.push(Hit { t: a1, n: na1 });
                    }
                }
            }
        }
    }

    /// The first crossing beyond `tmin`.
    fn hit(&self, o: DVec3, d: DVec3, tmin: f64, scratch: &mut Vec<Hit>) -> Option<Hit> {
        self.crossings(o, d, scratch);
        scratch.iter().copied().find(|h| h.t > tmin)
    }

    /// Whether a camera ray's hit point lies on the groove's floor (the thin part).
    fn on_thin_part(&self, p: DVec3) -> bool {
        match *self {
            Shape::GroovedSlab {
                half_thickness: h,
                groove_half_width: gw,
                groove_depth: gd,
                ..
            } => p.x.abs() < gw && (p.z - (h - gd)).abs() < 1e-6 * self.scale(),
            Shape::Sphere { .. } => false,
        }
    }

    /// The light's unscattered paths to the point `p` inside (propagation direction `wl`,
    /// relative index `eta`), into `out`.
    fn light_paths(
        &self,
        p: DVec3,
        light: &Entering,
        scratch: &mut Vec<Hit>,
        out: &mut Vec<LightPath>,
    ) {
        out.clear();
        match *self {
            Shape::Sphere { radius } => sphere_light_paths(radius, p, light.wl, light.eta, out),
            Shape::GroovedSlab { .. } => self.face_light_paths(p, light, scratch, out),
        }
    }

    /// The slab's light paths to `p` (module docs): every face is axis-aligned, so light that
    /// enters through a face and reflects specularly off others arrives at `p` along the
    /// refracted direction of its entry face with some components' signs flipped. For each
    /// such direction the path is traced backwards from `p`: at each crossing met, the light
    /// can have entered there (if the light refracted through that face travels along the
    /// current direction, the face is lit and sees the light) and it can have reflected there
    /// (the direction mirrored, the weight times the Fresnel reflectance from inside, 1 under
    /// total internal reflection). Up to [`REFLECTIONS`] reflections, while the product of
    /// reflectances stays above 10⁻⁶. The ray tube keeps its
    /// cross-section through plane reflections: `E⊥ = T cos θ / cos θ′` times the reflectances.
    fn face_light_paths(
        &self,
        p: DVec3,
        light: &Entering,
        scratch: &mut Vec<Hit>,
        out: &mut Vec<LightPath>,
    ) {
        let (tol, wl, eta) = (1e-9 * self.scale(), light.wl, light.eta);
        for &d0 in light.starts() {
            let (mut q, mut d, mut weight, mut dist) = (p, d0, 1.0, 0.0);
            for _ in 0..=REFLECTIONS {
                let Some(h) = self.hit(q, -d, tol, scratch) else {
                    break;
                };
                q -= d * h.t;
                dist += h.t;
                // Entered here?
                for &(n, t, e) in light.entries() {
                    if n.dot(h.n) > 0.999_999
                        && (t - d).length_squared() < 1e-20
                        && self.hit(q, -wl, 1e-7 * self.scale(), scratch).is_none()
                    {
                        out.push(LightPath {
                            s: dist,
                            e: e * weight,
                            dir: d0,
                        });
                    }
                }
                // Or reflected here, coming along the mirrored direction.
                let cos = d.dot(h.n);
                if cos >= 0.0 {
                    break;
                }
                weight *= o::fresnel_dielectric(-cos, 1.0 / eta);
                d -= h.n * (2.0 * cos);
                if weight < 1e-6 {
                    break;
                }
            }
        }
    }
}

/// The light as it enters the object: its propagation direction and the relative index, and
/// for the slab's axis-aligned faces the refracted light per lit face orientation (outward
/// normal, direction inside, `E⊥`) with the directions it can have inside after plane
/// reflections (each entry direction with any components' signs flipped, without repeats):
/// the same at every collision, so made once per scene.
#[derive(Clone, Copy, Debug)]
struct Entering {
    wl: DVec3,
    eta: f64,
    entries: [(DVec3, DVec3, f64); 6],
    entry_count: usize,
    starts: [DVec3; 48],
    start_count: usize,
}

impl Entering {
    fn new(wl: DVec3, eta: f64) -> Self {
        let mut e = Entering {
            wl,
            eta,
            entries: [(DVec3::ZERO, DVec3::ZERO, 0.0); 6],
            entry_count: 0,
            starts: [DVec3::ZERO; 48],
            start_count: 0,
        };
        for axis in 0..3 {
            for side in [1.0, -1.0] {
                let n = DVec3::AXES[axis] * side;
                let cos_i = -wl.dot(n);
                if cos_i <= 0.0 {
                    continue;
                }
                if let Some(t) = o::refract(wl, n, eta) {
                    let tr = 1.0 - o::fresnel_dielectric(cos_i, eta);
                    e.entries[e.entry_count] = (n, t, tr * cos_i / -t.dot(n));
                    e.entry_count += 1;
                }
            }
        }
        for k in 0..e.entry_count {
            let t = e.entries[k].1;
            for flips in 0..8u32 {
                let d = DVec3::new(
                    if flips & 1 == 1 { -t.x } else { t.x },
                    if flips & 2 == 2 { -t.y } else { t.y },
                    if flips & 4 == 4 { -t.z } else { t.z },
                );
                if !e.starts().iter().any(|s| (*s - d).length_squared() < 1e-24) {
                    e.starts[e.start_count] = d;
                    e.start_count += 1;
                }
            }
        }
        e
    }

    fn entries(&self) -> &[(DVec3, DVec3, f64)] {
        &self.entries[..self.entry_count]
    }

    fn starts(&self) -> &[DVec3] {
        &self.starts[..self.start_count]
    }
}

/// The most internal reflections of the light before its first scattering that the slab's
/// reference follows (module docs).
pub const REFLECTIONS: usize = 8;

/// The sphere's light paths to `p` (module docs): in the meridian plane through the axis
/// `c + λ wl` and `p`, entry points `q(β) = R(−cos β â + sin β ê)` for `β ∈ (−π/2, π/2)`;
/// the roots of the signed distance `f(β)` of `p` from the refracted ray of `q(β)` — or from
/// that ray after [`SPHERE_REFLECTIONS`] specular reflections inside, which stay in the plane —
/// each with `E⊥ = T(β) Π R |R sin β| R cos β / (ρ |f′(β)|)`, `ρ` the distance of `p` from the
/// axis (at least `10⁻³ R`: the axis is a caustic, integrable but of unbounded variance).
fn sphere_light_paths(radius: f64, p: DVec3, wl: DVec3, eta: f64, out: &mut Vec<LightPath>) {
    let z = p.dot(wl);
    let perp = p - wl * z;
    let rho_true = perp.length();
    let e = if rho_true > 1e-12 * radius {
        perp / rho_true
    } else {
        o::basis(wl).0
    };
    let rho = rho_true.max(1e-3 * radius);
    // For entry β after `bounces` reflections: (distance travelled to p, distance along the
    // last segment, signed miss distance, the direction at p, T Π R).
    let ray = |beta: f64, bounces: usize| -> Option<(f64, f64, f64, DVec3, f64)> {
        let (sb, cb) = beta.sin_cos();
        let n = -wl * cb + e * sb;
        let mut q = n * radius;
        let mut t = o::refract(wl, n, eta)?;
        let mut w = 1.0 - o::fresnel_dielectric(cb, eta);
        let mut s = 0.0;
        for _ in 0..bounces {
            let chord = -2.0 * q.dot(t);
            q += t * chord;
            s += chord;
            let n = q / radius;
            let cos = t.dot(n);
            w *= o::fresnel_dielectric(cos, 1.0 / eta);
            t -= n * (2.0 * cos);
        }
        let d = p - q;
        let (ta, te) = (t.dot(wl), t.dot(e));
        let (da, de) = (d.dot(wl), d.dot(e));
        let along = ta * da + te * de;
        Some((s + along, along, ta * de - te * da, t, w))
    };
    const SCAN: usize = 32;
    let lim = FRAC_PI_2 - 1e-6;
    for bounces in 0..=SPHERE_REFLECTIONS {
        let f_of = |beta: f64| ray(beta, bounces).map(|r| r.2);
        let mut prev: Option<(f64, f64)> = None;
        for k in 0..=SCAN {
            let beta = -lim + 2.0 * lim * k as f64 / SCAN as f64;
            let Some(f) = f_of(beta) else {
                prev = None;
                continue;
            };
            // (Whether the root lies ahead on its segment is checked at the root.)
            let root = match prev {
                Some((b0, f0)) if f0 * f <= 0.0 && f0 != f => illinois(&f_of, (b0, f0), (beta, f)),
                _ => None,
            };
            if let Some(root) = root {
                let h = 1e-6;
                if let (Some((s, along, _, t, w)), Some(fa), Some(fb)) =
                    (ray(root, bounces), f_of(root - h), f_of(root + h))
                {
                    let df = (fb - fa) / (2.0 * h);
                    if along > 0.0 && df != 0.0 {
                        let b = (radius * root.sin()).abs();
                        out.push(LightPath {
                            s,
                            e: w * b * radius * root.cos() / (rho * df.abs()),
                            dir: t,
                        });
                    }
                }
            }
            prev = Some((beta, f));
        }
    }
}

/// The internal reflections of the light before its first scattering that the sphere's
/// reference follows (module docs; each costs a fraction `R(θ′) e^{−σt chord}` of what reaches
/// the wall, a few percent at most at these indices).
pub const SPHERE_REFLECTIONS: usize = 1;

/// A root of `f` in the bracket `[a, b]` (signs differ) by regula falsi with the Illinois
/// modification, to 1e−13; `None` if `f` is undefined inside.
fn illinois(f: &impl Fn(f64) -> Option<f64>, a: (f64, f64), b: (f64, f64)) -> Option<f64> {
    let ((mut lo, mut flo), (mut hi, mut fhi)) = (a, b);
    let mut side = 0;
    let mut root = 0.5 * (lo + hi);
    for _ in 0..100 {
        root = if fhi != flo {
            (lo * fhi - hi * flo) / (fhi - flo)
        } else {
            0.5 * (lo + hi)
        };
        if !(root > lo.min(hi) && root < lo.max(hi)) {
            root = 0.5 * (lo + hi);
        }
        let fm = f(root)?;
        if (fm <= 0.0) == (flo <= 0.0) {
            lo = root;
            flo = fm;
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            hi = root;
            fhi = fm;
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
        if (hi - lo).abs() < 1e-13 || fm == 0.0 {
            break;
        }
    }
    Some(root)
}

/// One scene: object, material, light, camera, sampling.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectScene {
    /// Name (a row label and a file stem).
    pub name: String,
    /// The object.
    pub shape: Shape,
    /// `σt` per channel, 1/scene-unit.
    pub sigma_t: [f64; 3],
    /// Albedo per channel.
    pub albedo: [f64; 3],
    /// Henyey–Greenstein `g`.
    pub g: f64,
    /// `η`.
    pub eta: f64,
}

/// What to render (every scene with the same camera, light and sampling).
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectOptions {
    /// The scenes.
    pub scenes: Vec<ObjectScene>,
    /// Pixels per side.
    pub pixels: usize,
    /// Half the side of the square the orthographic camera sees, scene units.
    pub half_view: f64,
    /// Direction towards the camera (normalised when used; the image's right is horizontal).
    pub to_camera: [f64; 3],
    /// Direction towards the light (normalised when used).
    pub to_light: [f64; 3],
    /// Radiance of the constant environment.
    pub environment: f64,
    /// Camera rays per pixel for the kernel and the dipoles.
    pub model_spp: usize,
    /// Camera rays per pixel and channel for the reference.
    pub reference_spp: usize,
    /// Worker threads.
    pub threads: usize,
    /// Seed.
    pub seed: u64,
}

/// The paper's materials (scene units: millimetres).
pub fn paper_scenes() -> Vec<ObjectScene> {
    let sphere = Shape::Sphere { radius: 6.0 };
    let slab = Shape::GroovedSlab {
        half_width: 6.0,
        half_thickness: 1.5,
        groove_half_width: 1.5,
        groove_depth: 2.2,
    };
    let fig9 = |k: f64| [0.2, 0.3, 0.6].map(|s| k * s / 0.9);
    let mut out = Vec::new();
    for (shape_name, shape) in [("sphere", sphere), ("slab", slab)] {
        for (mat, sigma_t, albedo, g) in [
            ("fig1", [0.164, 0.26, 1.192], [0.95; 3], 0.3),
            ("fig8", [0.44, 0.88, 0.55], [0.6; 3], 0.5),
            ("fig9-x0.25", fig9(0.25), [0.9; 3], 0.2),
            ("fig9-x1", fig9(1.0), [0.9; 3], 0.2),
            ("fig9-x4", fig9(4.0), [0.9; 3], 0.2),
        ] {
            out.push(ObjectScene {
                name: format!("{shape_name}-{mat}"),
                shape,
                sigma_t,
                albedo,
                g,
                eta: 1.3,
            });
        }
    }
    out
}

impl ObjectOptions {
    /// Every scene of [`paper_scenes`] at 80 × 80 pixels (six panels in 501 pixels).
    pub fn paper(threads: usize) -> Self {
        Self {
            scenes: paper_scenes(),
            pixels: 80,
            half_view: 8.0,
            // 40° above the horizon, looking along +y.
            to_camera: [0.0, -0.766_044_443_118_978, 0.642_787_609_686_539_3],
            to_light: [-0.45, -0.25, 1.0],
            environment: ENVIRONMENT,
            model_spp: 256,
            reference_spp: 256,
            threads,
            seed: 2026,
        }
    }

    /// A quick look (under two minutes on two cores): fewer pixels and samples.
    pub fn quick(mut self) -> Self {
        self.pixels = 40;
        self.model_spp = 16;
        self.reference_spp = 24;
        self
    }

    fn lighting(&self) -> Lighting {
        Lighting {
            wl: -DVec3::from(self.to_light).normalize(),
            env: self.environment,
        }
    }

    /// The camera's propagation direction and its right and up vectors.
    fn camera(&self) -> (DVec3, DVec3, DVec3) {
        let v = -DVec3::from(self.to_camera).normalize();
        let right = v.cross(DVec3::Z).try_normalize().unwrap_or(DVec3::X);
        let up = right.cross(v);
        (v, right, up)
    }

    /// The area of one pixel in the image plane, scene units².
    pub fn pixel_area(&self) -> f64 {
        let side = 2.0 * self.half_view / self.pixels as f64;
        side * side
    }

    /// The camera ray through `(x, y)` of the image plane, `x, y ∈ [−1, 1]`.
    fn ray(&self, x: f64, y: f64) -> (DVec3, DVec3) {
        let (v, right, up) = self.camera();
        let o = (right * x + up * y) * self.half_view - v * 1000.0;
        (o, v)
    }

    fn check(&self) -> Result<(), String> {
        if self.pixels == 0 || self.model_spp == 0 || self.reference_spp < 2 {
            return Err("render: pixels and model samples ≥ 1, reference samples ≥ 2".into());
        }
        for s in &self.scenes {
            let ok = s.sigma_t.iter().all(|x| x.is_finite() && *x > 0.0)
                && s.albedo.iter().all(|a| (0.0..=1.0).contains(a))
                && s.g > -1.0
                && s.g < 1.0
                && s.eta >= 1.0;
            if !ok {
                return Err(format!(
                    "render: scene {}: σt > 0, α in [0, 1], |g| < 1, η ≥ 1",
                    s.name
                ));
            }
        }
        Ok(())
    }
}

/// One image: `pixels²` RGB radiances, row-major from the top-left.
pub type Image = Vec<[f64; 3]>;

/// A model's image of one scene and its cost.
#[derive(Clone, Debug)]
pub struct Render {
    /// Model name.
    pub name: String,
    /// The image.
    pub image: Image,
    /// Per-pixel standard error of the mean (its own sampling noise).
    pub stderr: Image,
    /// Seconds.
    pub seconds: f64,
}

/// Everything rendered for one scene: the reference first, then the models.
#[derive(Clone, Debug)]
pub struct SceneRenders {
    /// The scene.
    pub scene: ObjectScene,
    /// Reference, kernel (default), kernel (paper's method), classical and better dipoles.
    pub renders: Vec<Render>,
    /// Per pixel: the camera ray hits the object.
    pub object: Vec<bool>,
    /// Per pixel: the hit lies on the thin part (the groove's floor).
    pub thin: Vec<bool>,
}

/// A uniform number in `[0, 1)`.
fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A direction at cosine `mu` from `axis`, azimuth `2π u`.
fn around(axis: DVec3, mu: f64, u: f64) -> DVec3 {
    let (t, b) = o::basis(axis);
    let s = (1.0 - mu * mu).max(0.0).sqrt();
    let (sp, cp) = (2.0 * PI * u).sin_cos();
    axis * mu + (t * cp + b * sp) * s
}

/// A cosine-distributed direction about `n`.
fn cosine(n: DVec3, u1: f64, u2: f64) -> DVec3 {
    around(n, u1.sqrt(), u2)
}

/// Buffers a worker reuses from one camera ray to the next: the crossings of a ray with the
/// object and the light's paths to a collision.
#[derive(Default)]
struct Scratch {
    hits: Vec<Hit>,
    paths: Vec<LightPath>,
}

/// Per pixel, the mean and standard error of `spp` samples of `f(x, y, rng)` at jittered
/// points of the pixel (rows in parallel, each row its own seeded generator).
fn render_pixels(
    o: &ObjectOptions,
    spp: usize,
    seed: u64,
    f: &(impl Fn(DVec3, DVec3, &mut Xoshiro256PlusPlus, &mut Scratch) -> [f64; 3] + Sync),
) -> (Image, Image) {
    let n = o.pixels;
    let rows = crate::parallel::map(
        n,
        o.threads,
        |row| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(
                seed ^ (row as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            );
            let mut scratch = Scratch::default();
            (0..n)
                .map(|col| {
                    let (mut sum, mut sq) = ([0.0; 3], [0.0; 3]);
                    for _ in 0..spp {
                        let x = 2.0 * (col as f64 + uniform(&mut rng)) / n as f64 - 1.0;
                        let y = 1.0 - 2.0 * (row as f64 + uniform(&mut rng)) / n as f64;
                        let (origin, dir) = o.ray(x, y);
                        let v = f(origin, dir, &mut rng, &mut scratch);
                        for c in 0..3 {
                            sum[c] += v[c];
                            sq[c] += v[c] * v[c];
                        }
                    }
                    let k = spp as f64;
                    let mean = sum.map(|s| s / k);
                    let err = [0, 1, 2].map(|c| {
                        ((sq[c] / k - mean[c] * mean[c]).max(0.0) / (k - 1.0).max(1.0)).sqrt()
                    });
                    (mean, err)
                })
                .collect::<Vec<_>>()
        },
        |_, _| {},
    );
    let (mut img, mut err) = (Vec::with_capacity(n * n), Vec::with_capacity(n * n));
    for r in rows {
        for (m, e) in r {
            img.push(m);
            err.push(e);
        }
    }
    (img, err)
}

/// The environment's radiance along `dir` from the surface point `x`: 0 where the ray meets the
/// object again (the object does not light itself, in any render).
impl Lighting {
    fn environment(&self, shape: &Shape, x: DVec3, dir: DVec3, scratch: &mut Vec<Hit>) -> f64 {
        if shape.hit(x, dir, 1e-7 * shape.scale(), scratch).is_some() {
            0.0
        } else {
            self.env
        }
    }

    /// The light a camera ray `v` brings back by specular reflection at its hit `(x, n)`.
    fn reflection(
        &self,
        s: &ObjectScene,
        v: DVec3,
        hit: (DVec3, DVec3),
        scratch: &mut Vec<Hit>,
    ) -> f64 {
        let (x, n) = hit;
        let cos = -v.dot(n);
        o::fresnel_dielectric(cos, s.eta)
            * self.environment(&s.shape, x, v + n * (2.0 * cos), scratch)
    }
}

/// The reference's estimate for one camera ray in channel `c` (module docs).
#[allow(clippy::too_many_arguments)]
fn reference_ray(
    s: &ObjectScene,
    (light, entering): (&Lighting, &Entering),
    c: usize,
    origin: DVec3,
    v: DVec3,
    rng: &mut Xoshiro256PlusPlus,
    Scratch {
        hits: scratch,
        paths,
    }: &mut Scratch,
) -> f64 {
    let Some(h) = s.shape.hit(origin, v, 0.0, scratch) else {
        return light.env;
    };
    let (st, albedo) = (s.sigma_t[c], s.albedo[c]);
    let eps = 1e-9 * s.shape.scale();
    let cos_o = -v.dot(h.n);
    let r = o::fresnel_dielectric(cos_o, s.eta);
    let mut p = origin + v * h.t;
    let mut value = light.reflection(s, v, (p, h.n), scratch);
    let Some(mut d) = o::refract(v, h.n, s.eta) else {
        return value;
    };
    let mut throughput = 1.0 - r;
    for _ in 0..10_000_000u64 {
        let Some(b) = s.shape.hit(p, d, eps, scratch) else {
            break;
        };
        let free = -(1.0 - uniform(rng)).ln() / st;
        if free < b.t {
            p += d * free;
            throughput *= albedo;
            s.shape.light_paths(p, entering, scratch, paths);
            for lp in paths.iter() {
                value += throughput
                    * o::henyey_greenstein(lp.dir.dot(-d), s.g)
                    * lp.e
                    * (-st * lp.s).exp()
                    / (s.eta * s.eta);
            }
            // The light arriving here travels along w, at HG cosine from −d.
            let mu = o::sample_henyey_greenstein(s.g, uniform(rng));
            let w = around(-d, mu, uniform(rng));
            d = -w;
            if throughput < 0.05 {
                if uniform(rng) < 0.5 {
                    break;
                }
                throughput *= 2.0;
            }
        } else {
            p += d * b.t;
            let cos = d.dot(b.n);
            let fr = o::fresnel_dielectric(cos, 1.0 / s.eta);
            if uniform(rng) < fr {
                d -= b.n * (2.0 * cos);
            } else {
                if let Some(out) = o::refract(d, b.n, 1.0 / s.eta) {
                    value += throughput * light.environment(&s.shape, p, out, scratch);
                }
                break;
            }
        }
    }
    value
}

/// Which BSSRDF the sampled renders use for orders ≥ 2.
#[derive(Clone, Copy)]
enum Model<'a> {
    Kernel(&'a Prepared<'a>, Options),
    Classical(&'a [ClassicalDipole; 3]),
    Better(&'a [BetterDipole; 3]),
}

/// The sampled render's estimate for one camera ray, all channels (module docs).
#[allow(clippy::too_many_arguments)]
fn model_ray(
    s: &ObjectScene,
    light: &Lighting,
    p: &Prepared<'_>,
    sampler: &ProbeSampler<'_>,
    model: Model<'_>,
    origin: DVec3,
    v: DVec3,
    rng: &mut Xoshiro256PlusPlus,
    scratch: &mut Vec<Hit>,
) -> [f64; 3] {
    let Some(h) = s.shape.hit(origin, v, 0.0, scratch) else {
        return [light.env; 3];
    };
    let tol = 1e-7 * s.shape.scale();
    let (xo, no) = (origin + v * h.t, h.n);
    let wo = -v;
    let cos_o = wo.dot(no);
    let r = o::fresnel_dielectric(cos_o, s.eta);
    let mut value = [light.reflection(s, v, (xo, no), scratch); 3];
    let Some(inside) = o::refract(v, no, s.eta) else {
        return value;
    };
    // Unscattered transmission, its internal reflections followed deterministically.
    for (c, out) in value.iter_mut().enumerate() {
        let (mut q, mut d, mut w) = (xo, inside, 1.0 - r);
        for _ in 0..32 {
            let Some(b) = s.shape.hit(q, d, tol, scratch) else {
                break;
            };
            w *= (-s.sigma_t[c] * b.t).exp();
            q += d * b.t;
            let cos = d.dot(b.n);
            let fr = o::fresnel_dielectric(cos, 1.0 / s.eta);
            if let Some(leaving) = o::refract(d, b.n, 1.0 / s.eta) {
                *out += w * (1.0 - fr) * light.environment(&s.shape, q, leaving, scratch);
            }
            w *= fr;
            d -= b.n * (2.0 * cos);
            if w < 1e-6 {
                break;
            }
        }
    }
    let visible =
        |x: DVec3, dir: DVec3, scratch: &mut Vec<Hit>| s.shape.hit(x, dir, tol, scratch).is_none();
    let f32v = |x: DVec3| x.as_vec3();
    // Single scattering: the closed form, the light (shadowed) and one environment direction.
    let env_dir = cosine(no, uniform(rng), uniform(rng));
    for (wi, sun) in [(light.wl, true), (-env_dir, false)] {
        let cos_i = -wi.dot(no);
        if cos_i <= 0.0 || !visible(xo, -wi, scratch) {
            continue;
        }
        let geo = Geometry {
            xi: f32v(xo),
            wi: f32v(wi),
            xo: f32v(xo),
            wo: f32v(wo),
            n: f32v(no),
        };
        let f1 = p.single_scattering(&geo);
        // f₁ is a BRDF: radiance per unit irradiance; the environment's weight is π L (its
        // cosine-weighted sample).
        let irradiance = if sun { cos_i } else { light.env * PI };
        for c in 0..3 {
            value[c] += f64::from(f1[c]) * irradiance;
        }
    }
    // Orders ≥ 2: one probe, one of its hits, lit by the light and one environment direction.
    let u = [0; 4].map(|_| uniform(rng) as f32);
    let pick = uniform(rng);
    let env_u = (uniform(rng), uniform(rng));
    let Some(probe) = sampler.probe(f32v(xo), f32v(no), f32v(v), u) else {
        return value;
    };
    let (a, b) = (probe.start.as_dvec3(), probe.end.as_dvec3());
    let len = (b - a).length();
    if len <= 0.0 {
        return value;
    }
    s.shape.crossings(a, (b - a) / len, scratch);
    let on_segment = |hh: &&Hit| hh.t >= 0.0 && hh.t <= len;
    let hits = scratch.iter().filter(on_segment).count();
    let Some(&chosen) = scratch
        .iter()
        .filter(on_segment)
        .nth(((pick * hits as f64) as usize).min(hits.saturating_sub(1)))
    else {
        return value;
    };
    let (xi, ni) = (a + (b - a) / len * chosen.t, chosen.n);
    let pdf = f64::from(sampler.pdf(f32v(xo), f32v(no), f32v(v), f32v(xi), f32v(ni)));
    if pdf.is_nan() || pdf <= 0.0 {
        return value;
    }
    let count = hits as f64;
    let env_dir = cosine(ni, env_u.0, env_u.1);
    for (wi, sun) in [(light.wl, true), (-env_dir, false)] {
        let cos_i = -wi.dot(ni);
        if cos_i <= 0.0 || !visible(xi, -wi, scratch) {
            continue;
        }
        let irradiance = if sun { cos_i } else { light.env * PI };
        let sv = match model {
            Model::Kernel(k, opts) => {
                let geo = Geometry::from_two_normals(
                    f32v(xi),
                    f32v(ni),
                    f32v(wi),
                    f32v(xo),
                    f32v(no),
                    f32v(wo),
                );
                k.evaluate(&geo, &opts).orders_ge2().map(f64::from)
            }
            Model::Classical(d) => {
                let rr = (xo - xi).length();
                [0, 1, 2].map(|c| d[c].bssrdf(rr, cos_i, cos_o))
            }
            Model::Better(d) => {
                let rr = (xo - xi).length();
                [0, 1, 2].map(|c| d[c].bssrdf(rr, cos_i, cos_o))
            }
        };
        for c in 0..3 {
            value[c] += sv[c] * irradiance * count / pdf;
        }
    }
    value
}

/// Renders one scene with every model (module docs).
pub fn render_scene(o: &ObjectOptions, s: &ObjectScene) -> Result<SceneRenders, String> {
    let light = o.lighting();
    let entering = Entering::new(light.wl, s.eta);
    let n = o.pixels;
    // Which pixels see the object, and its thin part (pixel centres).
    let (mut object, mut thin) = (vec![false; n * n], vec![false; n * n]);
    let mut scratch = Vec::new();
    for row in 0..n {
        for col in 0..n {
            let x = 2.0 * (col as f64 + 0.5) / n as f64 - 1.0;
            let y = 1.0 - 2.0 * (row as f64 + 0.5) / n as f64;
            let (origin, v) = o.ray(x, y);
            if let Some(h) = s.shape.hit(origin, v, 0.0, &mut scratch) {
                object[row * n + col] = true;
                thin[row * n + col] = s.shape.on_thin_part(origin + v * h.t);
            }
        }
    }
    let mut renders = Vec::new();
    let t = Instant::now();
    let mut channels = Vec::new();
    for c in 0..3 {
        channels.push(render_pixels(
            o,
            o.reference_spp,
            o.seed ^ (0x5eed << c),
            &|origin, v, rng, scratch| {
                let x = reference_ray(s, (&light, &entering), c, origin, v, rng, scratch);
                [x, 0.0, 0.0]
            },
        ));
    }
    let image: Image = (0..n * n)
        .map(|k| [0, 1, 2].map(|c| channels[c].0[k][0]))
        .collect();
    let stderr: Image = (0..n * n)
        .map(|k| [0, 1, 2].map(|c| channels[c].1[k][0]))
        .collect();
    renders.push(Render {
        name: "reference (volumetric path tracing)".into(),
        image,
        stderr,
        seconds: t.elapsed().as_secs_f64(),
    });
    let m = Material {
        sigma_t: s.sigma_t.map(|x| x as f32),
        albedo: s.albedo.map(|x| x as f32),
        g: s.g as f32,
        eta: s.eta as f32,
    };
    let p = Prepared::try_new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
    .map_err(|e| format!("render: scene {}: {e}", s.name))?;
    let sampler = p.probe_sampler(0.999);
    let media = [0, 1, 2].map(|c| Medium {
        sigma_t: s.sigma_t[c],
        albedo: s.albedo[c],
        g: s.g,
        eta: s.eta,
    });
    let classical = media.map(|m| ClassicalDipole::new(&m));
    let better = media.map(|m| BetterDipole::new(&m));
    for (name, model) in [
        ("kernel (default)", Model::Kernel(&p, Options::default())),
        (
            "kernel (paper's method)",
            Model::Kernel(&p, Options::paper()),
        ),
        ("classical dipole", Model::Classical(&classical)),
        ("better dipole", Model::Better(&better)),
    ] {
        let t = Instant::now();
        // The same seed for every model: the same camera rays, probes and directions.
        let (image, stderr) = render_pixels(
            o,
            o.model_spp,
            o.seed ^ 0xab5,
            &|origin, v, rng, scratch| {
                model_ray(
                    s,
                    &light,
                    &p,
                    &sampler,
                    model,
                    origin,
                    v,
                    rng,
                    &mut scratch.hits,
                )
            },
        );
        renders.push(Render {
            name: name.into(),
            image,
            stderr,
            seconds: t.elapsed().as_secs_f64(),
        });
    }
    Ok(SceneRenders {
        scene: s.clone(),
        renders,
        object,
        thin,
    })
}

/// Renders every scene.
pub fn render_objects(
    o: &ObjectOptions,
    progress: &mut Progress,
) -> Result<Vec<SceneRenders>, String> {
    o.check()?;
    let mut out = Vec::new();
    for (i, s) in o.scenes.iter().enumerate() {
        progress.step(i as u64, o.scenes.len() as u64, &s.name);
        out.push(render_scene(o, s)?);
    }
    progress.step(o.scenes.len() as u64, o.scenes.len() as u64, "done");
    Ok(out)
}

/// Sum over the pixels where `mask` holds, per channel.
fn masked_sum(img: &Image, mask: &[bool]) -> [f64; 3] {
    let mut t = [0.0; 3];
    for (v, &m) in img.iter().zip(mask) {
        if m {
            for c in 0..3 {
                t[c] += v[c];
            }
        }
    }
    t
}

/// Tone map: exposure, then `1 − e^{−x}` per channel, sRGB.
fn tone(v: [f64; 3], exposure: f64) -> [u8; 3] {
    v.map(|x| srgb(1.0 - (-x * exposure).exp()))
}

/// Relative difference at full colour in the difference panel.
pub const DIFF_RANGE: f64 = 0.5;

/// One PNG of `scenes`: a row per scene, columns reference, kernel (default), kernel (paper's
/// method), classical dipole, better dipole (tone-mapped with the row's exposure: the
/// reference's 99th percentile maps to `1 − e^{−1.5}`), and the kernel's relative difference
/// from the reference (luminance; blue −50 % … white … red +50 %), a colour bar at the bottom.
#[allow(clippy::needless_range_loop)]
pub fn png(scenes: &[&SceneRenders], pixels: usize) -> Result<Vec<u8>, String> {
    let n = pixels;
    let gap = 3;
    let cols = 6;
    let bar = 8;
    let rows = scenes.len();
    let w = cols * n + (cols + 1) * gap;
    let h = rows * n + (rows + 1) * gap + bar + gap;
    let mut px = vec![255u8; w * h * 3];
    let mut put = |x: usize, y: usize, c: [u8; 3]| {
        if x < w && y < h {
            let i = (y * w + x) * 3;
            px[i..i + 3].copy_from_slice(&c);
        }
    };
    for (r, s) in scenes.iter().enumerate() {
        let reference = &s.renders[0].image;
        let mut lum: Vec<f64> = reference
            .iter()
            .map(|v| v.iter().copied().fold(0.0, f64::max))
            .collect();
        lum.sort_by(f64::total_cmp);
        let p99 = lum.get(lum.len() * 99 / 100).copied().unwrap_or(1.0);
        let exposure = if p99 > 0.0 { 1.5 / p99 } else { 1.0 };
        let y0 = gap + r * (n + gap);
        for col in 0..cols {
            let x0 = gap + col * (n + gap);
            for k in 0..n * n {
                let (row, cc) = (k / n, k % n);
                let c = if col < 5 {
                    match s.renders.get(col) {
                        Some(m) => tone(m.image[k], exposure),
                        None => [60, 60, 60],
                    }
                } else if s.object[k] {
                    let a: f64 = s.renders[1].image[k].iter().sum();
                    let b: f64 = reference[k].iter().sum();
                    diverging(if b > 0.0 {
                        (a / b - 1.0) / DIFF_RANGE
                    } else {
                        0.0
                    })
                } else {
                    [230, 230, 230]
                };
                put(x0 + cc, y0 + row, c);
            }
        }
    }
    colour_bar(
        &mut put,
        (gap + 5 * (n + gap), gap + rows * (n + gap)),
        n,
        bar,
    );
    rgb_png(w, h, &px)
}

/// The markdown summary: setting, the pictures, and per scene and model the error against the
/// reference over the object (and on the slab over its thin part), the reference's noise, the
/// energy over the object against the reference's, and the seconds.
pub fn summary(o: &ObjectOptions, all: &[SceneRenders], command: &str, images: &[&str]) -> String {
    let l = o.lighting().wl;
    let cam = DVec3::from(o.to_camera).normalize();
    let mut md = format!(
        "# Objects (the paper's Figures 1, 8 and 9)\n\nProduced by `{command}`. Orthographic \
         camera towards ({:.3}, {:.3}, {:.3}), {} × {} pixels over {} × {} scene units (mm); a \
         directional light of irradiance 1 propagating along ({:.3}, {:.3}, {:.3}) and a \
         constant environment of radiance {}. The kernel (default tables) and the \
         dipoles at {} camera rays per pixel (one probe and one environment direction each); \
         the reference at {} camera rays per pixel and channel. η = 1.3 everywhere.\n\n",
        cam.x,
        cam.y,
        cam.z,
        o.pixels,
        o.pixels,
        2.0 * o.half_view,
        2.0 * o.half_view,
        l.x,
        l.y,
        l.z,
        o.environment,
        o.model_spp,
        o.reference_spp,
    );
    for img in images {
        md += &format!("![renders]({img})\n\n");
    }
    md += "Columns: reference (volumetric path tracing), kernel (default), kernel (paper's \
           method), classical dipole, better dipole (tone-mapped, one exposure per row), and \
           the kernel's relative difference from the reference (blue −50 % … white … red \
           +50 %).\n\n\
           | scene | σt (1/mm) | α | g | model | error (object) | error (thin part) | energy / reference | seconds |\n\
           |---|---|---|---|---|---|---|---|---|\n";
    for s in all {
        let reference = &s.renders[0];
        let has_thin = s.thin.iter().any(|&t| t);
        let ref_sum = masked_sum(&reference.image, &s.object);
        for (i, m) in s.renders.iter().enumerate() {
            let (e, et) = if i == 0 {
                (
                    format!(
                        "noise {:.3}",
                        noise_error_where(&m.stderr, &m.image, Some(&s.object))
                    ),
                    if has_thin {
                        format!(
                            "noise {:.3}",
                            noise_error_where(&m.stderr, &m.image, Some(&s.thin))
                        )
                    } else {
                        "–".into()
                    },
                )
            } else {
                (
                    format!(
                        "{:.3} (own noise {:.3})",
                        energy_error_where(&m.image, &reference.image, Some(&s.object)),
                        noise_error_where(&m.stderr, &reference.image, Some(&s.object))
                    ),
                    if has_thin {
                        format!(
                            "{:.3}",
                            energy_error_where(&m.image, &reference.image, Some(&s.thin))
                        )
                    } else {
                        "–".into()
                    },
                )
            };
            let sum = masked_sum(&m.image, &s.object);
            let sc = &s.scene;
            md += &format!(
                "| {} | {:.3}, {:.3}, {:.3} | {} | {} | {} | {e} | {et} | {:.3}, {:.3}, {:.3} | {:.1} |\n",
                sc.name,
                sc.sigma_t[0],
                sc.sigma_t[1],
                sc.sigma_t[2],
                sc.albedo[0],
                sc.g,
                m.name,
                sum[0] / ref_sum[0],
                sum[1] / ref_sum[1],
                sum[2] / ref_sum[2],
                m.seconds
            );
        }
    }
    md += "\nError: `Σ |model − reference| / Σ reference` over the object's pixels (every \
           channel); \"thin part\": the same over the pixels of the slab's groove floor. A \
           model's own noise (its sampling, the same formula over its standard errors) and the \
           reference's noise add to its error; an error near their sum measures the noise, not \
           the model. The reference leaves out light that reflects inside before its first \
           scattering (module docs of `baker::objects`).\n";
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Just below the surface of a large sphere the light's path is the flat surface's: one
    /// root, `s = depth / cos θt`, `E⊥ = T cos θi / cos θt`.
    #[test]
    fn a_large_sphere_lights_a_point_below_its_surface_as_a_plane_does() {
        let radius = 200.0;
        let eta = 1.3;
        let wl = DVec3::new(0.45, 0.25, -1.0).normalize();
        let n = DVec3::new(0.0, -0.766, 0.643).normalize();
        let depth = 0.7;
        let p = n * (radius - depth);
        let mut out = Vec::new();
        sphere_light_paths(radius, p, wl, eta, &mut out);
        let cos_i = -wl.dot(n);
        let t = o::refract(wl, n, eta).unwrap();
        let cos_t = -t.dot(n);
        let tr = 1.0 - o::fresnel_dielectric(cos_i, eta);
        let near: Vec<_> = out.iter().filter(|l| l.s < 10.0).collect();
        assert_eq!(near.len(), 1, "{out:?}");
        let l = near[0];
        assert!(
            (l.s / (depth / cos_t) - 1.0).abs() < 1e-2,
            "{} {}",
            l.s,
            depth / cos_t
        );
        assert!(
            (l.e / (tr * cos_i / cos_t) - 1.0).abs() < 1e-2,
            "{} {}",
            l.e,
            tr * cos_i / cos_t
        );
        assert!(l.dir.dot(t) > 0.9999);
    }
}
