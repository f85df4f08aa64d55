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
