//! The table format and the density lookup: the embedded default set validates, every kind of
//! damage to a table is a typed error (never a panic), lookups match the quadrature and behave
//! at and beyond every edge, and bakes are reproducible.

use baker::bake::{self, DensityGrid, axis};
use std::sync::atomic::AtomicUsize;
use translucent::table::{self, Kind, Mapping, Table, TableError};
use translucent::{DensityTable, SecondScatter, default_density};

/// A small two-slice table made by the baker's writer.
fn small_table() -> Vec<u8> {
    let g = axis(2, Mapping::Linear, 0.0, 0.5, 0.0);
    let rho = axis(6, Mapping::Sinh, 0.0, 4.0, 0.5);
    let z = axis(8, Mapping::Sinh, -4.0, 6.0, 0.5);
    let mut values = Vec::new();
    for k in 0..2 {
        values.extend(bake::slice_values(
            g.node(k) as f64,
            &rho,
            &z,
            256,
            1,
            &AtomicUsize::new(0),
        ));
    }
    bake::encode_density(&g, &rho, &z, &values, "test table").unwrap()
}

#[test]
fn embedded_default_validates_completely() {
    let t = default_density();
    let full = DensityTable::try_from_bytes(t.table().bytes()).expect("embedded table is valid");
    assert_eq!(full.table().header(), t.table().header());
    let prov = t.table().provenance();
    assert!(prov.contains("bake-density"), "provenance: {prov}");
    assert_eq!(t.g_range(), (-0.9, 0.95));
    // A quarter of the paper's 7.5 MB at most.
    assert!(t.table().bytes().len() <= 7_500_000 / 4);
}

#[test]
fn embedded_default_is_what_its_provenance_command_bakes() {
    // The full bake takes seconds in release; here one slice of the default grid is rebaked and
    // compared with the embedded slice value by value (the CI compares the whole file's bytes).
    let t = default_density();
    let grid = DensityGrid::default_set();
    let h = *t.table().header();
    assert_eq!(
        (h.axes[0], h.axes[1], h.axes[2]),
        (grid.g, grid.rho, grid.z)
    );
    let k = 7;
    let v = bake::slice_values(
        grid.g.node(k) as f64,
        &grid.rho,
        &grid.z,
        grid.intervals,
        2,
        &AtomicUsize::new(0),
    );
    let scale = h.channels[0].scale as f64;
    let nz = grid.z.count as usize;
    for (n, val) in v.iter().enumerate() {
        let (i, j) = ((n / nz) as f64, (n % nz) as f64);
        let (r, z) = (grid.rho.node(i as u32) as f64, grid.z.node(j as u32) as f64);
        let q = val[0] * (r * r + z * z).sqrt().exp() / scale;
        let flat = (k as usize * grid.rho.count as usize * nz + n) * 3;
        for (c, x) in [q, val[1], val[2]].into_iter().enumerate() {
            let stored = t.table().stored(flat + c);
            assert_eq!(
                stored.to_bits(),
                table::decode_f16(table::encode_f16(x as f32)).to_bits(),
                "node {n} channel {c}"
            );
        }
    }
}

#[test]
fn bake_bytes_do_not_depend_on_thread_count() {
    let mut grid = DensityGrid::default_set();
    grid.g = axis(2, Mapping::Linear, -0.3, 0.6, 0.0);
    grid.rho = axis(10, Mapping::Sinh, 0.0, 5.0, 0.25);
    grid.z = axis(12, Mapping::Sinh, -5.0, 5.0, 0.25);
    grid.intervals = 128;
    let a = bake::bake_density(&grid, 1, "p", |_, _, _| {}).unwrap().0;
    let b = bake::bake_density(&grid, 3, "p", |_, _, _| {}).unwrap().0;
    assert_eq!(a, b);
}

#[test]
fn every_truncation_and_extension_is_an_error() {
    let bytes = small_table();
    DensityTable::try_from_bytes(&bytes).unwrap();
    for len in 0..bytes.len() {
        let e = Table::try_from_bytes(&bytes[..len]).unwrap_err();
        assert!(
            matches!(
                e,
                TableError::TooShort | TableError::BadHeaderLength | TableError::Truncated
            ),
            "len {len}: {e:?}"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        Table::try_from_bytes(&longer).unwrap_err(),
        TableError::TrailingBytes
    );
}

#[test]
fn every_single_bit_flip_is_detected() {
    let bytes = small_table();
    let mut damaged = bytes.clone();
    for i in 0..bytes.len() {
        for bit in [0, 3, 7] {
            damaged[i] ^= 1 << bit;
            assert!(
                DensityTable::try_from_bytes(&damaged).is_err(),
                "byte {i} bit {bit} undetected"
            );
            damaged[i] ^= 1 << bit;
        }
    }
}

/// Rewrites one header field or payload value and reseals, so the checksum passes and the
/// specific check must catch it.
fn resealed(mut bytes: Vec<u8>, at: usize, new: &[u8]) -> Vec<u8> {
    bytes[at..at + new.len()].copy_from_slice(new);
    table::seal(&mut bytes);
    bytes
}

#[test]
fn each_header_check_has_its_typed_error() {
    let b = small_table();
    let hl = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let cases: Vec<(usize, Vec<u8>, TableError)> = vec![
        (0, b"TRNSLCNX".to_vec(), TableError::BadMagic),
        (
            8,
            4u16.to_le_bytes().to_vec(),
            TableError::UnsupportedVersion(4),
        ),
        // Version 2 has six axis slots: version-1 bytes read that way have the wrong header
        // length for their provenance. Version 3 also has sixteen channel slots: its
        // provenance length falls inside this table's provenance text (more than 4096).
        (8, 2u16.to_le_bytes().to_vec(), TableError::BadHeaderLength),
        (8, 3u16.to_le_bytes().to_vec(), TableError::BadProvenance),
        (10, 9u16.to_le_bytes().to_vec(), TableError::UnknownKind(9)),
        (12, 8u32.to_le_bytes().to_vec(), TableError::BadHeaderLength),
        (
            12,
            u32::MAX.to_le_bytes().to_vec(),
            TableError::BadHeaderLength,
        ),
        (
            16,
            1u32.to_le_bytes().to_vec(),
            TableError::BadPayloadLength,
        ),
        (20, [0u8].to_vec(), TableError::BadDimensions),
        (20, [5u8].to_vec(), TableError::BadDimensions),
        (21, [9u8].to_vec(), TableError::BadDimensions),
        // axis 1 count 0; mapping 7; lo NaN; lo > hi; sinh parameter 0
        (32 + 24, 0u32.to_le_bytes().to_vec(), TableError::BadAxis(1)),
        (
            32 + 24 + 4,
            7u32.to_le_bytes().to_vec(),
            TableError::BadAxis(1),
        ),
        (
            32 + 24 + 8,
            f32::NAN.to_le_bytes().to_vec(),
            TableError::BadAxis(1),
        ),
        (
            32 + 24 + 8,
            9.0f32.to_le_bytes().to_vec(),
            TableError::BadAxis(1),
        ),
        (
            32 + 24 + 16,
            0.0f32.to_le_bytes().to_vec(),
            TableError::BadAxis(1),
        ),
        // an unused axis slot that is not zero
        (
            32 + 3 * 24,
            1u32.to_le_bytes().to_vec(),
            TableError::BadAxis(3),
        ),
        // huge counts: the product overflows
        (
            32,
            u32::MAX.to_le_bytes().to_vec(),
            TableError::SizeOverflow,
        ),
        // channel 0 encoding 5; channel 1 scale −1; an unused channel slot set
        (128, 5u32.to_le_bytes().to_vec(), TableError::BadChannel(0)),
        (
            128 + 8 + 4,
            (-1.0f32).to_le_bytes().to_vec(),
            TableError::BadChannel(1),
        ),
        (
            128 + 4 * 8,
            1u32.to_le_bytes().to_vec(),
            TableError::BadChannel(4),
        ),
        (
            192,
            5000u32.to_le_bytes().to_vec(),
            TableError::BadProvenance,
        ),
        (196, [0xff].to_vec(), TableError::BadProvenance),
        // payload: +inf in a lobe channel, NaN, a negative density
        (
            hl + 2,
            0x7c00u16.to_le_bytes().to_vec(),
            TableError::NonFinite(1),
        ),
        (
            hl + 6,
            0x7e01u16.to_le_bytes().to_vec(),
            TableError::NonFinite(3),
        ),
        (
            hl + 6,
            0xbc00u16.to_le_bytes().to_vec(),
            TableError::Negative(3),
        ),
    ];
    for (at, new, want) in cases {
        let got = DensityTable::try_from_bytes(&resealed(b.clone(), at, &new)).unwrap_err();
        assert_eq!(got, want, "bytes {new:x?} at {at}");
    }
    // Wrong kind: a valid table of the other kind.
    let other = resealed(b.clone(), 10, &2u16.to_le_bytes());
    assert_eq!(
        DensityTable::try_from_bytes(&other).unwrap_err(),
        TableError::WrongKind {
            expected: Kind::Density,
            found: Kind::Coefficients
        }
    );
    // Damage without resealing: the checksum.
    let mut c = b.clone();
    c[hl + 10] ^= 0x01;
    assert_eq!(
        DensityTable::try_from_bytes(&c).unwrap_err(),
        TableError::ChecksumMismatch
    );
    // Errors print a message.
    assert!(format!("{}", TableError::ChecksumMismatch).contains("corrupted"));
}

#[test]
fn lookup_matches_the_quadrature_in_the_energy_region() {
    // Energy-weighted mean relative error of d₂ at the table's own g nodes (spatial
    // interpolation only), against the quadrature at points drawn from the density.
    // `baker density-report` prints these for all grids; this guards the default table.
    let t = default_density();
    for k in [0u32, 10, 20, 35] {
        let g = t.table().header().axes[0].node(k) as f64;
        let r = baker::density_report::reference(g, 1500, 7 + k as u64, 2);
        let e = baker::density_report::interp_error(&r, |rho, z| {
            let s = t.density(g as f32, rho as f32, z as f32);
            [s.d2 as f64, s.lobe[0] as f64, s.lobe[1] as f64]
        });
        println!(
            "g = {g:.4}: mean rel {:.2e}, p99 {:.2e}, lobe {:.2e}",
            e.mean_rel, e.p99_rel, e.mean_lobe
        );
        assert!(e.mean_rel < 0.05 && e.mean_lobe < 0.01, "g = {g}: {e:?}");
    }
}

#[test]
fn table_integrates_to_one() {
    // ∫₀^∞∫ d₂ dz dρ = 1 (every photon collides a second time in the infinite medium). The
    // lookup integrated on a fine grid over ρ ∈ [0, 30], z ∈ [−30, 30], including the decay
    // beyond the table: within 1 % (interpolation error of a few 1e−3 plus the quadrature of the
    // integral itself).
    let t = default_density();
    for g in [-0.9f32, -0.3, 0.0, 0.5, 0.8, 0.95] {
        let s = t.slice(g);
        let mut total = 0.0f64;
        // Midpoint rule on a sinh-spaced grid.
        let n = 1200;
        let map = |u: f64, hi: f64| 0.05 * (u * (hi / 0.05).asinh()).sinh();
        for i in 0..n {
            let (r0, r1) = (
                map(i as f64 / n as f64, 30.0),
                map((i + 1) as f64 / n as f64, 30.0),
            );
            for j in 0..2 * n {
                let u0 = j as f64 / n as f64 - 1.0;
                let u1 = (j + 1) as f64 / n as f64 - 1.0;
                let (z0, z1) = (
                    u0.signum() * map(u0.abs(), 30.0),
                    u1.signum() * map(u1.abs(), 30.0),
                );
                let d = s.at((0.5 * (r0 + r1)) as f32, (0.5 * (z0 + z1)) as f32).d2 as f64;
                total += d * (r1 - r0) * (z1 - z0);
            }
        }
        println!("g = {g}: ∫∫ d₂ = {total:.5}");
        assert!((total - 1.0).abs() < 0.01, "g = {g}: {total}");
    }
}

#[test]
fn lookup_edges_are_continuous_finite_and_non_negative() {
    let t = default_density();
    let h = *t.table().header();
    for g in [-0.9f32, 0.3, 0.95] {
        let s = t.slice(g);
        // NaN gives zero; ρ is a distance.
        assert_eq!(s.at(f32::NAN, 1.0), SecondScatter::ZERO);
        assert_eq!(s.at(1.0, f32::NAN), SecondScatter::ZERO);
        assert_eq!(s.at(-0.7, 0.4), s.at(0.7, 0.4));
        // Infinities: no density, finite lobe.
        for (r, z) in [
            (f32::INFINITY, 0.0),
            (0.0, f32::INFINITY),
            (1.0, f32::NEG_INFINITY),
        ] {
            let v = s.at(r, z);
            assert_eq!(v.d2, 0.0);
            assert!(v.lobe.iter().all(|x| x.is_finite()) && v.g_p < 1.0);
        }
        // Across the table's ρ and z edges the value is continuous, and beyond them it decays.
        let (rmax, zmin, zmax) = (h.axes[1].hi, h.axes[2].lo, h.axes[2].hi);
        for &(r, z, dr, dz) in &[
            (rmax, 0.3f32, 1.0f32, 0.0f32),
            (0.4, zmax, 0.0, 1.0),
            (0.4, zmin, 0.0, -1.0),
        ] {
            let at = s.at(r, z).d2;
            let eps = 1e-3;
            let inside = s.at(r - eps * dr, z - eps * dz).d2;
            let outside = s.at(r + eps * dr, z + eps * dz).d2;
            assert!(at > 0.0 && outside > 0.0, "g {g} ({r}, {z}): {at}");
            assert!(
                (inside / at - 1.0).abs() < 2e-3 && (outside / at - 1.0).abs() < 2e-3,
                "g {g} edge ({r}, {z}): {inside} {at} {outside}"
            );
            let mut prev = at;
            for k in 1..40 {
                let step = k as f32 * 2.0;
                let v = s.at(r + step * dr, z + step * dz).d2;
                assert!(
                    v >= 0.0 && v <= prev,
                    "g {g}: no decay at step {step}: {v} > {prev}"
                );
                prev = v;
            }
        }
        // Subnormal and huge coordinates are fine.
        for (r, z) in [
            (1e-40f32, 1e-40f32),
            (0.0, -0.0),
            (f32::MAX, f32::MAX),
            (3e38, -3e38),
        ] {
            let v = s.at(r, z);
            assert!(
                v.d2.is_finite() && v.d2 >= 0.0 && v.g_p < 1.0,
                "({r}, {z}): {v:?}"
            );
        }
        // Per-volume density is finite even on the axis.
        let axis = s.at(0.0, 1.0);
        assert!(axis.d2 > 0.0 && axis.per_volume(0.0).is_finite());
        assert_eq!(axis.per_volume(f32::NAN), 0.0);
    }
    // g outside the table's range uses the end slices; NaN g uses the first slice.
    assert_eq!(t.density(0.99, 0.5, 0.5), t.density(0.95, 0.5, 0.5));
    assert_eq!(t.density(-1.0, 0.5, 0.5), t.density(-0.9, 0.5, 0.5));
    assert_eq!(t.density(f32::NAN, 0.5, 0.5), t.density(-0.9, 0.5, 0.5));
}

#[test]
fn lookup_at_nodes_returns_the_node_values_and_interpolates_between_slices() {
    let t = default_density();
    let h = *t.table().header();
    for (k, i, j) in [
        (3u32, 0u32, 100u32),
        (10, 5, 70),
        (35, 63, 111),
        (0, 40, 20),
    ] {
        let (g, r, z) = (h.axes[0].node(k), h.axes[1].node(i), h.axes[2].node(j));
        let v = t.density(g, r, z);
        let node = t.table().value(&[k, i, j], 0);
        assert!((v.d2 / node - 1.0).abs() < 1e-5, "{v:?} vs {node}");
        assert!((v.lobe[1] - t.table().value(&[k, i, j], 2)).abs() < 1e-6);
    }
    // Halfway between two g slices: the mean of their stored parts.
    let (g0, g1) = (h.axes[0].node(9), h.axes[0].node(10));
    let (a, b) = (t.density(g0, 0.5, 0.8), t.density(g1, 0.5, 0.8));
    let mid = t.density(0.5 * (g0 + g1), 0.5, 0.8);
    let (_, w) = h.axes[0].locate(0.5 * (g0 + g1));
    let expect = (1.0 - w) * a.d2 + w * b.d2;
    assert!(
        (mid.d2 / expect - 1.0).abs() < 1e-5,
        "{} vs {expect}",
        mid.d2
    );
}

#[test]
fn axis_mappings_round_trip() {
    for a in [
        axis(80, Mapping::Sinh, 0.0, 20.0, 0.25),
        axis(144, Mapping::Sinh, -20.0, 20.0, 0.25),
        axis(20, Mapping::Tanh, -0.9, 0.95, 0.0),
        axis(7, Mapping::Linear, -1.0, 3.0, 0.0),
        axis(5, Mapping::SinhFromLo, 1.0, 1.5, 0.1),
        axis(30, Mapping::SinhFromLo, -2.0, 40.0, 0.01),
    ] {
        assert_eq!(a.node(0), a.lo);
        assert_eq!(a.node(a.count - 1), a.hi);
        for i in 0..a.count - 1 {
            let (x0, x1) = (a.node(i), a.node(i + 1));
            assert!(x1 > x0);
            let (c, w) = a.locate(x0);
            assert!(
                (c == i as usize && w < 1e-4) || (c + 1 == i as usize && w > 1.0 - 1e-4),
                "{a:?} node {i}: {c} {w}"
            );
            let (c, w) = a.locate(0.5 * (x0 + x1));
            assert_eq!(c, i as usize);
            assert!(w > 0.0 && w < 1.0);
        }
        assert_eq!(a.locate(f32::NAN), (0, 0.0));
        assert_eq!(a.locate(f32::NEG_INFINITY), (0, 0.0));
        assert_eq!(a.locate(f32::INFINITY), (a.count as usize - 2, 1.0));
    }
    let one = axis(1, Mapping::Linear, 0.3, 0.3, 0.0);
    assert_eq!(one.locate(0.9), (0, 0.0));
    assert_eq!(one.node(5), 0.3);
}

/// `SinhFromLo` is the sinh map moved to start at `lo`: its nodes are `lo` plus those of a sinh
/// axis from 0 over `[0, hi − lo]`, and the first spacing is about `c·B/(n − 1)`.
#[test]
fn sinh_from_lo_is_a_shifted_sinh_axis() {
    let shifted = axis(5, Mapping::SinhFromLo, 1.0, 1.5, 0.1);
    let from_zero = axis(5, Mapping::Sinh, 0.0, 0.5, 0.1);
    for i in 0..5 {
        let (a, b) = (shifted.node(i), 1.0 + from_zero.node(i));
        assert!((a - b).abs() < 1e-6, "node {i}: {a} vs {b}");
    }
    let expect = 1.0 + 0.1 * (5.0f32.asinh() / 4.0).sinh();
    assert!((shifted.node(1) - expect).abs() < 1e-6);
    // Crowded toward lo: each spacing larger than the one before.
    for i in 1..4 {
        assert!(shifted.node(i + 1) - shifted.node(i) > shifted.node(i) - shifted.node(i - 1));
    }
}

#[test]
fn f16_decode_matches_half_for_every_bit_pattern() {
    for bits in 0..=u16::MAX {
        let ours = table::decode_f16(bits);
        let reference = half::f16::from_bits(bits).to_f32();
        assert!(
            ours.to_bits() == reference.to_bits() || (ours.is_nan() && reference.is_nan()),
            "{bits:#06x}: {ours} vs {reference}"
        );
    }
}

/// Version 3 (sixteen channel slots) is written only for more than eight channels, round-trips
/// through the writer and the parser, and still bounds the channel count.
#[test]
fn version_3_holds_up_to_sixteen_channels() {
    use translucent::table::{Channel, Encoding, Header};
    let lin = Channel {
        encoding: Encoding::Linear,
        scale: 1.0,
    };
    let axes = [axis(3, Mapping::Linear, 0.0, 1.0, 0.0)];
    for (channels, version) in [
        (8, table::VERSION),
        (9, table::VERSION_16_CHANNELS),
        (16, table::VERSION_16_CHANNELS),
    ] {
        let h = Header::new(Kind::Profile, &axes, &vec![lin; channels]).unwrap();
        assert_eq!(h.version, version, "{channels} channels");
        let bytes = bake::table_bytes(&h, "v3 test", (0..3 * channels).map(|i| i as f64)).unwrap();
        let t = Table::try_from_bytes(&bytes).unwrap();
        assert_eq!(t.header().channel_count as usize, channels);
        assert_eq!(t.header().version, version);
        let fixed = if channels > 8 { 308 } else { 196 };
        assert_eq!(t.header().layout().fixed_len(), fixed);
    }
    assert_eq!(
        Header::new(Kind::Profile, &axes, &[lin; 17]).unwrap_err(),
        TableError::BadDimensions
    );
    // A version-3 table declaring 17 channels.
    let h = Header::new(Kind::Profile, &axes, &[lin; 10]).unwrap();
    let bytes = bake::table_bytes(&h, "v3 test", (0..30).map(|i| i as f64)).unwrap();
    assert_eq!(
        Table::try_from_bytes(&resealed(bytes, 21, &[17])).unwrap_err(),
        TableError::BadDimensions
    );
}
