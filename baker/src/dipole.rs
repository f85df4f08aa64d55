//! Comparison models: the classical dipole (Jensen, Marschner, Levoy & Hanrahan 2001) and the
//! "better dipole" (d'Eon 2012), in our units and conventions: `S(r, θi, θo)` is outgoing
//! radiance per unit incident power, 1/(length²·sr), entry and exit Fresnel included, lengths
//! in the units of `σt` (mean free paths when `σt = 1`). Both are diffusion models of the whole
//! multiply scattered field, so we compare them with the simulator's orders ≥ 2.
//!
//! Shared definitions: reduced scattering `σs' = σs (1 − g)`, `σt' = σa + σs'`,
//! `α' = σs'/σt'`; internal Fresnel reflectance `F_int(μ)` for light inside meeting the boundary
//! (relative index `1/η`), its moments `c_k = ∫₀¹ F_int(μ) μ^k dμ`; external
//! `F(μ, η)` for light entering.

use crate::optics64 as o;

/// A material in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Medium {
    /// Extinction coefficient `σt`, 1/length.
    pub sigma_t: f64,
    /// Albedo `σs/σt`.
    pub albedo: f64,
    /// HG `g`.
    pub g: f64,
    /// `η = n_inside / n_outside`.
    pub eta: f64,
}

/// `∫₀¹ F(μ, η) μ^k dμ` by Gauss–Legendre (50 panels of 8 points). For `η < 1`, `F = 1` below
/// the critical cosine `μ_c` and has a square-root branch just above it, so the part above is
/// integrated in `t` with `μ = μ_c + (1 − μ_c) t²`, which makes the integrand smooth.
pub fn fresnel_moment(eta: f64, k: i32) -> f64 {
    let mu_c = if eta < 1.0 {
        (1.0 - eta * eta).max(0.0).sqrt()
    } else {
        0.0
    };
    let below = mu_c.powi(k + 1) / f64::from(k + 1);
    let mut above = 0.0;
    for panel in 0..50 {
        let (t0, t1) = (panel as f64 / 50.0, (panel + 1) as f64 / 50.0);
        for (t, w) in crate::quadrature::gauss_legendre_8(t0, t1) {
            let mu = mu_c + (1.0 - mu_c) * t * t;
            above += w * o::fresnel_dielectric(mu, eta) * mu.powi(k) * 2.0 * (1.0 - mu_c) * t;
        }
    }
    below + above
}

/// Fresnel transmission into the medium for light arriving at `cos θ` outside.
fn transmission(cos: f64, eta: f64) -> f64 {
    1.0 - o::fresnel_dielectric(cos, eta)
}

/// The classical dipole, as published: `S = (1/π) F_t(θi) R_d(r) F_t(θo)` with
/// `R_d = (α'/4π) [z_r (σ_tr d_r + 1) e^{−σ_tr d_r}/d_r³ + z_v (σ_tr d_v + 1) e^{−σ_tr d_v}/d_v³]`,
/// `σ_tr = √(3 σa σt')`, `D = 1/(3σt')`, `z_r = 1/σt'`, `z_v = z_r + 4AD`,
/// `A = (1 + F_dr)/(1 − F_dr)` and the empirical `F_dr = −1.440/η² + 0.710/η + 0.668 + 0.0636 η`.
#[derive(Clone, Copy, Debug)]
pub struct ClassicalDipole {
    alpha_p: f64,
    sigma_tr: f64,
    zr: f64,
    zv: f64,
    eta: f64,
}

impl ClassicalDipole {
    /// Precomputes the constants.
    pub fn new(m: &Medium) -> Self {
        let sigma_s = m.albedo * m.sigma_t;
        let sigma_a = m.sigma_t - sigma_s;
        let sp = sigma_s * (1.0 - m.g);
        let stp = sigma_a + sp;
        let fdr = -1.440 / (m.eta * m.eta) + 0.710 / m.eta + 0.668 + 0.0636 * m.eta;
        let a = (1.0 + fdr) / (1.0 - fdr);
        let d = 1.0 / (3.0 * stp);
        let zr = 1.0 / stp;
        Self {
            alpha_p: sp / stp,
            sigma_tr: (3.0 * sigma_a * stp).sqrt(),
            zr,
            zv: zr + 4.0 * a * d,
            eta: m.eta,
        }
    }

    /// Diffuse reflectance profile `R_d(r)`, 1/length².
    pub fn rd(&self, r: f64) -> f64 {
        let term = |z: f64| {
            let d = (r * r + z * z).sqrt();
            z * (self.sigma_tr * d + 1.0) * (-self.sigma_tr * d).exp() / (d * d * d)
        };
        self.alpha_p / (4.0 * std::f64::consts::PI) * (term(self.zr) + term(self.zv))
    }

    /// Jensen et al.'s closed form of `∫ R_d dA`:
    /// `(α'/2) (1 + e^{−(4/3) A √(3(1 − α'))}) e^{−√(3(1 − α'))}`.
    pub fn total_reflectance(&self) -> f64 {
        let s = (3.0 * (1.0 - self.alpha_p)).sqrt();
        let a = (self.zv - self.zr) / (4.0 * self.zr / 3.0);
        0.5 * self.alpha_p * (1.0 + (-(4.0 / 3.0) * a * s).exp()) * (-s).exp()
    }

    /// `S` for entry/exit cosines `cos_i`, `cos_o` (outside) and distance `r`.
    pub fn bssrdf(&self, r: f64, cos_i: f64, cos_o: f64) -> f64 {
        transmission(cos_i, self.eta) * self.rd(r) * transmission(cos_o, self.eta)
            / std::f64::consts::PI
    }
}

/// The better dipole (d'Eon 2012): Grosjean's `D = (2σa + σs')/(3σt'²)`, `σ_tr = √(σa/D)`,
/// boundary by the Fresnel moments `A = (1 + 3c₂)/(1 − 2c₁)`, `z_b = 2AD`, real source at
/// `z_r = 1/σt'`, virtual at `z_v = −z_r − 2z_b`; exitance from fluence and flux,
/// `R = C_φ φ + C_E E`, `C_φ = (1 − 2c₁)/4`, `C_E = (1 − 3c₂)/2` (the outgoing partial current
/// of the P1 radiance `φ/4π + 3Eμ/4π` through `1 − F_int`), with
/// `φ = (α'/(4πD)) [e^{−σ_tr d_r}/d_r − e^{−σ_tr d_v}/d_v]` and
/// `E = (α'/4π) [z_r (1 + σ_tr d_r) e^{−σ_tr d_r}/d_r³ − z_v (1 + σ_tr d_v) e^{−σ_tr d_v}/d_v³]`;
/// angular exit normalised so that `∫ S cos θo dωo = R·F_t(θi)`:
/// `S = F_t(θi) R(r) F_t(θo) / (π (1 − 2 c₁^{ext}))`, `c₁^{ext} = ∫ F(μ, η) μ dμ`.
#[derive(Clone, Copy, Debug)]
pub struct BetterDipole {
    alpha_p: f64,
    sigma_tr: f64,
    d: f64,
    zr: f64,
    zv: f64,
    c_phi: f64,
    c_e: f64,
    norm: f64,
    eta: f64,
}

impl BetterDipole {
    /// Precomputes the constants (two Fresnel-moment quadratures).
    pub fn new(m: &Medium) -> Self {
        let sigma_s = m.albedo * m.sigma_t;
        let sigma_a = m.sigma_t - sigma_s;
        let sp = sigma_s * (1.0 - m.g);
        let stp = sigma_a + sp;
        let d = (2.0 * sigma_a + sp) / (3.0 * stp * stp);
        let (c1, c2) = (
            fresnel_moment(1.0 / m.eta, 1),
            fresnel_moment(1.0 / m.eta, 2),
        );
        let a = (1.0 + 3.0 * c2) / (1.0 - 2.0 * c1);
        let zr = 1.0 / stp;
        Self {
            alpha_p: sp / stp,
            sigma_tr: (sigma_a / d).sqrt(),
            d,
            zr,
            zv: -zr - 4.0 * a * d,
            c_phi: 0.25 * (1.0 - 2.0 * c1),
            c_e: 0.5 * (1.0 - 3.0 * c2),
            norm: 1.0 - 2.0 * fresnel_moment(m.eta, 1),
            eta: m.eta,
        }
    }

    /// `(C_φ, C_E)`: exitance per unit fluence and per unit normal flux.
    pub fn exitance_coefficients(&self) -> (f64, f64) {
        (self.c_phi, self.c_e)
    }

    /// Fluence `φ(r)` at the surface.
    pub fn fluence(&self, r: f64) -> f64 {
        let (dr, dv) = (
            (r * r + self.zr * self.zr).sqrt(),
            (r * r + self.zv * self.zv).sqrt(),
        );
        self.alpha_p / (4.0 * std::f64::consts::PI * self.d)
            * ((-self.sigma_tr * dr).exp() / dr - (-self.sigma_tr * dv).exp() / dv)
    }

    /// Normal flux `E(r)` at the surface.
    pub fn flux(&self, r: f64) -> f64 {
        let term = |z: f64| {
            let d = (r * r + z * z).sqrt();
            z * (1.0 + self.sigma_tr * d) * (-self.sigma_tr * d).exp() / (d * d * d)
        };
        self.alpha_p / (4.0 * std::f64::consts::PI) * (term(self.zr) - term(self.zv))
    }

    /// Exitance profile `R(r) = C_φ φ + C_E E`, 1/length².
    pub fn rd(&self, r: f64) -> f64 {
        self.c_phi * self.fluence(r) + self.c_e * self.flux(r)
    }

    /// Closed form of `∫ R dA` (the point-source integrals `∫ e^{−σd}/d dA = 2π e^{−σ|z|}/σ` and
    /// `∫ |z|(1 + σd) e^{−σd}/d³ dA = 2π e^{−σ|z|}`).
    pub fn total_reflectance(&self) -> f64 {
        let (er, ev) = (
            (-self.sigma_tr * self.zr).exp(),
            (-self.sigma_tr * self.zv.abs()).exp(),
        );
        let phi = self.alpha_p / (2.0 * self.d * self.sigma_tr) * (er - ev);
        let e = 0.5 * self.alpha_p * (er + ev);
        self.c_phi * phi + self.c_e * e
    }

    /// `S` for entry/exit cosines outside and distance `r`.
    pub fn bssrdf(&self, r: f64, cos_i: f64, cos_o: f64) -> f64 {
        transmission(cos_i, self.eta) * self.rd(r) * transmission(cos_o, self.eta)
            / (std::f64::consts::PI * self.norm)
    }
}

/// The classical dipole in `f32` for timing against the kernel (`baker bench-kernel`): the
/// constants of [`ClassicalDipole`] rounded once, the same formula, and the kernel's own `f32`
/// Fresnel (`translucent::fresnel`), so a renderer's straightforward `f32` dipole is what the
/// kernel is compared with.
#[derive(Clone, Copy, Debug)]
pub struct ClassicalDipole32 {
    scale: f32,
    sigma_tr: f32,
    zr: f32,
    zv: f32,
    eta: f32,
}

impl ClassicalDipole {
    /// The `f32` twin.
    pub fn to_f32(&self) -> ClassicalDipole32 {
        ClassicalDipole32 {
            scale: (self.alpha_p / (4.0 * std::f64::consts::PI * std::f64::consts::PI)) as f32,
            sigma_tr: self.sigma_tr as f32,
            zr: self.zr as f32,
            zv: self.zv as f32,
            eta: self.eta as f32,
        }
    }
}

impl ClassicalDipole32 {
    /// `S` for entry/exit cosines outside and distance `r` (as [`ClassicalDipole::bssrdf`]).
    #[inline]
    pub fn bssrdf(&self, r: f32, cos_i: f32, cos_o: f32) -> f32 {
        let term = |z: f32| {
            let d = (r * r + z * z).sqrt();
            z * (self.sigma_tr * d + 1.0) * (-self.sigma_tr * d).exp() / (d * d * d)
        };
        transmission32(cos_i, self.eta)
            * self.scale
            * (term(self.zr) + term(self.zv))
            * transmission32(cos_o, self.eta)
    }
}

/// The better dipole in `f32` (see [`ClassicalDipole32`]).
#[derive(Clone, Copy, Debug)]
pub struct BetterDipole32 {
    fluence: f32,
    flux: f32,
    sigma_tr: f32,
    zr: f32,
    zv: f32,
    eta: f32,
}

impl BetterDipole {
    /// The `f32` twin: `C_φ`, `C_E`, `α'/4π`, `1/D` and the angular normalisation folded into
    /// two constants.
    pub fn to_f32(&self) -> BetterDipole32 {
        let k = self.alpha_p / (4.0 * std::f64::consts::PI) / (std::f64::consts::PI * self.norm);
        BetterDipole32 {
            fluence: (k * self.c_phi / self.d) as f32,
            flux: (k * self.c_e) as f32,
            sigma_tr: self.sigma_tr as f32,
            zr: self.zr as f32,
            zv: self.zv as f32,
            eta: self.eta as f32,
        }
    }
}

impl BetterDipole32 {
    /// `S` for entry/exit cosines outside and distance `r` (as [`BetterDipole::bssrdf`]).
    #[inline]
    pub fn bssrdf(&self, r: f32, cos_i: f32, cos_o: f32) -> f32 {
        let (dr, dv) = (
            (r * r + self.zr * self.zr).sqrt(),
            (r * r + self.zv * self.zv).sqrt(),
        );
        let (er, ev) = ((-self.sigma_tr * dr).exp(), (-self.sigma_tr * dv).exp());
        let phi = er / dr - ev / dv;
        let e = self.zr * (1.0 + self.sigma_tr * dr) * er / (dr * dr * dr)
            - self.zv * (1.0 + self.sigma_tr * dv) * ev / (dv * dv * dv);
        transmission32(cos_i, self.eta)
            * (self.fluence * phi + self.flux * e)
            * transmission32(cos_o, self.eta)
    }
}

fn transmission32(cos: f32, eta: f32) -> f32 {
    1.0 - translucent::fresnel::fresnel_dielectric(cos, eta)
}
