//! The robust likelihood's per-pixel term by table lookup, with no `exp`, `ln` or `sqrt` per
//! pixel, since those calls were half of scoring's profile at ten objects. Whether it pays
//! depends on the scene: criterion puts one 3-object score at 160 × 120 at 1.78 µs, against
//! 1.60 µs with the direct formula (libm's FMA paths are quick), while on ten-object generator
//! scenes a side-by-side timing (not a benchmark; noisy) had it faster in 6 of 7 pairs, by about
//! a fifth. The evaluation's records were made with it.
//!
//! With a = (1 − missing)(1 − outlier), u = outlier / range and v(r) = σ(r)² + σₘ² the variance
//! at rendered depth r, the term of a pixel reading z is
//!
//! ```text
//! ln(a · N(z; r, v(r)) + u) = ln u + softplus(c(r) − (z − r)² · h(r)),
//! c(r) = ln(a / u) − ½ ln(2π v(r)),   h(r) = 1 / (2 v(r)),   softplus(y) = ln(1 + eʸ).
//! ```
//!
//! `c` and `h` are tabulated over the rendered depth (1 mm apart up to 10 m, direct beyond) and
//! softplus over its argument (1/128 apart on ±20; y beyond 20 is softplus(y) to 2·10⁻⁹, below
//! −20 it is 0 to as much), both interpolated linearly: a term differs from the direct formula's
//! by under 10⁻⁵ (a test compares them over the working range).

use crate::sensor::KinectNoise;

/// Depth bins per metre of the c, h table.
const DEPTH_BINS: f32 = 1000.0;
/// The c, h table covers rendered depths up to this (metres); deeper ones are computed.
const DEPTH_MAX: f32 = 10.0;
/// Softplus bins per unit of its argument.
const SOFTPLUS_BINS: f32 = 128.0;
/// The softplus table covers arguments in ±this.
const SOFTPLUS_LIMIT: f32 = 20.0;

/// The robust model's terms for one set of parameters.
#[derive(Clone, Debug)]
pub(super) struct TermTable {
    log_uniform: f32,
    log_ratio: f64,
    model_variance: f64,
    kinect: KinectNoise,
    /// (c, h) at depth k / DEPTH_BINS.
    depth: Vec<[f32; 2]>,
    /// softplus at −SOFTPLUS_LIMIT + k / SOFTPLUS_BINS.
    softplus: Vec<f32>,
}

impl TermTable {
    /// The table for the robust model's parameters (`outlier` > 0).
    pub(super) fn new(
        missing: f64,
        outlier: f64,
        range: f64,
        model_sigma: f64,
        kinect: KinectNoise,
    ) -> TermTable {
        let uniform = outlier / range;
        let mut table = TermTable {
            log_uniform: (uniform as f32).ln(),
            log_ratio: ((1.0 - missing) * (1.0 - outlier) / uniform).ln(),
            model_variance: model_sigma * model_sigma,
            kinect,
            depth: Vec::new(),
            softplus: Vec::new(),
        };
        let depths = (DEPTH_MAX * DEPTH_BINS) as usize + 2;
        table.depth = (0..depths)
            .map(|k| table.depth_terms(k as f64 / DEPTH_BINS as f64))
            .collect();
        let arguments = (2.0 * SOFTPLUS_LIMIT * SOFTPLUS_BINS) as usize + 2;
        table.softplus = (0..arguments)
            .map(|k| {
                let y = -SOFTPLUS_LIMIT as f64 + k as f64 / SOFTPLUS_BINS as f64;
                softplus(y) as f32
            })
            .collect();
        table
    }

    /// c and h at rendered depth `r`, computed.
    fn depth_terms(&self, r: f64) -> [f32; 2] {
        let sigma = self.kinect.sigma(r);
        let variance = sigma * sigma + self.model_variance;
        [
            (self.log_ratio - 0.5 * (2.0 * std::f64::consts::PI * variance).ln()) as f32,
            (0.5 / variance) as f32,
        ]
    }

    /// The term of a pixel reading `z` where `r` is rendered (both positive), or `far_term`
    /// where (z − r)² · h(r) exceeds `far`.
    #[inline]
    pub(super) fn term(&self, z: f32, r: f32, far: f32, far_term: f32) -> f32 {
        let [c, h] = if r < DEPTH_MAX {
            let x = r * DEPTH_BINS;
            let k = x as usize;
            let (low, high) = (self.depth[k], self.depth[k + 1]);
            let t = x - k as f32;
            [
                low[0] + t * (high[0] - low[0]),
                low[1] + t * (high[1] - low[1]),
            ]
        } else {
            self.depth_terms(r as f64)
        };
        let d = z - r;
        let exponent = d * d * h;
        if exponent > far {
            return far_term;
        }
        self.log_uniform + self.softplus(c - exponent)
    }

    /// softplus(y) from the table.
    #[inline]
    fn softplus(&self, y: f32) -> f32 {
        if y >= SOFTPLUS_LIMIT {
            return y;
        }
        if y <= -SOFTPLUS_LIMIT {
            return 0.0;
        }
        let x = (y + SOFTPLUS_LIMIT) * SOFTPLUS_BINS;
        let k = x as usize;
        let t = x - k as f32;
        let (low, high) = (self.softplus[k], self.softplus[k + 1]);
        low + t * (high - low)
    }
}

/// ln(1 + eʸ), without overflow.
fn softplus(y: f64) -> f64 {
    if y > 0.0 {
        y + (-y).exp().ln_1p()
    } else {
        y.exp().ln_1p()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The term as the model defines it, in double precision.
    fn direct(z: f64, r: f64) -> f64 {
        let (missing, outlier, range, model_sigma) = (0.05, 0.1, 4.5, 0.003);
        let sigma = KinectNoise::default().sigma(r);
        let variance = sigma * sigma + model_sigma * model_sigma;
        let gaussian = (-(z - r) * (z - r) / (2.0 * variance)).exp()
            / (2.0 * std::f64::consts::PI * variance).sqrt();
        ((1.0 - missing) * (1.0 - outlier) * gaussian + outlier / range).ln()
    }

    #[test]
    fn the_table_gives_the_direct_term_to_within_its_resolution() {
        let table = TermTable::new(0.05, 0.1, 4.5, 0.003, KinectNoise::default());
        let mut worst = 0.0f64;
        for i in 0..=900 {
            let r = 0.3 + i as f64 * 0.01 + 0.000_37;
            for j in -400..=400 {
                let (z, r) = ((r + j as f64 * 0.000_25) as f32, r as f32);
                let got = table.term(z, r, f32::INFINITY, 0.0) as f64;
                worst = worst.max((got - direct(z as f64, r as f64)).abs());
            }
        }
        // Beyond the depth table, computed.
        let got = table.term(12.01, 12.0, f32::INFINITY, 0.0) as f64;
        worst = worst.max((got - direct(12.01, 12.0)).abs());
        assert!(worst < 1e-5, "worst difference {worst}");
    }
}
