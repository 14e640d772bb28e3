//! The statistics a batch of randomized runs reports: a proportion with its Wilson score
//! interval (how often a swarm collides, how often every goal is reached) and sample quantiles
//! (of the closest approach, of the final goal error).
//!
//! ```
//! use swarm_rmp::stats::{quantile, wilson, Z95};
//! let [lo, hi] = wilson(0, 20, Z95); // no collision in 20 runs
//! assert!(lo == 0.0 && (hi - 0.1611).abs() < 1e-4);
//! assert_eq!(quantile(&[4.0, 1.0, 3.0, 2.0], 0.5).unwrap(), Some(2.5));
//! ```

use crate::error::{Error, Result};

/// The normal quantile of a two-sided 95% interval, `Φ⁻¹(0.975)`.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval `[lo, hi]` of a proportion, `successes` out of `trials`, at normal
/// quantile `z` (Wilson 1927): the proportions `p` whose normal test at `z` the count passes.
/// Unlike `p̂ ± z √(p̂(1 − p̂)/n)` it stays inside `[0, 1]` and is not empty at `p̂ = 0` or 1,
/// which is where a swarm that never collides sits. No trials give `[0, 1]`.
pub fn wilson(successes: u64, trials: u64, z: f64) -> [f64; 2] {
    if trials == 0 {
        return [0.0, 1.0];
    }
    let (n, z2) = (trials as f64, z * z);
    let p = successes.min(trials) as f64 / n;
    let scale = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / scale;
    let half = z / scale * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At 0 (or all) successes the lower (upper) end is 0 (1) exactly, which rounding would
    // miss by an ulp.
    let lo = if successes == 0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if successes >= trials { 1.0 } else { (centre + half).min(1.0) };
    [lo, hi]
}

/// The `p`-quantile of `values` by linear interpolation between order statistics (Hyndman
/// and Fan's definition 7, numpy's default): with the values sorted, `x[h]` at `h = (n − 1) p`
/// between its neighbours. `None` for no values; a NaN among them, or `p` outside `[0, 1]`, is
/// an error naming it.
pub fn quantile(values: &[f64], p: f64) -> Result<Option<f64>> {
    if !(0.0..=1.0).contains(&p) {
        return Err(Error::Invalid { what: "quantile".into(), message: format!("p must be in [0, 1], got {p}") });
    }
    if let Some(k) = values.iter().position(|v| v.is_nan()) {
        return Err(Error::Invalid { what: "sample".into(), message: format!("value {k} is NaN") });
    }
    if values.is_empty() {
        return Ok(None);
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let h = (sorted.len() - 1) as f64 * p;
    let (low, t) = (h.floor() as usize, h - h.floor());
    if t == 0.0 {
        return Ok(Some(sorted[low]));
    }
    Ok(Some(sorted[low] + t * (sorted[low + 1] - sorted[low])))
}
