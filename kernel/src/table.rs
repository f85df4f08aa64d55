//! The table format of `tables/FORMAT.md`: validation of untrusted bytes, node access, and the
//! header writer and checksum the baker uses, so the reader and the writer share one definition.
//!
//! This module must never panic and never allocate, whatever the bytes. A [`Table`] is a
//! validated view: every later access is bounds-checked and falls back to `0.0` instead of
//! panicking, although validation already guarantees the bounds.
//!
//! Values are f16 little-endian, read with `u16::from_le_bytes`, so the bytes need no alignment
//! and no `unsafe` is involved on any target or endianness.

use crate::math;

/// The constructors every typed view of a [`Table`] shares (`density`, `extrapolate`,
/// `profile`): full validation, `const` header-only validation for embedded bytes, each followed
/// by the kind's own shape check, and the underlying table. `$ty` has one field,
/// `table: Table<'a>`; `$check` is its `const fn(&Table) -> Result<(), TableError>`.
macro_rules! typed_table {
    ($ty:ident, $check:ident, $shape:literal) => {
        impl<'a> $ty<'a> {
            #[doc = concat!(
                "Validates `bytes` completely (see [`Table::try_from_bytes`]) and checks the shape: ",
                $shape,
                " Never panics."
            )]
            #[cfg(feature = "runtime-loading")]
            pub fn try_from_bytes(bytes: &'a [u8]) -> Result<Self, $crate::table::TableError> {
                let table = $crate::table::Table::try_from_bytes(bytes)?;
                $check(&table)?;
                Ok(Self { table })
            }

            /// As `try_from_bytes` but without reading the payload or checksum; `const` for
            /// embedded tables (header and shape checked at compile time).
            pub const fn try_from_trusted_bytes(
                bytes: &'a [u8],
            ) -> Result<Self, $crate::table::TableError> {
                let table = match $crate::table::Table::try_from_trusted_bytes(bytes) {
                    Ok(t) => t,
                    Err(e) => return Err(e),
                };
                match $check(&table) {
                    Ok(()) => Ok(Self { table }),
                    Err(e) => Err(e),
                }
            }

            /// The underlying table.
            pub const fn table(&self) -> &$crate::table::Table<'a> {
                &self.table
            }

            /// The same view over other bytes holding the same table ([`Table::rebound`]).
            #[allow(dead_code)]
            pub(crate) const fn rebound<'b>(&self, bytes: &'b [u8]) -> $ty<'b> {
                $ty {
                    table: self.table.rebound(bytes),
                }
            }
        }
    };
}
pub(crate) use typed_table;

/// The first eight bytes of every table.
pub const MAGIC: [u8; 8] = *b"TRNSLCNT";
/// The format version of tables with at most four axes (every table before the profile tables).
pub const VERSION: u16 = 1;
/// The format version of tables with five or six axes: the same layout with six axis slots
/// (`tables/FORMAT.md`). [`Header::new`] picks the version from the axis count, so tables of
/// up to four axes keep their version-1 bytes.
pub const VERSION_6_AXES: u16 = 2;
/// The format version of tables with more than [`V1_CHANNELS`] channels: version 2 with
/// sixteen channel slots (`tables/FORMAT.md`). [`Header::new`] picks it only when eight
/// channels do not suffice, so every table of versions 1 and 2 keeps its bytes.
pub const VERSION_16_CHANNELS: u16 = 3;
/// Most axes a table may have (versions 2 and 3; version 1 has [`V1_AXES`] slots).
pub const MAX_AXES: usize = 6;
/// Axis slots of a version-1 header.
pub const V1_AXES: usize = 4;
/// Most channels (values per node) a table may have (version 3; versions 1 and 2 have
/// [`V1_CHANNELS`] slots).
pub const MAX_CHANNELS: usize = 16;
/// Channel slots of a version-1 or version-2 header.
pub const V1_CHANNELS: usize = 8;
/// Length of the fixed part of a version-1 header (the shortest there is); the provenance text
/// follows it. Version 2's is [`Layout::fixed_len`] of its six axis slots, 244; version 3's, with sixteen
/// channel slots, 308.
pub const FIXED_HEADER_LEN: usize = 196;
/// Longest provenance text, bytes.
pub const MAX_PROVENANCE: usize = 4096;
/// Most nodes in one table (bounds the payload at `2^24 × 16 × 2` bytes = 512 MiB).
pub const MAX_NODES: usize = 1 << 24;

const CHECKSUM_AT: usize = 24;
const AXES_AT: usize = 32;
const AXIS_LEN: usize = 24;
const CHANNEL_LEN: usize = 8;

/// Where the fields after the axes sit, which depends on the version's numbers of axis and
/// channel slots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Axis slots (4 for version 1, 6 for versions 2 and 3).
    pub axis_slots: usize,
    /// Channel slots (8 for versions 1 and 2, 16 for version 3).
    pub channel_slots: usize,
}

impl Layout {
    /// The layout of `version`, or `None` for a version this kernel does not read.
    pub const fn of(version: u16) -> Option<Self> {
        match version {
            VERSION => Some(Self {
                axis_slots: V1_AXES,
                channel_slots: V1_CHANNELS,
            }),
            VERSION_6_AXES => Some(Self {
                axis_slots: MAX_AXES,
                channel_slots: V1_CHANNELS,
            }),
            VERSION_16_CHANNELS => Some(Self {
                axis_slots: MAX_AXES,
                channel_slots: MAX_CHANNELS,
            }),
            _ => None,
        }
    }
    const fn channels_at(&self) -> usize {
        AXES_AT + self.axis_slots * AXIS_LEN
    }
    const fn provenance_len_at(&self) -> usize {
        self.channels_at() + self.channel_slots * CHANNEL_LEN
    }
    /// Length of the fixed header: everything before the provenance text.
    pub const fn fixed_len(&self) -> usize {
        self.provenance_len_at() + 4
    }
}

/// Why bytes are not a valid table. `Copy`, so it can be returned from `const fn` and stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableError {
    /// Fewer bytes than the fixed header.
    TooShort,
    /// The first eight bytes are not [`MAGIC`].
    BadMagic,
    /// A version this kernel does not read.
    UnsupportedVersion(u16),
    /// A table kind this kernel does not know.
    UnknownKind(u16),
    /// A kind other than the one the caller asked for.
    WrongKind {
        /// Kind the caller needs.
        expected: Kind,
        /// Kind the bytes declare.
        found: Kind,
    },
    /// Header length not a multiple of 8, shorter than its contents, or beyond the bytes.
    BadHeaderLength,
    /// Axis count outside `1..=MAX_AXES` or channel count outside `1..=MAX_CHANNELS`, or a shape
    /// the table kind does not allow.
    BadDimensions,
    /// An axis with zero nodes, an unknown mapping, non-finite or unordered bounds, or a bad
    /// mapping parameter; or an unused axis slot that is not zero.
    BadAxis(u8),
    /// A channel with an unknown encoding or a non-finite or non-positive scale.
    BadChannel(u8),
    /// The node count or the payload size overflows or exceeds [`MAX_NODES`].
    SizeOverflow,
    /// The declared payload length is not what the dimensions require.
    BadPayloadLength,
    /// Fewer bytes than the header and payload need.
    Truncated,
    /// More bytes than the header and payload need.
    TrailingBytes,
    /// The provenance text is too long or not UTF-8.
    BadProvenance,
    /// The checksum does not match the bytes.
    ChecksumMismatch,
    /// A payload value is infinite or NaN (flat index of the first one).
    NonFinite(u32),
    /// A payload value that must be non-negative is negative (flat index of the first one).
    Negative(u32),
}

impl core::fmt::Display for TableError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TooShort => write!(f, "table shorter than its {FIXED_HEADER_LEN}-byte header"),
            Self::BadMagic => write!(f, "not a translucent table (bad magic)"),
            Self::UnsupportedVersion(v) => {
                write!(
                    f,
                    "table version {v}, this kernel reads {VERSION} and {VERSION_6_AXES}"
                )
            }
            Self::UnknownKind(k) => write!(f, "unknown table kind {k}"),
            Self::WrongKind { expected, found } => {
                write!(f, "table is a {found:?} table, expected {expected:?}")
            }
            Self::BadHeaderLength => write!(f, "bad header length"),
            Self::BadDimensions => write!(f, "bad axis or channel count"),
            Self::BadAxis(i) => write!(f, "axis {i} is invalid"),
            Self::BadChannel(i) => write!(f, "channel {i} is invalid"),
            Self::SizeOverflow => write!(f, "table dimensions overflow"),
            Self::BadPayloadLength => write!(f, "payload length does not match the dimensions"),
            Self::Truncated => write!(f, "table truncated"),
            Self::TrailingBytes => write!(f, "bytes after the end of the table"),
            Self::BadProvenance => write!(f, "provenance text too long or not UTF-8"),
            Self::ChecksumMismatch => write!(f, "checksum mismatch (corrupted table)"),
            Self::NonFinite(i) => write!(f, "payload value {i} is not finite"),
            Self::Negative(i) => write!(f, "payload value {i} is negative"),
        }
    }
}

impl core::error::Error for TableError {}

/// What a table holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Second-collision density: axes `(g, ρ, z)`, channels `(d₂, m_ρ, m_z)` (see `density`).
    Density = 1,
    /// Extrapolation coefficients from double to multiple scattering.
    Coefficients = 2,
    /// Exit profiles of orders ≥ 3: axes `(g, s, η, θi, r)` (see `profile`).
    Profile = 3,
}

impl Kind {
    const fn from_u16(k: u16) -> Option<Self> {
        match k {
            1 => Some(Self::Density),
            2 => Some(Self::Coefficients),
            3 => Some(Self::Profile),
            _ => None,
        }
    }
}

/// Where the nodes of an axis sit. Node `i` of `n` has the uniform parameter
/// `u = i/(n − 1)` (`u = 0` when `n = 1`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mapping {
    /// `x = lo + (hi − lo) u`.
    Linear = 0,
    /// `x = c · sinh(A + (B − A) u)`, `A = asinh(lo/c)`, `B = asinh(hi/c)`, `c = param > 0`:
    /// spacing about `c·(B − A)/(n − 1)` near 0, growing geometrically away from it.
    Sinh = 1,
    /// `x = tanh(A + (B − A) u)`, `A = atanh(lo)`, `B = atanh(hi)`, `−1 < lo, hi < 1`: nodes
    /// crowd toward ±1.
    Tanh = 2,
    /// `x = lo + c · sinh(B u)`, `B = asinh((hi − lo)/c)`, `c = param > 0`: [`Mapping::Sinh`]
    /// moved to start at `lo` — spacing about `c·B/(n − 1)` next to `lo`, growing geometrically
    /// away from it (the profile table's `η` axis, whose nodes crowd toward `η = 1`).
    SinhFromLo = 3,
}

impl Mapping {
    const fn from_u32(m: u32) -> Option<Self> {
        match m {
            0 => Some(Self::Linear),
            1 => Some(Self::Sinh),
            2 => Some(Self::Tanh),
            3 => Some(Self::SinhFromLo),
            _ => None,
        }
    }
}

/// One axis of a table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// Number of nodes, `≥ 1`.
    pub count: u32,
    /// Node placement.
    pub mapping: Mapping,
    /// Coordinate of the first node.
    pub lo: f32,
    /// Coordinate of the last node (`= lo` when `count = 1`).
    pub hi: f32,
    /// Mapping parameter (`c` of [`Mapping::Sinh`] and [`Mapping::SinhFromLo`]; `0` otherwise).
    pub param: f32,
}

impl Axis {
    const UNUSED: Self = Self {
        count: 0,
        mapping: Mapping::Linear,
        lo: 0.0,
        hi: 0.0,
        param: 0.0,
    };

    /// `(A, B)`: the bounds in the mapped variable.
    fn mapped_bounds(&self) -> (f32, f32) {
        match self.mapping {
            Mapping::Linear => (self.lo, self.hi),
            Mapping::Sinh => (
                math::asinh(self.lo / self.param),
                math::asinh(self.hi / self.param),
            ),
            Mapping::Tanh => (math::atanh(self.lo), math::atanh(self.hi)),
            Mapping::SinhFromLo => (0.0, math::asinh((self.hi - self.lo) / self.param)),
        }
    }

    /// Coordinate of node `i` (clamped to the last node). The first and last nodes are exactly
    /// `lo` and `hi`.
    pub fn node(&self, i: u32) -> f32 {
        if self.count <= 1 || i == 0 {
            return self.lo;
        }
        if i >= self.count - 1 {
            return self.hi;
        }
        let (a, b) = self.mapped_bounds();
        let v = a + (b - a) * (i as f32 / (self.count - 1) as f32);
        match self.mapping {
            Mapping::Linear => v,
            Mapping::Sinh => self.param * math::sinh(v),
            Mapping::Tanh => math::tanh(v),
            Mapping::SinhFromLo => self.lo + self.param * math::sinh(v),
        }
    }

    /// The cell holding `x` and the weight of its upper node: `(i, w)` with
    /// `0 ≤ i ≤ count − 2` and `w ∈ [0, 1]`, so the value is `(1 − w)·v[i] + w·v[i + 1]`.
    /// `x` outside `[lo, hi]` is clamped to the nearest end (`w` = 0 or 1); NaN gives `(0, 0)`;
    /// a one-node axis gives `(0, 0)` for every `x`. Never panics. For repeated lookups prepare
    /// a [`Locator`] once.
    pub fn locate(&self, x: f32) -> (usize, f32) {
        self.locator().locate(x)
    }

    /// The axis prepared for repeated [`Locator::locate`] calls (the mapped bounds computed once).
    pub fn locator(&self) -> Locator {
        let (a, b) = self.mapped_bounds();
        let cells = self.count.saturating_sub(1) as usize;
        Locator {
            mapping: self.mapping,
            lo: self.lo,
            hi: self.hi,
            inv_param: if matches!(self.mapping, Mapping::Sinh | Mapping::SinhFromLo) {
                1.0 / self.param
            } else {
                0.0
            },
            a,
            scale: if cells > 0 {
                cells as f32 / (b - a)
            } else {
                0.0
            },
            cells,
        }
    }
}

/// An [`Axis`] prepared for lookups: what [`Axis::locate`] computes per call, computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Locator {
    mapping: Mapping,
    lo: f32,
    hi: f32,
    inv_param: f32,
    a: f32,
    scale: f32,
    cells: usize,
}

impl Locator {
    /// As [`Axis::locate`].
    #[inline]
    pub fn locate(&self, x: f32) -> (usize, f32) {
        if self.cells == 0 || x.is_nan() || x <= self.lo {
            return (0, 0.0);
        }
        if x >= self.hi {
            return (self.cells - 1, 1.0);
        }
        let mapped = match self.mapping {
            Mapping::Linear => x,
            Mapping::Sinh => math::asinh_fast(x * self.inv_param),
            Mapping::Tanh => math::atanh(x),
            Mapping::SinhFromLo => math::asinh_fast((x - self.lo) * self.inv_param),
        };
        // `u` is finite and within [0, cells] up to rounding; the clamps absorb that rounding.
        let u = math::clamp((mapped - self.a) * self.scale, 0.0, self.cells as f32);
        let i = (u as usize).min(self.cells - 1);
        (i, math::clamp(u - i as f32, 0.0, 1.0))
    }
}

/// How a channel's stored f16 `s` becomes its value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// `v = scale · s`.
    Linear = 0,
    /// `v = scale · s · e^{−√(x² + y²)}` with `(x, y)` the coordinates of the table's last two
    /// axes: the stored part varies slowly where `v` falls exponentially with distance from the
    /// origin, so f16 keeps its relative precision over the whole dynamic range, and the
    /// exponential is exact at any query point (also beyond the table).
    ExpRadial = 1,
}

impl Encoding {
    const fn from_u32(e: u32) -> Option<Self> {
        match e {
            0 => Some(Self::Linear),
            1 => Some(Self::ExpRadial),
            _ => None,
        }
    }
}

/// One channel of a table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    /// Decoding rule.
    pub encoding: Encoding,
    /// Positive finite scale.
    pub scale: f32,
}

impl Channel {
    const UNUSED: Self = Self {
        encoding: Encoding::Linear,
        scale: 0.0,
    };
}

/// A table header, validated by [`Header::parse`] or written by [`Header::write`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Header {
    /// Format version: [`VERSION`] for up to four axes, [`VERSION_6_AXES`] for more,
    /// [`VERSION_16_CHANNELS`] for more than eight channels.
    pub version: u16,
    /// What the table holds.
    pub kind: Kind,
    /// Bytes before the payload (a multiple of 8).
    pub header_len: u32,
    /// Payload bytes: `2 × nodes × channels`.
    pub payload_len: u32,
    /// Axes in use, `1..=MAX_AXES`.
    pub axis_count: u8,
    /// Channels per node, `1..=MAX_CHANNELS`.
    pub channel_count: u8,
    /// FNV-1a 64 of the whole table with the checksum field read as zero.
    pub checksum: u64,
    /// Axes; slots `axis_count..` are unused (zero).
    pub axes: [Axis; MAX_AXES],
    /// Channels; slots `channel_count..` are unused (zero).
    pub channels: [Channel; MAX_CHANNELS],
    /// Bytes of provenance text after the fixed header.
    pub provenance_len: u32,
}

// The parser checks every length before reading, so these never see an index beyond the
// bytes; they read 0 there all the same, which leaves no panic path in the binary (size/no-panic).
const fn byte_at(b: &[u8], i: usize) -> u8 {
    if i < b.len() { b[i] } else { 0 }
}
const fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([byte_at(b, i), byte_at(b, i.saturating_add(1))])
}
const fn u32_at(b: &[u8], i: usize) -> u32 {
    (u16_at(b, i) as u32) | ((u16_at(b, i.saturating_add(2)) as u32) << 16)
}
const fn f32_at(b: &[u8], i: usize) -> f32 {
    f32::from_bits(u32_at(b, i))
}
const fn u64_at(b: &[u8], i: usize) -> u64 {
    (u32_at(b, i) as u64) | ((u32_at(b, i + 4) as u64) << 32)
}

impl Header {
    /// `Ok` if this is a `kind` table with `axes` axes and `channels` channels: the common part
    /// of the typed loaders' shape checks (`WrongKind`, then `BadDimensions`).
    pub const fn expect(&self, kind: Kind, axes: u8, channels: u8) -> Result<(), TableError> {
        if self.kind as u16 != kind as u16 {
            return Err(TableError::WrongKind {
                expected: kind,
                found: self.kind,
            });
        }
        if self.axis_count != axes || self.channel_count != channels {
            return Err(TableError::BadDimensions);
        }
        Ok(())
    }

    /// A header for `kind` with these axes and channels, the unused slots zero. The lengths and
    /// the checksum are filled in by [`Header::write`] and [`seal`]. `BadDimensions` if there
    /// are no or too many axes or channels. Never panics.
    pub fn new(kind: Kind, axes: &[Axis], channels: &[Channel]) -> Result<Self, TableError> {
        if axes.is_empty()
            || axes.len() > MAX_AXES
            || channels.is_empty()
            || channels.len() > MAX_CHANNELS
        {
            return Err(TableError::BadDimensions);
        }
        let mut h = Self {
            version: if channels.len() > V1_CHANNELS {
                VERSION_16_CHANNELS
            } else if axes.len() > V1_AXES {
                VERSION_6_AXES
            } else {
                VERSION
            },
            kind,
            header_len: 0,
            payload_len: 0,
            axis_count: axes.len() as u8,
            channel_count: channels.len() as u8,
            checksum: 0,
            axes: [Axis::UNUSED; MAX_AXES],
            channels: [Channel::UNUSED; MAX_CHANNELS],
            provenance_len: 0,
        };
        h.axes[..axes.len()].copy_from_slice(axes);
        h.channels[..channels.len()].copy_from_slice(channels);
        Ok(h)
    }

    /// The layout of this header's version.
    pub const fn layout(&self) -> Layout {
        match Layout::of(self.version) {
            Some(l) => l,
            None => Layout {
                axis_slots: V1_AXES,
                channel_slots: V1_CHANNELS,
            },
        }
    }

    /// Header length for a provenance text of `provenance_len` bytes in this header's version.
    pub const fn len_for(&self, provenance_len: usize) -> usize {
        Self::len_in(self.layout(), provenance_len)
    }

    const fn len_in(layout: Layout, provenance_len: usize) -> usize {
        (layout.fixed_len() + provenance_len).div_ceil(8) * 8
    }

    /// Parses and validates a header: magic, version, kind, lengths, dimensions with checked
    /// arithmetic, axes and channels, and that `bytes` holds exactly header plus payload.
    /// Does not read the payload or the checksum (see [`Table::try_from_bytes`]). `const`, so an
    /// embedded table's header is checked at compile time. Never panics.
    pub const fn parse(b: &[u8]) -> Result<Self, TableError> {
        if b.len() < FIXED_HEADER_LEN {
            return Err(TableError::TooShort);
        }
        let mut i = 0;
        while i < 8 {
            if b[i] != MAGIC[i] {
                return Err(TableError::BadMagic);
            }
            i += 1;
        }
        let version = u16_at(b, 8);
        let Some(layout) = Layout::of(version) else {
            return Err(TableError::UnsupportedVersion(version));
        };
        if b.len() < layout.fixed_len() {
            return Err(TableError::TooShort);
        }
        let kind = match Kind::from_u16(u16_at(b, 10)) {
            Some(k) => k,
            None => return Err(TableError::UnknownKind(u16_at(b, 10))),
        };
        let header_len = u32_at(b, 12);
        let payload_len = u32_at(b, 16);
        let axis_count = b[20];
        let channel_count = b[21];
        if u16_at(b, 22) != 0 {
            return Err(TableError::BadDimensions);
        }
        let provenance_len = u32_at(b, layout.provenance_len_at());
        if provenance_len as usize > MAX_PROVENANCE {
            return Err(TableError::BadProvenance);
        }
        if header_len as usize != Self::len_in(layout, provenance_len as usize)
            || header_len as usize > b.len()
        {
            return Err(TableError::BadHeaderLength);
        }
        if axis_count == 0
            || axis_count as usize > layout.axis_slots
            || channel_count == 0
            || channel_count as usize > layout.channel_slots
        {
            return Err(TableError::BadDimensions);
        }
        let mut axes = [Axis::UNUSED; MAX_AXES];
        let mut nodes: usize = 1;
        let mut a = 0;
        while a < layout.axis_slots {
            let at = AXES_AT + a * AXIS_LEN;
            let count = u32_at(b, at);
            let mapping = u32_at(b, at + 4);
            let (lo, hi, param) = (f32_at(b, at + 8), f32_at(b, at + 12), f32_at(b, at + 16));
            let reserved = u32_at(b, at + 20);
            let bad = Err(TableError::BadAxis(a as u8));
            if a >= axis_count as usize {
                if count != 0
                    || mapping != 0
                    || u32_at(b, at + 8) != 0
                    || u32_at(b, at + 12) != 0
                    || u32_at(b, at + 16) != 0
                    || reserved != 0
                {
                    return bad;
                }
                a += 1;
                continue;
            }
            let Some(mapping) = Mapping::from_u32(mapping) else {
                return bad;
            };
            if count == 0 || reserved != 0 || !lo.is_finite() || !hi.is_finite() {
                return bad;
            }
            if (count == 1 && lo != hi) || (count > 1 && lo >= hi) {
                return bad;
            }
            let param_ok = match mapping {
                Mapping::Linear => param == 0.0,
                Mapping::Sinh | Mapping::SinhFromLo => param.is_finite() && param > 0.0,
                Mapping::Tanh => param == 0.0 && lo > -1.0 && hi < 1.0,
            };
            if !param_ok {
                return bad;
            }
            nodes = match nodes.checked_mul(count as usize) {
                Some(n) if n <= MAX_NODES => n,
                _ => return Err(TableError::SizeOverflow),
            };
            axes[a] = Axis {
                count,
                mapping,
                lo,
                hi,
                param,
            };
            a += 1;
        }
        let mut channels = [Channel::UNUSED; MAX_CHANNELS];
        let mut c = 0;
        while c < layout.channel_slots {
            let at = layout.channels_at() + c * CHANNEL_LEN;
            let (encoding, scale) = (u32_at(b, at), f32_at(b, at + 4));
            if c >= channel_count as usize {
                if encoding != 0 || u32_at(b, at + 4) != 0 {
                    return Err(TableError::BadChannel(c as u8));
                }
                c += 1;
                continue;
            }
            let Some(encoding) = Encoding::from_u32(encoding) else {
                return Err(TableError::BadChannel(c as u8));
            };
            if !(scale.is_finite() && scale > 0.0) {
                return Err(TableError::BadChannel(c as u8));
            }
            channels[c] = Channel { encoding, scale };
            c += 1;
        }
        // nodes ≤ 2^24 and channels ≤ 16, so this fits in u32 without overflow.
        let expected = nodes * channel_count as usize * 2;
        if payload_len as usize != expected {
            return Err(TableError::BadPayloadLength);
        }
        let total = header_len as usize + expected;
        if b.len() < total {
            return Err(TableError::Truncated);
        }
        if b.len() > total {
            return Err(TableError::TrailingBytes);
        }
        Ok(Self {
            version,
            kind,
            header_len,
            payload_len,
            axis_count,
            channel_count,
            checksum: u64_at(b, CHECKSUM_AT),
            axes,
            channels,
            provenance_len,
        })
    }

    /// Nodes in the table (product of the used axes' counts).
    pub fn nodes(&self) -> usize {
        let mut n = 1usize;
        for a in &self.axes[..self.axis_count as usize] {
            n = n.saturating_mul(a.count as usize);
        }
        n
    }

    /// Writes this header (checksum field zero) and `provenance` into `out`, which must be exactly
    /// [`Header::len_for`]`(provenance.len())` bytes. The baker appends the payload and then calls
    /// [`seal`]. `header_len`, `payload_len` and `provenance_len` are computed here, not taken
    /// from `self`. Errors if the result would not parse.
    pub fn write(&self, provenance: &str, out: &mut [u8]) -> Result<(), TableError> {
        let layout = self.layout();
        let header_len = self.len_for(provenance.len());
        if provenance.len() > MAX_PROVENANCE {
            return Err(TableError::BadProvenance);
        }
        if out.len() != header_len {
            return Err(TableError::BadHeaderLength);
        }
        out.fill(0);
        let payload_len = self
            .nodes()
            .checked_mul(self.channel_count as usize * 2)
            .and_then(|n| u32::try_from(n).ok())
            .ok_or(TableError::SizeOverflow)?;
        out[..8].copy_from_slice(&MAGIC);
        out[8..10].copy_from_slice(&self.version.to_le_bytes());
        out[10..12].copy_from_slice(&(self.kind as u16).to_le_bytes());
        out[12..16].copy_from_slice(&(header_len as u32).to_le_bytes());
        out[16..20].copy_from_slice(&payload_len.to_le_bytes());
        out[20] = self.axis_count;
        out[21] = self.channel_count;
        if self.axis_count as usize > layout.axis_slots {
            return Err(TableError::BadDimensions);
        }
        for (i, a) in self.axes[..(self.axis_count as usize).min(layout.axis_slots)]
            .iter()
            .enumerate()
        {
            let at = AXES_AT + i * AXIS_LEN;
            out[at..at + 4].copy_from_slice(&a.count.to_le_bytes());
            out[at + 4..at + 8].copy_from_slice(&(a.mapping as u32).to_le_bytes());
            out[at + 8..at + 12].copy_from_slice(&a.lo.to_le_bytes());
            out[at + 12..at + 16].copy_from_slice(&a.hi.to_le_bytes());
            out[at + 16..at + 20].copy_from_slice(&a.param.to_le_bytes());
        }
        if self.channel_count as usize > layout.channel_slots {
            return Err(TableError::BadDimensions);
        }
        for (i, c) in self.channels[..(self.channel_count as usize).min(layout.channel_slots)]
            .iter()
            .enumerate()
        {
            let at = layout.channels_at() + i * CHANNEL_LEN;
            out[at..at + 4].copy_from_slice(&(c.encoding as u32).to_le_bytes());
            out[at + 4..at + 8].copy_from_slice(&c.scale.to_le_bytes());
        }
        let (len_at, text_at) = (layout.provenance_len_at(), layout.fixed_len());
        out[len_at..len_at + 4].copy_from_slice(&(provenance.len() as u32).to_le_bytes());
        out[text_at..text_at + provenance.len()].copy_from_slice(provenance.as_bytes());
        Ok(())
    }
}

/// FNV-1a 64 of `bytes`, reading the eight checksum bytes (offset 24) as zero.
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (i, &b) in bytes.iter().enumerate() {
        let b = if (CHECKSUM_AT..CHECKSUM_AT + 8).contains(&i) {
            0
        } else {
            b
        };
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Writes the checksum of a complete table into its header. Does nothing to bytes shorter than
/// the fixed header.
pub fn seal(bytes: &mut [u8]) {
    if bytes.len() >= FIXED_HEADER_LEN {
        let h = checksum(bytes);
        bytes[CHECKSUM_AT..CHECKSUM_AT + 8].copy_from_slice(&h.to_le_bytes());
    }
}

/// The f16 bits that store `x` (round to nearest even; overflow gives ±inf, which the loader
/// rejects). The one encoder the baker uses.
pub fn encode_f16(x: f32) -> u16 {
    half::f16::from_f32(x).to_bits()
}

/// The value of f16 bits. Finite values (all a validated table holds) are decoded by moving
/// the exponent and mantissa into f32 position and rescaling by 2¹¹², which is exact for normal
/// and subnormal f16 alike and a handful of integer operations on any target; infinities and
/// NaN go through `half`. Equal to `half::f16::to_f32` for every finite pattern (tested).
#[inline]
pub fn decode_f16(bits: u16) -> f32 {
    if bits & 0x7c00 == 0x7c00 {
        return half::f16::from_bits(bits).to_f32();
    }
    let magnitude = f32::from_bits(u32::from(bits & 0x7fff) << 13) * 5.192_297e33;
    if bits & 0x8000 != 0 {
        -magnitude
    } else {
        magnitude
    }
}

/// A validated table: header plus the bytes it describes.
#[derive(Clone, Copy, Debug)]
pub struct Table<'a> {
    header: Header,
    bytes: &'a [u8],
}

impl<'a> Table<'a> {
    /// Validates everything: the header (see [`Header::parse`]), the checksum, that every
    /// payload value is finite, that the provenance is UTF-8, and for a [`Kind::Density`] table
    /// that channel 0 (the density) is non-negative. `O(size)`; never panics.
    #[cfg(feature = "runtime-loading")]
    pub fn try_from_bytes(bytes: &'a [u8]) -> Result<Self, TableError> {
        let header = Header::parse(bytes)?;
        let table = Self { header, bytes };
        if core::str::from_utf8(table.provenance_bytes()).is_err() {
            return Err(TableError::BadProvenance);
        }
        if checksum(bytes) != header.checksum {
            return Err(TableError::ChecksumMismatch);
        }
        let channels = header.channel_count as usize;
        for (i, pair) in table.payload().chunks_exact(2).enumerate() {
            let bits = u16::from_le_bytes([pair[0], pair[1]]);
            if bits & 0x7c00 == 0x7c00 {
                return Err(TableError::NonFinite(i as u32));
            }
            let nonnegative = header.kind == Kind::Density && i % channels == 0;
            if nonnegative && bits & 0x8000 != 0 && bits != 0x8000 {
                return Err(TableError::Negative(i as u32));
            }
        }
        Ok(table)
    }

    /// Validates the header only (see [`Header::parse`]); `const`, for tables embedded with
    /// `include_bytes!` whose payload and checksum the test suite verifies with
    /// [`Table::try_from_bytes`]. Never panics.
    pub const fn try_from_trusted_bytes(bytes: &'a [u8]) -> Result<Self, TableError> {
        match Header::parse(bytes) {
            Ok(header) => Ok(Self { header, bytes }),
            Err(e) => Err(e),
        }
    }

    /// The header.
    pub const fn header(&self) -> &Header {
        &self.header
    }

    /// The whole table's bytes.
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// The same header over other bytes. The owned holders ([`crate::owned`]) pass the very
    /// bytes the table was validated in, read through their own shared copy; any other bytes
    /// give wrong (never unsafe or panicking) lookups.
    pub(crate) const fn rebound<'b>(&self, bytes: &'b [u8]) -> Table<'b> {
        Table {
            header: self.header,
            bytes,
        }
    }

    fn provenance_bytes(&self) -> &'a [u8] {
        let start = self.header.layout().fixed_len();
        let end = start + self.header.provenance_len as usize;
        self.bytes.get(start..end).unwrap_or(&[])
    }

    /// The command and parameters that made the table (empty if not UTF-8, which
    /// [`Table::try_from_bytes`] rejects).
    pub fn provenance(&self) -> &'a str {
        core::str::from_utf8(self.provenance_bytes()).unwrap_or("")
    }

    #[cfg(feature = "runtime-loading")]
    fn payload(&self) -> &'a [u8] {
        self.bytes
            .get(self.header.header_len as usize..)
            .unwrap_or(&[])
    }

    /// Stored f16 value at a flat index `node × channels + channel`, before scale and
    /// encoding; `0.0` beyond the payload.
    #[inline]
    pub fn stored(&self, flat: usize) -> f32 {
        let at = self.header.header_len as usize + 2 * flat;
        match self.bytes.get(at..at + 2) {
            Some(p) => decode_f16(u16::from_le_bytes([p[0], p[1]])),
            None => 0.0,
        }
    }

    /// The `N` stored f16 values from flat index `flat` on (before scale and encoding; one
    /// bounds check for all of them), zeros beyond the payload.
    #[inline]
    pub fn stored_run<const N: usize>(&self, flat: usize) -> [f32; N] {
        let at = self.header.header_len as usize + 2 * flat;
        match self.bytes.get(at..at + 2 * N) {
            Some(p) => {
                let mut out = [0.0; N];
                for (o, b) in out.iter_mut().zip(p.chunks_exact(2)) {
                    *o = decode_f16(u16::from_le_bytes([b[0], b[1]]));
                }
                out
            }
            None => [0.0; N],
        }
    }

    /// Flat node index of `idx` (row-major, last axis fastest), or `None` if out of range.
    pub fn node_index(&self, idx: &[u32]) -> Option<usize> {
        let n = self.header.axis_count as usize;
        if idx.len() != n {
            return None;
        }
        let mut flat = 0usize;
        for (a, &i) in self.header.axes[..n].iter().zip(idx) {
            if i >= a.count {
                return None;
            }
            flat = flat * a.count as usize + i as usize;
        }
        Some(flat)
    }

    /// Decoded value of `channel` at node `idx` (scale and encoding applied), or `0.0` when out
    /// of range.
    pub fn value(&self, idx: &[u32], channel: usize) -> f32 {
        let (Some(node), Some(c)) = (
            self.node_index(idx),
            self.header.channels[..self.header.channel_count as usize].get(channel),
        ) else {
            return 0.0;
        };
        let s = self.stored(node * self.header.channel_count as usize + channel) * c.scale;
        match c.encoding {
            Encoding::Linear => s,
            Encoding::ExpRadial => {
                let n = idx.len();
                if n < 2 {
                    return s;
                }
                let x = self.header.axes[n - 2].node(idx[n - 2]);
                let y = self.header.axes[n - 1].node(idx[n - 1]);
                s * math::exp(-math::sqrt(x * x + y * y))
            }
        }
    }
}
