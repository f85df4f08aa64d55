//! Worst error of each kernel primitive against the `f64` reference, over dense sweeps of its
//! domain. `baker primitives` prints these; `tests/tests/primitives_vs_f64.rs` asserts on them.

use crate::optics64 as r;
use translucent as k;

/// One primitive's worst error over its sweep.
#[derive(Clone, Debug)]
pub struct ErrorReport {
    /// What was measured.
    pub name: &'static str,
    /// The metric, in words.
    pub metric: &'static str,
    /// Worst error found.
    pub worst: f64,
    /// The inputs at which it occurred.
    pub at: String,
    /// Number of points evaluated.
    pub points: usize,
    /// The bound we promise in the docs.
    pub target: f64,
}

struct Worst {
    worst: f64,
    at: String,
    points: usize,
}

impl Worst {
    fn new() -> Self {
        Worst {
            worst: 0.0,
            at: String::new(),
            points: 0,
        }
    }
    fn add(&mut self, err: f64, at: impl FnOnce() -> String) {
        self.points += 1;
        if err > self.worst || err.is_nan() {
            self.worst = if err.is_nan() { f64::INFINITY } else { err };
            self.at = at();
        }
    }
    fn report(self, name: &'static str, metric: &'static str, target: f64) -> ErrorReport {
        ErrorReport {
            name,
            metric,
            worst: self.worst,
            at: self.at,
            points: self.points,
            target,
        }
    }
}

/// `n` points in `[lo, hi]`, uniformly spaced, plus points crowding both ends geometrically.
fn sweep(lo: f32, hi: f32, n: usize) -> Vec<f32> {
    let mut v: Vec<f32> = (0..n)
        .map(|i| lo + (hi - lo) * i as f32 / (n - 1) as f32)
        .collect();
    for k in 1..=7 {
        let d = 10f32.powi(-k);
        let w = (hi - lo) * d;
        v.push(lo + w);
        v.push(hi - w);
    }
    v.push(lo);
    v.push(hi);
    v
}

fn rel(a: f32, b: f64, floor: f64) -> f64 {
    if a as f64 == b {
        return 0.0;
    }
    (a as f64 - b).abs() / b.abs().max(floor)
}

/// The sweeps of every primitive.
pub fn primitive_errors() -> Vec<ErrorReport> {
    let mut out = Vec::new();
    let gs = {
        let mut g = sweep(-0.9999, 0.9999, 401);
        g.extend_from_slice(&[0.0, 1e-7, -1e-7, 1e-6, -1e-6, 1e-3, -1e-3, 0.3, 0.9, 0.99]);
        g
    };

    let mut w = Worst::new();
    for &g in &gs {
        for &mu in &sweep(-1.0, 1.0, 801) {
            let got = k::henyey_greenstein(mu, g);
            let want = r::henyey_greenstein(mu as f64, g as f64);
            w.add(rel(got, want, 0.0), || format!("g={g:e} mu={mu:e}"));
        }
    }
    out.push(w.report("henyey_greenstein", "relative", 1e-5));

    let mut wc = Worst::new();
    let mut ws = Worst::new();
    for &g in &gs {
        for &u in &sweep(0.0, 1.0, 801) {
            let got = k::sample_henyey_greenstein(g, u);
            let mu = r::sample_henyey_greenstein(g as f64, u as f64);
            wc.add((got.cos_theta as f64 - mu).abs(), || {
                format!("g={g:e} u={u:e}")
            });
            let sin = ((1.0 - mu) * (1.0 + mu)).max(0.0).sqrt();
            if sin > 1e-3 {
                ws.add(rel(got.sin_theta, sin, 0.0), || format!("g={g:e} u={u:e}"));
            }
        }
    }
    out.push(wc.report("sample_henyey_greenstein cos", "absolute", 1e-6));
    out.push(ws.report(
        "sample_henyey_greenstein sin (sin > 1e-3)",
        "relative",
        1e-5,
    ));

    let etas = {
        let mut e = sweep(0.25, 4.0, 751);
        e.extend_from_slice(&[
            1.0,
            1.0 + 1e-6,
            1.0 - 1e-6,
            1.000_1,
            0.999_9,
            1.3,
            1.5,
            1.0 / 1.3,
        ]);
        e
    };
    let mut wf = Worst::new();
    let mut wfc = Worst::new();
    let mut wr = Worst::new();
    let mut wrc = Worst::new();
    for &eta in &etas {
        for &c in &sweep(0.0, 1.0, 801) {
            // For η < 1, η² − 1 + cos²θ_i cancels as the critical angle nears: its relative
            // rounding error, whatever the formula, is amplified by κ = cos²θ_i/(η² − 1 +
            // cos²θ_i), and both functions sit next to a square-root branch point. Where κ > 50
            // (the cancellation alone costs more than 1e-5 in f32), the error is reported as
            // absolute, elsewhere as relative.
            let ct = r::refract_cos(c as f64, eta as f64);
            let k2 = (eta as f64 - 1.0) * (eta as f64 + 1.0) + (c as f64).powi(2);
            let near_critical = eta < 1.0 && (c as f64).powi(2) > 50.0 * k2;
            let at = || format!("eta={eta:e} cos_i={c:e}");
            let want = r::fresnel_dielectric(c as f64, eta as f64);
            let got = k::fresnel_dielectric(c, eta);
            if near_critical {
                wfc.add((got as f64 - want).abs(), at);
            } else if want > 1e-6 {
                wf.add(rel(got, want, 0.0), at);
            }
            match (k::refract_cos(c, eta), ct) {
                (Some(a), Some(b)) if near_critical => wrc.add((a as f64 - b).abs(), at),
                (Some(a), Some(b)) => wr.add(rel(a, b, 0.0), at),
                (None, None) => {}
                // Exactly at the critical angle the two may round to opposite sides.
                (a, b) => wrc.add(a.map(f64::from).or(b).unwrap_or(0.0), at),
            }
        }
    }
    out.push(wf.report(
        "fresnel_dielectric (F > 1e-6, off critical)",
        "relative",
        1e-5,
    ));
    out.push(wfc.report("fresnel_dielectric (near critical angle)", "absolute", 1e-3));
    out.push(wr.report("refract_cos (off critical)", "relative", 1e-5));
    out.push(wrc.report("refract_cos (near critical angle)", "absolute", 1e-3));

    let mut wo = Worst::new();
    let axis = sweep(-1.0, 1.0, 61);
    for &x in &axis {
        for &y in &axis {
            for &z in &[-1.0f32, -0.5, -1e-3, -0.0, 0.0, 1e-7, 0.3, 1.0] {
                let f = k::Frame::from_normal(k::Vec3::new(x, y, z));
                let d = |a: k::Vec3, b: k::Vec3| {
                    a.x as f64 * b.x as f64 + a.y as f64 * b.y as f64 + a.z as f64 * b.z as f64
                };
                let e = [
                    d(f.t, f.t) - 1.0,
                    d(f.b, f.b) - 1.0,
                    d(f.n, f.n) - 1.0,
                    d(f.t, f.b),
                    d(f.t, f.n),
                    d(f.b, f.n),
                    (d(f.t.cross(f.b), f.n) - 1.0),
                ]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
                wo.add(e, || format!("n=({x:e},{y:e},{z:e})"));
            }
        }
    }
    out.push(wo.report("Frame::from_normal orthonormality", "absolute", 1e-6));
    out
}
