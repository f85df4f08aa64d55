//! The C interface of `translucent` (header `include/translucent.h`, generated from this file by
//! cbindgen; `.ci/run` checks it is up to date and builds and runs `examples/example.c`).
//!
//! A thin layer: every function converts its arguments, calls the kernel and converts back.
//! Conventions, units and domains are the kernel's (the crate docs of `translucent`): lengths in
//! the caller's scene unit, `σt` per that unit, propagation directions, results in
//! 1/(unit²·sr) per unit incident power.
//!
//! **Errors.** Every function that can fail returns a [`TlStatus`]; on failure nothing is
//! written to its outputs. A null pointer is [`TlStatus::NullPointer`], never a crash; bad blob
//! bytes are [`TlStatus::BadScene`]; a material outside its physical domain is
//! [`TlStatus::BadMaterial`]. [`tl_status_message`] names each code.
//!
//! **Ownership.** [`tl_prepare_default`] and [`tl_scene_prepare`] return a `TlPrepared*` the
//! caller frees with [`tl_prepared_free`]; [`tl_scene_load`] copies the bytes it is given (the
//! caller may free them at once) into a `TlScene*` freed with [`tl_scene_free`]. A prepared
//! material from a scene keeps its own reference to the scene's bytes, so the two may be freed
//! in any order. Strings returned are static and NUL-terminated.
//!
//! **Threads.** `TlPrepared` and `TlScene` are immutable after creation: any number of threads
//! may evaluate or prepare from the same object at once; freeing must not race with use.
//! Evaluation allocates nothing.

use std::ffi::{CStr, c_char};
use std::sync::Arc;
use translucent::owned::{OwnedPrepared, OwnedProbeSampler, SharedScene};
use translucent::{
    DoubleModel, Evaluation, Geometry, Material, MaterialError, MultipleModel, Options, Prepared,
    SceneError, Vec3, default_coefficients, default_density, default_profiles,
};

/// What a call did.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TlStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument was null.
    NullPointer = 1,
    /// A material parameter outside its physical domain (`σt` finite and > 0, `α` in [0, 1],
    /// `g` in (−1, 1), `η` finite and > 0).
    BadMaterial = 2,
    /// The bytes are not a valid scene blob (any structural error, a bad checksum, a bad
    /// table inside).
    BadScene = 3,
    /// No material of that name in the scene.
    UnknownMaterial = 4,
    /// A material index beyond the scene's materials.
    IndexOutOfRange = 5,
    /// A scene unit that is not finite and positive.
    BadUnit = 6,
    /// A name that is not valid UTF-8.
    BadName = 7,
    /// A surface albedo outside what the material can reflect (negative, NaN, or above the
    /// reflectance of a non-absorbing material with its `g` and `η`).
    BadSurfaceAlbedo = 8,
    /// The material has no profile table to sample exit points from.
    NoProfile = 9,
    /// A baked table that cannot be evaluated or fitted: not `tl_baked_len()` values, cell
    /// centres not `tl_baked_centre_len()` values, a fit's scratch shorter than
    /// `tl_baked_fit_scratch_len()`, or `r_max`, `σt` or `η` not finite and positive (for
    /// `tl_baked_write_file` also an albedo outside [0, 1] or a `g` outside [−1, 1]).
    BadBaked = 10,
    /// The bytes are not a baked-table file this kernel reads (`tl_baked_from_file`): not
    /// `tl_baked_file_len()` bytes, another magic or version, another grid or code encoding
    /// (a table baked by another version of the kernel: bake it again), non-zero reserved
    /// bytes, a checksum that does not match, or a material or `r_max` no bake writes.
    BadBakedFile = 11,
}

/// A vector (`x, y, z`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TlVec3 {
    /// x.
    pub x: f32,
    /// y.
    pub y: f32,
    /// z.
    pub z: f32,
}

/// A homogeneous material (the kernel's `Material`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TlMaterial {
    /// Extinction coefficient per channel, 1/scene-unit.
    pub sigma_t: [f32; 3],
    /// Single-scattering albedo per channel, in [0, 1].
    pub albedo: [f32; 3],
    /// Henyey–Greenstein mean cosine, in (−1, 1).
    pub g: f32,
    /// `n_inside / n_outside`.
    pub eta: f32,
}

/// The diffuse reflectance of one channel at normal incidence per order, per unit incident
/// power (the kernel's `albedo::Reflectance`; [`tl_prepared_effective_albedo`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TlReflectance {
    /// Exactly one scattering event.
    pub single_scattering: f32,
    /// Exactly two.
    pub double_scattering: f32,
    /// Three or more.
    pub multiple_scattering: f32,
}

/// A point pair and directions on a locally flat surface (the kernel's `Geometry`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TlGeometry {
    /// Entry point.
    pub xi: TlVec3,
    /// Incident propagation direction (into the surface).
    pub wi: TlVec3,
    /// Exit point.
    pub xo: TlVec3,
    /// Outgoing propagation direction (out of the surface).
    pub wo: TlVec3,
    /// Unit outward normal.
    pub n: TlVec3,
}

/// What to compute (the kernel's `Options`; flags are 0 or not 0). [`tl_options_default`]
/// gives the kernel's defaults, [`tl_options_paper`] the paper's method.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TlOptions {
    /// Samples along the refracted outgoing ray per channel (0 gives zeros; at most 32 are
    /// used by the quadrature model, whose inner rule grows with them: against the exact
    /// double scattering 8 samples are off by 0.3 % in median and 3.4 % at worst, 16 samples by
    /// 0.1 % and 1.1 %, at 2.0× the cost).
    pub samples: u32,
    /// Compute multiple scattering (orders ≥ 3).
    pub multiple: u8,
    /// Use the paper's extrapolation instead of the tabulated profiles.
    pub paper_model: u8,
    /// The internally reflected flights (η ≠ 1).
    pub image_source: u8,
    /// The exit tilt of the profile model.
    pub exit_tilt: u8,
    /// Double scattering by the table-free quadrature model (the kernel's
    /// `DoubleModel::Quadrature`, the default); 0: the paper's density table and one lobe
    /// per point (`DoubleModel::Table`).
    pub double_quadrature: u8,
    /// A Cranley–Patterson rotation of the samples along the ray (the kernel's
    /// `Options::rotation`): a fresh uniform value in `[0, 1)` per call for renderers that
    /// average many evaluations; negative or NaN: none (the fixed nodes, the default).
    pub rotation: f32,
}

/// One evaluation per channel, 1/(scene-unit²·sr) per unit incident power.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TlEvaluation {
    /// Exactly two scattering events.
    pub double_scattering: [f32; 3],
    /// Three or more.
    pub multiple_scattering: [f32; 3],
}

/// Where the material lies relative to the tables (the kernel's `Validity`; flags 0 or 1).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TlValidity {
    /// `g` within the density table.
    pub g_in_table: u8,
    /// Every channel within the coefficient table.
    pub coefficients: u8,
    /// Every channel within the profile table.
    pub profiles: u8,
    /// Every input finite and physical.
    pub physical: u8,
    /// Per channel: within the coefficient table.
    pub channel_coefficients: [u8; 3],
    /// Per channel: within the profile table.
    pub channel_profiles: [u8; 3],
}

/// A prepared material (opaque): owns what it reads.
pub struct TlPrepared {
    /// The kernel's owned holder: the embedded tables, or a share of a scene's bytes.
    prepared: OwnedPrepared,
}

/// An exit-point sampler of the probe-ray workflow (opaque; the kernel's
/// `sampling::ProbeSampler`): owns what it reads, independent of the `TlPrepared` it came from.
pub struct TlProbeSampler {
    sampler: OwnedProbeSampler,
}

/// A probe segment to intersect with the surface (the kernel's `sampling::Probe`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TlProbe {
    /// Start of the segment.
    pub start: TlVec3,
    /// End of the segment.
    pub end: TlVec3,
    /// The frame axis it is parallel to: 0 and 1 the tangents, 2 the normal.
    pub axis: u32,
    /// The channel whose distribution chose it.
    pub channel: u32,
    /// Its distance from the axis through the entry point, scene units.
    pub r: f32,
}

/// A baked material (opaque; the kernel's `baked::Baked`): owns a copy of its values.
pub struct TlBaked {
    baked: translucent::owned::OwnedBaked,
}

/// A scene blob loaded from bytes (opaque): owns a copy of them.
pub struct TlScene {
    scene: SharedScene,
}

fn to_vec3(v: TlVec3) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

fn from_vec3(v: Vec3) -> TlVec3 {
    TlVec3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn to_geometry(g: &TlGeometry) -> Geometry {
    Geometry {
        xi: to_vec3(g.xi),
        wi: to_vec3(g.wi),
        xo: to_vec3(g.xo),
        wo: to_vec3(g.wo),
        n: to_vec3(g.n),
    }
}

fn to_options(o: &TlOptions) -> Options {
    Options {
        samples: o.samples,
        multiple: o.multiple != 0,
        multiple_model: if o.paper_model != 0 {
            MultipleModel::Paper
        } else {
            MultipleModel::Profile
        },
        image_source: o.image_source != 0,
        exit_tilt: o.exit_tilt != 0,
        double_model: if o.double_quadrature != 0 {
            DoubleModel::Quadrature
        } else {
            DoubleModel::Table
        },
        rotation: (o.rotation >= 0.0).then_some(o.rotation),
    }
}

fn to_evaluation(e: Evaluation) -> TlEvaluation {
    TlEvaluation {
        double_scattering: e.double,
        multiple_scattering: e.multiple,
    }
}

fn to_material(m: &TlMaterial) -> Material {
    Material {
        sigma_t: m.sigma_t,
        albedo: m.albedo,
        g: m.g,
        eta: m.eta,
    }
}

/// The C material of a kernel `Material`.
fn from_material(m: &Material) -> TlMaterial {
    TlMaterial {
        sigma_t: m.sigma_t,
        albedo: m.albedo,
        g: m.g,
        eta: m.eta,
    }
}

fn scene_status(e: SceneError) -> TlStatus {
    match e {
        SceneError::UnknownMaterial(_) => TlStatus::UnknownMaterial,
        SceneError::IndexOutOfRange(_) => TlStatus::IndexOutOfRange,
        SceneError::BadUnit => TlStatus::BadUnit,
        _ => TlStatus::BadScene,
    }
}

fn boxed(prepared: OwnedPrepared) -> *mut TlPrepared {
    Box::into_raw(Box::new(TlPrepared { prepared }))
}

/// The library's version, e.g. `"0.1.0"` (static, NUL-terminated).
#[unsafe(no_mangle)]
pub extern "C" fn tl_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// A short English description of `status` (static, NUL-terminated).
#[unsafe(no_mangle)]
pub extern "C" fn tl_status_message(status: TlStatus) -> *const c_char {
    let s: &'static str = match status {
        TlStatus::Ok => "ok\0",
        TlStatus::NullPointer => "a required pointer argument is null\0",
        TlStatus::BadMaterial => {
            "a material parameter is outside its physical domain (sigma_t > 0, albedo in [0, 1], g in (-1, 1), eta > 0)\0"
        }
        TlStatus::BadScene => "the bytes are not a valid scene blob\0",
        TlStatus::UnknownMaterial => "no material of that name in the scene\0",
        TlStatus::IndexOutOfRange => "material index beyond the scene's materials\0",
        TlStatus::BadUnit => "the scene unit must be finite and positive\0",
        TlStatus::BadName => "the name is not valid UTF-8\0",
        TlStatus::BadSurfaceAlbedo => {
            "the surface albedo is outside what the material can reflect (0 to the reflectance at albedo 1)\0"
        }
        TlStatus::NoProfile => "the material has no profile table to sample exit points from\0",
        TlStatus::BadBaked => {
            "the baked table is incomplete or holds a bad value, or r_max, sigma_t or eta is not finite and positive\0"
        }
        TlStatus::BadBakedFile => {
            "the bytes are not a baked-table file this kernel reads (length, magic, version, grid of another kernel version, checksum or values)\0"
        }
    };
    s.as_ptr().cast()
}

/// The provenance text of an embedded default table (`which`: 0 density, 1 coefficients,
/// 2 profiles): the command that baked it. Returns a static pointer and writes its length in
/// bytes to `len` (the text is UTF-8 and *not* NUL-terminated); null for another `which` or a
/// null `len`.
///
/// # Safety
/// `len` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_default_table_provenance(which: u32, len: *mut usize) -> *const u8 {
    let text = match which {
        0 => default_density().table().provenance(),
        1 => default_coefficients().table().provenance(),
        2 => default_profiles().table().provenance(),
        _ => return std::ptr::null(),
    };
    // SAFETY: the caller guarantees `len` is null or valid for a write; `as_mut` checks null.
    match unsafe { len.as_mut() } {
        Some(l) => {
            *l = text.len();
            text.as_ptr()
        }
        None => std::ptr::null(),
    }
}

fn options_to_c(o: Options) -> TlOptions {
    TlOptions {
        samples: o.samples,
        multiple: u8::from(o.multiple),
        paper_model: u8::from(o.multiple_model == MultipleModel::Paper),
        image_source: u8::from(o.image_source),
        exit_tilt: u8::from(o.exit_tilt),
        double_quadrature: u8::from(o.double_model == DoubleModel::Quadrature),
        rotation: o.rotation.unwrap_or(-1.0),
    }
}

/// The kernel's default options (8 samples, double scattering by the quadrature model with the
/// internally reflected flights, multiple scattering by the tabulated profiles with the exit
/// tilt).
#[unsafe(no_mangle)]
pub extern "C" fn tl_options_default() -> TlOptions {
    options_to_c(Options::default())
}

/// The paper's method, for comparison (the kernel's `Options::paper`: 8 samples, the density
/// table and one lobe per point without internally reflected flights, the extrapolation for
/// multiple scattering).
#[unsafe(no_mangle)]
pub extern "C" fn tl_options_paper() -> TlOptions {
    options_to_c(Options::paper())
}

/// Prepares `material` with the embedded default tables, refusing parameters outside their
/// physical domain ([`TlStatus::BadMaterial`]); on success writes a new `TlPrepared*` to
/// `out`, to be freed with [`tl_prepared_free`].
///
/// # Safety
/// `material` is null or points to a `TlMaterial`; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_prepare_default(
    material: *const TlMaterial,
    out: *mut *mut TlPrepared,
) -> TlStatus {
    // SAFETY: the caller guarantees each pointer is null or valid; `as_ref`/`as_mut` check null.
    let (Some(m), Some(out)) = (unsafe { material.as_ref() }, unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    match Prepared::try_new(
        &to_material(m),
        &default_density(),
        &default_coefficients(),
        &default_profiles(),
    ) {
        Ok(p) => {
            *out = boxed(OwnedPrepared::from(p));
            TlStatus::Ok
        }
        Err(_) => TlStatus::BadMaterial,
    }
}

/// The material whose diffuse reflectance at normal incidence is `surface_albedo` (3 floats,
/// all orders, the surface's specular reflection excluded) with mean free paths
/// `mean_free_path` (3 floats, `1/σt` in scene units), `g` and `eta`: the kernel's
/// `Material::from_surface_albedo` on the embedded default tables. Writes it to `out`;
/// [`TlStatus::BadMaterial`] for a mean free path, `g` or `η` outside their domains,
/// [`TlStatus::BadSurfaceAlbedo`] for an unreachable surface albedo. A few milliseconds.
///
/// # Safety
/// `surface_albedo` and `mean_free_path` are null or point to 3 floats; `out` is null or valid
/// for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_material_from_surface_albedo(
    surface_albedo: *const f32,
    mean_free_path: *const f32,
    g: f32,
    eta: f32,
    out: *mut TlMaterial,
) -> TlStatus {
    // SAFETY: the caller guarantees each pointer is null or valid for its length; null is
    // checked by `as_ref`/`as_mut` (the arrays are read as `[f32; 3]`).
    let (Some(s), Some(l), Some(out)) = (unsafe {
        (
            surface_albedo.cast::<[f32; 3]>().as_ref(),
            mean_free_path.cast::<[f32; 3]>().as_ref(),
            out.as_mut(),
        )
    }) else {
        return TlStatus::NullPointer;
    };
    match Material::from_surface_albedo(*s, *l, g, eta, &default_profiles()) {
        Ok(m) => {
            *out = from_material(&m);
            TlStatus::Ok
        }
        Err(MaterialError::SurfaceAlbedo { .. }) => TlStatus::BadSurfaceAlbedo,
        Err(_) => TlStatus::BadMaterial,
    }
}

/// Writes the effective albedo of `prepared` (each channel's diffuse reflectance at normal
/// incidence per order: the kernel's `Prepared::effective_albedo`) to `out` (3 entries).
/// Every material this library prepares has a profile table per channel. A few hundred
/// microseconds.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `out` is null or valid for 3 writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_prepared_effective_albedo(
    prepared: *const TlPrepared,
    out: *mut TlReflectance,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(p), Some(out)) =
        (unsafe { (prepared.as_ref(), out.cast::<[TlReflectance; 3]>().as_mut()) })
    else {
        return TlStatus::NullPointer;
    };
    *out = p.prepared.get().effective_albedo().map(|r| {
        let r = r.unwrap_or_default();
        TlReflectance {
            single_scattering: r.single,
            double_scattering: r.double,
            multiple_scattering: r.multiple,
        }
    });
    TlStatus::Ok
}

/// Frees a prepared material (null is ignored).
///
/// # Safety
/// `prepared` is null or a pointer returned by this library and not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_prepared_free(prepared: *mut TlPrepared) {
    if !prepared.is_null() {
        // SAFETY: the caller guarantees it came from `Box::into_raw` here and is freed once.
        drop(unsafe { Box::from_raw(prepared) });
    }
}

/// Writes the validity flags of `prepared` to `out`.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_prepared_validity(
    prepared: *const TlPrepared,
    out: *mut TlValidity,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(p), Some(out)) = (unsafe { prepared.as_ref() }, unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    let v = p.prepared.validity();
    *out = TlValidity {
        g_in_table: u8::from(v.g_in_table),
        coefficients: u8::from(v.coefficients),
        profiles: u8::from(v.profiles),
        physical: u8::from(v.physical),
        channel_coefficients: v.channel_coefficients.map(u8::from),
        channel_profiles: v.channel_profiles.map(u8::from),
    };
    TlStatus::Ok
}

/// The work of one [`tl_evaluate`]'s double scattering with the default quadrature model, for
/// `options`: its four-lane integrand evaluations over the three channels (the kernel's
/// `Prepared::double_evaluations`: fixed by the options and the material, the same for every
/// geometry, an upper bound), written to `out`; 0 for the table model and for `samples = 0`.
/// What the evaluation's cost scales with, for budgeting.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `options` is null or points to a `TlOptions`;
/// `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_prepared_double_evaluations(
    prepared: *const TlPrepared,
    options: *const TlOptions,
    out: *mut u32,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(p), Some(o), Some(out)) =
        (unsafe { (prepared.as_ref(), options.as_ref(), out.as_mut()) })
    else {
        return TlStatus::NullPointer;
    };
    *out = p.prepared.get().double_evaluations(&to_options(o));
    TlStatus::Ok
}

/// The grid the C interface bakes on: the kernel's default, `baked::Grid::Compact` (a table
/// of the fine grid, baked in Rust, loads through [`tl_baked_new`] and [`tl_baked_from_file`],
/// which take the grid from the length or the file).
const C_GRID: translucent::baked::Grid = translucent::baked::Grid::Compact;

/// The number of codes (`uint16_t`, the values' base-2 logarithms in fixed point) of a baked
/// table of the default grid (the kernel's `baked::Grid::Compact.len()`).
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_len() -> usize {
    C_GRID.len()
}

/// The values of one angle node of a baked table (`baked::Grid::node_len`): what
/// [`tl_baked_bake`] fills per node.
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_node_len() -> usize {
    C_GRID.node_len()
}

/// The angle nodes of a baked table (`baked::Grid::angle_nodes`): `tl_baked_len()` is this
/// times `tl_baked_node_len()`.
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_angle_nodes() -> usize {
    C_GRID.angle_nodes()
}

/// The kernel's `baked::default_r_max` for `prepared` (mean free paths of its densest channel,
/// the largest `σt`), written to `out`.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_default_r_max(
    prepared: *const TlPrepared,
    out: *mut f32,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(p), Some(out)) = (unsafe { prepared.as_ref() }, unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    *out = translucent::baked::default_r_max(&p.prepared.get());
    TlStatus::Ok
}

/// Bakes angle nodes `first, first + 1, …` of `prepared` with `options` into `values` (`len`
/// of them: as many whole nodes of `tl_baked_node_len()` values as fit, up to the last of
/// `tl_baked_angle_nodes()`), writing how many nodes it filled to `filled` (the kernel's
/// `baked::bake`; 0 for an `r_max` that is not finite and positive). A whole table is
/// `first = 0` into `tl_baked_len()` values; threads may bake disjoint ranges into their own
/// parts of one buffer. Seconds per whole table on one core. Allocates nothing. A table to look
/// up is these codes fitted to the cells' centres ([`tl_baked_bake_centres`], [`tl_baked_fit`]).
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `options` is null or points to a `TlOptions`;
/// `values` is null or valid for `len` writes; `filled` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_bake(
    prepared: *const TlPrepared,
    options: *const TlOptions,
    r_max: f32,
    first: usize,
    values: *mut u16,
    len: usize,
    filled: *mut usize,
) -> TlStatus {
    // SAFETY: as documented.
    unsafe {
        bake_with(
            translucent::baked::bake,
            prepared,
            options,
            r_max,
            first,
            values,
            len,
            filled,
        )
    }
}

/// A kernel function that bakes whole pieces of a grid from `first` into `out`
/// (`baked::bake`, `baked::bake_centres`).
type BakeFn = fn(
    &translucent::Prepared<'_>,
    &translucent::Options,
    translucent::baked::Grid,
    f32,
    usize,
    &mut [u16],
) -> usize;

/// [`tl_baked_bake`] and [`tl_baked_bake_centres`] with the kernel's `bake`.
///
/// # Safety
/// As [`tl_baked_bake`].
#[allow(clippy::too_many_arguments)]
unsafe fn bake_with(
    bake: BakeFn,
    prepared: *const TlPrepared,
    options: *const TlOptions,
    r_max: f32,
    first: usize,
    values: *mut u16,
    len: usize,
    filled: *mut usize,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(p), Some(o), Some(filled)) =
        (unsafe { (prepared.as_ref(), options.as_ref(), filled.as_mut()) })
    else {
        return TlStatus::NullPointer;
    };
    if values.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: the caller guarantees `values` is valid for `len` writes.
    let out = unsafe { std::slice::from_raw_parts_mut(values, len) };
    *filled = bake(&p.prepared.get(), &to_options(o), C_GRID, r_max, first, out);
    TlStatus::Ok
}

/// The number of codes of a baked table's cell centres (`baked::Grid::centre_len`): what
/// [`tl_baked_bake_centres`] fills for the whole table and [`tl_baked_fit`] reads.
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_centre_len() -> usize {
    C_GRID.centre_len()
}

/// The codes of one angle cell's centres (`baked::Grid::centre_node_len`).
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_centre_node_len() -> usize {
    C_GRID.centre_node_len()
}

/// The angle cells of a baked table (`baked::Grid::angle_cells`): `tl_baked_centre_len()` is
/// this times `tl_baked_centre_node_len()`.
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_angle_cells() -> usize {
    C_GRID.angle_cells()
}

/// The `float`s of scratch [`tl_baked_fit`] needs (`baked::Grid::fit_scratch_len`, about
/// 19 MB).
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_fit_scratch_len() -> usize {
    C_GRID.fit_scratch_len()
}

/// Bakes the cell centres of angle cells `first, first + 1, …` of `prepared` with `options`
/// into `values` (`len` of them: as many whole angle cells of `tl_baked_centre_node_len()`
/// codes as fit), writing how many it filled to `filled` (the kernel's `baked::bake_centres`),
/// as [`tl_baked_bake`] does the nodes. Allocates nothing.
///
/// # Safety
/// As [`tl_baked_bake`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_bake_centres(
    prepared: *const TlPrepared,
    options: *const TlOptions,
    r_max: f32,
    first: usize,
    values: *mut u16,
    len: usize,
    filled: *mut usize,
) -> TlStatus {
    // SAFETY: as documented.
    unsafe {
        bake_with(
            translucent::baked::bake_centres,
            prepared,
            options,
            r_max,
            first,
            values,
            len,
            filled,
        )
    }
}

/// Fits a whole baked table (`len` = `tl_baked_len()` codes from [`tl_baked_bake`], rewritten
/// in place) to its nodes and its cell centres (`centres_len` = `tl_baked_centre_len()` codes
/// from [`tl_baked_bake_centres`]), with `scratch` of at least `tl_baked_fit_scratch_len()`
/// floats (the kernel's `baked::fit`; about a second on one core). `TL_STATUS_BAD_BAKED` for
/// other lengths. Allocates nothing.
///
/// # Safety
/// `values` is null or valid for `len` reads and writes, `centres` null or valid for
/// `centres_len` reads, `scratch` null or valid for `scratch_len` writes; none overlap.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_fit(
    values: *mut u16,
    len: usize,
    centres: *const u16,
    centres_len: usize,
    scratch: *mut f32,
    scratch_len: usize,
) -> TlStatus {
    if values.is_null() || centres.is_null() || scratch.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: the caller guarantees the three are valid for their lengths and do not overlap.
    let (v, c, s) = unsafe {
        (
            std::slice::from_raw_parts_mut(values, len),
            std::slice::from_raw_parts(centres, centres_len),
            std::slice::from_raw_parts_mut(scratch, scratch_len),
        )
    };
    match translucent::baked::fit(v, c, s) {
        Ok(()) => TlStatus::Ok,
        Err(_) => TlStatus::BadBaked,
    }
}

/// A baked material from `len` values (a complete bake fitted by [`tl_baked_fit`],
/// `tl_baked_len()` of them, or a table of the kernel's fine grid, copied), the bake's `r_max` and the `σt` per channel (per scene
/// unit), `g` and `η` it is evaluated with, taken from `material` (its albedo is the bake's
/// and is not read; its `g` and `η` the bake's; its `σt` the bake's, or those times one
/// factor: the table holds their ratios). Writes a new `TlBaked*` to `out` (free it with
/// [`tl_baked_free`]), or a null pointer and `TL_STATUS_BAD_BAKED` when the kernel's
/// `Baked::new` refuses it.
///
/// # Safety
/// `values` is null or valid for `len` reads; `material` is null or points to a `TlMaterial`;
/// `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_new(
    values: *const u16,
    len: usize,
    r_max: f32,
    material: *const TlMaterial,
    out: *mut *mut TlBaked,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(m), Some(out)) = (unsafe { material.as_ref() }, unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    *out = std::ptr::null_mut();
    if values.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: the caller guarantees `values` is valid for `len` reads.
    let v = unsafe { std::slice::from_raw_parts(values, len) };
    match translucent::owned::OwnedBaked::new(v.to_vec(), r_max, m.sigma_t, m.g, m.eta) {
        Ok(baked) => {
            *out = Box::into_raw(Box::new(TlBaked { baked }));
            TlStatus::Ok
        }
        Err(_) => TlStatus::BadBaked,
    }
}

/// The bytes of a baked-table file of the default grid (the kernel's
/// `baked::Grid::Compact.file_len()`): what [`tl_baked_write_file`] writes for a table of
/// `tl_baked_len()` codes.
#[unsafe(no_mangle)]
pub extern "C" fn tl_baked_file_len() -> usize {
    C_GRID.file_len()
}

/// Writes a baked table (`len` codes, `tl_baked_len()` of them, fitted; or a whole table of
/// the kernel's fine grid, its file then `baked::Grid::Fine.file_len()` bytes), the bake's
/// `r_max`, the `material` it was baked from (all its fields are recorded) and the bake's
/// `samples` as one file into `out` (`out_len` bytes; the kernel's `baked::write_file`, layout
/// in its docs). `TL_STATUS_BAD_BAKED` for values of another length or a material or `r_max`
/// that a file cannot hold, `TL_STATUS_BAD_BAKED_FILE` for an `out_len` that is not the file's
/// length (`tl_baked_file_len()` for the default grid). Allocates nothing.
///
/// # Safety
/// `values` is null or valid for `len` reads; `material` is null or points to a `TlMaterial`;
/// `out` is null or valid for `out_len` writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_write_file(
    values: *const u16,
    len: usize,
    r_max: f32,
    material: *const TlMaterial,
    samples: u32,
    out: *mut u8,
    out_len: usize,
) -> TlStatus {
    // SAFETY: as documented; `as_ref` checks null.
    let Some(m) = (unsafe { material.as_ref() }) else {
        return TlStatus::NullPointer;
    };
    if values.is_null() || out.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: the caller guarantees `values` for `len` reads and `out` for `out_len` writes.
    let (v, o) = unsafe {
        (
            std::slice::from_raw_parts(values, len),
            std::slice::from_raw_parts_mut(out, out_len),
        )
    };
    let Some(grid) = translucent::baked::Grid::of_len(len) else {
        return TlStatus::BadBaked;
    };
    let info = translucent::baked::FileInfo {
        grid,
        material: to_material(m),
        r_max,
        samples,
    };
    match translucent::baked::write_file(v, &info, o) {
        Ok(()) => TlStatus::Ok,
        Err(translucent::baked::BakedError::FileLength { .. }) => TlStatus::BadBakedFile,
        Err(_) => TlStatus::BadBaked,
    }
}

/// A baked material from a baked-table file of `len` bytes (validated completely by the
/// kernel's `baked::read_codes`; its codes copied), evaluated with the `σt` and `η` the file
/// records. Writes a new `TlBaked*` to `out` (free it with [`tl_baked_free`]) and, where
/// `material` and `r_max` are not null, the material and `r_max` the file records; on
/// failure a null pointer and `TL_STATUS_BAD_BAKED_FILE`. Bytes need no alignment.
///
/// # Safety
/// `bytes` is null or valid for `len` reads; `material` and `r_max` are null or valid for one
/// write each; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_from_file(
    bytes: *const u8,
    len: usize,
    material: *mut TlMaterial,
    r_max: *mut f32,
    out: *mut *mut TlBaked,
) -> TlStatus {
    // SAFETY: as documented; `as_mut` checks null.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    *out = std::ptr::null_mut();
    if bytes.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: the caller guarantees `bytes` is valid for `len` reads.
    let b = unsafe { std::slice::from_raw_parts(bytes, len) };
    let Ok((baked, info)) = translucent::owned::OwnedBaked::from_file(b) else {
        return TlStatus::BadBakedFile;
    };
    // SAFETY: as documented; `as_mut` checks null.
    if let Some(m) = unsafe { material.as_mut() } {
        *m = from_material(&info.material);
    }
    // SAFETY: as documented; `as_mut` checks null.
    if let Some(r) = unsafe { r_max.as_mut() } {
        *r = info.r_max;
    }
    *out = Box::into_raw(Box::new(TlBaked { baked }));
    TlStatus::Ok
}

/// Frees a `TlBaked*` from [`tl_baked_new`]; null is ignored.
///
/// # Safety
/// `baked` is null or a `TlBaked*` not freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_free(baked: *mut TlBaked) {
    if !baked.is_null() {
        // SAFETY: the caller guarantees it came from `Box::into_raw` here and is freed once.
        drop(unsafe { Box::from_raw(baked) });
    }
}

/// Orders ≥ 2 of `baked` at one geometry (three floats into `out`, 1/(unit²·sr) per unit
/// incident power; the kernel's `Baked::evaluate`: finite and non-negative for every input).
/// Allocates nothing.
///
/// # Safety
/// `baked` is null or a live `TlBaked*`; `geometry` is null or points to a `TlGeometry`;
/// `out` is null or valid for three float writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_baked_evaluate(
    baked: *const TlBaked,
    geometry: *const TlGeometry,
    out: *mut f32,
) -> TlStatus {
    // SAFETY: as documented; `as_ref` checks null.
    let (Some(b), Some(g)) = (unsafe { baked.as_ref() }, unsafe { geometry.as_ref() }) else {
        return TlStatus::NullPointer;
    };
    if out.is_null() {
        return TlStatus::NullPointer;
    }
    let v = b.baked.evaluate(&to_geometry(g));
    // SAFETY: the caller guarantees `out` is valid for three writes.
    unsafe { std::ptr::copy_nonoverlapping(v.as_ptr(), out, 3) };
    TlStatus::Ok
}

/// The pointer checks of the single-query evaluations, then `eval` of the checked values into
/// `out`.
///
/// # Safety
/// As [`tl_evaluate`].
unsafe fn evaluate_checked(
    prepared: *const TlPrepared,
    geometry: *const TlGeometry,
    options: *const TlOptions,
    out: *mut TlEvaluation,
    eval: impl FnOnce(&Prepared<'_>, &Geometry, &Options) -> Evaluation,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(p), Some(g), Some(o), Some(out)) = (unsafe {
        (
            prepared.as_ref(),
            geometry.as_ref(),
            options.as_ref(),
            out.as_mut(),
        )
    }) else {
        return TlStatus::NullPointer;
    };
    *out = to_evaluation(eval(&p.prepared.get(), &to_geometry(g), &to_options(o)));
    TlStatus::Ok
}

/// Evaluates `prepared` at one geometry (the kernel's `Prepared::evaluate`: finite,
/// non-negative results for every input). Allocates nothing.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `geometry` and `options` are null or point to
/// their types; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_evaluate(
    prepared: *const TlPrepared,
    geometry: *const TlGeometry,
    options: *const TlOptions,
    out: *mut TlEvaluation,
) -> TlStatus {
    // SAFETY: the caller's guarantees are `evaluate_checked`'s.
    unsafe { evaluate_checked(prepared, geometry, options, out, |p, g, o| p.evaluate(g, o)) }
}

/// [`tl_evaluate`] with this query's albedo (`albedo`: three floats, e.g. from a texture)
/// instead of the material's, without preparing it again (the kernel's
/// `Prepared::evaluate_with_albedo`). Allocates nothing.
///
/// # Safety
/// As [`tl_evaluate`]; `albedo` is null or points to three readable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_evaluate_with_albedo(
    prepared: *const TlPrepared,
    geometry: *const TlGeometry,
    options: *const TlOptions,
    albedo: *const f32,
    out: *mut TlEvaluation,
) -> TlStatus {
    if albedo.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: non-null and, by the caller's guarantee, three readable floats.
    let a: [f32; 3] = unsafe { [*albedo, *albedo.add(1), *albedo.add(2)] };
    // SAFETY: the caller's guarantees are `evaluate_checked`'s.
    unsafe {
        evaluate_checked(prepared, geometry, options, out, |p, g, o| {
            p.evaluate_with_albedo(g, o, a)
        })
    }
}

/// Single scattering at the geometry's exit point as a BRDF per channel, 1/sr (the kernel's
/// `Prepared::single_scattering`: the radiance leaving `xo` per unit irradiance on the surface,
/// uniform over a few mean free paths; only the directions and the normal are read), written to
/// `out` (three floats). Finite and non-negative for every input. Allocates nothing.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `geometry` is null or points to a
/// `TlGeometry`; `out` is null or valid for three float writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_single_scattering(
    prepared: *const TlPrepared,
    geometry: *const TlGeometry,
    out: *mut f32,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(p), Some(g), Some(out)) = (unsafe {
        (
            prepared.as_ref(),
            geometry.as_ref(),
            out.cast::<[f32; 3]>().as_mut(),
        )
    }) else {
        return TlStatus::NullPointer;
    };
    *out = p.prepared.get().single_scattering(&to_geometry(g));
    TlStatus::Ok
}

/// A geometry for a point pair on a curved surface, each point with its own outward normal
/// (the kernel's `Geometry::from_two_normals`: the plane through `xi` with the mean normal,
/// each direction keeping its angle to its own point's normal, `xo` moved onto the plane at
/// its chord distance), written to `out`. Never fails on values (non-finite ones give a
/// geometry that evaluates to zeros).
///
/// # Safety
/// `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_geometry_from_two_normals(
    xi: TlVec3,
    ni: TlVec3,
    wi: TlVec3,
    xo: TlVec3,
    no: TlVec3,
    wo: TlVec3,
    out: *mut TlGeometry,
) -> TlStatus {
    // SAFETY: as documented; `as_mut` checks null.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    let g = Geometry::from_two_normals(
        to_vec3(xi),
        to_vec3(ni),
        to_vec3(wi),
        to_vec3(xo),
        to_vec3(no),
        to_vec3(wo),
    );
    *out = TlGeometry {
        xi: from_vec3(g.xi),
        wi: from_vec3(g.wi),
        xo: from_vec3(g.xo),
        wo: from_vec3(g.wo),
        n: from_vec3(g.n),
    };
    TlStatus::Ok
}

/// Builds the probe-ray exit-point sampler of `prepared` into `*out` (free it with
/// [`tl_probe_sampler_free`]): per channel a radial distribution truncated at the radius
/// holding `fraction` of it (clamped to [0.5, 1]; NaN: 0.999) and the azimuthal profile (the
/// kernel's `Prepared::probe_sampler`). About 600 profile lookups; allocates the sampler.
/// `*out` is left null on failure.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_probe_sampler_new(
    prepared: *const TlPrepared,
    fraction: f32,
    out: *mut *mut TlProbeSampler,
) -> TlStatus {
    // SAFETY: as documented; `as_mut` checks null.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    *out = std::ptr::null_mut();
    // SAFETY: as documented; `as_ref` checks null.
    let Some(p) = (unsafe { prepared.as_ref() }) else {
        return TlStatus::NullPointer;
    };
    *out = Box::into_raw(Box::new(TlProbeSampler {
        sampler: p.prepared.probe_sampler(fraction),
    }));
    TlStatus::Ok
}

/// Frees a probe sampler (null is ignored).
///
/// # Safety
/// `sampler` is null or a pointer returned by this library and not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_probe_sampler_free(sampler: *mut TlProbeSampler) {
    if !sampler.is_null() {
        // SAFETY: the caller guarantees it came from `Box::into_raw` here and is freed once.
        drop(unsafe { Box::from_raw(sampler) });
    }
}

/// A probe segment for the entry point `xi` with outward normal `n` and incident propagation
/// direction `wi`, from four uniform numbers `u` in [0, 1) (axis, channel, radius, azimuth),
/// written to `out`. [`TlStatus::NoProfile`] (and a zero `out`) when no channel has a profile
/// table. Allocates nothing.
///
/// # Safety
/// `sampler` is null or a live `TlProbeSampler*`; `u` is null or points to four readable
/// floats; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_probe_sample(
    sampler: *const TlProbeSampler,
    xi: TlVec3,
    n: TlVec3,
    wi: TlVec3,
    u: *const f32,
    out: *mut TlProbe,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(s), Some(u), Some(out)) = (unsafe {
        (
            sampler.as_ref(),
            u.cast::<[f32; 4]>().as_ref(),
            out.as_mut(),
        )
    }) else {
        return TlStatus::NullPointer;
    };
    match s
        .sampler
        .get()
        .probe(to_vec3(xi), to_vec3(n), to_vec3(wi), *u)
    {
        Some(p) => {
            *out = TlProbe {
                start: from_vec3(p.start),
                end: from_vec3(p.end),
                axis: p.axis as u32,
                channel: p.channel as u32,
                r: p.r,
            };
            TlStatus::Ok
        }
        None => {
            *out = TlProbe::default();
            TlStatus::NoProfile
        }
    }
}

/// The density per unit area of the exit point `xo` (outward normal `no` there) that
/// [`tl_probe_sample`] and an intersection produce for the same `xi`, `n`, `wi`, combined over
/// the axes and channels, 1/scene-unit² (0 for a null sampler, points beyond every channel's
/// reach and non-finite input). Allocates nothing.
///
/// # Safety
/// `sampler` is null or a live `TlProbeSampler*`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_probe_pdf(
    sampler: *const TlProbeSampler,
    xi: TlVec3,
    n: TlVec3,
    wi: TlVec3,
    xo: TlVec3,
    no: TlVec3,
) -> f32 {
    // SAFETY: as documented; `as_ref` checks null.
    let Some(s) = (unsafe { sampler.as_ref() }) else {
        return 0.0;
    };
    s.sampler.get().pdf(
        to_vec3(xi),
        to_vec3(n),
        to_vec3(wi),
        to_vec3(xo),
        to_vec3(no),
    )
}

/// The radius within which `channel`'s probes lie, scene units (0 for a null sampler, a
/// channel beyond 2 or one without a profile table).
///
/// # Safety
/// `sampler` is null or a live `TlProbeSampler*`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_probe_r_max(sampler: *const TlProbeSampler, channel: u32) -> f32 {
    // SAFETY: as documented; `as_ref` checks null.
    unsafe { sampler.as_ref() }.map_or(0.0, |s| s.sampler.get().r_max(channel as usize))
}

/// Evaluates `prepared` at `count` geometries, writing `count` results: the same values as
/// `count` calls of [`tl_evaluate`], bit for bit. `count = 0` does nothing (the arrays may then
/// be null). Allocates nothing.
///
/// # Safety
/// `prepared` is null or a live `TlPrepared*`; `options` is null or points to a `TlOptions`;
/// for `count > 0`, `geometries` points to `count` geometries and `out` to room for `count`
/// results, not overlapping.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_evaluate_many(
    prepared: *const TlPrepared,
    geometries: *const TlGeometry,
    count: usize,
    options: *const TlOptions,
    out: *mut TlEvaluation,
) -> TlStatus {
    // SAFETY: as documented; `as_ref` checks null.
    let (Some(p), Some(o)) = (unsafe { prepared.as_ref() }, unsafe { options.as_ref() }) else {
        return TlStatus::NullPointer;
    };
    if count == 0 {
        return TlStatus::Ok;
    }
    if geometries.is_null() || out.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: non-null, and the caller guarantees `count` valid, non-overlapping elements.
    let (geos, outs) = unsafe {
        (
            std::slice::from_raw_parts(geometries, count),
            std::slice::from_raw_parts_mut(out, count),
        )
    };
    let (opts, prepared) = (to_options(o), p.prepared.get());
    for (g, e) in geos.iter().zip(outs.iter_mut()) {
        *e = to_evaluation(prepared.evaluate(&to_geometry(g), &opts));
    }
    TlStatus::Ok
}

/// Loads a scene blob (`baker bake-scene`) from `len` bytes at `bytes`, which are copied and
/// validated completely (structure, checksum, every table): bad bytes are
/// [`TlStatus::BadScene`], never a crash. On success writes a new `TlScene*` to `out`, freed
/// with [`tl_scene_free`].
///
/// # Safety
/// `bytes` is null or points to `len` readable bytes; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_scene_load(
    bytes: *const u8,
    len: usize,
    out: *mut *mut TlScene,
) -> TlStatus {
    // SAFETY: as documented; `as_mut` checks null.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    if bytes.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: non-null and, by the caller's guarantee, `len` readable bytes.
    let copy: Arc<[u8]> = Arc::from(unsafe { std::slice::from_raw_parts(bytes, len) });
    match SharedScene::new(copy) {
        Ok(scene) => {
            *out = Box::into_raw(Box::new(TlScene { scene }));
            TlStatus::Ok
        }
        Err(e) => scene_status(e),
    }
}

/// Frees a scene (null is ignored). Prepared materials made from it stay valid.
///
/// # Safety
/// `scene` is null or a pointer returned by [`tl_scene_load`] and not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_scene_free(scene: *mut TlScene) {
    if !scene.is_null() {
        // SAFETY: the caller guarantees it came from `Box::into_raw` here and is freed once.
        drop(unsafe { Box::from_raw(scene) });
    }
}

/// Materials in the scene (0 for a null scene).
///
/// # Safety
/// `scene` is null or a live `TlScene*`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_scene_material_count(scene: *const TlScene) -> u32 {
    // SAFETY: as documented; `as_ref` checks null.
    unsafe { scene.as_ref() }.map_or(0, |s| s.scene.scene().len() as u32)
}

/// The name of material `index` of `scene` (UTF-8, *not* NUL-terminated): returns a pointer
/// into the scene's bytes, valid while the scene lives, and writes its length to `len`; null
/// for an index out of range or a null argument.
///
/// # Safety
/// `scene` is null or a live `TlScene*`; `len` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_scene_material_name(
    scene: *const TlScene,
    index: u32,
    len: *mut usize,
) -> *const u8 {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(s), Some(len)) = (unsafe { scene.as_ref() }, unsafe { len.as_mut() }) else {
        return std::ptr::null();
    };
    match s.scene.scene().names().nth(index as usize) {
        Some(name) => {
            *len = name.len();
            name.as_ptr()
        }
        None => std::ptr::null(),
    }
}

/// Writes the index of the material named `name` (NUL-terminated UTF-8) to `index`.
///
/// # Safety
/// `scene` is null or a live `TlScene*`; `name` is null or a NUL-terminated string; `index` is
/// null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_scene_find(
    scene: *const TlScene,
    name: *const c_char,
    index: *mut u32,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(s), Some(index)) = (unsafe { scene.as_ref() }, unsafe { index.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    if name.is_null() {
        return TlStatus::NullPointer;
    }
    // SAFETY: non-null and NUL-terminated by the caller's guarantee.
    let Ok(name) = unsafe { CStr::from_ptr(name) }.to_str() else {
        return TlStatus::BadName;
    };
    match s.scene.scene().find(name) {
        Ok(i) => {
            *index = i as u32;
            TlStatus::Ok
        }
        Err(e) => scene_status(e),
    }
}

/// Prepares material `index` of `scene` for positions in units of `metres_per_unit` metres
/// (0 keeps the blob's own unit; otherwise finite and positive, else [`TlStatus::BadUnit`]).
/// On success writes a new `TlPrepared*` to `out` (freed with [`tl_prepared_free`]; it keeps
/// the scene's bytes alive itself).
///
/// # Safety
/// `scene` is null or a live `TlScene*`; `out` is null or valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tl_scene_prepare(
    scene: *const TlScene,
    index: u32,
    metres_per_unit: f32,
    out: *mut *mut TlPrepared,
) -> TlStatus {
    // SAFETY: as documented; `as_ref`/`as_mut` check null.
    let (Some(s), Some(out)) = (unsafe { scene.as_ref() }, unsafe { out.as_mut() }) else {
        return TlStatus::NullPointer;
    };
    let i = index as usize;
    let prepared = if metres_per_unit == 0.0 {
        s.scene.prepare(i)
    } else {
        s.scene.prepare_in_unit(i, metres_per_unit)
    };
    match prepared {
        Ok(p) => {
            *out = boxed(p);
            TlStatus::Ok
        }
        Err(e) => scene_status(e),
    }
}
