//! Output files of `baker simulate`, written atomically (temporary file, then rename), so an
//! interrupted run leaves no half-written file.
//!
//! `summary.csv`: `theta_i_deg,order,estimator,reflectance,stderr`, `order` in
//! `1, 2, 3+, all, truncated`, `estimator` in `analog, nee` (the truncated energy is a property
//! of the walk, written once, under `analog`). `orders.csv`: the same for every order class when
//! `--orders` asks for more than three.
//!
//! `bssrdf.bin` — format `translucent-sim-bssrdf 1`: a UTF-8 header of `key value` lines ending
//! with the line `end`, then little-endian `f32` values: the BSSRDF
//! `value[theta_i][class][r][theta_s][theta_o][phi_o]` in 1/(mfp²·sr) per unit incident power,
//! then its standard error in the same layout. Keys: `baker_version, albedo, g, eta,
//! theta_i_deg, transmission, r, theta_s_deg, detector_radius_frac, detector_radius_max,
//! theta_o_bins, phi_o_bins, classes, photons, seed, max_order, skip_attenuation, units,
//! layout`; lists are comma-separated, numbers in shortest round-trip form.

use super::grid::Grid;
use super::{AngleResult, Estimate, Material, Output};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// The format line of `bssrdf.bin`.
pub const MAGIC: &str = "translucent-sim-bssrdf 1";

/// Write `bytes` to `path` through a temporary file in the same folder and a rename; creates
/// the folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The CSV of reflectances (`summary.csv`).
pub fn summary_csv(out: &Output) -> String {
    let mut s = String::from("theta_i_deg,order,estimator,reflectance,stderr\n");
    for a in &out.angles {
        let mut row = |order: &str, est: &str, e: super::Estimate| {
            let _ = writeln!(
                s,
                "{:?},{order},{est},{:e},{:e}",
                a.theta_i_deg, e.value, e.stderr
            );
        };
        for (i, est) in ["analog", "nee"].into_iter().enumerate() {
            let per = if i == 0 { &a.analog } else { &a.nee };
            row("1", est, per[0]);
            row("2", est, per[1]);
            row("3+", est, a.ge3[i]);
            row("all", est, a.all[i]);
        }
        row("truncated", "analog", a.truncated);
    }
    s
}

/// The CSV of every order class (`orders.csv`).
pub fn orders_csv(out: &Output) -> String {
    let mut s = String::from("theta_i_deg,order,estimator,reflectance,stderr\n");
    for a in &out.angles {
        for (est, per) in [("analog", &a.analog), ("nee", &a.nee)] {
            for (label, e) in out.config.class_labels().iter().zip(per.iter()) {
                let _ = writeln!(
                    s,
                    "{:?},{label},{est},{:e},{:e}",
                    a.theta_i_deg, e.value, e.stderr
                );
            }
        }
    }
    s
}

/// The bytes of `bssrdf.bin`; `None` without a grid.
pub fn bssrdf_bin(out: &Output) -> Option<Vec<u8>> {
    let c = &out.config;
    let g = c.grid.as_ref()?;
    let mut h = String::new();
    let kv: [(&str, String); 19] = [
        ("baker_version", env!("CARGO_PKG_VERSION").to_string()),
        ("albedo", format!("{:?}", c.material.albedo)),
        ("g", format!("{:?}", c.material.g)),
        ("eta", format!("{:?}", c.material.eta)),
        ("theta_i_deg", list(&c.theta_i_deg)),
        (
            "transmission",
            list(
                &out.angles
                    .iter()
                    .map(|a| a.transmission)
                    .collect::<Vec<_>>(),
            ),
        ),
        ("r", list(&g.r)),
        ("theta_s_deg", list(&g.theta_s_deg)),
        (
            "detector_radius_frac",
            format!("{:?}", g.detector_radius_frac),
        ),
        (
            "detector_radius_max",
            format!("{:?}", g.detector_radius_max),
        ),
        ("theta_o_bins", g.theta_o_bins.to_string()),
        ("phi_o_bins", g.phi_o_bins.to_string()),
        ("classes", c.class_labels().join(",")),
        ("photons", c.photons_used().to_string()),
        ("seed", c.seed.to_string()),
        ("max_order", c.max_order.to_string()),
        ("skip_attenuation", format!("{:?}", c.skip_attenuation)),
        ("units", "1/(mfp^2 sr) per unit incident power".to_string()),
        (
            "layout",
            "f32le value[theta_i][class][r][theta_s][theta_o][phi_o], then stderr alike"
                .to_string(),
        ),
    ];
    let _ = writeln!(h, "{MAGIC}");
    for (k, v) in kv {
        let _ = writeln!(h, "{k} {v}");
    }
    h.push_str("end\n");
    let mut bytes = h.into_bytes();
    for a in &out.angles {
        bytes.extend(a.bssrdf.iter().flat_map(|&v| (v as f32).to_le_bytes()));
    }
    for a in &out.angles {
        bytes.extend(
            a.bssrdf_stderr
                .iter()
                .flat_map(|&v| (v as f32).to_le_bytes()),
        );
    }
    Some(bytes)
}

/// Write `summary.csv`, `orders.csv` (more than three classes) and `bssrdf.bin` (with a grid).
pub fn write_all(out: &Output, dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    if let Some(b) = bssrdf_bin(out) {
        write_atomic(&dir.join("bssrdf.bin"), &b)?;
    }
    if out.config.orders > 3 {
        write_atomic(&dir.join("orders.csv"), orders_csv(out).as_bytes())?;
    }
    write_atomic(&dir.join("profile.csv"), profile_csv(out).as_bytes())?;
    write_atomic(&dir.join("azimuth.csv"), azimuth_csv(out).as_bytes())?;
    write_atomic(&dir.join("direction.csv"), direction_csv(out).as_bytes())?;
    write_atomic(&dir.join("summary.csv"), summary_csv(out).as_bytes())
}

/// The CSV columns `single,double,multiple,single_se,double_se,multiple_se` of one escape cell
/// (`per` cells per class): the sums of the classes 1, 2 and ≥ 3, their standard errors added in
/// quadrature.
fn by_order(e: &[Estimate], classes: usize, per: usize, cell: usize) -> String {
    let mut out = [(0.0f64, 0.0f64); 3];
    for c in 0..classes {
        let x = e[c * per + cell];
        let o = &mut out[c.min(2)];
        o.0 += x.value;
        o.1 = o.1.hypot(x.stderr);
    }
    format!(
        "{:e},{:e},{:e},{:e},{:e},{:e}",
        out[0].0, out[1].0, out[2].0, out[0].1, out[1].1, out[2].1
    )
}

/// One escape binning as CSV: per incidence angle and cell, `theta_i`, the cell's own columns
/// (`label`, matching `columns`), then the six order columns of [`by_order`].
fn cells_csv(
    out: &Output,
    columns: &str,
    cells: usize,
    tally: impl Fn(&AngleResult) -> &[Estimate],
    label: impl Fn(usize) -> String,
) -> String {
    let mut s =
        format!("theta_i,{columns},single,double,multiple,single_se,double_se,multiple_se\n");
    for a in &out.angles {
        for cell in 0..cells {
            let v = by_order(tally(a), out.config.orders, cells, cell);
            s += &format!("{},{},{v}\n", a.theta_i_deg, label(cell));
        }
    }
    s
}

/// `profile.csv`: the analog escapes per radial bin of `crate::radial` (the binning of
/// `baker profile`), per incidence angle, orders 1, 2 and ≥ 3, energy per unit incident power,
/// with standard errors; the last row of each angle (`r_hi = inf`) is everything beyond 1000 mfp.
pub fn profile_csv(out: &Output) -> String {
    use crate::radial;
    cells_csv(
        out,
        "r_lo,r_hi",
        radial::RADIAL_BINS + 1,
        |a| &a.profile,
        |k| {
            let (lo, hi) = radial::radial_edges(k);
            format!("{},{}", radial::edge_text(lo), radial::edge_text(hi))
        },
    )
}

/// `azimuth.csv`: the analog escapes per radius band × θs sector of `crate::radial`, as
/// `profile.csv`.
pub fn azimuth_csv(out: &Output) -> String {
    use crate::radial;
    cells_csv(
        out,
        "r_lo,r_hi,theta_s_lo,theta_s_hi",
        radial::AZIMUTH_CELLS,
        |a| &a.azimuth,
        |cell| {
            let (lo, hi) = radial::band_edges(cell / radial::SECTORS);
            let sector = (cell % radial::SECTORS) as f64 * 30.0;
            format!(
                "{},{},{},{}",
                radial::edge_text(lo),
                radial::edge_text(hi),
                sector,
                sector + 30.0
            )
        },
    )
}

/// `direction.csv`: the analog escapes per radius band × exit direction (`θo` band × `ψ`
/// sector) of `crate::radial`, as `profile.csv`.
pub fn direction_csv(out: &Output) -> String {
    use crate::radial;
    cells_csv(
        out,
        "r_lo,r_hi,theta_o_lo,theta_o_hi,psi_lo,psi_hi",
        radial::DIRECTION_CELLS,
        |a| &a.direction,
        |cell| {
            let (lo, hi) = radial::band_edges(cell / radial::DIRECTIONS);
            let (t0, t1, p0, p1) = radial::direction_edges(cell % radial::DIRECTIONS);
            format!(
                "{},{},{t0},{t1},{p0},{p1}",
                radial::edge_text(lo),
                radial::edge_text(hi)
            )
        },
    )
}

/// A `bssrdf.bin` read back.
#[derive(Clone, Debug)]
pub struct SimFile {
    /// The material.
    pub material: Material,
    /// Incidence angles, degrees.
    pub theta_i_deg: Vec<f64>,
    /// Entry transmission per angle.
    pub transmission: Vec<f64>,
    /// The grid.
    pub grid: Grid,
    /// Order class labels.
    pub classes: Vec<String>,
    /// Photons per angle.
    pub photons: u64,
    /// Seed.
    pub seed: u64,
    /// Values, layout as in the file.
    pub value: Vec<f32>,
    /// Standard errors, same layout.
    pub stderr: Vec<f32>,
}

impl SimFile {
    /// Index of `(angle, class, r, θs, θo, φo)` in `value`/`stderr`.
    pub fn index(
        &self,
        angle: usize,
        class: usize,
        ir: usize,
        is: usize,
        it: usize,
        ip: usize,
    ) -> usize {
        (angle * self.classes.len() + class) * self.grid.bins() + self.grid.index(ir, is, it, ip)
    }

    /// Parse the bytes of a `bssrdf.bin`.
    pub fn parse(bytes: &[u8]) -> Result<SimFile, String> {
        let end = bytes
            .windows(5)
            .position(|w| w == b"\nend\n")
            .ok_or("no header end line: not a bssrdf.bin or truncated")?;
        let header = std::str::from_utf8(&bytes[..end]).map_err(|_| "header is not UTF-8")?;
        let mut lines = header.lines();
        if lines.next() != Some(MAGIC) {
            return Err(format!("first line is not {MAGIC:?}"));
        }
        let kv: std::collections::HashMap<&str, &str> =
            lines.filter_map(|l| l.split_once(' ')).collect();
        let get = |k: &str| kv.get(k).copied().ok_or(format!("header lacks {k}"));
        let num = |k: &str| -> Result<f64, String> {
            get(k)?.parse().map_err(|_| format!("bad number for {k}"))
        };
        let nums = |k: &str| -> Result<Vec<f64>, String> {
            get(k)?
                .split(',')
                .map(|x| x.parse().map_err(|_| format!("bad list for {k}")))
                .collect()
        };
        let int = |k: &str| -> Result<u64, String> {
            get(k)?.parse().map_err(|_| format!("bad integer for {k}"))
        };
        let grid = Grid {
            r: nums("r")?,
            theta_s_deg: nums("theta_s_deg")?,
            detector_radius_frac: num("detector_radius_frac")?,
            detector_radius_max: num("detector_radius_max")?,
            theta_o_bins: int("theta_o_bins")? as usize,
            phi_o_bins: int("phi_o_bins")? as usize,
        };
        grid.validate()?;
        let f = SimFile {
            material: Material {
                albedo: num("albedo")?,
                g: num("g")?,
                eta: num("eta")?,
            },
            theta_i_deg: nums("theta_i_deg")?,
            transmission: nums("transmission")?,
            classes: get("classes")?.split(',').map(String::from).collect(),
            photons: int("photons")?,
            seed: int("seed")?,
            grid,
            value: Vec::new(),
            stderr: Vec::new(),
        };
        let n = f
            .theta_i_deg
            .len()
            .checked_mul(f.classes.len())
            .and_then(|x| x.checked_mul(f.grid.bins()))
            .ok_or("sizes overflow")?;
        let payload = &bytes[end + 5..];
        if Some(payload.len()) != n.checked_mul(8) {
            return Err(format!(
                "payload has {} bytes, the header implies {}",
                payload.len(),
                n * 8
            ));
        }
        let floats: Vec<f32> = payload
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        let (value, stderr) = floats.split_at(n);
        Ok(SimFile {
            value: value.to_vec(),
            stderr: stderr.to_vec(),
            ..f
        })
    }

    /// Read and parse a file.
    pub fn read(path: &Path) -> Result<SimFile, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        SimFile::parse(&bytes).map_err(|e| format!("{}: {e}", path.display()))
    }
}
