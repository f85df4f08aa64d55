//! Scene blobs: exactly what a handful of materials need, baked by `baker bake-scene` — one
//! density table per distinct `g` (a single `g` slice each, so no interpolation between `g`
//! tables and half the lookups of the default set), one exit-profile table per distinct
//! channel `(g, α, η)` (a single node each: the default profiles interpolated at the channel,
//! so no interpolation over `g`, `α`, `η` at evaluation), and per material the extrapolation
//! coefficients fitted on its own simulation, with its constants (`σt` per scene unit, albedo,
//! `g`, `η`) and its name.
//!
//! ## Format, version 2 (little-endian; `tables/FORMAT.md` has the same)
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `TRNSCENE` |
//! | 8 | 4 | version (1) |
//! | 12 | 4 | material count `M` (1 ..= 256) |
//! | 16 | 4 | table count `T` (1 ..= 4 `M`) |
//! | 20 | 4 | record size (128) |
//! | 24 | 8 | FNV-1a 64 of the whole blob with these 8 bytes read as zero (as for tables) |
//! | 32 | 8 `T` | table directory: (offset u32, length u32) of each table, in order, contiguous |
//! | 32 + 8 `T` | 128 `M` | material records |
//! | … | … | the tables: complete density tables (`tables/FORMAT.md`, kind 1) with one `g` node and profile tables (kind 3) with one `(g, s, η)` node |
//!
//! Record: name (32 bytes, UTF-8, NUL-padded, non-empty, unique), `σt` (3 × f32, per scene
//! unit, finite, > 0), albedo (3 × f32 in `[0, 1]`), `g` (f32, the `g` node of its table), `η`
//! (f32, finite, > 0), table index (u32 < `T`, a density table), flags (u32: bit `c` set when
//! channel `c`'s fit is validated, bit `3 + c` when its profile lies inside the default
//! profile table's axes), `(a, b, p)` per channel (9 × f32, finite), metres per scene unit
//! (f32, finite, > 0), the profile table of each channel (3 × u32 < `T`, profile tables whose
//! `g` and `η` nodes are the material's and whose `s` node is `√(1 − α)` of the channel's
//! albedo within 1e−5), 4 zero bytes.
//!
//! A blob handed over at run time is validated completely by [`Scene::try_from_bytes`]
//! (feature `runtime-loading`); an embedded one (feature `embed-scene`) is checked when the
//! kernel compiles, except the checksum and the table payloads, which
//! [`Scene::try_from_bytes`] verifies in the test suite. Looking up a material that is not in
//! the blob is an error at preparation ([`Scene::find`], [`Scene::prepare`]), never at
//! evaluation. Never panics, never allocates.

use crate::bssrdf::{Material, Prepared};
use crate::density::DensityTable;
use crate::extrapolate::Extrapolation;
use crate::profile::ProfileTable;
#[cfg(feature = "runtime-loading")]
use crate::table::checksum;
use crate::table::{Kind, Table, TableError};

/// First eight bytes of a scene blob.
pub const MAGIC: [u8; 8] = *b"TRNSCENE";
/// The version this kernel reads and the baker writes (version 1 had no profile tables).
pub const VERSION: u32 = 2;
/// Bytes per material record.
pub const RECORD_LEN: usize = 128;
/// Bytes of the fixed header before the table directory.
pub const HEADER_LEN: usize = 32;
/// Longest material name in bytes.
pub const NAME_LEN: usize = 32;
/// Most materials in one blob.
pub const MAX_MATERIALS: u32 = 256;
/// Most tables in one blob: a density table and three profile tables per material.
pub const MAX_TABLES: u32 = 4 * MAX_MATERIALS;

/// A material name as a caller asked for it, kept inline (no allocation) so that
/// [`SceneError::UnknownMaterial`] can say which: its first [`NAME_LEN`] bytes, cut at a
/// character boundary, and whether it was longer (no blob name is).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct AskedName {
    bytes: [u8; NAME_LEN],
    len: u8,
    truncated: bool,
}

impl AskedName {
    /// `name`, cut to at most [`NAME_LEN`] bytes at a character boundary.
    pub fn new(name: &str) -> Self {
        let mut len = name.len().min(NAME_LEN);
        while !name.is_char_boundary(len) {
            len -= 1;
        }
        let mut bytes = [0u8; NAME_LEN];
        for (b, c) in bytes.iter_mut().zip(name.bytes().take(len)) {
            *b = c;
        }
        Self {
            bytes,
            len: len as u8,
            truncated: len < name.len(),
        }
    }

    /// The name (its first [`NAME_LEN`] bytes if [`AskedName::truncated`]).
    pub fn as_str(&self) -> &str {
        self.bytes
            .get(..usize::from(self.len))
            .and_then(|b| core::str::from_utf8(b).ok())
            .unwrap_or("")
    }

    /// Whether the name asked for was longer than [`NAME_LEN`] bytes.
    pub fn truncated(&self) -> bool {
        self.truncated
    }
}

impl AskedName {
    /// `…` after a truncated name.
    fn mark(&self) -> &'static str {
        if self.truncated { "…" } else { "" }
    }
}

impl core::fmt::Debug for AskedName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{:?}{}", self.as_str(), self.mark())
    }
}

impl core::fmt::Display for AskedName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}{}", self.as_str(), self.mark())
    }
}

/// Why bytes are not a valid scene blob, or a lookup failed. `Copy`, `const`-friendly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneError {
    /// Fewer bytes than the header and directory (and the material records) need.
    TooShort {
        /// Bytes the header, directory and records need.
        needed: u32,
        /// Bytes given (saturated at `u32::MAX`).
        len: u32,
    },
    /// Not a scene blob.
    BadMagic,
    /// A version this kernel does not read.
    UnsupportedVersion(u32),
    /// Material or table count out of range, or a record size other than 128.
    BadCounts,
    /// The directory's tables are not contiguous after the records, or run past the end.
    BadDirectory {
        /// Which directory entry.
        table: u32,
        /// Where the directory puts it, bytes from the start.
        at: u32,
        /// Its length as the directory gives it.
        table_len: u32,
        /// Where it should start: the end of the previous table (or of the records).
        expected_at: u32,
        /// Bytes given (saturated at `u32::MAX`).
        len: u32,
    },
    /// Bytes after the last table.
    TrailingBytes,
    /// The checksum does not match the bytes.
    ChecksumMismatch,
    /// Material `i`'s name is empty, not UTF-8, or not NUL-padded.
    BadName(u32),
    /// Material `i` has the same name as an earlier one.
    DuplicateName(u32),
    /// Material `i` has a value outside its documented range, or non-zero reserved bytes.
    BadMaterial(u32),
    /// Material `i` names a table that does not exist, or whose `g` is not the material's.
    BadTableIndex(u32),
    /// Material `i` names a profile table that does not exist, is not a profile table, or
    /// whose node is not the channel's `(g, α, η)`.
    BadProfileIndex(u32),
    /// Table `index` is not a valid single-slice density table or single-node profile table.
    Table {
        /// Which table.
        index: u32,
        /// What is wrong with it.
        error: TableError,
    },
    /// No material of that name in the blob (the name asked for; [`Scene::names`] lists
    /// those there are).
    UnknownMaterial(AskedName),
    /// A material index at or beyond the material count.
    IndexOutOfRange(u32),
    /// A caller's unit ([`Scene::prepare_in_unit`]) that is not a finite positive length.
    BadUnit,
}

impl core::fmt::Display for SceneError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TooShort { needed, len } => write!(
                f,
                "scene blob of {len} bytes is shorter than its header, directory and records ({needed} bytes)"
            ),
            Self::BadMagic => write!(f, "not a translucent scene blob (bad magic)"),
            Self::UnsupportedVersion(v) => {
                write!(f, "scene blob version {v}, this kernel reads {VERSION}")
            }
            Self::BadCounts => write!(f, "bad material count, table count or record size"),
            Self::BadDirectory {
                table,
                at,
                table_len,
                expected_at,
                len,
            } => write!(
                f,
                "table directory entry {table} ({table_len} bytes at byte {at}) does not match \
                 the blob: expected at byte {expected_at}, within its {len} bytes"
            ),
            Self::TrailingBytes => write!(f, "bytes after the last table"),
            Self::ChecksumMismatch => write!(f, "checksum mismatch (corrupted scene blob)"),
            Self::BadName(i) => write!(f, "material {i}: bad name"),
            Self::DuplicateName(i) => write!(f, "material {i}: name used twice"),
            Self::BadMaterial(i) => write!(f, "material {i}: value out of range"),
            Self::BadTableIndex(i) => write!(f, "material {i}: bad table index or g"),
            Self::BadProfileIndex(i) => {
                write!(f, "material {i}: bad profile table index or node")
            }
            Self::Table { index, error } => write!(f, "table {index}: {error}"),
            Self::UnknownMaterial(name) => write!(f, "no material named \"{name}\" in the scene"),
            Self::IndexOutOfRange(i) => write!(f, "material index {i} out of range"),
            Self::BadUnit => f.write_str("the caller's unit must be a finite positive length"),
        }
    }
}

impl core::error::Error for SceneError {}

const fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}
const fn f32_at(b: &[u8], i: usize) -> f32 {
    f32::from_bits(u32_at(b, i))
}

/// A validated scene blob.
#[derive(Clone, Copy, Debug)]
pub struct Scene<'a> {
    bytes: &'a [u8],
    materials: u32,
    tables: u32,
}

/// One material of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneMaterial<'a> {
    /// Its name in the scene file.
    pub name: &'a str,
    /// The constants (`σt` per scene unit).
    pub material: Material,
    /// Its own fitted extrapolation per channel.
    pub extrapolation: [Extrapolation; 3],
    /// Per channel: the fit counted enough bins and `g ≥ −0.5`.
    pub validated: [bool; 3],
    /// Metres per scene unit, as the scene file declared.
    pub metres_per_unit: f32,
    /// Index of its density table.
    pub table: u32,
    /// Index of each channel's profile table.
    pub profiles: [u32; 3],
    /// Per channel: its profile lies inside the default profile table's axes.
    pub profiles_validated: [bool; 3],
}

const fn table_range(b: &[u8], t: usize) -> (usize, usize) {
    let at = HEADER_LEN + 8 * t;
    (u32_at(b, at) as usize, u32_at(b, at + 4) as usize)
}

const fn record_at(tables: u32, i: usize) -> usize {
    HEADER_LEN + 8 * tables as usize + RECORD_LEN * i
}

/// `len` bytes from `at` as a sub-slice; the caller has checked the range.
const fn sub(b: &[u8], at: usize, len: usize) -> &[u8] {
    let (_, rest) = b.split_at(at);
    let (s, _) = rest.split_at(len);
    s
}

const fn name_of(b: &[u8], rec: usize) -> Option<&str> {
    let raw = sub(b, rec, NAME_LEN);
    let mut len = 0;
    while len < NAME_LEN && raw[len] != 0 {
        len += 1;
    }
    let mut k = len;
    while k < NAME_LEN {
        if raw[k] != 0 {
            return None;
        }
        k += 1;
    }
    if len == 0 {
        return None;
    }
    match core::str::from_utf8(sub(raw, 0, len)) {
        Ok(s) => Some(s),
        Err(_) => None,
    }
}

const fn same_bytes(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const fn positive_finite(x: f32) -> bool {
    x.is_finite() && x > 0.0
}

impl<'a> Scene<'a> {
    /// Validates `bytes` completely: [`Scene::from_trusted_bytes`]'s checks, the checksum, and
    /// every table's payload ([`DensityTable::try_from_bytes`]). `O(size)`. Never panics.
    #[cfg(feature = "runtime-loading")]
    pub fn try_from_bytes(bytes: &'a [u8]) -> Result<Self, SceneError> {
        let scene = Self::from_trusted_bytes(bytes)?;
        let stored = (u32_at(bytes, 24) as u64) | ((u32_at(bytes, 28) as u64) << 32);
        if checksum(bytes) != stored {
            return Err(SceneError::ChecksumMismatch);
        }
        for t in 0..scene.tables {
            let (at, len) = table_range(bytes, t as usize);
            let b = &bytes[at..at + len];
            let checked = match Table::try_from_bytes(b) {
                Ok(t) if t.header().kind == Kind::Profile => {
                    ProfileTable::try_from_bytes(b).map(|_| ())
                }
                _ => DensityTable::try_from_bytes(b).map(|_| ()),
            };
            if let Err(error) = checked {
                return Err(SceneError::Table { index: t, error });
            }
        }
        Ok(scene)
    }

    /// Validates the structure — header, directory, every record, every table's header —
    /// without the checksum and the table payloads; `const`, for blobs embedded at build time.
    /// Never panics.
    pub const fn from_trusted_bytes(bytes: &'a [u8]) -> Result<Self, SceneError> {
        let given = if bytes.len() > u32::MAX as usize {
            u32::MAX
        } else {
            bytes.len() as u32
        };
        if bytes.len() < HEADER_LEN {
            return Err(SceneError::TooShort {
                needed: HEADER_LEN as u32,
                len: given,
            });
        }
        if !same_bytes(sub(bytes, 0, 8), &MAGIC) {
            return Err(SceneError::BadMagic);
        }
        let version = u32_at(bytes, 8);
        if version != VERSION {
            return Err(SceneError::UnsupportedVersion(version));
        }
        let (materials, tables) = (u32_at(bytes, 12), u32_at(bytes, 16));
        if materials == 0
            || materials > MAX_MATERIALS
            || tables == 0
            || tables > 4 * materials
            || u32_at(bytes, 20) as usize != RECORD_LEN
        {
            return Err(SceneError::BadCounts);
        }
        let records_end = record_at(tables, materials as usize);
        if bytes.len() < records_end {
            return Err(SceneError::TooShort {
                needed: records_end as u32,
                len: given,
            });
        }
        // The directory: contiguous tables from the end of the records to the end of the blob.
        // Each density table's single `g` node, for the records' check below (NaN for the
        // profile tables, whose headers the records' check parses again).
        let mut table_g = [0.0f32; MAX_TABLES as usize];
        let mut expected = records_end;
        let mut t = 0;
        while t < tables as usize {
            let (at, len) = table_range(bytes, t);
            if at != expected || len > bytes.len() || at > bytes.len() - len {
                return Err(SceneError::BadDirectory {
                    table: t as u32,
                    at: at as u32,
                    table_len: len as u32,
                    expected_at: expected as u32,
                    len: given,
                });
            }
            let b = sub(bytes, at, len);
            let is_profile = match Table::try_from_trusted_bytes(b) {
                Ok(t) => t.header().kind as u16 == Kind::Profile as u16,
                Err(_) => false,
            };
            // The typed loader of its kind checks the table's shape.
            let parsed = if is_profile {
                match ProfileTable::try_from_trusted_bytes(b) {
                    Ok(p) => Ok(*p.table().header()),
                    Err(e) => Err(e),
                }
            } else {
                match DensityTable::try_from_trusted_bytes(b) {
                    Ok(d) => Ok(*d.table().header()),
                    Err(e) => Err(e),
                }
            };
            let header = match parsed {
                Ok(h) => h,
                Err(error) => {
                    return Err(SceneError::Table {
                        index: t as u32,
                        error,
                    });
                }
            };
            let single = if is_profile { 3 } else { 1 };
            let mut k = 0;
            while k < single {
                if header.axes[k].count != 1 {
                    return Err(SceneError::Table {
                        index: t as u32,
                        error: TableError::BadAxis(k as u8),
                    });
                }
                k += 1;
            }
            table_g[t] = if is_profile {
                f32::NAN
            } else {
                header.axes[0].lo
            };
            expected = at + len;
            t += 1;
        }
        if expected != bytes.len() {
            return Err(SceneError::TrailingBytes);
        }
        let mut i = 0;
        while i < materials as usize {
            let rec = record_at(tables, i);
            let Some(name) = name_of(bytes, rec) else {
                return Err(SceneError::BadName(i as u32));
            };
            let mut j = 0;
            while j < i {
                if let Some(other) = name_of(bytes, record_at(tables, j)) {
                    if same_bytes(name.as_bytes(), other.as_bytes()) {
                        return Err(SceneError::DuplicateName(i as u32));
                    }
                }
                j += 1;
            }
            let mut ok = true;
            let mut c = 0;
            while c < 3 {
                let a = f32_at(bytes, rec + 44 + 4 * c);
                ok &= positive_finite(f32_at(bytes, rec + 32 + 4 * c));
                ok &= a >= 0.0 && a <= 1.0;
                let mut k = 0;
                while k < 3 {
                    ok &= f32_at(bytes, rec + 72 + 12 * c + 4 * k).is_finite();
                    k += 1;
                }
                c += 1;
            }
            let g = f32_at(bytes, rec + 56);
            ok &= g > -1.0 && g < 1.0;
            ok &= positive_finite(f32_at(bytes, rec + 60));
            ok &= u32_at(bytes, rec + 68) < 64;
            ok &= positive_finite(f32_at(bytes, rec + 108));
            let mut k = 124;
            while k < RECORD_LEN {
                ok &= bytes[rec + k] == 0;
                k += 1;
            }
            if !ok {
                return Err(SceneError::BadMaterial(i as u32));
            }
            let index = u32_at(bytes, rec + 64);
            if index >= tables {
                return Err(SceneError::BadTableIndex(i as u32));
            }
            if table_g[index as usize] != g {
                return Err(SceneError::BadTableIndex(i as u32));
            }
            let eta = f32_at(bytes, rec + 60);
            let mut c = 0;
            while c < 3 {
                let p = u32_at(bytes, rec + 112 + 4 * c);
                let albedo = f32_at(bytes, rec + 44 + 4 * c);
                if p >= tables || !table_g[p as usize].is_nan() {
                    return Err(SceneError::BadProfileIndex(i as u32));
                }
                let (at, len) = table_range(bytes, p as usize);
                let Ok(t) = ProfileTable::try_from_trusted_bytes(sub(bytes, at, len)) else {
                    return Err(SceneError::BadProfileIndex(i as u32));
                };
                let a = &t.table().header().axes;
                let s = a[1].lo;
                let gap = s * s - (1.0 - albedo);
                if a[0].lo != g || a[2].lo != eta || gap.is_nan() || gap.abs() > 1e-5 {
                    return Err(SceneError::BadProfileIndex(i as u32));
                }
                c += 1;
            }
            i += 1;
        }
        Ok(Self {
            bytes,
            materials,
            tables,
        })
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials as usize
    }

    /// Always `false`: a valid blob holds at least one material.
    pub fn is_empty(&self) -> bool {
        self.materials == 0
    }

    /// Number of tables (density tables, one per distinct `g`, and profile tables, one per
    /// distinct channel).
    pub fn table_count(&self) -> usize {
        self.tables as usize
    }

    fn table_bytes(&self, t: usize) -> Option<&'a [u8]> {
        if t >= self.tables as usize {
            return None;
        }
        let (at, len) = table_range(self.bytes, t);
        self.bytes.get(at..at + len)
    }

    /// Table `t` as a density table (`None` beyond [`Scene::table_count`] or for a profile
    /// table).
    pub fn density(&self, t: usize) -> Option<DensityTable<'a>> {
        DensityTable::try_from_trusted_bytes(self.table_bytes(t)?).ok()
    }

    /// Table `t` as a profile table (`None` beyond [`Scene::table_count`] or for a density
    /// table).
    pub fn profile(&self, t: usize) -> Option<ProfileTable<'a>> {
        ProfileTable::try_from_trusted_bytes(self.table_bytes(t)?).ok()
    }

    /// The material names in blob order (index `i` is [`Scene::material`]`(i)`'s name): what a
    /// caller can ask [`Scene::find`] and [`Scene::prepare_named`] for. No allocation.
    pub fn names(&self) -> impl Iterator<Item = &'a str> + '_ {
        (0..self.len()).map(|i| name_of(self.bytes, record_at(self.tables, i)).unwrap_or(""))
    }

    /// The index of the material called `name`, or [`SceneError::UnknownMaterial`].
    pub fn find(&self, name: &str) -> Result<usize, SceneError> {
        (0..self.len())
            .find(|&i| name_of(self.bytes, record_at(self.tables, i)) == Some(name))
            .ok_or(SceneError::UnknownMaterial(AskedName::new(name)))
    }

    /// Material `i`, or [`SceneError::IndexOutOfRange`].
    pub fn material(&self, i: usize) -> Result<SceneMaterial<'a>, SceneError> {
        if i >= self.len() {
            return Err(SceneError::IndexOutOfRange(i.min(u32::MAX as usize) as u32));
        }
        let b = self.bytes;
        let rec = record_at(self.tables, i);
        let f = |k: usize| f32_at(b, rec + k);
        let three = |k: usize| [f(k), f(k + 4), f(k + 8)];
        let flags = u32_at(b, rec + 68);
        let g = f(56);
        Ok(SceneMaterial {
            name: name_of(b, rec).unwrap_or(""),
            material: Material {
                sigma_t: three(32),
                albedo: three(44),
                g,
                eta: f(60),
            },
            extrapolation: [0, 1, 2].map(|c| {
                let k = 72 + 12 * c;
                Extrapolation::new(f(k), f(k + 4), f(k + 8))
            }),
            validated: [0, 1, 2].map(|c| flags >> c & 1 == 1),
            metres_per_unit: f(108),
            table: u32_at(b, rec + 64),
            profiles: [0, 1, 2].map(|c| u32_at(b, rec + 112 + 4 * c)),
            profiles_validated: [0, 1, 2].map(|c| flags >> (3 + c) & 1 == 1),
        })
    }

    /// Material `i` prepared with its own tables and coefficients, `σt` per the blob's own scene
    /// unit ([`SceneMaterial::metres_per_unit`]: positions passed to evaluation must be in that
    /// unit; see [`Scene::prepare_in_unit`] for any other). Errors only for an index out of
    /// range; evaluation of the result cannot fail.
    pub fn prepare(&self, i: usize) -> Result<Prepared<'a>, SceneError> {
        self.prepare_scaled(i, 1.0)
    }

    /// [`Scene::prepare`] for a caller whose positions are in units of `metres_per_unit`
    /// metres (1 for metres, 0.001 for millimetres), whatever unit the blob was baked in: `σt`
    /// is converted, so evaluation returns 1/(caller-unit²·sr). A `metres_per_unit` that is not
    /// finite and positive gives [`SceneError::BadUnit`]. Never panics.
    pub fn prepare_in_unit(
        &self,
        i: usize,
        metres_per_unit: f32,
    ) -> Result<Prepared<'a>, SceneError> {
        if !(metres_per_unit.is_finite() && metres_per_unit > 0.0) {
            return Err(SceneError::BadUnit);
        }
        let blob = self.material(i)?.metres_per_unit;
        self.prepare_scaled(i, metres_per_unit / blob)
    }

    /// `σt` (per blob unit) multiplied by `k` blob units per caller unit.
    fn prepare_scaled(&self, i: usize, k: f32) -> Result<Prepared<'a>, SceneError> {
        let mut m = self.material(i)?;
        m.material.sigma_t = m.material.sigma_t.map(|s| s * k);
        let density = self
            .density(m.table as usize)
            .ok_or(SceneError::BadTableIndex(i as u32))?;
        let mut profiles = [None; 3];
        for (c, p) in profiles.iter_mut().enumerate() {
            let t = self
                .profile(m.profiles[c] as usize)
                .ok_or(SceneError::BadProfileIndex(i as u32))?;
            let mut ch = t.prepare(m.material.g, m.material.albedo[c], m.material.eta);
            // The single node is the channel's own: what counts is whether the default table
            // it was cut from covered the channel.
            ch.validated = m.profiles_validated[c];
            *p = Some((t, ch));
        }
        Ok(Prepared::from_parts(
            &m.material,
            &density,
            m.extrapolation,
            m.validated,
            profiles,
        ))
    }

    /// [`Scene::prepare`] by name; [`SceneError::UnknownMaterial`] if it is not in the blob.
    pub fn prepare_named(&self, name: &str) -> Result<Prepared<'a>, SceneError> {
        self.prepare(self.find(name)?)
    }

    /// The blob's bytes.
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// The same validated scene over other bytes holding the same blob (the owned holder
    /// [`crate::owned::SharedScene`] parks it on empty bytes and puts it back on its copy).
    #[cfg_attr(not(feature = "alloc"), allow(dead_code))]
    pub(crate) const fn rebound<'b>(&self, bytes: &'b [u8]) -> Scene<'b> {
        Scene {
            bytes,
            materials: self.materials,
            tables: self.tables,
        }
    }
}

#[cfg(feature = "embed-scene")]
static EMBEDDED_BYTES: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/scene.blob"));

#[cfg(feature = "embed-scene")]
const EMBEDDED: Scene<'static> = match Scene::from_trusted_bytes(EMBEDDED_BYTES) {
    Ok(s) => s,
    Err(_) => panic!(
        "the scene blob in TRANSLUCENT_SCENE_BLOB is not a valid scene: rebake it with `baker bake-scene`"
    ),
};

/// The scene blob chosen at build time (feature `embed-scene`, path in the environment
/// variable `TRANSLUCENT_SCENE_BLOB` when the kernel is compiled; docs/scenes.md). Its structure was
/// checked when the kernel compiled. Free: no parsing at run time.
#[cfg(feature = "embed-scene")]
pub fn embedded_scene() -> Scene<'static> {
    EMBEDDED
}
