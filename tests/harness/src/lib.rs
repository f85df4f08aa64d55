//! Bodies of the fuzz targets. `fuzz/` calls them under libFuzzer (nightly); the stable test
//! suite (`tests/tests/fuzz_regressions.rs`) replays every committed corpus and crash input
//! through them, so a crash found once stays fixed.
//!
//! `table`: arbitrary bytes into the table loader. Input byte 0 selects the mode: even values
//! parse the rest as is; odd values build a valid header (dimensions, axes, encodings and scales
//! from the input) over a payload from the input, sealed, so parsing reaches the payload checks
//! and the lookups see arbitrary values. Whatever loads is then looked up at coordinates taken
//! from the input. Nothing may panic; every lookup must be finite, with `d₂ ≥ 0` and `g_P < 1`.
//! The whole input also goes to the baked-table file's validation (`baked::read_file`).

use translucent::table;
use translucent::{DensityTable, default_density, default_profiles};

/// A sealed three-axis, three-channel table of `kind` with a payload of input bytes from
/// `payload_at` on; `None` if the header would not write.
fn sealed_table(
    kind: table::Kind,
    axes: [table::Axis; 3],
    channels: [table::Channel; 3],
    input: &[u8],
    payload_at: usize,
) -> Option<Vec<u8>> {
    let header = table::Header::new(kind, &axes, &channels).ok()?;
    let mut bytes = vec![0u8; header.len_for(0)];
    header.write("", &mut bytes).ok()?;
    let values = (axes[0].count * axes[1].count * axes[2].count * 3) as usize;
    bytes.extend((0..2 * values).map(|i| input.get(payload_at + i).copied().unwrap_or(0)));
    table::seal(&mut bytes);
    Some(bytes)
}

/// Looks `t` up at every 12-byte `(g, ρ, z)` triple of `coords` and checks the result.
fn check(t: &DensityTable<'_>, coords: &[u8]) {
    for c in coords.chunks_exact(12) {
        let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
        let s = t.density(f(0), f(4), f(8));
        assert!(s.d2.is_finite() && s.d2 >= 0.0, "{s:?}");
        assert!(s.lobe.iter().all(|x| x.is_finite()) && s.g_p < 1.0, "{s:?}");
    }
}

/// The table target: see the crate docs.
pub fn table(data: &[u8]) {
    // The baked-table file's validation on arbitrary bytes (refusals; a whole valid file is
    // 2 MB, beyond the fuzzer's inputs, and is tested in the kernel).
    if let Ok(info) = translucent::baked::read_file(data) {
        assert!(info.r_max.is_finite() && info.r_max > 0.0);
    }
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    if mode & 1 == 0 {
        if let Ok(t) = DensityTable::try_from_bytes(rest) {
            check(&t, rest);
        }
        return;
    }
    // A valid header for a small table whose dimensions, axes and payload come from the input,
    // sealed, so parsing reaches the payload checks and the lookups see arbitrary values.
    let b = |i: usize| rest.get(i).copied().unwrap_or(0);
    let f = |i: usize| f32::from_le_bytes([b(i), b(i + 1), b(i + 2), b(i + 3)]);
    let mapping = |m: u8| match m % 4 {
        0 => table::Mapping::Linear,
        1 => table::Mapping::Sinh,
        2 => table::Mapping::Tanh,
        _ => table::Mapping::SinhFromLo,
    };
    let ax = |count: u32, m: u8, lo: f32, hi: f32, param: f32| table::Axis {
        count,
        mapping: mapping(m),
        lo,
        hi,
        param,
    };
    let channels = [0, 1, 2].map(|c| table::Channel {
        encoding: if b(1) >> c & 1 == 1 {
            table::Encoding::ExpRadial
        } else {
            table::Encoding::Linear
        },
        scale: f(2 + 4 * c),
    });
    let (ng, nr, nz) = (
        1 + b(14) as u32 % 3,
        2 + b(15) as u32 % 4,
        2 + b(16) as u32 % 4,
    );
    let axes = [
        ax(ng, b(17), f(18), f(22), 0.0),
        ax(nr, b(26), f(27), f(31), f(35)),
        ax(nz, b(39), f(40), f(44), f(48)),
    ];
    let Some(bytes) = sealed_table(table::Kind::Density, axes, channels, rest, 52) else {
        return;
    };
    if let Ok(t) = DensityTable::try_from_bytes(&bytes) {
        check(&t, rest);
    }
    check(&default_density(), rest);
}

/// The extrapolation target: arbitrary `(a, b, p)` and two `x`, then a coefficient table built
/// from the input like the density one of [`table`], looked up at input coordinates. `f` must
/// be finite and non-negative for finite `x`, zero for `x ≤ 0` and NaN, and increasing.
pub fn extrapolation(data: &[u8]) {
    use translucent::{CoefficientTable, Extrapolation};
    let b = |i: usize| data.get(i).copied().unwrap_or(0);
    let f = |i: usize| f32::from_le_bytes([b(i), b(i + 1), b(i + 2), b(i + 3)]);
    let check = |e: &Extrapolation, x1: f32, x2: f32| {
        for x in [x1, x2] {
            let y = e.eval(x);
            if x.is_finite() || x.is_nan() {
                assert!(y.is_finite() && y >= 0.0, "{e:?} f({x}) = {y}");
            }
            if x.is_nan() || x <= 0.0 {
                assert_eq!(y, 0.0);
            }
        }
        if x1 <= x2 {
            assert!(e.eval(x1) <= e.eval(x2), "{e:?} not increasing: {x1} {x2}");
        }
    };
    let e = Extrapolation::new(f(0), f(4), f(8));
    check(&e, f(12), f(16));
    // A small coefficient table from the input.
    let ax = |count: u32, lo: f32, hi: f32| table::Axis {
        count,
        mapping: table::Mapping::Linear,
        lo,
        hi,
        param: 0.0,
    };
    let channels = [0, 1, 2].map(|c| table::Channel {
        encoding: table::Encoding::Linear,
        scale: f(20 + 4 * c),
    });
    let (ng, ns, ne) = (
        1 + b(32) as u32 % 3,
        1 + b(33) as u32 % 3,
        1 + b(34) as u32 % 3,
    );
    let span = |lo: f32, hi: f32, n: u32| if n == 1 { (lo, lo) } else { (lo, hi) };
    let (g0, g1) = span(f(36), f(40), ng);
    let (s0, s1) = span(f(44), f(48), ns);
    let (e0, e1) = span(f(52), f(56), ne);
    let axes = [ax(ng, g0, g1), ax(ns, s0, s1), ax(ne, e0, e1)];
    let Some(bytes) = sealed_table(table::Kind::Coefficients, axes, channels, data, 60) else {
        return;
    };
    if let Ok(t) = CoefficientTable::try_from_bytes(&bytes) {
        let c = t.lookup(f(0), f(4), f(8));
        check(&c.extrapolation, f(12), f(16));
    }
}

/// The BSSRDF target: a material and a geometry from arbitrary bits, evaluated with the
/// embedded tables at up to 32 samples, with and without the image source, and looked up in a
/// baked table of either grid. Every output must be finite and non-negative, whatever the
/// input.
pub fn bssrdf(data: &[u8]) {
    use translucent::extrapolate::default_coefficients;
    use translucent::{DoubleModel, Geometry, Material, MultipleModel, Options, Prepared, Vec3};
    let b = |i: usize| data.get(i).copied().unwrap_or(0);
    let f = |i: usize| f32::from_le_bytes([b(i), b(i + 1), b(i + 2), b(i + 3)]);
    let v = |i: usize| Vec3::new(f(i), f(i + 4), f(i + 8));
    let m = Material {
        sigma_t: [f(0), f(4), f(8)],
        albedo: [f(12), f(16), f(20)],
        g: f(24),
        eta: f(28),
    };
    let p = Prepared::new(
        &m,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    );
    let geo = Geometry {
        xi: v(32),
        wi: v(44),
        xo: v(56),
        wo: v(68),
        n: v(80),
    };
    let opts = Options {
        samples: u32::from(b(92) % 33),
        multiple: b(93) & 1 == 1,
        multiple_model: if b(93) & 4 == 4 {
            MultipleModel::Paper
        } else {
            MultipleModel::Profile
        },
        image_source: b(93) & 2 == 2,
        exit_tilt: b(93) & 8 == 0,
        double_model: if b(93) & 16 == 16 {
            DoubleModel::Quadrature
        } else {
            DoubleModel::Table
        },
        rotation: (b(93) & 32 == 32).then(|| f(94)),
    };
    let e = p.evaluate(&geo, &opts);
    for x in e.double.iter().chain(&e.multiple) {
        assert!(x.is_finite() && *x >= 0.0, "{m:?} {geo:?} {opts:?}: {e:?}");
    }
    // The baked lookup at the same geometry, over a table of codes spanning all 16 bits on
    // the grid that bit 6 of byte 93 selects (the material's σt, η and an r_max from the
    // input; refused ones must be refused cleanly).
    use translucent::baked::Grid;
    let grid = if b(93) & 64 == 64 {
        Grid::Fine
    } else {
        Grid::Compact
    };
    let k = grid as usize;
    static TABLE: [std::sync::OnceLock<Vec<u16>>; 2] =
        [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    let table = TABLE[k].get_or_init(|| {
        (0..grid.len())
            .map(|i| ((i as u32).wrapping_mul(2_654_435_761) >> 16) as u16)
            .collect()
    });
    if let Ok(baked) = translucent::baked::Baked::new(table, f(96), m.sigma_t, m.g, m.eta) {
        let v = baked.evaluate(&geo);
        assert!(
            v.iter().all(|x| x.is_finite() && *x >= 0.0),
            "{m:?} {geo:?} r_max {}: {v:?}",
            f(96)
        );
        // The batch (four queries' set-up in lanes, then the remainder) gives the same bits.
        let mut out = [[f32::NAN; 3]; 5];
        assert_eq!(baked.evaluate_many(&[geo; 5], &mut out), 5);
        assert!(
            out.iter()
                .all(|o| o.map(f32::to_bits) == v.map(f32::to_bits)),
            "{m:?} {geo:?} r_max {}: {out:?} against {v:?}",
            f(96)
        );
    }
    // The same codes looked up in a file's bytes in place: the same bits as the buffer.
    static FILE: [std::sync::OnceLock<Vec<u8>>; 2] =
        [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    static FROM_FILE: [std::sync::OnceLock<translucent::baked::Baked<'static>>; 2] =
        [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    let info = translucent::baked::FileInfo {
        grid,
        material: translucent::Material {
            sigma_t: [1.0, 2.0, 0.5],
            albedo: [0.9; 3],
            g: 0.5,
            eta: 1.3,
        },
        r_max: 40.0,
        samples: 8,
    };
    let from_file = FROM_FILE[k].get_or_init(|| {
        let file = FILE[k].get_or_init(|| {
            let mut bytes = vec![0u8; grid.file_len()];
            translucent::baked::write_file(table, &info, &mut bytes).expect("a valid file");
            bytes
        });
        translucent::baked::Baked::from_file(file)
            .expect("a valid file")
            .0
    });
    let words =
        translucent::baked::Baked::new(table, 40.0, info.material.sigma_t, info.material.g, 1.3)
            .expect("valid constants");
    let (a, b2) = (from_file.evaluate(&geo), words.evaluate(&geo));
    assert_eq!(a.map(f32::to_bits), b2.map(f32::to_bits), "{geo:?}");
    let mut out = [[f32::NAN; 3]; 5];
    assert_eq!(from_file.evaluate_many(&[geo; 5], &mut out), 5);
    assert!(
        out.iter()
            .all(|o| o.map(f32::to_bits) == a.map(f32::to_bits)),
        "{geo:?}"
    );
}

/// The committed one-material scene blob, the valid starting point of the `scene` target.
static ONE_SCENE: &[u8] = include_bytes!("../../../tables/scenes/one.blob");

/// The scene target: input byte 0 selects the mode. Even: the rest is parsed as a scene blob as
/// is. Odd: the committed one-material blob (`tables/scenes/one.blob`) with up to 16 patches
/// from the input written over its header, directory and record (5 bytes each: offset, then 4
/// bytes), resealed, so parsing reaches every structural check. Whatever loads is prepared —
/// every material, and one by a name from the input — and evaluated at a geometry from the
/// input. Nothing may panic; every result must be finite and non-negative.
pub fn scene(data: &[u8]) {
    use translucent::{Geometry, Options, Scene, Vec3};
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let patched;
    let bytes: &[u8] = if mode & 1 == 0 {
        rest
    } else {
        let mut b = ONE_SCENE.to_vec();
        let editable = translucent::scene::HEADER_LEN + 8 + translucent::scene::RECORD_LEN;
        for p in rest.chunks_exact(5).take(16) {
            let at = p[0] as usize * editable / 256;
            for (k, v) in p[1..].iter().enumerate() {
                if let Some(x) = b.get_mut(at + k) {
                    *x = *v;
                }
            }
        }
        table::seal(&mut b);
        patched = b;
        &patched
    };
    let Ok(scene) = Scene::try_from_bytes(bytes) else {
        return;
    };
    let b = |i: usize| rest.get(i).copied().unwrap_or(0);
    let f = |i: usize| f32::from_le_bytes([b(i), b(i + 1), b(i + 2), b(i + 3)]);
    let v = |i: usize| Vec3::new(f(i), f(i + 4), f(i + 8));
    let geo = Geometry {
        xi: v(80),
        wi: v(92),
        xo: v(104),
        wo: v(116),
        n: Vec3::Z,
    };
    let name = core::str::from_utf8(rest.get(128..136).unwrap_or(&[])).unwrap_or("");
    let _ = scene.prepare_named(name);
    for i in 0..scene.len() {
        let p = scene
            .prepare(i)
            .expect("every material of a valid scene prepares");
        let e = p.evaluate(&geo, &Options::default());
        for x in e.double.iter().chain(&e.multiple) {
            assert!(x.is_finite() && *x >= 0.0, "{geo:?}: {e:?}");
        }
    }
}

/// The primitives target: the first 24 input bytes as six little-endian `f32` (missing bytes
/// are zero) into every optical primitive. Nothing may panic, and no NaN or out-of-range value
/// may come from non-NaN inputs.
pub fn primitives(data: &[u8]) {
    use translucent::{
        Frame, Vec3, fresnel_dielectric, henyey_greenstein, refract, refract_cos,
        sample_henyey_greenstein, sample_henyey_greenstein_direction,
    };
    let byte = |i: usize| data.get(i).copied().unwrap_or(0);
    let data: [u32; 6] = core::array::from_fn(|k| {
        u32::from_le_bytes([
            byte(4 * k),
            byte(4 * k + 1),
            byte(4 * k + 2),
            byte(4 * k + 3),
        ])
    });
    let [a, b, c, d, e, f] = data.map(f32::from_bits);
    let any_nan = |xs: &[f32]| xs.iter().any(|x| x.is_nan());

    let p = henyey_greenstein(a, b);
    if !any_nan(&[a, b]) {
        assert!(p.is_finite() && p > 0.0, "hg({a}, {b}) = {p}");
    }
    let s = sample_henyey_greenstein(a, b);
    if !any_nan(&[a, b]) {
        assert!(s.cos_theta.abs() <= 1.0 && (0.0..=1.0).contains(&s.sin_theta));
    }
    let fr = fresnel_dielectric(a, b);
    if !any_nan(&[a, b]) {
        assert!((0.0..=1.0).contains(&fr), "fresnel({a}, {b}) = {fr}");
    }
    if let Some(t) = refract_cos(a, b) {
        if !any_nan(&[a, b]) {
            assert!((0.0..=1.0).contains(&t));
        }
    }
    let v = Vec3::new(c, d, e);
    let frame = Frame::from_normal(v);
    assert!(frame.t.is_finite() && frame.b.is_finite() && frame.n.is_finite());
    let w = sample_henyey_greenstein_direction(v, a, b, f);
    if !any_nan(&[a, b, f]) {
        assert!(w.is_finite(), "direction {w:?}");
    }
    if let Some(t) = refract(frame.n, Vec3::Z, f) {
        if !f.is_nan() {
            assert!(t.is_finite(), "refract {t:?}");
        }
    }
}
