//! Bakes the second-collision density tables (`tables/density.tbl`) by quadrature, in the
//! kernel's own format (`translucent::table`): the kernel's header writer, f16 encoder and
//! checksum make the bytes, so reader and writer cannot drift.
//!
//! Deterministic: every node is an independent quadrature, so the bytes do not depend on the
//! thread count, and the same command regenerates the committed table bit for bit.

use crate::density::second_collisions;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use translucent::table::{self, Axis, Channel, Encoding, Header, Kind, Mapping};

/// Where the nodes of a density table sit, and the quadrature that fills them.
#[derive(Clone, Debug, PartialEq)]
pub struct DensityGrid {
    /// `g` axis.
    pub g: Axis,
    /// `ρ` axis (`lo = 0`).
    pub rho: Axis,
    /// `z` axis.
    pub z: Axis,
    /// Simpson intervals of each node's quadrature.
    pub intervals: usize,
}

/// An axis with the nodes of `mapping` between `lo` and `hi`.
pub fn axis(count: u32, mapping: Mapping, lo: f32, hi: f32, param: f32) -> Axis {
    Axis {
        count,
        mapping,
        lo,
        hi,
        param,
    }
}

/// The default `g` nodes: the paper's range (−0.9 to 0.95), 36 nodes on a tanh map, denser
/// toward ±1 where the density changes fastest with `g`. `baker density-report` measures the
/// error at the midpoints; with the paper's 20 uniform nodes the error between slices was
/// 4–5 times larger near the ends and dominated the table's error.
pub fn default_g_axis() -> Axis {
    axis(36, Mapping::Tanh, -0.9, 0.95, 0.0)
}

impl DensityGrid {
    /// The default set (chosen by `baker density-report`): [`default_g_axis`],
    /// `ρ ∈ [0, 20]` × `z ∈ [−20, 20]` on sinh maps of scale 0.05 mfp, 64 × 112 nodes.
    pub fn default_set() -> Self {
        Self {
            g: default_g_axis(),
            rho: axis(64, Mapping::Sinh, 0.0, 20.0, 0.05),
            z: axis(112, Mapping::Sinh, -20.0, 20.0, 0.05),
            intervals: 1024,
        }
    }

    /// Checks the grid before any work: the kernel's header rules for each axis, `g` inside
    /// `(−1, 1)`, `ρ` starting at 0, at least two `ρ` and `z` nodes, at least 2 intervals.
    pub fn validate(&self) -> Result<(), String> {
        let lin = Channel {
            encoding: Encoding::Linear,
            scale: 1.0,
        };
        for (name, a) in [("g", &self.g), ("rho", &self.rho), ("z", &self.z)] {
            Header::new(Kind::Density, &[*a], &[lin])
                .map_err(|e| format!("--{name} {}: {e}", axis_arg(a)))?;
        }
        if !(self.g.lo > -1.0 && self.g.hi < 1.0) {
            return Err(format!("--g {}: g must lie in (-1, 1)", axis_arg(&self.g)));
        }
        if self.rho.lo != 0.0 || self.rho.count < 2 {
            return Err(format!(
                "--rho {}: rho must start at 0 and have at least 2 nodes",
                axis_arg(&self.rho)
            ));
        }
        if self.z.count < 2 {
            return Err(format!(
                "--z {}: z needs at least 2 nodes",
                axis_arg(&self.z)
            ));
        }
        if self.intervals < 2 {
            return Err("--intervals must be at least 2".into());
        }
        Ok(())
    }

    /// Command-line arguments of `baker bake-density` that make this grid.
    pub fn args(&self) -> String {
        format!(
            "--g {} --rho {} --z {} --intervals {}",
            axis_arg(&self.g),
            axis_arg(&self.rho),
            axis_arg(&self.z),
            self.intervals
        )
    }
}

/// `count:mapping:lo:hi[:param]`, the syntax of [`parse_axis`].
pub fn axis_arg(a: &Axis) -> String {
    let m = match a.mapping {
        Mapping::Linear => "linear",
        Mapping::Sinh => "sinh",
        Mapping::Tanh => "tanh",
        Mapping::SinhFromLo => "sinh-from-lo",
    };
    if matches!(a.mapping, Mapping::Sinh | Mapping::SinhFromLo) {
        format!("{}:{m}:{:?}:{:?}:{:?}", a.count, a.lo, a.hi, a.param)
    } else {
        format!("{}:{m}:{:?}:{:?}", a.count, a.lo, a.hi)
    }
}

/// Parses `count:mapping:lo:hi[:param]` (`mapping` one of `linear`, `sinh`, `tanh`,
/// `sinh-from-lo`; `param` is the sinh scale).
pub fn parse_axis(s: &str) -> Result<Axis, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad =
        || format!("axis {s:?}: expected count:mapping:lo:hi[:param], e.g. 80:sinh:0:20:0.25");
    if parts.len() < 4 || parts.len() > 5 {
        return Err(bad());
    }
    let count: u32 = parts[0].parse().map_err(|_| bad())?;
    let mapping = match parts[1] {
        "linear" => Mapping::Linear,
        "sinh" => Mapping::Sinh,
        "tanh" => Mapping::Tanh,
        "sinh-from-lo" => Mapping::SinhFromLo,
        _ => return Err(bad()),
    };
    let num = |t: &str| t.parse::<f32>().map_err(|_| bad());
    let (lo, hi) = (num(parts[2])?, num(parts[3])?);
    let param = if parts.len() == 5 {
        num(parts[4])?
    } else {
        0.0
    };
    Ok(axis(count, mapping, lo, hi, param))
}

/// Node values of one `g` slice: `(d₂, m_ρ, m_z)` per node, `ρ`-major, by quadrature with
/// `intervals` Simpson intervals. `m` is the mean direction after the second scatter, `g` times
/// the mean arrival direction. At `ρ = 0` the quadrature (which needs `ρ > 0`) is evaluated at
/// `ρ = 1e−9`, where `d₂` has converged to its axis value to well below f16 precision.
pub fn slice_values(
    g: f64,
    rho: &Axis,
    z: &Axis,
    intervals: usize,
    threads: usize,
    done: &AtomicUsize,
) -> Vec<[f64; 3]> {
    let (nr, nz) = (rho.count as usize, z.count as usize);
    let zs: Vec<f64> = (0..z.count).map(|j| z.node(j) as f64).collect();
    let mut out = vec![[0.0; 3]; nr * nz];
    let threads = threads.max(1);
    let rows_per = nr.div_ceil(threads);
    std::thread::scope(|s| {
        for (c, rows) in out.chunks_mut(rows_per * nz).enumerate() {
            let zs = &zs;
            s.spawn(move || {
                for (k, v) in rows.iter_mut().enumerate() {
                    let (i, j) = (c * rows_per + k / nz, k % nz);
                    let r = (rho.node(i as u32) as f64).max(1e-9);
                    let q = second_collisions(g, r, zs[j], intervals);
                    *v = [q.d2d, g * q.mean_dir[0], g * q.mean_dir[1]];
                    if j + 1 == nz {
                        done.fetch_add(1, Ordering::Relaxed);
                    }
                }
            });
        }
    });
    out
}

/// Encodes node values (all slices, `g`-major) as a density table with the kernel's writer.
/// Channel 0 stores `q = d₂ · e^{√(ρ² + z²)}` scaled so its largest value is 2¹⁵: f16 keeps its
/// full relative precision (normal numbers) down to `1.9e−9` of the largest. Only nodes next
/// to the axis behind the entry point, where `d₂ → 0` like `ρ`, fall below that (into f16
/// subnormals); `bake-density` prints the worst error. Channels 1–2 store `m` unscaled.
pub fn encode_density(
    g: &Axis,
    rho: &Axis,
    z: &Axis,
    values: &[[f64; 3]],
    provenance: &str,
) -> Result<Vec<u8>, String> {
    let (nr, nz) = (rho.count as usize, z.count as usize);
    if values.len() != g.count as usize * nr * nz {
        return Err("node count does not match the axes".into());
    }
    let envelope = |k: usize| {
        let (i, j) = ((k / nz) % nr, k % nz);
        let (r, zz) = (rho.node(i as u32) as f64, z.node(j as u32) as f64);
        (r * r + zz * zz).sqrt().exp()
    };
    let qmax = values
        .iter()
        .enumerate()
        .map(|(k, v)| v[0] * envelope(k))
        .fold(0.0, f64::max);
    let scale = if qmax > 0.0 { qmax / 32768.0 } else { 1.0 };
    let lin = Channel {
        encoding: Encoding::Linear,
        scale: 1.0,
    };
    let channels = [
        Channel {
            encoding: Encoding::ExpRadial,
            scale: scale as f32,
        },
        lin,
        lin,
    ];
    let header =
        Header::new(Kind::Density, &[*g, *rho, *z], &channels).map_err(|e| e.to_string())?;
    // Divide by the scale actually stored (f32), so decoding multiplies back exactly that.
    let scale = f64::from(scale as f32);
    let stored = values.iter().enumerate().flat_map(|(k, v)| {
        let q = v[0] * envelope(k) / scale;
        [q, v[1], v[2]]
    });
    let bytes = table_bytes(&header, provenance, stored)?;
    translucent::DensityTable::try_from_bytes(&bytes).map_err(|e| format!("baked table: {e}"))?;
    Ok(bytes)
}

/// A complete sealed table: `header` written with the kernel's writer, then `stored` (the
/// values before scale and encoding, node-major, channels interleaved) as f16 with the kernel's
/// encoder. The one way the baker writes tables.
pub fn table_bytes(
    header: &Header,
    provenance: &str,
    stored: impl IntoIterator<Item = f64>,
) -> Result<Vec<u8>, String> {
    let mut bytes = vec![0u8; header.len_for(provenance.len())];
    header
        .write(provenance, &mut bytes)
        .map_err(|e| e.to_string())?;
    for x in stored {
        bytes.extend_from_slice(&table::encode_f16(x as f32).to_le_bytes());
    }
    table::seal(&mut bytes);
    Ok(bytes)
}

/// What [`bake_density`] measured.
#[derive(Clone, Debug)]
pub struct BakeStats {
    /// Wall time, seconds.
    pub seconds: f64,
    /// Worst relative error of a node's `d₂` after f16 storage against its f64 value, over
    /// nodes off the axis (on the axis behind the entry point `d₂` is 0).
    pub quant_rel_d2: f64,
    /// Mean relative f16 error of `d₂` weighted by `d₂`: `Σ|Δd₂| / Σd₂` over the nodes.
    pub quant_mean_d2: f64,
    /// Worst absolute f16 error of a lobe component.
    pub quant_abs_lobe: f64,
}

/// Bakes every slice of `grid`; calls `progress(done_rows, total_rows, seconds)` now and then.
pub fn bake_density(
    grid: &DensityGrid,
    threads: usize,
    provenance: &str,
    mut progress: impl FnMut(u64, u64, f64),
) -> Result<(Vec<u8>, BakeStats), String> {
    let start = Instant::now();
    let total = (grid.g.count * grid.rho.count) as u64;
    let done = AtomicUsize::new(0);
    let mut values = Vec::new();
    for k in 0..grid.g.count {
        let g = grid.g.node(k) as f64;
        std::thread::scope(|s| {
            let h = s.spawn(|| slice_values(g, &grid.rho, &grid.z, grid.intervals, threads, &done));
            while !h.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(100));
                progress(
                    done.load(Ordering::Relaxed) as u64,
                    total,
                    start.elapsed().as_secs_f64(),
                );
            }
            values.extend(h.join().expect("bake thread panicked"));
        });
    }
    progress(total, total, start.elapsed().as_secs_f64());
    let bytes = encode_density(&grid.g, &grid.rho, &grid.z, &values, provenance)?;
    let t = translucent::DensityTable::try_from_bytes(&bytes).map_err(|e| e.to_string())?;
    let (mut worst, mut sum_abs, mut sum, mut worst_lobe) = (0.0f64, 0.0, 0.0, 0.0f64);
    let (nr, nz) = (grid.rho.count, grid.z.count);
    for (k, v) in values.iter().enumerate() {
        let k = k as u32;
        let idx = [k / (nr * nz), (k / nz) % nr, k % nz];
        let d = t.table().value(&idx, 0) as f64;
        if idx[1] > 0 {
            worst = worst.max((d / v[0] - 1.0).abs());
        }
        sum_abs += (d - v[0]).abs();
        sum += v[0];
        for (c, &m) in v.iter().enumerate().skip(1) {
            worst_lobe = worst_lobe.max((t.table().value(&idx, c) as f64 - m).abs());
        }
    }
    Ok((
        bytes,
        BakeStats {
            seconds: start.elapsed().as_secs_f64(),
            quant_rel_d2: worst,
            quant_mean_d2: sum_abs / sum,
            quant_abs_lobe: worst_lobe,
        },
    ))
}
