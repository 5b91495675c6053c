//! Resampling: systematic resampling within a graph when its effective sample size falls, and
//! the share of particles each graph gets from its posterior, with a floor.

use rand::{Rng, RngExt};

/// Normalized weights from log-weights (the largest becomes the reference, so nothing
/// underflows to all zeros); all equal when every log-weight is −∞.
pub fn normalized(log_weights: &[f64]) -> Vec<f64> {
    let max = log_weights
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return vec![1.0 / log_weights.len().max(1) as f64; log_weights.len()];
    }
    let weights: Vec<f64> = log_weights.iter().map(|l| (l - max).exp()).collect();
    let total: f64 = weights.iter().sum();
    weights.into_iter().map(|w| w / total).collect()
}

/// 1 / Σ w² of normalized weights: how many particles the weights are worth.
pub fn effective_sample_size(weights: &[f64]) -> f64 {
    1.0 / weights
        .iter()
        .map(|w| w * w)
        .sum::<f64>()
        .max(f64::MIN_POSITIVE)
}

/// Systematic resampling: `count` indices drawn with one uniform offset, so each particle is
/// kept ⌊count·w⌋ or ⌈count·w⌉ times.
///
/// ```
/// use apf::filter::resample::systematic;
/// let picked = systematic(&[0.5, 0.25, 0.25], 4, &mut rand::rng());
/// assert_eq!(picked.iter().filter(|i| **i == 0).count(), 2);
/// ```
pub fn systematic(weights: &[f64], count: usize, rng: &mut impl Rng) -> Vec<usize> {
    let mut picked = Vec::with_capacity(count);
    if weights.is_empty() || count == 0 {
        return picked;
    }
    let step = 1.0 / count as f64;
    let mut position = rng.random_range(0.0..step);
    let mut cumulative = weights[0];
    let mut index = 0;
    for _ in 0..count {
        while position > cumulative && index + 1 < weights.len() {
            index += 1;
            cumulative += weights[index];
        }
        picked.push(index);
        position += step;
    }
    picked
}

/// Particles per graph: `floor` each, and the rest of `total` by posterior mass (largest
/// remainders rounded up, so the counts add up to `total`).
pub fn allocate(masses: &[f64], total: usize, floor: usize) -> Vec<usize> {
    let graphs = masses.len();
    if graphs == 0 {
        return Vec::new();
    }
    let floor = floor.min(total / graphs);
    let spare = total - floor * graphs;
    let sum: f64 = masses.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let shares: Vec<f64> = masses.iter().map(|m| m / sum * spare as f64).collect();
    let mut counts: Vec<usize> = shares.iter().map(|s| floor + s.floor() as usize).collect();
    let mut order: Vec<usize> = (0..graphs).collect();
    order.sort_by(|a, b| {
        (shares[*b] - shares[*b].floor()).total_cmp(&(shares[*a] - shares[*a].floor()))
    });
    let mut missing = total - counts.iter().sum::<usize>();
    for index in order.into_iter().cycle() {
        if missing == 0 {
            break;
        }
        counts[index] += 1;
        missing -= 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allocation_keeps_the_floor_and_the_total() {
        let counts = allocate(&[0.98, 0.01, 0.01], 300, 10);
        assert_eq!(counts.iter().sum::<usize>(), 300);
        assert!(counts[1] >= 10 && counts[2] >= 10);
        assert!(counts[0] > 270);
        assert_eq!(
            normalized(&[f64::NEG_INFINITY, f64::NEG_INFINITY]),
            vec![0.5, 0.5]
        );
        let w = normalized(&[-1000.0, -1000.0 - 2f64.ln()]);
        assert!((w[0] - 2.0 / 3.0).abs() < 1e-12);
        assert!((effective_sample_size(&[0.25; 4]) - 4.0).abs() < 1e-12);
    }
}
