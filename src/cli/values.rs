//! Parsers for command-line values clap cannot check by type alone: limits with Fast Downward's
//! driver suffixes, and finite, non-negative measurements. A value they refuse is a usage error
//! (exit 2) with clap's message, before any work starts.

use std::time::Duration;

/// A time limit: seconds, or a number with Fast Downward's suffix `s`, `m` or `h` (`30s`, `30m`,
/// `1h`; fractions allowed, `0.5h`). Negative, NaN, infinite or absurdly long limits are refused.
pub fn time_limit(text: &str) -> Result<Duration, String> {
    let text = text.trim();
    let (number, scale) = split_unit(text, &[('s', 1.0), ('m', 60.0), ('h', 3600.0)]);
    let value: f64 = number.parse().map_err(|_| {
        format!("`{text}` is not a duration: give seconds, or a number with `s`, `m` or `h` (`30s`, `30m`, `1h`)")
    })?;
    let seconds = value * scale;
    if !seconds.is_finite() || seconds < 0.0 {
        return Err(format!(
            "`{text}` is not a duration: it must be a finite, non-negative time"
        ));
    }
    Duration::try_from_secs_f64(seconds).map_err(|_| format!("`{text}` is too long a time limit"))
}

/// `text` without its unit suffix (any case), and the unit's factor; factor 1 without one.
fn split_unit<'t, T: Copy + From<u8>>(text: &'t str, units: &[(char, T)]) -> (&'t str, T) {
    let last = text.chars().last().map(|c| c.to_ascii_lowercase());
    match units.iter().find(|(unit, _)| Some(*unit) == last) {
        Some(&(_, factor)) => (&text[..text.len() - 1], factor),
        None => (text, T::from(1)),
    }
}

/// A memory limit in MiB: a whole number of MiB, or with Fast Downward's suffix `K`, `M` or `G`
/// (`500M`, `4G`; `K` rounds up to whole MiB).
pub fn memory_limit(text: &str) -> Result<u64, String> {
    let text = text.trim();
    // Kibibytes are counted as 1/1024 MiB and rounded up below.
    let (number, unit) = split_unit(text, &[('k', 0u64), ('m', 1), ('g', 1024)]);
    let value: u64 = number.parse().map_err(|_| {
        format!("`{text}` is not a memory size: give MiB, or a whole number with `K`, `M` or `G` (`500M`, `4G`)")
    })?;
    let mib = match unit {
        0 => Some(value.div_ceil(1024)),
        factor => value.checked_mul(factor),
    };
    mib.ok_or_else(|| format!("`{text}` is too large a memory limit"))
}

/// A finite number at least zero (a tolerance, a noise level).
pub fn non_negative(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(value) if value.is_finite() && value >= 0.0 => Ok(value),
        Ok(_) => Err(format!("`{text}` must be a finite number, zero or more")),
        Err(_) => Err(format!("`{text}` is not a number")),
    }
}

/// A probability, from 0 to 1.
pub fn probability(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(value) if (0.0..=1.0).contains(&value) => Ok(value),
        Ok(_) => Err(format!("`{text}` must be a probability, from 0 to 1")),
        Err(_) => Err(format!("`{text}` is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_take_fast_downwards_suffixes() {
        assert_eq!(time_limit("30"), Ok(Duration::from_secs(30)));
        assert_eq!(time_limit("30s"), Ok(Duration::from_secs(30)));
        assert_eq!(time_limit("30m"), Ok(Duration::from_secs(1800)));
        assert_eq!(time_limit("1h"), Ok(Duration::from_secs(3600)));
        assert_eq!(time_limit("1H"), Ok(Duration::from_secs(3600)));
        assert_eq!(time_limit("0.5"), Ok(Duration::from_millis(500)));
        assert_eq!(time_limit("0"), Ok(Duration::ZERO));
    }

    #[test]
    fn bad_time_limits_are_refused_not_panicked_on() {
        for bad in [
            "-1", "nan", "NaN", "inf", "-inf", "1e300", "1e300h", "", "s", "10x", "1 h", "--5",
        ] {
            assert!(time_limit(bad).is_err(), "{bad:?} was accepted");
        }
    }

    #[test]
    fn memory_limits_take_fast_downwards_suffixes() {
        assert_eq!(memory_limit("500"), Ok(500));
        assert_eq!(memory_limit("500M"), Ok(500));
        assert_eq!(memory_limit("4G"), Ok(4096));
        assert_eq!(memory_limit("4g"), Ok(4096));
        assert_eq!(memory_limit("1536K"), Ok(2));
        for bad in [
            "-1",
            "1.5G",
            "4T",
            "",
            "G",
            "99999999999999999999G",
            "18446744073709551615G",
        ] {
            assert!(memory_limit(bad).is_err(), "{bad:?} was accepted");
        }
    }

    #[test]
    fn measurements_must_be_finite() {
        assert_eq!(non_negative("0.002"), Ok(0.002));
        assert!(non_negative("-0.1").is_err());
        assert!(non_negative("nan").is_err());
        assert!(non_negative("inf").is_err());
        assert_eq!(probability("0.3"), Ok(0.3));
        assert!(probability("1.5").is_err());
        assert!(probability("nan").is_err());
    }
}
