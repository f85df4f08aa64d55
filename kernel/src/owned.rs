//! Owned, `'static` holders for a renderer that loads scene blobs at run time (feature
//! `alloc`, off by default).
//!
//! [`Prepared`], [`ProbeSampler`] and [`Scene`] borrow the bytes they read, which is free for
//! the embedded tables (`'static`) but means a renderer that loads a blob at run time cannot
//! keep the bytes and the prepared materials in one struct. The holders here own a shared
//! copy of the bytes (`Arc<[u8]>`) beside the prepared value, parked without its borrow, and
//! hand the borrowing value back on demand:
//!
//! - [`SharedScene`] validates a blob once and prepares [`OwnedPrepared`] materials from it;
//! - [`OwnedPrepared`] is `'static`, `Send + Sync`, `Clone` (the bytes are shared, not
//!   copied) and can be made from any [`Prepared`] whose tables lie in shared bytes, or from
//!   one over the embedded tables;
//! - [`OwnedProbeSampler`], the same for the exit-point sampler.
//!
//! `get()` rebuilds the borrowing value: a copy of the parked value (`size_of` printed by
//! `cargo test -p translucent-tests --test owned -- --nocapture`) and one bounds check per
//! table, no validation and no allocation — against microseconds per evaluation (`baker
//! bench-kernel`'s owned row: within a few percent of the borrowing one per call).
//! [`SharedScene::new`] also needs the feature `runtime-loading` (a default one).
//! For many queries call `get()` once and evaluate through what it returns. The results are the
//! borrowing value's, bit for bit. Allocation happens only when a holder is made (the shared
//! copy of a blob, once); cloning a holder bumps a reference count; evaluation never allocates.
//!
//! ```
//! use std::sync::Arc;
//! use translucent::owned::{OwnedPrepared, SharedScene};
//! use translucent::{Geometry, Options, Vec3};
//!
//! /// What a renderer keeps: the loaded scene and its prepared materials, side by side.
//! struct Materials {
//!     _scene: SharedScene,
//!     skin: OwnedPrepared,
//! }
//!
//! fn load(bytes: Vec<u8>) -> Result<Materials, translucent::SceneError> {
//!     let scene = SharedScene::new(bytes)?; // validated once, then shared
//!     let name = scene.scene().names().next().unwrap_or("").to_owned();
//!     let skin = scene.prepare_named_in_unit(&name, 0.001)?; // positions in millimetres
//!     Ok(Materials { _scene: scene, skin })
//! }
//!
//! # let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/scenes/one.blob"))
//! #     .unwrap();
//! let m = load(bytes).unwrap();
//! let geo = Geometry {
//!     xi: Vec3::ZERO,
//!     wi: Vec3::new(0.0, 0.0, -1.0),
//!     xo: Vec3::new(0.5, 0.0, 0.0),
//!     wo: Vec3::new(0.0, 0.0, 1.0),
//!     n: Vec3::Z,
//! };
//! let value = m.skin.evaluate(&geo, &Options::default());
//! assert!(value.orders_ge2().iter().all(|x| x.is_finite() && *x > 0.0));
//! // A holder can move to other threads.
//! let shared = Arc::new(m);
//! std::thread::spawn(move || shared.skin.get().validity()).join().unwrap();
//! ```

extern crate alloc;

use alloc::sync::Arc;

use crate::bssrdf::{Evaluation, Geometry, Options, Prepared, Validity};
use crate::sampling::ProbeSampler;
use crate::scene::{Scene, SceneError};

/// Where one table lies in the shared bytes: offset and length.
type Span = (usize, usize);

/// At most four tables per prepared material: the density slice and three profile tables.
const TABLES: usize = 4;

/// The offset and length of `inner` inside `outer`, if it lies there (compared as addresses:
/// `inner` is a borrow of `outer`'s memory).
fn span_in(outer: &[u8], inner: &[u8]) -> Option<Span> {
    let start = (inner.as_ptr() as usize).checked_sub(outer.as_ptr() as usize)?;
    let end = start.checked_add(inner.len())?;
    (end <= outer.len()).then_some((start, inner.len()))
}

/// The bytes of each parked table, in the order [`Prepared`]'s rebinding visits them.
fn unpark<'b>(bytes: &'b [u8], spans: &'b [Span; TABLES]) -> impl FnMut(&[u8]) -> &'b [u8] {
    let mut k = 0;
    move |_| {
        let (at, len) = spans.get(k).copied().unwrap_or((0, 0));
        k += 1;
        bytes.get(at..).and_then(|b| b.get(..len)).unwrap_or(&[])
    }
}

/// A borrowing value that can be parked on empty bytes and put back on others.
trait Rebind: Copy {
    /// The value over bytes borrowed for `'b`.
    type On<'b>;
    /// The value reading each of its tables from what `bytes` returns for it.
    fn on<'b>(&self, bytes: impl FnMut(&[u8]) -> &'b [u8]) -> Self::On<'b>;
    /// The value as it is (its tables `'static`).
    fn as_is(&self) -> Self::On<'_>;
}

impl Rebind for Prepared<'static> {
    type On<'b> = Prepared<'b>;
    fn on<'b>(&self, bytes: impl FnMut(&[u8]) -> &'b [u8]) -> Prepared<'b> {
        self.rebound(bytes)
    }
    fn as_is(&self) -> Prepared<'_> {
        *self
    }
}

impl Rebind for ProbeSampler<'static> {
    type On<'b> = ProbeSampler<'b>;
    fn on<'b>(&self, bytes: impl FnMut(&[u8]) -> &'b [u8]) -> ProbeSampler<'b> {
        self.rebound(bytes)
    }
    fn as_is(&self) -> ProbeSampler<'_> {
        *self
    }
}

/// A value over the embedded tables as it is, or one parked on empty bytes with the shared
/// bytes and where each of its tables lies in them.
#[derive(Clone)]
enum Holder<T> {
    Static(T),
    Shared {
        bytes: Arc<[u8]>,
        parked: T,
        spans: [Span; TABLES],
    },
}

/// The value and the length of the shared bytes (not the bytes themselves).
impl<T: core::fmt::Debug> core::fmt::Debug for Holder<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Holder::Static(v) => f.debug_tuple("Static").field(v).finish(),
            Holder::Shared { bytes, parked, .. } => f
                .debug_struct("Shared")
                .field("shared_bytes", &bytes.len())
                .field("parked", parked)
                .finish(),
        }
    }
}

impl<T: Rebind> Holder<T> {
    /// The borrowing value, over the held bytes.
    fn get(&self) -> T::On<'_> {
        match self {
            Holder::Static(v) => v.as_is(),
            Holder::Shared {
                bytes,
                parked,
                spans,
            } => parked.on(unpark(bytes, spans)),
        }
    }
}

/// The tables of a [`Prepared`] handed to [`OwnedPrepared::new`] do not all lie in the shared
/// bytes given with it (prepare it from a borrow of those very bytes, or use
/// `OwnedPrepared::from` for one over `'static` tables).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotInBytes;

impl core::fmt::Display for NotInBytes {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("the prepared material reads tables outside the shared bytes given with it")
    }
}

impl core::error::Error for NotInBytes {}

/// A prepared material that owns (a share of) the bytes it reads: `'static`, `Send + Sync`,
/// cheap to clone (module docs).
#[derive(Clone, Debug)]
pub struct OwnedPrepared(Holder<Prepared<'static>>);

impl From<Prepared<'static>> for OwnedPrepared {
    /// A material over `'static` tables (the embedded defaults, an embedded scene) held as it
    /// is: `get()` is a copy.
    fn from(p: Prepared<'static>) -> Self {
        Self(Holder::Static(p))
    }
}

impl OwnedPrepared {
    /// Holds `prepared`, every table of which must lie in `bytes` (prepared from a borrow of
    /// them, e.g. `Scene::try_from_bytes(&bytes)?.prepare(i)?`), with a share of `bytes`.
    /// [`NotInBytes`] otherwise. Never panics.
    pub fn new(prepared: &Prepared<'_>, bytes: &Arc<[u8]>) -> Result<Self, NotInBytes> {
        let mut spans = [(0, 0); TABLES];
        let (mut k, mut inside) = (0, true);
        let parked = prepared.rebound(|b| {
            match (span_in(bytes, b), spans.get_mut(k)) {
                (Some(s), Some(slot)) => *slot = s,
                _ => inside = false,
            }
            k += 1;
            &[]
        });
        if !inside {
            return Err(NotInBytes);
        }
        Ok(Self(Holder::Shared {
            bytes: Arc::clone(bytes),
            parked,
            spans,
        }))
    }

    /// The borrowing prepared material, over the held bytes (module docs for the cost).
    pub fn get(&self) -> Prepared<'_> {
        self.0.get()
    }

    /// [`Prepared::evaluate`].
    pub fn evaluate(&self, geo: &Geometry, opts: &Options) -> Evaluation {
        self.get().evaluate(geo, opts)
    }

    /// [`Prepared::evaluate_many`].
    pub fn evaluate_many(
        &self,
        geos: &[Geometry],
        opts: &Options,
        out: &mut [Evaluation],
    ) -> usize {
        self.get().evaluate_many(geos, opts, out)
    }

    /// [`Prepared::validity`].
    pub fn validity(&self) -> Validity {
        self.get().validity()
    }

    /// [`Prepared::probe_sampler`], held with a share of the same bytes.
    pub fn probe_sampler(&self, fraction: f32) -> OwnedProbeSampler {
        OwnedProbeSampler(match &self.0 {
            Holder::Static(p) => Holder::Static(p.probe_sampler(fraction)),
            Holder::Shared { bytes, spans, .. } => {
                let sampler = self.get().probe_sampler(fraction);
                Holder::Shared {
                    bytes: Arc::clone(bytes),
                    // The sampler reads the same tables in the same order: the spans stay.
                    parked: sampler.rebound(|_| &[]),
                    spans: *spans,
                }
            }
        })
    }
}

/// An exit-point sampler that owns (a share of) the bytes it reads; made by
/// [`OwnedPrepared::probe_sampler`] (module docs).
#[derive(Clone, Debug)]
pub struct OwnedProbeSampler(Holder<ProbeSampler<'static>>);

impl OwnedProbeSampler {
    /// The borrowing sampler, over the held bytes.
    pub fn get(&self) -> ProbeSampler<'_> {
        self.0.get()
    }
}

/// A validated scene blob that owns (a share of) its bytes (module docs).
#[derive(Clone)]
pub struct SharedScene {
    bytes: Arc<[u8]>,
    /// The validated scene, parked on empty bytes.
    parked: Scene<'static>,
}

/// The scene's counts and the length of its bytes (not the bytes themselves).
impl core::fmt::Debug for SharedScene {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let scene = self.scene();
        f.debug_struct("SharedScene")
            .field("bytes", &self.bytes.len())
            .field("materials", &scene.len())
            .field("tables", &scene.table_count())
            .finish()
    }
}

impl SharedScene {
    /// Takes the blob (a `Vec<u8>`, `Box<[u8]>` or `Arc<[u8]>`; a `Vec` or `Box` is moved into
    /// one shared allocation) and validates it completely ([`Scene::try_from_bytes`]). Never
    /// panics.
    #[cfg(feature = "runtime-loading")]
    pub fn new(bytes: impl Into<Arc<[u8]>>) -> Result<Self, SceneError> {
        let bytes = bytes.into();
        let parked = Scene::try_from_bytes(&bytes)?.rebound(&[]);
        Ok(Self { bytes, parked })
    }

    /// The scene over the held bytes: names, materials, tables (no validation, no copy of
    /// bytes).
    pub fn scene(&self) -> Scene<'_> {
        self.parked.rebound(&self.bytes)
    }

    /// The shared bytes.
    pub fn bytes(&self) -> &Arc<[u8]> {
        &self.bytes
    }

    /// [`Scene::prepare`], owned.
    pub fn prepare(&self, i: usize) -> Result<OwnedPrepared, SceneError> {
        self.hold(i, self.scene().prepare(i)?)
    }

    /// [`Scene::prepare_in_unit`], owned.
    pub fn prepare_in_unit(
        &self,
        i: usize,
        metres_per_unit: f32,
    ) -> Result<OwnedPrepared, SceneError> {
        self.hold(i, self.scene().prepare_in_unit(i, metres_per_unit)?)
    }

    /// [`Scene::prepare_named`], owned.
    pub fn prepare_named(&self, name: &str) -> Result<OwnedPrepared, SceneError> {
        self.prepare(self.scene().find(name)?)
    }

    /// [`Scene::prepare_in_unit`] by name, owned.
    pub fn prepare_named_in_unit(
        &self,
        name: &str,
        metres_per_unit: f32,
    ) -> Result<OwnedPrepared, SceneError> {
        self.prepare_in_unit(self.scene().find(name)?, metres_per_unit)
    }

    /// A material of this scene reads only this scene's bytes; [`NotInBytes`] cannot happen
    /// and would read as a bad table index.
    fn hold(&self, i: usize, p: Prepared<'_>) -> Result<OwnedPrepared, SceneError> {
        OwnedPrepared::new(&p, &self.bytes).map_err(|_| SceneError::BadTableIndex(i as u32))
    }
}

/// A baked table ([`crate::baked`]) that owns its values: `'static`, `Send + Sync`, cheap to
/// clone (an `Arc` of the values, checked once when made).
#[derive(Clone, Debug)]
pub struct OwnedBaked {
    values: Arc<[u16]>,
    /// The table's constants (its values borrowed from a placeholder; `get` puts them back).
    parked: crate::baked::Baked<'static>,
}

impl OwnedBaked {
    /// [`crate::baked::Baked::new`] over owned values (the same checks). Never panics.
    pub fn new(
        values: impl Into<Arc<[u16]>>,
        r_max: f32,
        sigma_t: [f32; 3],
        g: f32,
        eta: f32,
    ) -> Result<Self, crate::baked::BakedError> {
        let values: Arc<[u16]> = values.into();
        let parked = {
            let b = crate::baked::Baked::new(&values, r_max, sigma_t, g, eta)?;
            crate::baked::Baked::checked(&b, &[])
        };
        Ok(Self { values, parked })
    }

    /// A baked-table file ([`crate::baked::read_file`]: validated completely, once) unpacked into
    /// owned values, evaluated with the `σt` and `η` it records; also what it records. Never
    /// panics.
    pub fn from_file(
        bytes: &[u8],
    ) -> Result<(Self, crate::baked::FileInfo), crate::baked::BakedError> {
        // Validated once (the checksum runs over the whole file), then copied.
        let info = crate::baked::read_file(bytes)?;
        let mut values = alloc::vec![0u16; info.grid.len()];
        crate::baked::copy_codes(bytes, &info, &mut values)?;
        let m = &info.material;
        Ok((Self::new(values, info.r_max, m.sigma_t, m.g, m.eta)?, info))
    }

    /// The borrowing table, over the held values (a copy of a few constants; no check again).
    pub fn get(&self) -> crate::baked::Baked<'_> {
        crate::baked::Baked::checked(&self.parked, &self.values)
    }

    /// [`crate::baked::Baked::evaluate`].
    pub fn evaluate(&self, geo: &Geometry) -> [f32; 3] {
        self.get().evaluate(geo)
    }
}
