//! The radial and azimuthal binning of exit energy shared by `baker simulate` (the analog
//! escapes per order) and `baker profile` (the kernel integrated over each bin), so the two are
//! compared like with like.
//!
//! Radial bins: 48, bin `k` from `10^(k/8 − 3)` to `10^((k+1)/8 − 3)` mean free paths, except
//! that bin 0 starts at 0; one more bin (index 48) holds everything beyond 1000 mfp. Azimuth:
//! radius bands with edges 0, 0.3, 1, 3, 10, ∞ × six sectors of `θs` of 30° from 0°
//! (downstream: the beam's horizontal direction, `+x`) to 180°, each sector holding both mirror
//! halves `±θs`. Exit directions: per radius band, the exit direction outside in three bands
//! of `θo` (0–30°, 30–60°, 60–90°) × four sectors of 45° of `ψ`, the angle between the
//! direction's horizontal part and the direction away from the entry point (`ψ = 0`: leaving
//! outwards; `+x` at the entry point itself), each holding both mirror halves. Values are
//! energy per unit incident power.

/// Radial bins up to 1000 mfp.
pub const RADIAL_BINS: usize = 48;
/// Radius band edges of the azimuthal split (the last band is unbounded).
pub const BAND_EDGES: [f64; 5] = [0.0, 0.3, 1.0, 3.0, 10.0];
/// Bands × sectors.
pub const SECTORS: usize = 6;
/// Cells of the azimuthal split.
pub const AZIMUTH_CELLS: usize = BAND_EDGES.len() * SECTORS;

/// `θo` bands of the exit-direction split, degrees (the last ends at 90°).
pub const THETA_O_EDGES: [f64; 3] = [0.0, 30.0, 60.0];
/// `ψ` sectors of the exit-direction split (45° each, 0° to 180°).
pub const PSI_SECTORS: usize = 4;
/// Exit-direction cells per radius band.
pub const DIRECTIONS: usize = THETA_O_EDGES.len() * PSI_SECTORS;
/// Cells of the exit-direction split: bands × directions.
pub const DIRECTION_CELLS: usize = BAND_EDGES.len() * DIRECTIONS;

/// Edges `(r_lo, r_hi)` of radial bin `k < 48` (bin 48 is `(1000, ∞)`).
pub fn radial_edges(k: usize) -> (f64, f64) {
    let e = |k: usize| 10f64.powf(k as f64 / 8.0 - 3.0);
    if k >= RADIAL_BINS {
        return (e(RADIAL_BINS), f64::INFINITY);
    }
    (if k == 0 { 0.0 } else { e(k) }, e(k + 1))
}

/// The radial bin of `r` (48 beyond 1000 mfp).
pub fn radial_bin(r: f64) -> usize {
    if r < 1e-3 {
        return 0;
    }
    (((r.log10() + 3.0) * 8.0).floor() as usize).min(RADIAL_BINS)
}

/// Edges of radius band `b` (the last is `(10, ∞)`).
pub fn band_edges(b: usize) -> (f64, f64) {
    (
        BAND_EDGES[b],
        BAND_EDGES.get(b + 1).copied().unwrap_or(f64::INFINITY),
    )
}

/// The azimuthal cell `band × 6 + sector` of a surface point `(x, y)` relative to the entry
/// point.
pub fn azimuth_cell(x: f64, y: f64) -> usize {
    let r = x.hypot(y);
    let band = BAND_EDGES.iter().rposition(|&e| r >= e).unwrap_or(0);
    let theta = y.abs().atan2(x).to_degrees();
    band * SECTORS + ((theta / 30.0).floor() as usize).min(SECTORS - 1)
}

/// Edges in degrees `(θo_lo, θo_hi, ψ_lo, ψ_hi)` of exit direction `d < DIRECTIONS` of a band.
pub fn direction_edges(d: usize) -> (f64, f64, f64, f64) {
    let t = d / PSI_SECTORS;
    let psi = (d % PSI_SECTORS) as f64 * 45.0;
    (
        THETA_O_EDGES[t],
        THETA_O_EDGES.get(t + 1).copied().unwrap_or(90.0),
        psi,
        psi + 45.0,
    )
}

/// The exit-direction cell `band × 12 + direction` of light leaving the surface at `(x, y)`
/// (relative to the entry point) in the direction `(ux, uy, μo)` outside.
pub fn direction_cell(x: f64, y: f64, ux: f64, uy: f64, mu_o: f64) -> usize {
    let r = x.hypot(y);
    let band = BAND_EDGES.iter().rposition(|&e| r >= e).unwrap_or(0);
    let (rx, ry) = if r > 0.0 { (x / r, y / r) } else { (1.0, 0.0) };
    let psi = (ux * ry - uy * rx)
        .abs()
        .atan2(ux * rx + uy * ry)
        .to_degrees();
    let theta_o = mu_o.clamp(-1.0, 1.0).acos().to_degrees();
    let t = THETA_O_EDGES
        .iter()
        .rposition(|&e| theta_o >= e)
        .unwrap_or(0);
    let s = ((psi / 45.0).floor() as usize).min(PSI_SECTORS - 1);
    band * DIRECTIONS + t * PSI_SECTORS + s
}

/// `r_lo,r_hi` as written in the CSVs (`inf` for the open end).
pub fn edge_text(x: f64) -> String {
    if x.is_infinite() {
        "inf".into()
    } else {
        format!("{x}")
    }
}
