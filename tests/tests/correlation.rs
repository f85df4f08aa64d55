//! The study's statistics on synthetic data with known answers, the coefficient table's
//! encoding and lookup, and the reproducibility of a coefficient bake.

use baker::bake::axis;
use baker::coefficients::{self, CoefficientGrid, Fit};
use baker::correlation::{self, Point};
use baker::sim::Material;
use translucent::CoefficientTable;
use translucent::table::Mapping;

#[test]
fn pearson_and_affine_fit_known_answers() {
    let pts: Vec<(f64, f64, f64)> = (0..50)
        .map(|i| (i as f64, 3.0 * i as f64 - 2.0, 1.0))
        .collect();
    assert!((correlation::pearson(pts.iter().copied()) - 1.0).abs() < 1e-12);
    let (a, b) = correlation::affine_fit(pts.iter().copied());
    assert!((a - 3.0).abs() < 1e-12 && (b + 2.0).abs() < 1e-10);
    let anti: Vec<(f64, f64, f64)> = pts.iter().map(|&(x, y, w)| (x, -y, w)).collect();
    assert!((correlation::pearson(anti.iter().copied()) + 1.0).abs() < 1e-12);
    // Weights: a zero-weight outlier changes nothing.
    let mut w = pts.clone();
    w.push((10.0, 1e6, 0.0));
    assert!((correlation::pearson(w.iter().copied()) - 1.0).abs() < 1e-12);
    // Independent: y alternates with no relation to x.
    let ind: Vec<(f64, f64, f64)> = (0..1000)
        .map(|i| (i as f64, if (i / 2) % 2 == 0 { 1.0 } else { -1.0 }, 1.0))
        .collect();
    assert!(correlation::pearson(ind.iter().copied()).abs() < 0.01);
}

#[test]
fn fit_recovers_the_coefficients_of_exact_data() {
    let (a, b, p) = (1.3, 0.02, 0.4);
    let pts: Vec<Point> = (0..400)
        .map(|i| {
            let x = 10f64.powf(-5.0 + 5.0 * i as f64 / 399.0);
            Point {
                x,
                y: correlation::f64_extrapolate(x, a, b, p),
                sx: 0.0,
                sy: 0.0,
                m: 1.0,
            }
        })
        .collect();
    let (fa, fb, fp) = correlation::fit_f(&pts);
    assert!(
        (fa / a - 1.0).abs() < 1e-3 && (fb / b - 1.0).abs() < 1e-3 && (fp / p - 1.0).abs() < 1e-3,
        "{fa} {fb} {fp}"
    );
    assert!(
        correlation::energy_rel_error(&pts, |x| correlation::f64_extrapolate(x, fa, fb, fp)) < 1e-3
    );
}

fn small_grid() -> CoefficientGrid {
    CoefficientGrid {
        g: axis(2, Mapping::Linear, 0.0, 0.6, 0.0),
        s: axis(2, Mapping::Linear, 0.5, 0.9, 0.0),
        eta: axis(1, Mapping::Linear, 1.0, 1.0, 0.0),
        photons: 300,
        theta_i: vec![0.0, 60.0],
        seed: 3,
    }
}

#[test]
fn coefficient_bake_is_reproducible_and_looks_up_its_nodes() {
    let grid = small_grid();
    let (a, fits) = coefficients::bake(&grid, 1, "test", |_, _, _| {}).unwrap();
    let (b, _) = coefficients::bake(&grid, 2, "test", |_, _, _| {}).unwrap();
    assert_eq!(a, b, "bytes depend on the thread count");
    let t = CoefficientTable::try_from_bytes(&a).unwrap();
    for (k, f) in fits.iter().enumerate() {
        let m = grid.material(k);
        let c = t.lookup(m.g as f32, m.albedo as f32, m.eta as f32);
        let (ta, tb, tp) = c.extrapolation.coefficients();
        let (fa, fb, fp) = f.coefficients;
        // f16 storage: 4.9e−4 relative, plus the f32 round trip of α → √(1 − α).
        for (x, y) in [(ta as f64, fa), (tb as f64, fb), (tp as f64, fp)] {
            assert!((x / y - 1.0).abs() < 2e-3, "node {k}: {x} vs {y}");
        }
        assert!(c.validated);
    }
    // Outside the axes: clamped and flagged; g < −0.5 flagged.
    let out = t.lookup(0.9, 0.6, 1.0);
    assert!(!out.validated);
    assert_eq!(out.extrapolation, t.lookup(0.6, 0.6, 1.0).extrapolation);
    assert!(!t.lookup(f32::NAN, 0.6, 1.0).validated);
    let e = t.lookup(0.3, 0.5, 1.0).extrapolation;
    assert!(e.eval(0.01).is_finite() && e.eval(0.01) > 0.0);
}

#[test]
fn failed_fits_are_stored_as_the_zero_fallback() {
    let grid = CoefficientGrid {
        g: axis(1, Mapping::Linear, 0.0, 0.0, 0.0),
        s: axis(1, Mapping::Linear, 0.5, 0.5, 0.0),
        ..small_grid()
    };
    let fit = Fit {
        material: Material {
            albedo: 0.75,
            g: 0.0,
            eta: 1.0,
        },
        coefficients: (f64::NAN, 1.0, 0.5),
        used: 0,
        energy_share: 0.0,
        error: f64::NAN,
        noise_floor: f64::NAN,
    };
    let bytes = coefficients::encode(&grid, &[fit], "t").unwrap();
    let t = CoefficientTable::try_from_bytes(&bytes).unwrap();
    let c = t.lookup(0.0, 0.75, 1.0);
    assert_eq!(
        c.extrapolation.fallback(),
        translucent::extrapolate::Fallback::Zero
    );
    assert_eq!(c.extrapolation.eval(1.0), 0.0);
}
