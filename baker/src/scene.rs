//! Scene files and scene bakes (`baker bake-scene`): the materials a game ships, baked into one
//! blob that holds exactly what they need (`translucent::scene` documents the blob).
//!
//! ## Scene file
//! UTF-8 text, one material per line; `#` starts a comment; blank lines are ignored.
//! ```text
//! units mm                      # optional, before any material: the scene unit (m, cm, mm, um); default m
//! # name    σt (r,g,b)/unit          albedo (r,g,b)        g     η
//! marble    0.164,0.26,1.192/mm      0.95,0.95,0.95        0.3   1.3
//! jade      2.1/cm                   0.99                  0.5   1.6
//! ```
//! - `name`: 1 to 32 bytes, no whitespace, unique in the file.
//! - `σt`: one value (grey) or three, comma-separated, then `/` and the length unit they are per
//!   (`m`, `cm`, `mm`, `um`); finite and `> 0`. Stored per scene unit.
//! - albedo: one or three values in `[0, 1]`.
//! - `g` in `(−1, 1)`, `η = n_inside/n_outside`, finite and `> 0`.
//!
//! Every error names the line, the field, what was expected and what was found.
//!
//! ## What a bake does
//! One density table per distinct `g` (the default spatial grid, a single `g` slice by the same
//! quadrature as `bake-density`), and per distinct channel `(g, α, η)` a fit of `(a, b, p)` on
//! its own simulation ([`crate::coefficients::fit_material`]; seeded from the channel's values,
//! so the same material fits the same in any scene). Materials sharing a `g` share a table;
//! channels sharing `(g, α, η)` share a fit (`σt` only scales lengths).

use crate::bake::{self, DensityGrid};
use crate::coefficients::{self, Fit};
use crate::sim::Material as SimMaterial;
use std::collections::BTreeMap;
use std::time::Instant;
use translucent::scene::{HEADER_LEN, MAGIC, NAME_LEN, RECORD_LEN, VERSION};
use translucent::table::{self, Mapping};

/// A length unit of the scene file, in metres.
pub fn unit_metres(u: &str) -> Option<f64> {
    match u {
        "m" => Some(1.0),
        "cm" => Some(1e-2),
        "mm" => Some(1e-3),
        "um" => Some(1e-6),
        _ => None,
    }
}

/// One material of a scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSpec {
    /// Name.
    pub name: String,
    /// `σt` per scene unit.
    pub sigma_t: [f64; 3],
    /// Albedo per channel.
    pub albedo: [f64; 3],
    /// HG `g`.
    pub g: f64,
    /// Relative index.
    pub eta: f64,
}

/// A parsed scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSpec {
    /// Metres per scene unit.
    pub metres_per_unit: f64,
    /// The materials, in file order.
    pub materials: Vec<MaterialSpec>,
}

fn values(field: &str, token: &str, line: usize) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = token.split(',').collect();
    let parse = |t: &str| {
        t.parse::<f64>()
            .map_err(|_| format!("line {line}: {field}: expected a number, found {t:?}"))
    };
    match parts.as_slice() {
        [a] => {
            let v = parse(a)?;
            Ok([v; 3])
        }
        [a, b, c] => Ok([parse(a)?, parse(b)?, parse(c)?]),
        _ => Err(format!(
            "line {line}: {field}: expected one value or three comma-separated (r,g,b), found {token:?}"
        )),
    }
}

/// Parses one material line (the scene file's syntax) with the scene unit `metres_per_unit`.
pub fn parse_material(
    text: &str,
    line: usize,
    metres_per_unit: f64,
) -> Result<MaterialSpec, String> {
    let fields: Vec<&str> = text.split_whitespace().collect();
    if fields.len() != 5 {
        return Err(format!(
            "line {line}: expected 5 fields `name sigma_t/unit albedo g eta`, found {}: {text:?}",
            fields.len()
        ));
    }
    let name = fields[0];
    if name.len() > NAME_LEN {
        return Err(format!(
            "line {line}: name: at most {NAME_LEN} bytes, found {} ({name:?})",
            name.len()
        ));
    }
    let Some((sigma, unit)) = fields[1].rsplit_once('/') else {
        return Err(format!(
            "line {line}: sigma_t: expected values followed by /unit (e.g. 0.16,0.26,1.19/mm), found {:?}",
            fields[1]
        ));
    };
    let Some(per) = unit_metres(unit) else {
        return Err(format!(
            "line {line}: sigma_t: expected a unit m, cm, mm or um after '/', found {unit:?}"
        ));
    };
    let sigma = values("sigma_t", sigma, line)?;
    if let Some(s) = sigma.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(format!(
            "line {line}: sigma_t: expected finite values > 0, found {s}"
        ));
    }
    let albedo = values("albedo", fields[2], line)?;
    if let Some(a) = albedo.iter().find(|a| !(0.0..=1.0).contains(*a)) {
        return Err(format!(
            "line {line}: albedo: expected values in [0, 1], found {a}"
        ));
    }
    let number = |field: &str, t: &str| {
        t.parse::<f64>()
            .map_err(|_| format!("line {line}: {field}: expected a number, found {t:?}"))
    };
    let g = number("g", fields[3])?;
    if !(g > -1.0 && g < 1.0) {
        return Err(format!(
            "line {line}: g: expected a value in (-1, 1), found {g}"
        ));
    }
    let eta = number("eta", fields[4])?;
    if !(eta.is_finite() && eta > 0.0) {
        return Err(format!(
            "line {line}: eta: expected a finite value > 0, found {eta}"
        ));
    }
    // σt per `unit` → per scene unit: a scene unit holds metres_per_unit / per of them.
    let scale = metres_per_unit / per;
    Ok(MaterialSpec {
        name: name.to_string(),
        sigma_t: sigma.map(|s| s * scale),
        albedo,
        g,
        eta,
    })
}

/// Parses a scene file (module docs).
pub fn parse_scene(text: &str) -> Result<SceneSpec, String> {
    let mut metres_per_unit = 1.0;
    let mut materials: Vec<MaterialSpec> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let mut words = body.split_whitespace();
        if words.next() == Some("units") {
            let rest: Vec<&str> = words.collect();
            if !materials.is_empty() {
                return Err(format!(
                    "line {line}: units: must come before the first material"
                ));
            }
            metres_per_unit = match rest.as_slice() {
                [u] => unit_metres(u).ok_or_else(|| {
                    format!("line {line}: units: expected m, cm, mm or um, found {u:?}")
                })?,
                _ => {
                    return Err(format!(
                        "line {line}: units: expected one unit (m, cm, mm or um), found {body:?}"
                    ));
                }
            };
            continue;
        }
        let m = parse_material(body, line, metres_per_unit)?;
        if materials.iter().any(|o| o.name == m.name) {
            return Err(format!(
                "line {line}: name: {:?} is already defined",
                m.name
            ));
        }
        materials.push(m);
    }
    if materials.is_empty() {
        return Err("the scene lists no material".into());
    }
    if materials.len() > translucent::scene::MAX_MATERIALS as usize {
        return Err(format!(
            "the scene lists {} materials, at most {} fit in a blob",
            materials.len(),
            translucent::scene::MAX_MATERIALS
        ));
    }
    Ok(SceneSpec {
        metres_per_unit,
        materials,
    })
}

/// How to bake.
#[derive(Clone, Debug)]
pub struct BakeOptions {
    /// Photons per incidence angle per fit.
    pub photons: u64,
    /// Incidence angles pooled per fit.
    pub theta_i: Vec<f64>,
    /// Threads.
    pub threads: usize,
    /// The command that runs this bake, recorded in each table's provenance.
    pub command: String,
}

impl Default for BakeOptions {
    /// Four times the photons of a coefficient-table node, at its angles.
    fn default() -> Self {
        Self {
            photons: 40_000,
            theta_i: vec![0.0, 40.0, 70.0],
            threads: 2,
            command: "baker bake-scene".into(),
        }
    }
}

/// What a bake produced.
#[derive(Clone, Debug)]
pub struct Baked {
    /// The blob.
    pub bytes: Vec<u8>,
    /// Distinct `g`, in table order.
    pub gs: Vec<f32>,
    /// Bytes of each density table.
    pub table_bytes: Vec<usize>,
    /// Bytes of each profile table (one per distinct channel).
    pub profile_bytes: Vec<usize>,
    /// The fits, keyed by the channel's `(g, α, η)` as f32 bits.
    pub fits: Vec<([u32; 3], Fit)>,
    /// Seconds for the density tables and for the fits.
    pub seconds: (f64, f64),
}

/// The key of a channel: `(g, α, η)` as stored (f32 bits).
fn channel_key(g: f64, albedo: f64, eta: f64) -> [u32; 3] {
    [
        (g as f32).to_bits(),
        (albedo as f32).to_bits(),
        (eta as f32).to_bits(),
    ]
}

/// Seed of a channel's fit, from its values alone.
fn fit_seed(key: [u32; 3]) -> u64 {
    key.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &k| {
        (h ^ k as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Whether a fit is trusted: it counted at least 3 bins and `g ≥ −0.5` (where the study finds
/// the correlation; `translucent::extrapolate::G_VALID_MIN`).
pub fn fit_validated(f: &Fit) -> bool {
    f.used >= 3 && f.material.g >= f64::from(translucent::extrapolate::G_VALID_MIN)
}

/// Bakes `spec`; `progress` gets a step and a line per table and fit.
pub fn bake(
    spec: &SceneSpec,
    o: &BakeOptions,
    progress: &mut crate::progress::Progress,
) -> Result<Baked, String> {
    // Distinct g, in order of first use.
    let mut gs: Vec<f32> = Vec::new();
    for m in &spec.materials {
        if !gs.contains(&(m.g as f32)) {
            gs.push(m.g as f32);
        }
    }
    // Distinct channels.
    let mut keys: BTreeMap<[u32; 3], SimMaterial> = BTreeMap::new();
    for m in &spec.materials {
        for c in 0..3 {
            let key = channel_key(m.g, m.albedo[c], m.eta);
            keys.entry(key).or_insert(SimMaterial {
                albedo: f64::from(m.albedo[c] as f32),
                g: f64::from(m.g as f32),
                eta: f64::from(m.eta as f32),
            });
        }
    }
    let steps = (gs.len() + keys.len()) as u64;
    let t0 = Instant::now();
    let mut tables = Vec::new();
    for (k, &g) in gs.iter().enumerate() {
        let grid = DensityGrid {
            g: bake::axis(1, Mapping::Linear, g, g, 0.0),
            ..DensityGrid::default_set()
        };
        grid.validate()?;
        let provenance = format!(
            "{} (table {}: g = {g}, the grid of bake-density {}) (baker {})",
            o.command,
            k,
            grid.args(),
            env!("CARGO_PKG_VERSION")
        );
        let (bytes, _) = bake::bake_density(&grid, o.threads, &provenance, |_, _, _| {})?;
        progress.message(&format!(
            "bake-scene: density table {}/{} (g = {g}) {} bytes, {:.1} s",
            k + 1,
            gs.len(),
            bytes.len(),
            t0.elapsed().as_secs_f64()
        ));
        progress.step(k as u64 + 1, steps, "density tables");
        tables.push(bytes);
    }
    let density_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut fits = Vec::new();
    for (k, (key, mat)) in keys.iter().enumerate() {
        let fit =
            coefficients::fit_material(*mat, o.photons, &o.theta_i, fit_seed(*key), o.threads)?;
        progress.message(&format!(
            "bake-scene: fit {}/{} (g = {}, α = {}, η = {}): a = {:.4}, b = {:.4}, p = {:.4}, \
             error {:.3} (noise floor {:.3}), {} bins, {:.0} s",
            k + 1,
            keys.len(),
            mat.g as f32,
            mat.albedo as f32,
            mat.eta as f32,
            fit.coefficients.0,
            fit.coefficients.1,
            fit.coefficients.2,
            fit.error,
            fit.noise_floor,
            fit.used,
            t1.elapsed().as_secs_f64()
        ));
        fits.push((*key, fit));
        progress.step((gs.len() + k + 1) as u64, steps, "fits");
    }
    let fit_seconds = t1.elapsed().as_secs_f64();
    // One single-node profile table per distinct channel (in the order of `fits`), cut from
    // the default profiles.
    let profiles = keys
        .values()
        .enumerate()
        .map(|(k, mat)| profile_slice(mat, &format!("{} (profile table {k})", o.command)))
        .collect::<Result<Vec<_>, _>>()?;
    let bytes = encode(spec, &gs, &tables, &fits, &profiles)?;
    Ok(Baked {
        bytes,
        gs,
        table_bytes: tables.iter().map(Vec::len).collect(),
        profile_bytes: profiles.iter().map(Vec::len).collect(),
        fits,
        seconds: (density_seconds, fit_seconds),
    })
}

/// The default profile table (`tables/profiles.tbl`) interpolated at one channel, as a table
/// with one `(g, s, η)` node and the default `θi` and `r` axes; the `s` node is the kernel's own
/// `√(1 − α)` of the f32 albedo, so a lookup at the channel lands on it exactly.
pub fn profile_slice(mat: &SimMaterial, command: &str) -> Result<Vec<u8>, String> {
    let t = translucent::default_profiles();
    let h = t.table().header();
    let (g, albedo, eta) = (mat.g as f32, mat.albedo as f32, mat.eta as f32);
    let ch = t.prepare(g, albedo, eta);
    let s = translucent::math::sqrt_clamped(1.0 - albedo.clamp(0.0, 1.0));
    let single = |x: f32| bake::axis(1, Mapping::Linear, x, x, 0.0);
    let axes = [single(g), single(s), single(eta), h.axes[3], h.axes[4]];
    let mut values = Vec::new();
    for it in 0..h.axes[3].count {
        for ir in 0..h.axes[4].count {
            values.extend(t.node_values(&ch, it, ir).map(f64::from));
        }
    }
    let provenance = format!(
        "{command}: the default profiles at g = {g}, albedo = {albedo}, eta = {eta} (inside their axes: {}) (baker {})",
        ch.validated,
        env!("CARGO_PKG_VERSION")
    );
    let header = table::Header::new(
        table::Kind::Profile,
        &axes,
        &h.channels[..h.channel_count as usize],
    )
    .map_err(|e| e.to_string())?;
    bake::table_bytes(&header, &provenance, values)
}

/// Writes the blob (format in `translucent::scene`) and validates it with the kernel's loader:
/// the density `tables` (one per `g` of `gs`), then the `profiles` (one per entry of `fits`,
/// in its order).
pub fn encode(
    spec: &SceneSpec,
    gs: &[f32],
    tables: &[Vec<u8>],
    fits: &[([u32; 3], Fit)],
    profiles: &[Vec<u8>],
) -> Result<Vec<u8>, String> {
    if profiles.len() != fits.len() {
        return Err("internal: one profile table per fit".into());
    }
    let tables: Vec<&Vec<u8>> = tables.iter().chain(profiles).collect();
    let (nm, nt) = (spec.materials.len(), tables.len());
    let records_at = HEADER_LEN + 8 * nt;
    let mut b = vec![0u8; records_at + RECORD_LEN * nm];
    b[..8].copy_from_slice(&MAGIC);
    let put_u32 = |b: &mut [u8], at: usize, v: u32| b[at..at + 4].copy_from_slice(&v.to_le_bytes());
    let put_f32 =
        |b: &mut [u8], at: usize, v: f64| b[at..at + 4].copy_from_slice(&(v as f32).to_le_bytes());
    put_u32(&mut b, 8, VERSION);
    put_u32(&mut b, 12, nm as u32);
    put_u32(&mut b, 16, nt as u32);
    put_u32(&mut b, 20, RECORD_LEN as u32);
    let mut at = b.len();
    for (t, bytes) in tables.iter().enumerate() {
        put_u32(&mut b, HEADER_LEN + 8 * t, at as u32);
        put_u32(&mut b, HEADER_LEN + 8 * t + 4, bytes.len() as u32);
        at += bytes.len();
    }
    for (i, m) in spec.materials.iter().enumerate() {
        let r = records_at + RECORD_LEN * i;
        b[r..r + m.name.len()].copy_from_slice(m.name.as_bytes());
        let mut flags = 0u32;
        for c in 0..3 {
            put_f32(&mut b, r + 32 + 4 * c, m.sigma_t[c]);
            put_f32(&mut b, r + 44 + 4 * c, m.albedo[c]);
            let key = channel_key(m.g, m.albedo[c], m.eta);
            let fit = fits
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, f)| f)
                .ok_or("internal: a channel has no fit")?;
            if fit_validated(fit) {
                flags |= 1 << c;
            }
            let profile = translucent::default_profiles().prepare(
                m.g as f32,
                m.albedo[c] as f32,
                m.eta as f32,
            );
            if profile.validated {
                flags |= 1 << (3 + c);
            }
            let p = fits
                .iter()
                .position(|(k, _)| *k == key)
                .ok_or("internal: a channel has no profile")?;
            put_u32(&mut b, r + 112 + 4 * c, (gs.len() + p) as u32);
            let (a, bb, p) = fit.coefficients;
            put_f32(&mut b, r + 72 + 12 * c, a);
            put_f32(&mut b, r + 76 + 12 * c, bb);
            put_f32(&mut b, r + 80 + 12 * c, p);
        }
        put_f32(&mut b, r + 56, m.g);
        put_f32(&mut b, r + 60, m.eta);
        let t = gs
            .iter()
            .position(|&g| g == m.g as f32)
            .ok_or("internal: a material has no table")?;
        put_u32(&mut b, r + 64, t as u32);
        put_u32(&mut b, r + 68, flags);
        put_f32(&mut b, r + 108, spec.metres_per_unit);
    }
    for bytes in tables {
        b.extend_from_slice(bytes);
    }
    table::seal(&mut b);
    translucent::Scene::try_from_bytes(&b).map_err(|e| format!("baked blob: {e}"))?;
    Ok(b)
}

/// One row of the scene report: one distinct channel at one incidence angle.
#[derive(Clone, Debug)]
pub struct ReportRow {
    /// Materials and channels sharing these values, e.g. `fig7-blue (g)`.
    pub label: String,
    /// The channel's values.
    pub material: SimMaterial,
    /// Incidence angle, degrees.
    pub theta_i: f64,
    /// Reference noise floor: double, orders ≥ 2.
    pub noise: [f64; 2],
    /// Default tables (interpolated `g`, interpolated coefficients): double, ≥ 2.
    pub general: (Err3, Err3),
    /// The scene blob (its own `g` slice, its own fit): double, ≥ 2.
    pub scene: (Err3, Err3),
}

use crate::report::Err3;

/// Double scattering of one distinct channel against the f64 model without tables
/// ([`crate::reference64`]), kernel at 256 samples so that only the tables differ.
#[derive(Clone, Debug)]
pub struct ModelRow {
    /// As [`ReportRow::label`].
    pub label: String,
    /// The channel's values.
    pub material: SimMaterial,
    /// Geometries evaluated.
    pub points: usize,
    /// `Σ|kernel − model| / Σ model`: default tables, scene blob.
    pub error: (f64, f64),
}

/// The error of a scene blob against the general grid on one reference per distinct channel
/// (seeded apart from the fits): energy-weighted relative error over the report's bins
/// ([`crate::report`]), kernel at 8 samples for both; and, free of Monte Carlo noise, double
/// scattering of both against the f64 model on a fixed set of geometries ([`ModelRow`]).
pub fn report(
    blob: &[u8],
    photons: u64,
    theta_i: &[f64],
    threads: usize,
    progress: &mut crate::progress::Progress,
) -> Result<(Vec<ReportRow>, Vec<ModelRow>), String> {
    use crate::compare::kernel_bins;
    use crate::report::{err, measures, noise, simulate};
    use translucent::{Material, Options, Prepared};
    let scene = translucent::Scene::try_from_bytes(blob).map_err(|e| format!("blob: {e}"))?;
    let opts = Options::default();
    // Distinct channels, labelled by every material channel that has them.
    let mut keys: BTreeMap<[u32; 3], (SimMaterial, Vec<String>, usize, usize)> = BTreeMap::new();
    for i in 0..scene.len() {
        let m = scene.material(i).map_err(|e| e.to_string())?;
        let k = &m.material;
        for (c, ch) in ["r", "g", "b"].iter().enumerate() {
            let key = channel_key(k.g.into(), k.albedo[c].into(), k.eta.into());
            let e = keys.entry(key).or_insert((
                SimMaterial {
                    albedo: f64::from(k.albedo[c]),
                    g: f64::from(k.g),
                    eta: f64::from(k.eta),
                },
                Vec::new(),
                i,
                c,
            ));
            e.1.push(format!("{} ({ch})", m.name));
        }
    }
    let mut rows = Vec::new();
    let mut model_rows = Vec::new();
    for (k, (key, (mat, labels, i, c))) in keys.iter().enumerate() {
        let sm = scene.material(*i).map_err(|e| e.to_string())?;
        let grey = Material {
            sigma_t: [1.0; 3],
            albedo: [mat.albedo as f32; 3],
            g: mat.g as f32,
            eta: mat.eta as f32,
        };
        let general = crate::compare::grey_unit(mat.albedo, mat.g, mat.eta);
        let table = scene
            .density(sm.table as usize)
            .ok_or("blob: missing table")?;
        // The blob's own parts for this channel: its fit and its single-node profile table.
        let profile = scene
            .profile(sm.profiles[*c] as usize)
            .ok_or("blob: missing profile table")?;
        let mut ch = profile.prepare(grey.g, grey.albedo[0], grey.eta);
        ch.validated = sm.profiles_validated[*c];
        let own = Prepared::from_parts(
            &grey,
            &table,
            [sm.extrapolation[*c]; 3],
            [true; 3],
            [Some((profile, ch)); 3],
        );
        let (out, grid) = simulate(*mat, theta_i, photons, fit_seed(*key) ^ 0x5eed, threads)?;
        let n = grid.bins();
        for a in &out.angles {
            let m = measures(&grid, a);
            let l2 = &a.bssrdf[n..2 * n];
            let l3 = &a.bssrdf[2 * n..3 * n];
            let (s2, s3) = (&a.bssrdf_stderr[n..2 * n], &a.bssrdf_stderr[2 * n..3 * n]);
            let ge2: Vec<f64> = l2.iter().zip(l3).map(|(a, b)| a + b).collect();
            let sd_ge2: Vec<f64> = s2.iter().zip(s3).map(|(a, b)| a.hypot(*b)).collect();
            let errors = |p: &Prepared<'_>| {
                let kb = kernel_bins(p, &grid, a.theta_i_deg, &opts);
                let kd: Vec<f64> = kb.iter().map(|v| v[0]).collect();
                let k2: Vec<f64> = kb.iter().map(|v| v[0] + v[1]).collect();
                (err(&m, &kd, l2), err(&m, &k2, &ge2))
            };
            rows.push(ReportRow {
                label: labels.join(", "),
                material: *mat,
                theta_i: a.theta_i_deg,
                noise: [noise(&m, s2, l2), noise(&m, &sd_ge2, &ge2)],
                general: errors(&general),
                scene: errors(&own),
            });
        }
        let (points, error) = model_error(*mat, &general, &own, theta_i);
        model_rows.push(ModelRow {
            label: labels.join(", "),
            material: *mat,
            points,
            error,
        });
        progress.step(k as u64 + 1, keys.len() as u64, &labels.join(", "));
    }
    Ok((rows, model_rows))
}

/// `Σ|kernel − model| / Σ model` of double scattering for `general` and `own` at 256 samples
/// over `r ∈ {0.1, 0.3, 1, 3}` mfp (along the beam's plane), `θo ∈ {0, 40, 70}`,
/// `φo ∈ {0, 90, 180}`, each `θi`; returns the point count too.
fn model_error(
    mat: SimMaterial,
    general: &translucent::Prepared<'_>,
    own: &translucent::Prepared<'_>,
    theta_i: &[f64],
) -> (usize, (f64, f64)) {
    use crate::reference64::{self, Channel64, Geometry64, Resolution};
    use translucent::{Geometry, Options, Vec3};
    // The table model without image source: what `reference64` computes in f64.
    let opts = Options {
        samples: 256,
        multiple: false,
        ..Options::paper()
    };
    let ch = Channel64 {
        sigma_t: 1.0,
        albedo: mat.albedo,
        g: mat.g,
        eta: mat.eta,
    };
    let (mut eg, mut es, mut sum, mut n) = (0.0, 0.0, 0.0, 0);
    for &ti in theta_i {
        let wi = crate::compare::incident(ti);
        for r in [0.1f32, 0.3, 1.0, 3.0] {
            for to in [0.0f32, 40.0, 70.0] {
                for po in [0.0f32, 90.0, 180.0] {
                    let (t, p) = (to.to_radians(), po.to_radians());
                    let wo = Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
                    let geo = Geometry {
                        xi: Vec3::ZERO,
                        wi,
                        xo: Vec3::new(r, 0.0, 0.0),
                        wo,
                        n: Vec3::Z,
                    };
                    let m = reference64::double(&ch, &Geometry64::from_f32(&geo), Resolution::FINE);
                    eg += (f64::from(general.evaluate_channel(&geo, &opts, 0).0) - m).abs();
                    es += (f64::from(own.evaluate_channel(&geo, &opts, 0).0) - m).abs();
                    sum += m;
                    n += 1;
                }
            }
        }
    }
    (n, (eg / sum, es / sum))
}

/// The report as markdown: sizes, then one row per channel and angle, then the means.
pub fn report_markdown(
    (rows, model): (&[ReportRow], &[ModelRow]),
    blob_len: usize,
    default_len: usize,
    command: &str,
) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "## Scene bake against the general grid\n");
    let _ = writeln!(s, "Printed by `{command}`.\n");
    let _ = writeln!(
        s,
        "Blob {blob_len} bytes; the default set (tables/density.tbl + tables/coefficients.tbl + tables/profiles.tbl) {default_len} bytes ({:.1} %).\n",
        100.0 * blob_len as f64 / default_len as f64
    );
    let _ = writeln!(
        s,
        "Energy-weighted relative error against the Monte Carlo reference (kernel at 8 samples); noise = the reference's own floor.\n"
    );
    let _ = writeln!(
        s,
        "| channel | α | g | η | θi | noise ≥ 2 | general double | scene double | general ≥ 2 | scene ≥ 2 |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    let mut sums = [0.0f64; 4];
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.label,
            r.material.albedo as f32,
            r.material.g as f32,
            r.material.eta as f32,
            r.theta_i,
            r.noise[1],
            r.general.0.e,
            r.scene.0.e,
            r.general.1.e,
            r.scene.1.e
        );
        for (acc, v) in
            sums.iter_mut()
                .zip([r.general.0.e, r.scene.0.e, r.general.1.e, r.scene.1.e])
        {
            *acc += v;
        }
    }
    let n = rows.len().max(1) as f64;
    let [gd, sd, g2, s2] = sums.map(|x| x / n);
    let _ = writeln!(
        s,
        "\nMean over the rows: double {gd:.4} (general) → {sd:.4} (scene), {:+.1} %; orders ≥ 2 {g2:.4} → {s2:.4}, {:+.1} %.",
        100.0 * (sd / gd - 1.0),
        100.0 * (s2 / g2 - 1.0)
    );
    let _ = writeln!(
        s,
        "\n### Double scattering against the f64 model (no Monte Carlo noise)\n\n\
         Σ|kernel − model| / Σ model over {} geometries per channel (r ∈ {{0.1, 0.3, 1, 3}} mfp, θo ∈ {{0, 40, 70}}, φo ∈ {{0, 90, 180}}, the θi above), kernel at 256 samples so that only the tables differ; model: `baker::reference64` (quadrature density at every point, exact g).\n",
        model.first().map_or(0, |m| m.points)
    );
    let _ = writeln!(s, "| channel | α | g | η | default tables | scene blob |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for m in model {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.2e} | {:.2e} |",
            m.label,
            m.material.albedo as f32,
            m.material.g as f32,
            m.material.eta as f32,
            m.error.0,
            m.error.1
        );
    }
    s
}
