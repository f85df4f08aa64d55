//! The C interface from Rust: the same values as the kernel bit for bit, every error code, no
//! crash on null pointers or bad bytes, and prepared materials that outlive their scene.

use std::ptr::{null, null_mut};
use translucent::{
    Geometry, Material, Options, Prepared, Vec3, default_coefficients, default_density,
    default_profiles,
};
use translucent_c::*;

const BLOB: &[u8] = include_bytes!("../../tables/scenes/one.blob");

fn fig1() -> TlMaterial {
    TlMaterial {
        sigma_t: [0.164, 0.26, 1.192],
        albedo: [0.95; 3],
        g: 0.3,
        eta: 1.3,
    }
}

/// [`fig1`] as the kernel's `Material`.
fn kernel_fig1_material() -> Material {
    let m = fig1();
    Material {
        sigma_t: m.sigma_t,
        albedo: m.albedo,
        g: m.g,
        eta: m.eta,
    }
}

/// The kernel's own preparation of [`fig1`].
fn kernel_fig1() -> Prepared<'static> {
    Prepared::new(
        &kernel_fig1_material(),
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
}

fn tl_vec3(v: Vec3) -> TlVec3 {
    TlVec3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn geometry(i: u32) -> (TlGeometry, Geometry) {
    let t = i as f32 * 0.37;
    let v = |x: f32, y: f32, z: f32| (TlVec3 { x, y, z }, Vec3::new(x, y, z));
    let (wi, wi_) = v((0.2 * t).sin(), 0.0, -(0.2 * t).cos());
    let (xo, xo_) = v(t.cos() * 0.3 * t, t.sin() * 0.3 * t, 0.0);
    let (wo, wo_) = v(0.4 * (1.7 * t).cos(), 0.4 * (1.7 * t).sin(), 0.9165);
    let (z, z_) = v(0.0, 0.0, 0.0);
    let (n, n_) = v(0.0, 0.0, 1.0);
    (
        TlGeometry {
            xi: z,
            wi,
            xo,
            wo,
            n,
        },
        Geometry {
            xi: z_,
            wi: wi_,
            xo: xo_,
            wo: wo_,
            n: n_,
        },
    )
}

#[test]
fn evaluation_is_the_kernels_bit_for_bit_singly_and_in_batches() {
    let mut p = null_mut();
    assert_eq!(unsafe { tl_prepare_default(&fig1(), &mut p) }, TlStatus::Ok);
    let k = kernel_fig1();
    let opts = tl_options_default();
    assert_eq!(opts.samples, Options::default().samples);
    let (geos, want): (Vec<_>, Vec<_>) = (0..40).map(geometry).unzip();
    let mut many = vec![TlEvaluation::default(); geos.len()];
    assert_eq!(
        unsafe { tl_evaluate_many(p, geos.as_ptr(), geos.len(), &opts, many.as_mut_ptr()) },
        TlStatus::Ok
    );
    for (i, (g, w)) in geos.iter().zip(&want).enumerate() {
        let mut e = TlEvaluation::default();
        assert_eq!(unsafe { tl_evaluate(p, g, &opts, &mut e) }, TlStatus::Ok);
        let r = k.evaluate(w, &Options::default());
        assert_eq!(
            e.double_scattering.map(f32::to_bits),
            r.double.map(f32::to_bits),
            "{i}"
        );
        assert_eq!(
            e.multiple_scattering.map(f32::to_bits),
            r.multiple.map(f32::to_bits)
        );
        assert_eq!(e, many[i]);
        // The paper's method through tl_options_paper, bit for bit with Options::paper.
        let mut e = TlEvaluation::default();
        assert_eq!(
            unsafe { tl_evaluate(p, g, &tl_options_paper(), &mut e) },
            TlStatus::Ok
        );
        let r = k.evaluate(w, &Options::paper());
        assert_eq!(e.double_scattering, r.double);
        assert_eq!(e.multiple_scattering, r.multiple);
        let mut t = TlEvaluation::default();
        let albedo = [0.5, 0.9, 0.99];
        assert_eq!(
            unsafe { tl_evaluate_with_albedo(p, g, &opts, albedo.as_ptr(), &mut t) },
            TlStatus::Ok
        );
        let r = k.evaluate_with_albedo(w, &Options::default(), albedo);
        assert_eq!(t.double_scattering, r.double);
        assert_eq!(t.multiple_scattering, r.multiple);
        assert_eq!(
            unsafe { tl_evaluate_with_albedo(p, g, &opts, null(), &mut t) },
            TlStatus::NullPointer
        );
    }
    let mut v = TlValidity::default();
    assert_eq!(unsafe { tl_prepared_validity(p, &mut v) }, TlStatus::Ok);
    assert_eq!((v.physical, v.profiles, v.channel_profiles), (1, 1, [1; 3]));
    // The work figure is the kernel's, for the default and the paper's options alike.
    for (o, ko) in [
        (opts, Options::default()),
        (tl_options_paper(), Options::paper()),
    ] {
        let mut n = u32::MAX;
        assert_eq!(
            unsafe { tl_prepared_double_evaluations(p, &o, &mut n) },
            TlStatus::Ok
        );
        assert_eq!(n, k.double_evaluations(&ko));
    }
    let mut n = 0;
    assert!(unsafe { tl_prepared_double_evaluations(p, &opts, &mut n) } == TlStatus::Ok && n > 0);
    for status in [
        unsafe { tl_prepared_double_evaluations(null(), &opts, &mut n) },
        unsafe { tl_prepared_double_evaluations(p, null(), &mut n) },
        unsafe { tl_prepared_double_evaluations(p, &opts, null_mut()) },
    ] {
        assert_eq!(status, TlStatus::NullPointer);
    }
    unsafe { tl_prepared_free(p) };
}

#[test]
fn every_error_code_and_no_crash_on_null_or_bad_bytes() {
    let opts = tl_options_default();
    let (g, _) = geometry(3);
    let mut e = TlEvaluation::default();
    let mut p = null_mut();
    unsafe {
        assert_eq!(
            tl_evaluate(null(), &g, &opts, &mut e),
            TlStatus::NullPointer
        );
        assert_eq!(tl_prepare_default(null(), &mut p), TlStatus::NullPointer);
        assert_eq!(
            tl_prepare_default(&fig1(), null_mut()),
            TlStatus::NullPointer
        );
        let mut bad = fig1();
        bad.albedo[2] = 1.5;
        assert_eq!(tl_prepare_default(&bad, &mut p), TlStatus::BadMaterial);
        assert!(p.is_null(), "nothing written on failure");
        assert_eq!(
            tl_scene_load(null(), 10, &mut null_mut()),
            TlStatus::NullPointer
        );
        assert_eq!(tl_scene_material_count(null()), 0);
        // Every truncation of a valid blob is a typed error.
        for len in (0..BLOB.len()).step_by(97) {
            let mut s = null_mut();
            assert_eq!(
                tl_scene_load(BLOB.as_ptr(), len, &mut s),
                TlStatus::BadScene
            );
            assert!(s.is_null());
        }
        let mut s = null_mut();
        assert_eq!(
            tl_scene_load(BLOB.as_ptr(), BLOB.len(), &mut s),
            TlStatus::Ok
        );
        let mut n = 0;
        let name = tl_scene_material_name(s, 0, &mut n);
        assert_eq!(std::slice::from_raw_parts(name, n), b"fig1");
        assert!(tl_scene_material_name(s, 1, &mut n).is_null());
        assert!(tl_scene_material_name(s, 0, null_mut()).is_null());
        let mut i = 7;
        assert_eq!(tl_scene_find(s, c"fig1".as_ptr(), &mut i), TlStatus::Ok);
        assert_eq!(i, 0);
        assert_eq!(
            tl_scene_find(s, c"nothing".as_ptr(), &mut i),
            TlStatus::UnknownMaterial
        );
        assert_eq!(
            tl_scene_find(s, c"\xff".as_ptr(), &mut i),
            TlStatus::BadName
        );
        assert_eq!(
            tl_scene_prepare(s, 5, 0.0, &mut p),
            TlStatus::IndexOutOfRange
        );
        assert_eq!(tl_scene_prepare(s, 0, f32::NAN, &mut p), TlStatus::BadUnit);
        assert_eq!(tl_scene_prepare(s, 0, 0.001, &mut p), TlStatus::Ok);
        // The prepared material keeps the bytes alive after the scene is freed.
        tl_scene_free(s);
        assert_eq!(tl_evaluate(p, &g, &opts, &mut e), TlStatus::Ok);
        assert!(
            e.multiple_scattering
                .iter()
                .all(|x| x.is_finite() && *x >= 0.0)
        );
        tl_prepared_free(p);
        for k in 0..12 {
            let msg = std::ffi::CStr::from_ptr(tl_status_message(std::mem::transmute::<
                i32,
                TlStatus,
            >(k)));
            assert!(!msg.to_bytes().is_empty());
        }
        let mut n = 0;
        assert!(!tl_default_table_provenance(2, &mut n).is_null() && n > 0);
        assert!(tl_default_table_provenance(9, &mut n).is_null());
        assert_eq!(
            std::ffi::CStr::from_ptr(tl_version()).to_str().unwrap(),
            env!("CARGO_PKG_VERSION")
        );
    }
}

#[test]
fn artist_materials_and_effective_albedo_are_the_kernels() {
    let (surface, mfp) = ([0.48f32, 0.22, 0.12], [1.2f32, 0.6, 0.3]);
    let mut m = TlMaterial::default();
    unsafe {
        assert_eq!(
            tl_material_from_surface_albedo(surface.as_ptr(), mfp.as_ptr(), 0.0, 1.4, &mut m),
            TlStatus::Ok
        );
    }
    let k = Material::from_surface_albedo(surface, mfp, 0.0, 1.4, &default_profiles()).unwrap();
    assert_eq!(
        (m.sigma_t, m.albedo, m.g, m.eta),
        (k.sigma_t, k.albedo, k.g, k.eta)
    );
    let mut p = null_mut();
    let mut rho = [TlReflectance::default(); 3];
    unsafe {
        assert_eq!(tl_prepare_default(&m, &mut p), TlStatus::Ok);
        assert_eq!(
            tl_prepared_effective_albedo(p, rho.as_mut_ptr()),
            TlStatus::Ok
        );
        assert_eq!(
            tl_prepared_effective_albedo(null(), rho.as_mut_ptr()),
            TlStatus::NullPointer
        );
        assert_eq!(
            tl_prepared_effective_albedo(p, null_mut()),
            TlStatus::NullPointer
        );
        tl_prepared_free(p);
    }
    let want = Prepared::new(
        &k,
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    )
    .effective_albedo();
    for (r, w) in rho.iter().zip(want) {
        let w = w.unwrap();
        assert_eq!(
            (
                r.single_scattering,
                r.double_scattering,
                r.multiple_scattering
            ),
            (w.single, w.double, w.multiple)
        );
    }
    let bright = [0.48f32, 1.5, 0.12];
    unsafe {
        assert_eq!(
            tl_material_from_surface_albedo(bright.as_ptr(), mfp.as_ptr(), 0.0, 1.4, &mut m),
            TlStatus::BadSurfaceAlbedo
        );
        assert_eq!(
            tl_material_from_surface_albedo(surface.as_ptr(), mfp.as_ptr(), f32::NAN, 1.4, &mut m),
            TlStatus::BadMaterial
        );
        assert_eq!(
            tl_material_from_surface_albedo(null(), mfp.as_ptr(), 0.0, 1.4, &mut m),
            TlStatus::NullPointer
        );
    }
}

#[test]
fn handles_are_send_and_sync() {
    fn both<T: Send + Sync>() {}
    both::<TlPrepared>();
    both::<TlScene>();
    both::<TlBaked>();
    println!(
        "size_of TlPrepared {} (Prepared {}), TlScene {}",
        std::mem::size_of::<TlPrepared>(),
        std::mem::size_of::<Prepared<'static>>(),
        std::mem::size_of::<TlScene>()
    );
}

#[test]
fn single_scattering_and_curved_pairs_are_the_kernels() {
    let mut p = null_mut();
    assert_eq!(unsafe { tl_prepare_default(&fig1(), &mut p) }, TlStatus::Ok);
    let k = kernel_fig1();
    let t = tl_vec3;
    for i in 1..16 {
        let (tg, g) = geometry(i);
        let mut out = [0.0f32; 3];
        assert_eq!(
            unsafe { tl_single_scattering(p, &tg, out.as_mut_ptr()) },
            TlStatus::Ok
        );
        assert_eq!(
            out.map(f32::to_bits),
            k.single_scattering(&g).map(f32::to_bits)
        );
        let no = Vec3::new(0.1 * i as f32, -0.2, 1.0);
        let mut c = tg;
        assert_eq!(
            unsafe {
                tl_geometry_from_two_normals(tg.xi, tg.n, tg.wi, tg.xo, t(no), tg.wo, &mut c)
            },
            TlStatus::Ok
        );
        let want = Geometry::from_two_normals(g.xi, g.n, g.wi, g.xo, no, g.wo);
        for (a, b) in [
            (c.xi, want.xi),
            (c.wi, want.wi),
            (c.xo, want.xo),
            (c.wo, want.wo),
            (c.n, want.n),
        ] {
            assert_eq!(
                [a.x, a.y, a.z].map(f32::to_bits),
                b.to_array().map(f32::to_bits)
            );
        }
    }
    let (tg, _) = geometry(3);
    let mut out = [0.0f32; 3];
    unsafe {
        assert_eq!(
            tl_single_scattering(null(), &tg, out.as_mut_ptr()),
            TlStatus::NullPointer
        );
        assert_eq!(
            tl_single_scattering(p, null(), out.as_mut_ptr()),
            TlStatus::NullPointer
        );
        assert_eq!(
            tl_single_scattering(p, &tg, null_mut()),
            TlStatus::NullPointer
        );
        assert_eq!(
            tl_geometry_from_two_normals(tg.xi, tg.n, tg.wi, tg.xo, tg.n, tg.wo, null_mut()),
            TlStatus::NullPointer
        );
        tl_prepared_free(p);
    }
}

#[test]
fn the_probe_sampler_is_the_kernels_and_outlives_its_material() {
    let mut p = null_mut();
    assert_eq!(unsafe { tl_prepare_default(&fig1(), &mut p) }, TlStatus::Ok);
    let k = kernel_fig1();
    let want = k.probe_sampler(0.99);
    let mut s = null_mut();
    unsafe {
        assert_eq!(tl_probe_sampler_new(p, 0.99, &mut s), TlStatus::Ok);
        // The sampler owns what it reads: the material may go first.
        tl_prepared_free(p);
    }
    let t = tl_vec3;
    let (xi, n, wi) = (Vec3::ZERO, Vec3::Z, Vec3::new(0.5, 0.0, -0.866));
    for i in 0..32 {
        let u = [
            0.03 * i as f32,
            0.7,
            0.031 * i as f32,
            0.9 - 0.02 * i as f32,
        ];
        let mut out = TlProbe::default();
        assert_eq!(
            unsafe { tl_probe_sample(s, t(xi), t(n), t(wi), u.as_ptr(), &mut out) },
            TlStatus::Ok
        );
        let w = want.probe(xi, n, wi, u).unwrap();
        assert_eq!(
            (out.axis, out.channel, out.r.to_bits()),
            (w.axis as u32, w.channel as u32, w.r.to_bits())
        );
        assert_eq!(out.start, t(w.start));
        assert_eq!(out.end, t(w.end));
        let xo = Vec3::new(0.1 * i as f32, 0.05 * i as f32, 0.0);
        assert_eq!(
            unsafe { tl_probe_pdf(s, t(xi), t(n), t(wi), t(xo), t(n)) }.to_bits(),
            want.pdf(xi, n, wi, xo, n).to_bits()
        );
    }
    let u = [0.5f32; 4];
    let mut out = TlProbe::default();
    unsafe {
        assert_eq!(tl_probe_r_max(s, 1).to_bits(), want.r_max(1).to_bits());
        assert_eq!(tl_probe_r_max(s, 7), 0.0);
        assert_eq!(tl_probe_r_max(null(), 0), 0.0);
        assert_eq!(tl_probe_pdf(null(), t(xi), t(n), t(wi), t(xi), t(n)), 0.0);
        for (sampler, u, o) in [
            (null(), u.as_ptr(), &mut out as *mut TlProbe),
            (s as *const TlProbeSampler, null(), &mut out as *mut TlProbe),
            (s as *const TlProbeSampler, u.as_ptr(), null_mut()),
        ] {
            assert_eq!(
                tl_probe_sample(sampler, t(xi), t(n), t(wi), u, o),
                TlStatus::NullPointer
            );
        }
        tl_probe_sampler_free(s);
        tl_probe_sampler_free(null_mut());
        assert_eq!(
            tl_probe_sampler_new(null(), 0.9, &mut s),
            TlStatus::NullPointer
        );
        assert!(s.is_null());
        let mut q = null_mut();
        assert_eq!(tl_prepare_default(&fig1(), &mut q), TlStatus::Ok);
        assert_eq!(
            tl_probe_sampler_new(q, 0.9, null_mut()),
            TlStatus::NullPointer
        );
        tl_prepared_free(q);
    }
}

/// `tl_baked_evaluate` of `b` gives `kernel`'s values bit for bit at the first `n` geometries.
///
/// # Safety
/// `b` is a live table from `tl_baked_new` or `tl_baked_from_file`.
unsafe fn assert_baked_is_the_kernels(
    b: *const TlBaked,
    kernel: &translucent::baked::Baked<'_>,
    n: u32,
) {
    for i in 0..n {
        let (g, g_) = geometry(i);
        let mut out = [f32::NAN; 3];
        assert_eq!(
            unsafe { tl_baked_evaluate(b, &g, out.as_mut_ptr()) },
            TlStatus::Ok
        );
        let k = kernel.evaluate(&g_);
        assert_eq!(out.map(f32::to_bits), k.map(f32::to_bits), "geometry {i}");
    }
}

/// The baked table through C: the bake of a node is the kernel's, a table is refused or
/// accepted as the kernel's `Baked::new` does, and evaluation is the kernel's bit for bit.
#[test]
fn baked_tables_are_the_kernels() {
    use translucent::baked::{self, Baked, Grid};
    let m = fig1();
    unsafe {
        let mut p = null_mut();
        assert_eq!(tl_prepare_default(&m, &mut p), TlStatus::Ok);
        let mut r_max = 0.0f32;
        assert_eq!(tl_baked_default_r_max(p, &mut r_max), TlStatus::Ok);
        assert_eq!(r_max, baked::default_r_max(&kernel_fig1()));
        assert_eq!(tl_baked_len(), tl_baked_angle_nodes() * tl_baked_node_len());
        // One angle node through C and through the kernel.
        let opts = tl_options_default();
        let mut node = vec![0u16; tl_baked_node_len()];
        let mut filled = 0usize;
        let status = tl_baked_bake(
            p,
            &opts,
            r_max,
            59,
            node.as_mut_ptr(),
            node.len(),
            &mut filled,
        );
        assert_eq!((status, filled), (TlStatus::Ok, 1));
        // The C interface bakes on the default grid.
        let grid = Grid::default();
        assert_eq!(tl_baked_len(), grid.len());
        let mut want = vec![0u16; grid.node_len()];
        baked::bake(
            &kernel_fig1(),
            &Options::default(),
            grid,
            r_max,
            59,
            &mut want,
        );
        assert_eq!(node, want);
        let status = tl_baked_bake(p, &opts, r_max, 0, std::ptr::null_mut(), 4, &mut filled);
        assert_eq!(status, TlStatus::NullPointer);
        // One angle cell's centres, the same way.
        assert_eq!(
            tl_baked_centre_len(),
            tl_baked_angle_cells() * tl_baked_centre_node_len()
        );
        let mut cell = vec![0u16; tl_baked_centre_node_len()];
        let status = tl_baked_bake_centres(
            p,
            &opts,
            r_max,
            200,
            cell.as_mut_ptr(),
            cell.len(),
            &mut filled,
        );
        assert_eq!((status, filled), (TlStatus::Ok, 1));
        let mut want = vec![0u16; grid.centre_node_len()];
        baked::bake_centres(
            &kernel_fig1(),
            &Options::default(),
            grid,
            r_max,
            200,
            &mut want,
        );
        assert_eq!(cell, want);
        // A table: that node in place, the rest a constant.
        let mut values = vec![baked::encode_log(0.5); grid.len()];
        values[59 * grid.node_len()..60 * grid.node_len()].copy_from_slice(&node);
        let mut b = null_mut();
        assert_eq!(
            tl_baked_new(values.as_ptr(), values.len() - 1, r_max, &m, &mut b),
            TlStatus::BadBaked
        );
        assert!(b.is_null());
        let bad = TlMaterial { eta: f32::NAN, ..m };
        assert_eq!(
            tl_baked_new(values.as_ptr(), values.len(), r_max, &bad, &mut b),
            TlStatus::BadBaked
        );
        assert_eq!(
            tl_baked_new(null(), 0, r_max, &m, &mut b),
            TlStatus::NullPointer
        );
        assert_eq!(
            tl_baked_new(values.as_ptr(), values.len(), r_max, &m, &mut b),
            TlStatus::Ok
        );
        let kernel = Baked::new(&values, r_max, m.sigma_t, m.g, m.eta).unwrap();
        assert_baked_is_the_kernels(b, &kernel, 64);
        let (g, _) = geometry(1);
        assert_eq!(tl_baked_evaluate(b, &g, null_mut()), TlStatus::NullPointer);
        assert_eq!(
            tl_baked_evaluate(null(), &g, [0.0f32; 3].as_mut_ptr()),
            TlStatus::NullPointer
        );
        tl_baked_free(b);
        tl_baked_free(null_mut());
        // The fit through C and through the kernel (centres a constant but for that cell).
        let mut centres = vec![baked::encode_log(0.6); grid.centre_len()];
        let at = 200 * grid.centre_node_len();
        centres[at..at + grid.centre_node_len()].copy_from_slice(&cell);
        let mut scratch = vec![0.0f32; tl_baked_fit_scratch_len()];
        let mut fitted = values.clone();
        let status = tl_baked_fit(
            fitted.as_mut_ptr(),
            fitted.len(),
            centres.as_ptr(),
            centres.len(),
            scratch.as_mut_ptr(),
            scratch.len(),
        );
        assert_eq!(status, TlStatus::Ok);
        let mut want = values.clone();
        baked::fit(&mut want, &centres, &mut scratch).unwrap();
        assert_eq!(fitted, want);
        assert_ne!(fitted, values);
        let status = tl_baked_fit(
            fitted.as_mut_ptr(),
            fitted.len(),
            centres.as_ptr(),
            centres.len(),
            scratch.as_mut_ptr(),
            scratch.len() - 1,
        );
        assert_eq!(status, TlStatus::BadBaked);
        let status = tl_baked_fit(
            fitted.as_mut_ptr(),
            fitted.len(),
            null(),
            0,
            scratch.as_mut_ptr(),
            scratch.len(),
        );
        assert_eq!(status, TlStatus::NullPointer);
        // A file of the fitted table through C, read back through C and through the kernel.
        let mut file = vec![0u8; tl_baked_file_len()];
        // The fitted codes (the first `len` of them) into the first `out_len` bytes of `file`.
        let write = |len: usize, file: &mut [u8], out_len: usize| {
            tl_baked_write_file(
                fitted.as_ptr(),
                len,
                r_max,
                &m,
                8,
                file.as_mut_ptr(),
                out_len,
            )
        };
        let n = file.len();
        assert_eq!(write(fitted.len(), &mut file, n), TlStatus::Ok);
        let info = baked::read_file(&file).unwrap();
        assert_eq!((info.r_max, info.samples), (r_max, 8));
        assert_eq!(info.material, kernel_fig1_material());
        let (mut back, mut rm) = (TlMaterial::default(), 0.0f32);
        let mut b = null_mut();
        let status = tl_baked_from_file(file.as_ptr(), file.len(), &mut back, &mut rm, &mut b);
        assert_eq!((status, back, rm), (TlStatus::Ok, m, r_max));
        let kernel = Baked::new(&fitted, r_max, m.sigma_t, m.g, m.eta).unwrap();
        assert_baked_is_the_kernels(b, &kernel, 16);
        tl_baked_free(b);
        // Its refusals: a flipped byte, a short file, nulls; a short buffer to write.
        file[1000] ^= 1;
        let status = tl_baked_from_file(file.as_ptr(), file.len(), null_mut(), null_mut(), &mut b);
        assert_eq!((status, b.is_null()), (TlStatus::BadBakedFile, true));
        let status = tl_baked_from_file(file.as_ptr(), 100, null_mut(), null_mut(), &mut b);
        assert_eq!(status, TlStatus::BadBakedFile);
        let status = tl_baked_from_file(null(), 0, null_mut(), null_mut(), &mut b);
        assert_eq!(status, TlStatus::NullPointer);
        assert_eq!(
            write(fitted.len(), &mut file, n - 1),
            TlStatus::BadBakedFile
        );
        assert_eq!(write(fitted.len() - 1, &mut file, n), TlStatus::BadBaked);
        // A table of the fine grid (baked in Rust) loads from its codes and from its file,
        // which C writes at its own length; the lookup is the kernel's.
        let fine: Vec<u16> = (0..Grid::Fine.len())
            .map(|k| baked::encode_log(0.5 + (k % 101) as f32 / 100.0))
            .collect();
        let mut b = null_mut();
        assert_eq!(
            tl_baked_new(fine.as_ptr(), fine.len(), r_max, &m, &mut b),
            TlStatus::Ok
        );
        tl_baked_free(b);
        let mut file = vec![0u8; Grid::Fine.file_len()];
        let status = tl_baked_write_file(
            fine.as_ptr(),
            fine.len(),
            r_max,
            &m,
            8,
            file.as_mut_ptr(),
            tl_baked_file_len(),
        );
        assert_eq!(status, TlStatus::BadBakedFile);
        let status = tl_baked_write_file(
            fine.as_ptr(),
            fine.len(),
            r_max,
            &m,
            8,
            file.as_mut_ptr(),
            file.len(),
        );
        assert_eq!(status, TlStatus::Ok);
        assert_eq!(baked::read_file(&file).map(|i| i.grid), Ok(Grid::Fine));
        let status = tl_baked_from_file(file.as_ptr(), file.len(), null_mut(), null_mut(), &mut b);
        assert_eq!(status, TlStatus::Ok);
        let kernel = Baked::new(&fine, r_max, m.sigma_t, m.g, m.eta).unwrap();
        assert_baked_is_the_kernels(b, &kernel, 16);
        tl_baked_free(b);
        tl_prepared_free(p);
    }
}
