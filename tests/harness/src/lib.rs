//! Bodies of the fuzz targets. `fuzz/` calls them under libFuzzer (nightly); the stable test
//! suite (`tests/tests/fuzz_regressions.rs`) replays every committed corpus and crash input
//! through them, so a crash found once stays fixed.
//!
//! `table`: arbitrary bytes into the table loader. Input byte 0 selects the mode: even values
//! parse the rest as is; odd values build a valid header (dimensions, axes, encodings and scales
//! from the input) over a payload from the input, sealed, so parsing reaches the payload checks
//! and the lookups see arbitrary values. Whatever loads is then looked up at coordinates taken
//! from the input. Nothing may panic; every lookup must be finite, with `d₂ ≥ 0` and `g_P < 1`.

use translucent::table;
use translucent::{DensityTable, default_density};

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
    let mapping = |m: u8| match m % 3 {
        0 => table::Mapping::Linear,
        1 => table::Mapping::Sinh,
        _ => table::Mapping::Tanh,
    };
    let ax = |count: u32, m: u8, lo: f32, hi: f32, param: f32| table::Axis {
        count,
        mapping: mapping(m),
        lo,
        hi,
        param,
    };
    let unused_ch = table::Channel {
        encoding: table::Encoding::Linear,
        scale: 0.0,
    };
    let mut channels = [unused_ch; table::MAX_CHANNELS];
    for (c, ch) in channels.iter_mut().take(3).enumerate() {
        *ch = table::Channel {
            encoding: if b(1) >> c & 1 == 1 {
                table::Encoding::ExpRadial
            } else {
                table::Encoding::Linear
            },
            scale: f(2 + 4 * c),
        };
    }
    let (ng, nr, nz) = (
        1 + b(14) as u32 % 3,
        2 + b(15) as u32 % 4,
        2 + b(16) as u32 % 4,
    );
    let header = table::Header {
        kind: table::Kind::Density,
        header_len: 0,
        payload_len: 0,
        axis_count: 3,
        channel_count: 3,
        checksum: 0,
        axes: [
            ax(ng, b(17), f(18), f(22), 0.0),
            ax(nr, b(26), f(27), f(31), f(35)),
            ax(nz, b(39), f(40), f(44), f(48)),
            ax(0, 0, 0.0, 0.0, 0.0),
        ],
        channels,
        provenance_len: 0,
    };
    let mut bytes = vec![0u8; table::Header::len_for(0)];
    if header.write("", &mut bytes).is_err() {
        return;
    }
    let values = (ng * nr * nz * 3) as usize;
    bytes.extend((0..2 * values).map(|i| b(52 + i)));
    table::seal(&mut bytes);
    if let Ok(t) = DensityTable::try_from_bytes(&bytes) {
        check(&t, rest);
    }
    check(&default_density(), rest);
}
