//! Fixed quadrature rules shared by the baker and the workspace tests.

/// The 8-point Gauss–Legendre rule mapped onto `[a, b]`: `(node, weight)` pairs whose weights
/// sum to `b − a`.
pub fn gauss_legendre_8(a: f64, b: f64) -> Vec<(f64, f64)> {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    X.iter()
        .zip(W)
        .flat_map(|(&x, w)| [(mid - half * x, half * w), (mid + half * x, half * w)])
        .collect()
}

/// Abscissae of the 15-point Kronrod rule on `[−1, 1]` (non-negative half, descending); the odd
/// entries (1, 3, 5, 7) are the 7-point Gauss nodes.
const KRONROD_X: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights for [`KRONROD_X`].
const KRONROD_W: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// 7-point Gauss weights for `KRONROD_X[1]`, `[3]`, `[5]`, `[7]`.
const GAUSS7_W: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// One Gauss–Kronrod 7/15 panel on `[a, b]`: `(K15 value, |K15 − G7|)`.
pub fn gauss_kronrod_15(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let centre = f(mid);
    let (mut k, mut g) = (KRONROD_W[7] * centre, GAUSS7_W[3] * centre);
    for j in 0..7 {
        let pair = f(mid - half * KRONROD_X[j]) + f(mid + half * KRONROD_X[j]);
        k += KRONROD_W[j] * pair;
        if j % 2 == 1 {
            g += GAUSS7_W[j / 2] * pair;
        }
    }
    (k * half, ((k - g) * half).abs())
}

/// Result of [`adaptive`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// The integral.
    pub value: f64,
    /// The sum of the panels' `|K15 − G7|` (a pessimistic error estimate for smooth integrands).
    pub error: f64,
    /// Panels used.
    pub panels: usize,
}

/// Globally adaptive Gauss–Kronrod 7/15 quadrature of `f` over `[a, b]`: start from `initial`
/// equal panels (so that a feature narrower than the interval is seen by some node), then
/// bisect the panel with the largest error estimate until the summed estimate is at most
/// `rel_tol · |value|` (or `abs_tol`) or `max_panels` are used. Integrable end-point
/// singularities are fine (no node sits on an end point). `a < b`, finite.
pub fn adaptive(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    initial: usize,
    rel_tol: f64,
    abs_tol: f64,
    max_panels: usize,
) -> Adaptive {
    let initial = initial.max(1);
    let mut panels: Vec<(f64, f64, f64, f64)> = (0..initial)
        .map(|k| {
            let lo = a + (b - a) * k as f64 / initial as f64;
            let hi = a + (b - a) * (k + 1) as f64 / initial as f64;
            let (v, e) = gauss_kronrod_15(&mut f, lo, hi);
            (lo, hi, v, e)
        })
        .collect();
    loop {
        let value: f64 = panels.iter().map(|p| p.2).sum();
        let error: f64 = panels.iter().map(|p| p.3).sum();
        let worst = panels
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.3.total_cmp(&y.1.3))
            .map(|(i, _)| i);
        let done = error <= (rel_tol * value.abs()).max(abs_tol) || panels.len() >= max_panels;
        match worst {
            Some(i) if !done => {
                let (lo, hi, _, _) = panels.swap_remove(i);
                let mid = 0.5 * (lo + hi);
                if !(mid > lo && mid < hi) {
                    // No more bisection possible in f64: keep what we have.
                    return Adaptive {
                        value,
                        error,
                        panels: panels.len() + 1,
                    };
                }
                let (v0, e0) = gauss_kronrod_15(&mut f, lo, mid);
                let (v1, e1) = gauss_kronrod_15(&mut f, mid, hi);
                panels.push((lo, mid, v0, e0));
                panels.push((mid, hi, v1, e1));
            }
            _ => {
                return Adaptive {
                    value,
                    error,
                    panels: panels.len(),
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kronrod_is_exact_to_degree_22_and_gauss_to_13() {
        // K15 integrates x^22 exactly; G7 integrates x^13 (odd: zero) and x^12 exactly, so the
        // error estimate of x^12 is K15 − G7 = 0 to rounding.
        for deg in 0..=22 {
            let (v, _) = gauss_kronrod_15(&mut |x: f64| x.powi(deg), 0.0, 1.0);
            let exact = 1.0 / (deg as f64 + 1.0);
            assert!((v - exact).abs() < 1e-14, "degree {deg}: {v} vs {exact}");
        }
        let (_, e) = gauss_kronrod_15(&mut |x: f64| x.powi(12), -1.0, 1.0);
        assert!(e < 1e-14, "{e}");
    }

    #[test]
    fn adaptive_resolves_a_log_singularity_and_a_narrow_peak() {
        let r = adaptive(|x: f64| -x.ln(), 0.0, 1.0, 1, 1e-10, 0.0, 200);
        assert!((r.value - 1.0).abs() < 1e-9, "{r:?}");
        // A Lorentzian of width 1e−3 at 0.3: ∫₀¹ = (atan(0.7/w) + atan(0.3/w))/w.
        let w = 1e-3f64;
        let exact = ((0.7 / w).atan() + (0.3 / w).atan()) / w;
        let r = adaptive(
            |x: f64| 1.0 / ((x - 0.3) * (x - 0.3) + w * w),
            0.0,
            1.0,
            8,
            1e-10,
            0.0,
            400,
        );
        assert!((r.value / exact - 1.0).abs() < 1e-9, "{r:?} vs {exact}");
    }
}
