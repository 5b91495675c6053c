//! Depth units: the scale from a file's raw values to metres, given (`mm`, `0.1mm`, `tum`, `m`
//! or a number) or detected from the values themselves.
//!
//! Detection weighs two kinds of evidence. The sensor's range: a unit that puts most readings
//! outside [`DepthRange`] is implausible. And, for a structured-light camera such as the Kinect,
//! the disparity quantization: adjacent depth levels lie `z² / C` apart (C = focal × baseline /
//! disparity step ≈ 348 m for a Kinect v1), so the gap between adjacent raw values `g` at raw
//! value `v` gives the scale directly, `s = C·g / v²`. Range alone cannot tell 0.1 mm from
//! TUM's 1/5000 m (a factor of 2); the quantization can.

use std::fmt;

/// Metres per raw unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthScale {
    /// Metres per unit.
    pub metres_per_unit: f64,
}

/// The named units.
pub const PRESETS: [(&str, f64); 4] = [("mm", 1e-3), ("0.1mm", 1e-4), ("tum", 2e-4), ("m", 1.0)];

impl DepthScale {
    /// Millimetres (ROS `16UC1`).
    pub const MILLIMETRES: DepthScale = DepthScale {
        metres_per_unit: 1e-3,
    };
    /// Metres (ROS `32FC1`).
    pub const METRES: DepthScale = DepthScale {
        metres_per_unit: 1.0,
    };

    /// A preset name or a positive number of metres per unit.
    ///
    /// ```
    /// use apf::sensor::DepthScale;
    /// assert_eq!(DepthScale::parse("tum").unwrap().metres_per_unit, 2e-4);
    /// assert_eq!(DepthScale::parse("0.00025").unwrap().metres_per_unit, 0.00025);
    /// assert!(DepthScale::parse("-1").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<DepthScale, String> {
        let text = text.trim();
        if let Some((_, metres)) = PRESETS.iter().find(|(name, _)| *name == text) {
            return Ok(DepthScale {
                metres_per_unit: *metres,
            });
        }
        match text.parse::<f64>() {
            Ok(metres) if metres.is_finite() && metres > 0.0 => Ok(DepthScale {
                metres_per_unit: metres,
            }),
            _ => Err(format!(
                "`{text}` is not a depth unit: give mm, 0.1mm, tum (1/5000 m), m, or metres per unit as a positive number"
            )),
        }
    }

    /// The preset's name, when it is one.
    pub fn name(&self) -> Option<&'static str> {
        PRESETS
            .iter()
            .find(|(_, m)| (m / self.metres_per_unit - 1.0).abs() < 1e-9)
            .map(|(name, _)| *name)
    }
}

impl fmt::Display for DepthScale {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self.name() {
            Some(name) => write!(f, "{name} ({} m per unit)", self.metres_per_unit),
            None => write!(f, "{} m per unit", self.metres_per_unit),
        }
    }
}

/// The depths a camera can report, metres; readings outside are "no reading".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthRange {
    /// Nearest.
    pub min: f64,
    /// Farthest.
    pub max: f64,
}

impl Default for DepthRange {
    /// 0.2–10 m: a depth camera's working range (Kinect v1 0.5–4.5 m, RealSense D400 0.2–10 m).
    fn default() -> DepthRange {
        DepthRange {
            min: 0.2,
            max: 10.0,
        }
    }
}

impl DepthRange {
    /// Whether `metres` is a depth the camera can report.
    pub fn contains(&self, metres: f64) -> bool {
        metres >= self.min && metres <= self.max
    }
}

/// A detected unit and why it was chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct Detection {
    /// The unit.
    pub scale: DepthScale,
    /// The reason, for the warning that states the assumption.
    pub reason: String,
}

/// Kinect v1 focal length × baseline / disparity step (580 px × 0.075 m × 8), metres: adjacent
/// depth levels lie z² / this apart.
const KINECT_QUANTIZATION: f64 = 580.0 * 0.075 * 8.0;
/// Disparity steps show only when adjacent levels lie this many raw units apart (median).
const MIN_RESOLVED_GAP: f64 = 3.0;
/// A disparity estimate decides between plausible units only within this factor of one.
const QUANTIZATION_TOLERANCE: f64 = 1.5;
/// A unit is plausible when this share of readings falls in range.
const PLAUSIBLE_SHARE: f64 = 0.9;

/// Picks the unit of `values` (raw, 0 or non-finite = no reading) among `candidates`; `Err`
/// says why none gives plausible depths.
pub fn detect(
    values: &[f64],
    candidates: &[DepthScale],
    range: DepthRange,
) -> Result<Detection, String> {
    let readings = readings(values);
    if readings.is_empty() {
        return Err("no pixel holds a reading".into());
    }
    let median = median(&readings);
    let shares: Vec<(DepthScale, f64)> = candidates
        .iter()
        .map(|s| (*s, in_range_share(&readings, *s, range)))
        .collect();
    let plausible: Vec<DepthScale> = shares
        .iter()
        .filter(|(_, share)| *share >= PLAUSIBLE_SHARE)
        .map(|(s, _)| *s)
        .collect();
    let describe = |s: &DepthScale| format!("{:.2} m", median * s.metres_per_unit);
    if plausible.is_empty() {
        let tried: Vec<String> = shares
            .iter()
            .map(|(s, share)| {
                format!(
                    "{} gives a median of {} with {:.0}% in range",
                    s.name().unwrap_or("?"),
                    describe(s),
                    share * 100.0
                )
            })
            .collect();
        return Err(format!(
            "no depth unit gives plausible depths ({}–{} m): {}; give --depth-scale",
            range.min,
            range.max,
            tried.join(", ")
        ));
    }
    let quantized = quantization_scale(&readings).filter(|estimate| {
        plausible
            .iter()
            .any(|s| (s.metres_per_unit / estimate).ln().abs() <= QUANTIZATION_TOLERANCE.ln())
    });
    let chosen = match (plausible.len(), quantized) {
        (1, _) => {
            let scale = plausible[0];
            let others: Vec<String> = shares
                .iter()
                .filter(|(s, _)| *s != scale)
                .map(|(s, _)| format!("{} {}", s.name().unwrap_or("?"), describe(s)))
                .collect();
            Detection {
                scale,
                reason: format!(
                    "only it puts the readings in a depth camera's range ({}–{} m): median {} (the others give {})",
                    range.min,
                    range.max,
                    describe(&scale),
                    others.join(", ")
                ),
            }
        }
        (_, Some(estimate)) => {
            let scale = *plausible
                .iter()
                .min_by(|a, b| {
                    let off = |s: &DepthScale| (s.metres_per_unit / estimate).ln().abs();
                    off(a).total_cmp(&off(b))
                })
                .unwrap_or(&plausible[0]);
            Detection {
                scale,
                reason: format!(
                    "{} put the readings in range; the gaps between adjacent depth levels grow as a Kinect's disparity steps do at {:.2e} m per unit (median {})",
                    names(&plausible),
                    estimate,
                    describe(&scale)
                ),
            }
        }
        (_, None) => {
            let scale = if plausible.contains(&DepthScale::MILLIMETRES) {
                DepthScale::MILLIMETRES
            } else {
                plausible[0]
            };
            Detection {
                scale,
                reason: format!(
                    "{} put the readings in range and the values show no disparity steps to tell them apart; taking {} (median {}), the first of ROS's convention and the list",
                    names(&plausible),
                    scale.name().unwrap_or("?"),
                    describe(&scale)
                ),
            }
        }
    };
    Ok(chosen)
}

fn names(scales: &[DepthScale]) -> String {
    let names: Vec<&str> = scales.iter().map(|s| s.name().unwrap_or("?")).collect();
    names.join(" and ")
}

/// The share of `readings` in `range` under `scale`.
pub fn in_range_share(readings: &[f64], scale: DepthScale, range: DepthRange) -> f64 {
    let inside = readings
        .iter()
        .filter(|v| range.contains(*v * scale.metres_per_unit))
        .count();
    inside as f64 / readings.len().max(1) as f64
}

/// The scale the disparity quantization implies, when the values show it: at least 50
/// distinct levels each read at least twice, gaps between them of at least 3 raw units in the
/// median (else the gaps are the file's own rounding, as in a noise-free rendering stored in
/// millimetres), and per-level estimates that agree (interquartile range within half the
/// median).
fn quantization_scale(readings: &[f64]) -> Option<f64> {
    let mut sorted = readings.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut levels: Vec<(f64, usize)> = Vec::new();
    for v in sorted {
        match levels.last_mut() {
            Some((level, count)) if *level == v => *count += 1,
            _ => levels.push((v, 1)),
        }
    }
    levels.retain(|(_, count)| *count >= 2);
    let mut gaps: Vec<f64> = levels.windows(2).map(|p| p[1].0 - p[0].0).collect();
    gaps.sort_by(f64::total_cmp);
    if gaps
        .get(gaps.len() / 2)
        .is_none_or(|gap| *gap < MIN_RESOLVED_GAP)
    {
        return None;
    }
    let mut estimates: Vec<f64> = levels
        .windows(2)
        .map(|pair| KINECT_QUANTIZATION * (pair[1].0 - pair[0].0) / (pair[0].0 * pair[1].0))
        .collect();
    if estimates.len() < 50 {
        return None;
    }
    estimates.sort_by(f64::total_cmp);
    let quartile = |q: f64| estimates[((estimates.len() - 1) as f64 * q) as usize];
    let (low, middle, high) = (quartile(0.25), quartile(0.5), quartile(0.75));
    (high - low <= 0.5 * middle).then_some(middle)
}

/// The raw values that are readings: finite and above 0.
pub(super) fn readings(values: &[f64]) -> Vec<f64> {
    values
        .iter()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect()
}

/// The median (the upper one of an even count); `values` must not be empty.
pub(super) fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Raw values of a Kinect seeing depths `from..to`, at `scale` metres per unit.
    fn kinect_values(from: f64, to: f64, metres_per_unit: f64) -> Vec<f64> {
        let mut values = Vec::new();
        let mut z = from;
        while z < to {
            // Each disparity level read a few times, rounded to the unit.
            let disparity = (KINECT_QUANTIZATION / z).round();
            let level = KINECT_QUANTIZATION / disparity;
            for _ in 0..3 {
                values.push((level / metres_per_unit).round());
            }
            z += 0.001;
        }
        values
    }

    #[test]
    fn range_alone_settles_millimetres_against_tenths() {
        let values = kinect_values(0.8, 1.6, 1e-3);
        let all = [1e-3, 1e-4, 2e-4].map(|m| DepthScale { metres_per_unit: m });
        let found = detect(&values, &all, DepthRange::default()).expect("plausible");
        assert_eq!(found.scale, DepthScale::MILLIMETRES);
    }

    #[test]
    fn disparity_steps_tell_tenths_of_a_millimetre_from_tum() {
        let all = [1e-3, 1e-4, 2e-4].map(|m| DepthScale { metres_per_unit: m });
        for truth in [1e-4, 2e-4] {
            let values = kinect_values(1.2, 2.5, truth);
            let found = detect(&values, &all, DepthRange::default()).expect("plausible");
            assert_eq!(found.scale.metres_per_unit, truth, "{}", found.reason);
            assert!(found.reason.contains("disparity"), "{}", found.reason);
        }
    }

    #[test]
    fn a_noise_free_rendering_in_millimetres_is_not_taken_for_disparity_steps() {
        // Every millimetre from 1.0 to 1.8 m, each read a few times: the file's rounding only.
        let values: Vec<f64> = (1000..1800).flat_map(|mm| [mm as f64; 3]).collect();
        let all = [1e-3, 1e-4, 2e-4].map(|m| DepthScale { metres_per_unit: m });
        let found = detect(&values, &all, DepthRange::default()).expect("plausible");
        assert_eq!(found.scale, DepthScale::MILLIMETRES, "{}", found.reason);
        assert!(
            found.reason.contains("no disparity steps"),
            "{}",
            found.reason
        );
    }

    #[test]
    fn no_plausible_unit_is_an_error() {
        let values = vec![3.0e6; 100];
        let error = detect(&values, &[DepthScale::MILLIMETRES], DepthRange::default())
            .expect_err("3 km is no depth");
        assert!(error.contains("no depth unit"), "{error}");
        assert!(DepthScale::parse("furlong").is_err());
        assert_eq!(DepthScale::parse("0.1mm").unwrap().name(), Some("0.1mm"));
    }
}
