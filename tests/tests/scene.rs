//! Scene files and blobs: the parser's errors for bad lines, unit conversion, the blob's
//! structure (shared tables, own fits), its validation against corruption, and lookups that
//! fail at preparation, never at evaluation.

use baker::bake::{self, DensityGrid};
use baker::coefficients::Fit;
use baker::scene::{self, SceneSpec};
use translucent::scene::{AskedName, SceneError};
use translucent::table::Mapping;
use translucent::{Extrapolation, Geometry, Options, Prepared, Scene, Vec3};

#[test]
fn bad_scene_lines_name_the_line_the_field_and_what_was_expected() {
    let cases = [
        ("a 1/mm 0.5 0 1 extra", "line 1: expected 5 fields"),
        (
            "a 1 0.5 0 1",
            "line 1: sigma_t: expected values followed by /unit",
        ),
        (
            "a 1/inch 0.5 0 1",
            "line 1: sigma_t: expected a unit m, cm, mm or um",
        ),
        (
            "a 1,2/mm 0.5 0 1",
            "line 1: sigma_t: expected one value or three",
        ),
        (
            "a 0/mm 0.5 0 1",
            "line 1: sigma_t: expected finite values > 0, found 0",
        ),
        (
            "a x/mm 0.5 0 1",
            "line 1: sigma_t: expected a number, found \"x\"",
        ),
        (
            "a 1/mm 1.5 0 1",
            "line 1: albedo: expected values in [0, 1], found 1.5",
        ),
        (
            "a 1/mm 0.5 1 1",
            "line 1: g: expected a value in (-1, 1), found 1",
        ),
        (
            "a 1/mm 0.5 0 nan",
            "line 1: eta: expected a finite value > 0",
        ),
        (
            "a 1/mm 0.5 zero 1",
            "line 1: g: expected a number, found \"zero\"",
        ),
        (
            "\n# comment\na 1/mm 0.5 0 1\na 2/mm 0.5 0 1",
            "line 4: name: \"a\" is already defined",
        ),
        (
            "a 1/mm 0.5 0 1\nunits mm",
            "line 2: units: must come before the first material",
        ),
        (
            "units feet\na 1/mm 0.5 0 1",
            "line 1: units: expected m, cm, mm or um",
        ),
        ("# nothing", "the scene lists no material"),
        (
            "a234567890123456789012345678901234 1/mm 0.5 0 1",
            "line 1: name: at most 32 bytes, found 34",
        ),
    ];
    for (text, message) in cases {
        let e = scene::parse_scene(text).expect_err(text);
        assert!(e.contains(message), "{text:?}: {e:?} lacks {message:?}");
    }
}

#[test]
fn sigma_t_is_converted_to_the_scene_unit() {
    let s = scene::parse_scene("units cm  # scene in cm\nm 1,2,4/mm 0.9,0.8,0.7 0.3 1.3 # mat\n")
        .unwrap();
    assert_eq!(s.metres_per_unit, 1e-2);
    let m = &s.materials[0];
    // 1/mm = 10/cm.
    for (got, want) in m.sigma_t.iter().zip([10.0, 20.0, 40.0]) {
        assert!((got / want - 1.0).abs() < 1e-12, "{got} vs {want}");
    }
    assert_eq!(m.albedo, [0.9, 0.8, 0.7]);
    let grey = scene::parse_scene("g 3/m 0.5 0 1").unwrap();
    assert_eq!(grey.metres_per_unit, 1.0);
    assert_eq!(grey.materials[0].sigma_t, [3.0; 3]);
    assert_eq!(grey.materials[0].albedo, [0.5; 3]);
}

/// A cheap single-slice density table at `g` (coarse grid, few intervals).
fn small_table(g: f32) -> Vec<u8> {
    let grid = DensityGrid {
        g: bake::axis(1, Mapping::Linear, g, g, 0.0),
        rho: bake::axis(12, Mapping::Sinh, 0.0, 20.0, 0.5),
        z: bake::axis(16, Mapping::Sinh, -20.0, 20.0, 0.5),
        intervals: 64,
    };
    bake::bake_density(&grid, 1, "test", |_, _, _| {})
        .unwrap()
        .0
}

fn fake_fit(g: f64, albedo: f64, eta: f64, abp: (f64, f64, f64), used: usize) -> Fit {
    Fit {
        material: baker::sim::Material { albedo, g, eta },
        coefficients: abp,
        used,
        energy_share: 0.5,
        error: 0.3,
        noise_floor: 0.2,
    }
}

/// Fabricated coefficients that differ per channel.
fn fake_abp(albedo: f64, g: f64) -> (f64, f64, f64) {
    (0.1 * albedo, 0.02 + 0.01 * g, 0.5)
}

/// Three materials, two sharing g = 0.3, with fabricated fits (no simulation).
fn small_blob() -> (SceneSpec, Vec<u8>) {
    let spec = scene::parse_scene(
        "units mm\n\
         jade 2/mm 0.99 0.3 1.6\n\
         milk 1,2,3/mm 0.9,0.8,0.7 0.3 1.33\n\
         back 1/mm 0.9 -0.7 1.3\n",
    )
    .unwrap();
    let gs = vec![0.3f32, -0.7];
    let tables = vec![small_table(0.3), small_table(-0.7)];
    let key = |g: f64, a: f64, e: f64| {
        [
            (g as f32).to_bits(),
            (a as f32).to_bits(),
            (e as f32).to_bits(),
        ]
    };
    let mut fits = Vec::new();
    for m in &spec.materials {
        for c in 0..3 {
            let k = key(m.g, m.albedo[c], m.eta);
            if fits.iter().any(|(o, _)| *o == k) {
                continue;
            }
            let abp = fake_abp(m.albedo[c], m.g);
            fits.push((k, fake_fit(m.g, m.albedo[c], m.eta, abp, 100)));
        }
    }
    let profiles: Vec<Vec<u8>> = fits
        .iter()
        .map(|(_, f)| scene::profile_slice(&f.material, "test").unwrap())
        .collect();
    let bytes = scene::encode(&spec, &gs, &tables, &fits, &profiles).unwrap();
    (spec, bytes)
}

#[test]
fn a_blob_holds_one_table_per_g_and_each_materials_own_fit() {
    let (spec, bytes) = small_blob();
    let s = Scene::try_from_bytes(&bytes).unwrap();
    // Two density tables and one profile table per distinct channel (1 + 3 + 1).
    assert_eq!((s.len(), s.table_count()), (3, 2 + 5));
    for (i, m) in spec.materials.iter().enumerate() {
        let sm = s.material(i).unwrap();
        assert_eq!(sm.name, m.name);
        assert_eq!(sm.material.sigma_t, m.sigma_t.map(|x| x as f32));
        assert_eq!(sm.material.albedo, m.albedo.map(|x| x as f32));
        assert_eq!(sm.material.g, m.g as f32);
        assert_eq!(sm.metres_per_unit, 1e-3);
        // The table is the material's g, shared by materials with equal g.
        assert_eq!(
            s.density(sm.table as usize).unwrap().g_range(),
            (m.g as f32, m.g as f32)
        );
        // Own fits; g = −0.7 is below the validated range.
        assert_eq!(sm.validated, [m.g >= -0.5; 3]);
        // Each channel has its own fit.
        for c in 0..3 {
            let (a, b, p) = fake_abp(m.albedo[c], m.g);
            let want = Extrapolation::new(a as f32, b as f32, p as f32);
            assert_eq!(sm.extrapolation[c], want);
        }
        assert_eq!(s.find(&m.name), Ok(i));
    }
    assert_eq!(s.material(0).unwrap().table, s.material(1).unwrap().table);
    // Prepared from the scene = Prepared by hand from the same parts.
    let geo = Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(0.3, 0.0, -0.95).normalize(),
        xo: Vec3::new(0.4, 0.2, 0.0),
        wo: Vec3::new(0.1, 0.2, 0.97).normalize(),
        n: Vec3::Z,
    };
    for i in 0..3 {
        let sm = s.material(i).unwrap();
        let profiles = [0, 1, 2].map(|c| {
            let t = s.profile(sm.profiles[c] as usize).unwrap();
            let mut ch = t.prepare(sm.material.g, sm.material.albedo[c], sm.material.eta);
            ch.validated = sm.profiles_validated[c];
            Some((t, ch))
        });
        // Each channel's profile table is its own single node.
        for c in 0..3 {
            let t = s.profile(sm.profiles[c] as usize).unwrap();
            let a = t.table().header().axes;
            assert_eq!((a[0].lo, a[2].lo), (sm.material.g, sm.material.eta));
            assert!(
                t.prepare(sm.material.g, sm.material.albedo[c], sm.material.eta)
                    .validated
            );
        }
        // Inside the default profiles' axes: jade's η = 1.6 and back's g = −0.7 are not.
        assert_eq!(sm.profiles_validated, [i == 1; 3]);
        let by_hand = Prepared::from_parts(
            &sm.material,
            &s.density(sm.table as usize).unwrap(),
            sm.extrapolation,
            sm.validated,
            profiles,
        );
        let p = s.prepare(i).unwrap();
        let e = p.evaluate(&geo, &Options::default());
        assert_eq!(e, by_hand.evaluate(&geo, &Options::default()));
        assert!(e.double.iter().all(|x| *x > 0.0) && e.multiple.iter().all(|x| *x > 0.0));
        assert_eq!(p.validity().coefficients, sm.validated[0]);
        assert_eq!(p.validity().profiles, sm.profiles_validated[0]);
    }
}

#[test]
fn unknown_materials_fail_at_preparation() {
    let (_, bytes) = small_blob();
    let s = Scene::try_from_bytes(&bytes).unwrap();
    let unknown = |name: &str| Some(SceneError::UnknownMaterial(AskedName::new(name)));
    assert_eq!(s.find("marble").err(), unknown("marble"));
    assert_eq!(s.prepare_named("marble").err(), unknown("marble"));
    // The error says which name was asked for.
    let e = s.find("marble").unwrap_err();
    assert_eq!(e.to_string(), "no material named \"marble\" in the scene");
    // A name longer than any in a blob is kept to NAME_LEN bytes, cut at a character boundary
    // (31 ASCII bytes and a two-byte character: the character would end at byte 33).
    let long = format!("{}é and more", "x".repeat(31));
    let Err(SceneError::UnknownMaterial(n)) = s.find(&long) else {
        panic!("{long} found")
    };
    assert_eq!((n.as_str(), n.truncated()), ("x".repeat(31).as_str(), true));
    assert!(
        s.find(&long)
            .unwrap_err()
            .to_string()
            .contains("x…\" in the scene")
    );
    let n = AskedName::new("é");
    assert_eq!((n.as_str(), n.truncated()), ("é", false));
    assert_eq!(s.prepare(3).err(), Some(SceneError::IndexOutOfRange(3)));
    assert_eq!(
        s.material(usize::MAX).err(),
        Some(SceneError::IndexOutOfRange(u32::MAX))
    );
    assert!(s.prepare_named("milk").is_ok());
    // The names a caller can ask for, in blob order, each found at its own index.
    let names: Vec<&str> = s.names().collect();
    assert_eq!(names.len(), s.len());
    for (i, name) in names.iter().enumerate() {
        assert_eq!(s.material(i).unwrap().name, *name);
        assert_eq!(s.find(name), Ok(i));
    }
    assert!(names.contains(&"milk") && !names.contains(&"marble"));
    assert!(s.density(2).is_none() && s.profile(2).is_some());
    assert!(s.density(7).is_none() && s.profile(7).is_none() && s.profile(0).is_none());
}

/// `bytes` with `new` at `at`, checksum resealed.
fn patched(bytes: &[u8], at: usize, new: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + new.len()].copy_from_slice(new);
    translucent::table::seal(&mut b);
    b
}

#[test]
fn every_corruption_is_a_typed_error() {
    let (_, bytes) = small_blob();
    // Every truncation, an extension, and every single-bit flip of the header, directory and
    // records (the tables carry their own checksums, tested with the density tables).
    for n in 0..bytes.len() {
        assert!(
            Scene::try_from_bytes(&bytes[..n]).is_err(),
            "truncated to {n}"
        );
    }
    // The errors say where: a blob cut inside its records names what it needs, one cut inside
    // its last table names the directory entry that runs past the end.
    let tables = 7;
    let records_end = 32 + 8 * tables + 128 * 3;
    assert_eq!(
        Scene::try_from_bytes(&bytes[..100]).unwrap_err(),
        SceneError::TooShort {
            needed: records_end as u32,
            len: 100
        }
    );
    let cut = bytes.len() - 10;
    match Scene::try_from_bytes(&bytes[..cut]).unwrap_err() {
        e @ SceneError::BadDirectory { table, len, .. } => {
            assert_eq!((table, len), (tables as u32 - 1, cut as u32));
            assert!(
                e.to_string().contains(&format!("entry {}", tables - 1)),
                "{e}"
            );
        }
        e => panic!("{e:?}"),
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(Scene::try_from_bytes(&longer).is_err());
    for bit in 0..8 * records_end {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        assert!(Scene::try_from_bytes(&b).is_err(), "bit {bit} flipped");
    }
    // Resealed edits reach the structural checks, each with its own error.
    let rec = |i: usize| 32 + 8 * tables + 128 * i;
    let f = |x: f32| x.to_le_bytes();
    let cases: Vec<(Vec<u8>, SceneError)> = vec![
        (patched(&bytes, 0, b"TRNSCENX"), SceneError::BadMagic),
        (
            patched(&bytes, 8, &3u32.to_le_bytes()),
            SceneError::UnsupportedVersion(3),
        ),
        (
            patched(&bytes, 8, &1u32.to_le_bytes()),
            SceneError::UnsupportedVersion(1),
        ),
        (
            patched(&bytes, 12, &0u32.to_le_bytes()),
            SceneError::BadCounts,
        ),
        (
            patched(&bytes, 16, &13u32.to_le_bytes()),
            SceneError::BadCounts,
        ),
        (
            patched(&bytes, 20, &64u32.to_le_bytes()),
            SceneError::BadCounts,
        ),
        (
            patched(&bytes, 32, &0u32.to_le_bytes()),
            SceneError::BadDirectory {
                table: 0,
                at: 0,
                table_len: u32::from_le_bytes(bytes[36..40].try_into().unwrap()),
                expected_at: records_end as u32,
                len: bytes.len() as u32,
            },
        ),
        (
            patched(&bytes, rec(1), b"jade\0"),
            SceneError::DuplicateName(1),
        ),
        (patched(&bytes, rec(0), &[0]), SceneError::BadName(0)),
        (patched(&bytes, rec(0) + 5, b"x"), SceneError::BadName(0)),
        (patched(&bytes, rec(0), &[0xff]), SceneError::BadName(0)),
        (
            patched(&bytes, rec(0) + 32, &f(-1.0)),
            SceneError::BadMaterial(0),
        ),
        (
            patched(&bytes, rec(1) + 44, &f(1.5)),
            SceneError::BadMaterial(1),
        ),
        (
            patched(&bytes, rec(2) + 56, &f(1.0)),
            SceneError::BadMaterial(2),
        ),
        (
            patched(&bytes, rec(2) + 60, &f(f32::NAN)),
            SceneError::BadMaterial(2),
        ),
        (
            patched(&bytes, rec(0) + 80, &f(f32::INFINITY)),
            SceneError::BadMaterial(0),
        ),
        (
            patched(&bytes, rec(0) + 124, &[1]),
            SceneError::BadMaterial(0),
        ),
        (
            patched(&bytes, rec(0) + 68, &64u32.to_le_bytes()),
            SceneError::BadMaterial(0),
        ),
        (
            patched(&bytes, rec(0) + 64, &7u32.to_le_bytes()),
            SceneError::BadTableIndex(0),
        ),
        // A profile table as the density table.
        (
            patched(&bytes, rec(0) + 64, &2u32.to_le_bytes()),
            SceneError::BadTableIndex(0),
        ),
        // Profile indices: beyond the tables, a density table, another channel's node.
        (
            patched(&bytes, rec(0) + 112, &7u32.to_le_bytes()),
            SceneError::BadProfileIndex(0),
        ),
        (
            patched(&bytes, rec(0) + 116, &0u32.to_le_bytes()),
            SceneError::BadProfileIndex(0),
        ),
        (
            patched(&bytes, rec(1) + 120, &bytes[rec(1) + 112..rec(1) + 116]),
            SceneError::BadProfileIndex(1),
        ),
        (
            patched(&bytes, rec(0) + 64, &1u32.to_le_bytes()),
            SceneError::BadTableIndex(0),
        ),
        (
            patched(&bytes, rec(0) + 56, &f(0.31)),
            SceneError::BadTableIndex(0),
        ),
    ];
    for (b, want) in cases {
        assert_eq!(Scene::try_from_bytes(&b).err(), Some(want));
    }
    let mut bad_sum = bytes.clone();
    bad_sum[24] ^= 1;
    assert_eq!(
        Scene::try_from_bytes(&bad_sum).err(),
        Some(SceneError::ChecksumMismatch)
    );
    // A corrupted table payload (its own checksum) is named by index.
    let last = bytes.len() - 1;
    let b = patched(&bytes, last, &[bytes[last] ^ 0x01]);
    assert!(matches!(
        Scene::try_from_bytes(&b),
        Err(SceneError::Table { index: 6, .. })
    ));
}

#[test]
fn the_callers_unit_is_honoured() {
    // The blob is in millimetres (σt = 2/mm for jade). A caller in metres asks for it in
    // metres: σt becomes 2000/m, so positions in metres give the same reduced geometry and the
    // value per m² is 1e6 times the value per mm².
    let (_, bytes) = small_blob();
    let s = Scene::try_from_bytes(&bytes).unwrap();
    let i = s.find("jade").unwrap();
    assert!((s.material(i).unwrap().metres_per_unit - 1e-3).abs() < 1e-9);
    let mm = s.prepare(i).unwrap();
    let same = s.prepare_in_unit(i, 1e-3).unwrap();
    let metres = s.prepare_in_unit(i, 1.0).unwrap();
    let geo_mm = Geometry {
        xi: Vec3::ZERO,
        wi: Vec3::new(0.5, 0.0, -0.866).normalize(),
        xo: Vec3::new(0.4, 0.1, 0.0),
        wo: Vec3::new(-0.2, 0.3, 0.93).normalize(),
        n: Vec3::Z,
    };
    let geo_m = Geometry {
        xo: geo_mm.xo * 1e-3,
        ..geo_mm
    };
    let opts = Options::default();
    let a = mm.evaluate(&geo_mm, &opts);
    assert_eq!(a, same.evaluate(&geo_mm, &opts));
    let b = metres.evaluate(&geo_m, &opts);
    for c in 0..3 {
        for (x, y) in [(a.double[c], b.double[c]), (a.multiple[c], b.multiple[c])] {
            assert!(x > 0.0);
            assert!(
                (y / (x * 1e6) - 1.0).abs() < 1e-4,
                "{x} per mm² against {y} per m²"
            );
        }
    }
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert_eq!(s.prepare_in_unit(i, bad).err(), Some(SceneError::BadUnit));
    }
    assert_eq!(
        s.prepare_in_unit(99, 1.0).err(),
        Some(SceneError::IndexOutOfRange(99))
    );
}
