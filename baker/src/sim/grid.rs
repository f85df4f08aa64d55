//! The sample grid of the simulator: detector disks on the surface and outgoing-direction
//! buckets, and the index of a bin.
//!
//! Conventions: the beam's horizontal component travels along `+x` (plane of incidence `xz`);
//! `θs` and `φo` are azimuths measured from `+x`, so `θs = 0` is downstream of the beam and
//! `φo = 0` leaves forward. `θs` runs over `[0°, 180°]` only: the configuration is symmetric
//! about the plane of incidence, and the simulator folds the mirror image in (see `walk`).

/// Where the BSSRDF is sampled, and how finely.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Distances of the detectors from the entry point, mean free paths.
    pub r: Vec<f64>,
    /// Detector azimuths `θs`, degrees, each in `[0, 180]`.
    pub theta_s_deg: Vec<f64>,
    /// Detector disk radius as a fraction of its `r`...
    pub detector_radius_frac: f64,
    /// ...capped at this radius (mean free paths).
    pub detector_radius_max: f64,
    /// Number of `θo` buckets, uniform over `[0°, 90°]`.
    pub theta_o_bins: usize,
    /// Number of `φo` buckets, uniform over the circle; bucket `j` is centred on
    /// `φo = j · 360°/phi_o_bins` (so the plane of incidence lies on bucket centres).
    pub phi_o_bins: usize,
}

impl Grid {
    /// The paper's grid: `r ∈ {0.01 … 10}`, `θs` every 15°, 5° direction buckets; detector disks
    /// of radius `min(0.25 r, 0.25)`.
    pub fn paper() -> Grid {
        Grid {
            r: vec![
                0.01, 0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0, 2.0, 4.0, 8.0, 10.0,
            ],
            theta_s_deg: (0..=12).map(|i| 15.0 * i as f64).collect(),
            detector_radius_frac: 0.25,
            detector_radius_max: 0.25,
            theta_o_bins: 18,
            phi_o_bins: 72,
        }
    }

    /// Number of detectors.
    pub fn detectors(&self) -> usize {
        self.r.len() * self.theta_s_deg.len()
    }

    /// Number of direction buckets per detector.
    pub fn directions(&self) -> usize {
        self.theta_o_bins * self.phi_o_bins
    }

    /// Number of bins per order.
    pub fn bins(&self) -> usize {
        self.detectors() * self.directions()
    }

    /// The disk radius of the detectors at distance `r`.
    pub fn detector_radius(&self, r: f64) -> f64 {
        (self.detector_radius_frac * r).min(self.detector_radius_max)
    }

    /// `∫ cos θo dωo` over direction bucket `(it, ip)` (outside directions), sr.
    pub fn projected_solid_angle(&self, it: usize) -> f64 {
        let dt = std::f64::consts::FRAC_PI_2 / self.theta_o_bins as f64;
        let (s0, s1) = ((it as f64 * dt).sin(), ((it + 1) as f64 * dt).sin());
        let dphi = 2.0 * std::f64::consts::PI / self.phi_o_bins as f64;
        0.5 * (s1 * s1 - s0 * s0) * dphi
    }

    /// Index of a bin within one order: `((ir · nθs + is) · nθo + it) · nφo + ip`.
    pub fn index(&self, ir: usize, is: usize, it: usize, ip: usize) -> usize {
        ((ir * self.theta_s_deg.len() + is) * self.theta_o_bins + it) * self.phi_o_bins + ip
    }

    /// Check the grid; the message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        if self.r.iter().any(|&r| !(r.is_finite() && r > 0.0)) {
            return Err("every r must be a positive finite distance".into());
        }
        if self
            .theta_s_deg
            .iter()
            .any(|&t| !(0.0..=180.0).contains(&t))
        {
            return Err(
                "every theta_s must be in [0, 180] degrees (the mirror half is folded in)".into(),
            );
        }
        if !(self.detector_radius_frac > 0.0 && self.detector_radius_frac < 1.0) {
            return Err("detector radius fraction must be in (0, 1)".into());
        }
        if !(self.detector_radius_max > 0.0 && self.detector_radius_max.is_finite()) {
            return Err("detector radius cap must be positive".into());
        }
        if self.theta_o_bins == 0 || self.phi_o_bins < 2 || self.phi_o_bins % 2 != 0 {
            return Err(
                "need at least one theta_o bucket and an even number of phi_o buckets".into(),
            );
        }
        Ok(())
    }
}

const THETA_LUT: usize = 4096;

/// Precomputed lookup from an outgoing direction to its bucket.
#[derive(Clone, Debug)]
pub struct DirectionBins {
    /// `sin² θo` at the upper edge of each θo bucket but the last.
    sin2_edges: Vec<f64>,
    /// Bucket of the lower end of each of `THETA_LUT` equal cells of `sin² θo ∈ [0, 1]`: a start
    /// for a short linear search, instead of a branchy binary search per connection.
    theta_lut: Vec<u16>,
    /// `(sin e, cos e)` of the φ bucket edges `e = (k + ½)Δφ` inside the first quadrant.
    phi_edges: Vec<(f64, f64)>,
    phi_bins: usize,
}

impl DirectionBins {
    /// For `grid`.
    pub fn new(grid: &Grid) -> DirectionBins {
        let dt = std::f64::consts::FRAC_PI_2 / grid.theta_o_bins as f64;
        let sin2_edges: Vec<f64> = (1..grid.theta_o_bins)
            .map(|i| (i as f64 * dt).sin().powi(2))
            .collect();
        let theta_lut = (0..THETA_LUT)
            .map(|c| sin2_edges.partition_point(|&e| e <= c as f64 / THETA_LUT as f64) as u16)
            .collect();
        DirectionBins {
            sin2_edges,
            theta_lut,
            phi_edges: (0..grid.phi_o_bins / 4)
                .map(|k| {
                    let e = (k as f64 + 0.5) * 2.0 * std::f64::consts::PI / grid.phi_o_bins as f64;
                    (e.sin(), e.cos())
                })
                .collect(),
            phi_bins: grid.phi_o_bins,
        }
    }

    /// `θo` bucket of an outside direction with `sin² θo`.
    #[inline]
    pub fn theta(&self, sin2: f64) -> usize {
        let cell = ((sin2 * THETA_LUT as f64) as usize).min(THETA_LUT - 1);
        let mut k = self.theta_lut[cell] as usize;
        while k < self.sin2_edges.len() && self.sin2_edges[k] <= sin2 {
            k += 1;
        }
        k
    }

    /// `φo` bucket of horizontal direction `(x, y)`: `round(atan2(y, x)/Δφ) mod n`, found
    /// without `atan2`: fold into the first quadrant, count the bucket edges the direction lies
    /// beyond (`y cos e > x sin e`), unfold (exact because `n` is a multiple of 4).
    #[inline]
    pub fn phi(&self, x: f64, y: f64) -> usize {
        let (ax, ay) = (x.abs(), y.abs());
        let k = self.phi_edges.partition_point(|&(s, c)| ay * c > ax * s);
        let q = self.phi_bins / 4;
        let j = match (x < 0.0, y < 0.0) {
            (false, false) => k,
            (true, false) => 2 * q - k,
            (true, true) => 2 * q + k,
            (false, true) => 4 * q - k,
        };
        j % self.phi_bins
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_bucket_matches_atan2_rounding() {
        for n in [4usize, 12, 72] {
            let grid = Grid {
                phi_o_bins: n,
                ..Grid::paper()
            };
            let bins = DirectionBins::new(&grid);
            let d = 2.0 * std::f64::consts::PI / n as f64;
            for i in 0..100_000 {
                let phi = -3.2 + 6.4 * i as f64 / 100_000.0;
                let want = ((phi / d).round() as i64).rem_euclid(n as i64) as usize;
                // Skip directions within 1e-9 rad of an edge, where rounding may go either way.
                let frac = (phi / d).rem_euclid(1.0);
                if (frac - 0.5).abs() < 1e-9 {
                    continue;
                }
                assert_eq!(bins.phi(phi.cos(), phi.sin()), want, "n={n} phi={phi}");
            }
        }
    }

    #[test]
    fn theta_bucket_matches_binary_search() {
        for n in [1usize, 9, 18, 90] {
            let grid = Grid {
                theta_o_bins: n,
                ..Grid::paper()
            };
            let bins = DirectionBins::new(&grid);
            for i in 0..=200_000 {
                let s2 = i as f64 / 200_000.0;
                assert_eq!(
                    bins.theta(s2),
                    bins.sin2_edges.partition_point(|&e| e <= s2),
                    "n={n} sin2={s2}"
                );
            }
        }
    }

    #[test]
    fn theta_bucket_edges() {
        let bins = DirectionBins::new(&Grid::paper());
        assert_eq!(bins.theta(0.0), 0);
        assert_eq!(bins.theta((7.0f64.to_radians().sin()).powi(2)), 1);
        assert_eq!(bins.theta(0.999_999_9), 17);
    }
}
