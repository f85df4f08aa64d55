//! Point pairs on curved surfaces (`Geometry::from_two_normals`, `Geometry::off_plane`): the rule
//! reduces to the planar geometry when the normals agree, keeps each direction's angle to its
//! own normal and the chord length, and stays finite at its edges. On a sphere of growing
//! radius the mapped pair gives the flat surface's value (same angles to the normals, the chord
//! as the distance) up to rounding at every radius, and the pair taken as given converges to
//! the same value only as the curvature vanishes (printed: 31 % off at R = 3 mfp).

use translucent::{
    Geometry, Material, Options, Prepared, Vec3, default_coefficients, default_density,
    default_profiles,
};

fn prepared() -> Prepared<'static> {
    let m = Material {
        sigma_t: [1.0, 2.0, 0.5],
        albedo: [0.99, 0.95, 0.8],
        g: 0.3,
        eta: 1.3,
    };
    Prepared::new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
}

fn total(p: &Prepared, geo: &Geometry) -> [f32; 3] {
    p.evaluate(geo, &Options::default()).orders_ge2()
}

fn rel(a: [f32; 3], b: [f32; 3]) -> f32 {
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x / y - 1.0).abs())
        .fold(0.0, f32::max)
}

const WI: Vec3 = Vec3::new(0.5, 0.1, -0.86);
const WO: Vec3 = Vec3::new(-0.2, 0.4, 0.89);

#[test]
fn agreeing_normals_give_the_planar_geometry() {
    let p = prepared();
    let planar = Geometry {
        xi: Vec3::new(0.3, -0.2, 0.0),
        wi: WI.normalize(),
        xo: Vec3::new(1.1, 0.4, 0.0),
        wo: WO.normalize(),
        n: Vec3::Z,
    };
    let g = Geometry::from_two_normals(planar.xi, Vec3::Z, WI, planar.xo, Vec3::Z, WO);
    assert!(g.n.abs_diff_eq(Vec3::Z, 1e-6));
    assert!(g.xo.abs_diff_eq(planar.xo, 1e-6), "{:?}", g.xo);
    assert!(g.wi.normalize().abs_diff_eq(planar.wi, 1e-6));
    assert!(g.wo.normalize().abs_diff_eq(planar.wo, 1e-6));
    assert!(g.off_plane().abs() < 1e-6);
    assert!(rel(total(&p, &g), total(&p, &planar)) < 1e-4);
}

#[test]
fn each_direction_keeps_its_angle_to_its_own_normal_and_the_chord_its_length() {
    let ni = Vec3::new(0.1, 0.0, 1.0).normalize();
    let no = Vec3::new(-0.3, 0.2, 0.9).normalize();
    let (xi, xo) = (Vec3::ZERO, Vec3::new(1.0, -0.5, -0.2));
    let g = Geometry::from_two_normals(xi, ni, WI, xo, no, WO);
    assert!((g.n.length() - 1.0).abs() < 1e-6);
    assert!((g.wi.normalize().dot(g.n) - WI.normalize().dot(ni)).abs() < 1e-6);
    assert!((g.wo.normalize().dot(g.n) - WO.normalize().dot(no)).abs() < 1e-6);
    assert!(((g.xo - g.xi).length() - (xo - xi).length()).abs() < 1e-6);
    assert!(g.off_plane().abs() < 1e-6);
    // The raw pair lies off the plane of xi.
    let raw = Geometry {
        xi,
        wi: WI,
        xo,
        wo: WO,
        n: ni,
    };
    assert!((raw.off_plane() - xo.dot(ni)).abs() < 1e-6 && raw.off_plane() < -0.05);
}

#[test]
fn on_a_sphere_the_raw_pair_converges_to_what_the_rule_gives() {
    let p = prepared();
    // xi at the top of a sphere of radius R, xo at arc length 1 from it; the flat reference has
    // the directions at the same angles to their normals and the chord as the distance.
    let mut previous = f32::INFINITY;
    let mut raw_error: Vec<f32> = Vec::new();
    for radius in [3.0f32, 10.0, 100.0, 1000.0] {
        let centre = Vec3::new(0.0, 0.0, -radius);
        let a = 1.0 / radius;
        let xo = centre + radius * Vec3::new(a.sin(), 0.0, a.cos());
        let (ni, no) = (Vec3::Z, (xo - centre).normalize());
        // wo given in xo's own frame: the same local direction as WO has at the top.
        let (s, c) = a.sin_cos();
        let rot = |v: Vec3| Vec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z);
        let wo = rot(WO.normalize());
        let curved = Geometry::from_two_normals(Vec3::ZERO, ni, WI, xo, no, wo);
        let chord = xo.length();
        let flat = Geometry {
            xi: Vec3::ZERO,
            wi: WI,
            xo: Vec3::new(chord, 0.0, 0.0),
            wo: WO,
            n: Vec3::Z,
        };
        let raw = Geometry {
            xi: Vec3::ZERO,
            wi: WI,
            xo,
            wo,
            n: Vec3::Z,
        };
        let (e, e_raw) = (
            rel(total(&p, &curved), total(&p, &flat)),
            rel(total(&p, &raw), total(&p, &flat)),
        );
        println!("R {radius}: mapped {e:.2e}, taken as given {e_raw:.2e} off the flat value");
        assert!(e < 1e-4, "R {radius}: {e}");
        assert!(e_raw < previous, "R {radius}: {e_raw} after {previous}");
        previous = e_raw;
        raw_error.push(e_raw);
    }
    assert!(raw_error[0] > 0.1 && previous < 2e-3, "{raw_error:?}");
}

#[test]
fn edges_stay_finite() {
    let p = prepared();
    let nan = Vec3::splat(f32::NAN);
    for (ni, no, xo) in [
        (Vec3::Z, -Vec3::Z, Vec3::new(0.0, 0.0, -0.1)), // opposite normals, thin sheet
        (Vec3::Z, Vec3::ZERO, Vec3::X),
        (Vec3::ZERO, Vec3::Z, Vec3::X),
        (Vec3::Z, nan, Vec3::X),
        (Vec3::Z, Vec3::X, Vec3::new(0.0, 0.0, 1.0)), // chord along the mean normal
        (Vec3::Z, Vec3::Z, Vec3::ZERO),
        (Vec3::Z, Vec3::Z, nan),
        (Vec3::Z, Vec3::Z, Vec3::splat(1e30)),
    ] {
        let g = Geometry::from_two_normals(Vec3::ZERO, ni, WI, xo, no, WO);
        let v = total(&p, &g);
        assert!(
            v.iter().all(|x| x.is_finite() && *x >= 0.0),
            "{ni} {no} {xo}: {v:?}"
        );
        let _ = g.off_plane();
    }
    assert!(
        Geometry {
            n: Vec3::ZERO,
            ..Geometry::from_two_normals(Vec3::ZERO, Vec3::Z, WI, Vec3::X, Vec3::Z, WO)
        }
        .off_plane()
        .is_nan()
    );
}
