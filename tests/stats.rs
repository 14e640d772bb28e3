//! The statistics of randomized runs against hand-computed and published values.

use swarm_rmp::stats::{quantile, wilson, Z95};

#[test]
fn wilson_intervals_match_newcombes_worked_examples() {
    // Newcombe (1998), "Two-sided confidence intervals for the single proportion", Table I,
    // method 3 (the Wilson score interval), to its four decimals.
    for (r, n, lo, hi) in
        [(81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605), (0, 20, 0.0, 0.1611), (1, 29, 0.0061, 0.1718)]
    {
        let [a, b] = wilson(r, n, Z95);
        assert!((a - lo).abs() < 5e-5 && (b - hi).abs() < 5e-5, "{r}/{n}: [{a}, {b}] vs [{lo}, {hi}]");
    }
}

#[test]
fn wilson_intervals_at_the_ends_are_the_closed_forms() {
    // At p̂ = 0 the interval is [0, z²/(n + z²)]; at p̂ = 1, [n/(n + z²), 1]; no trials, [0, 1].
    // (To rounding: the ends are sums of terms that cancel exactly only in exact arithmetic.)
    for n in [1u64, 10, 1000, 1_000_000] {
        let z2 = Z95 * Z95;
        let edge = z2 / (n as f64 + z2);
        let [lo, hi] = wilson(0, n, Z95);
        assert!(lo.abs() < 1e-15 && (hi - edge).abs() < 1e-15, "0/{n}: [{lo}, {hi}]");
        let [lo, hi] = wilson(n, n, Z95);
        assert!((hi - 1.0).abs() < 1e-15 && (lo - (1.0 - edge)).abs() < 1e-12, "{n}/{n}: [{lo}, {hi}]");
    }
    assert_eq!(wilson(0, 0, Z95), [0.0, 1.0]);
}

#[test]
fn quantiles_interpolate_between_order_statistics_as_numpy_does() {
    // numpy.quantile's default (linear, Hyndman and Fan 7), by hand: h = (n − 1) p.
    let x = [7.0, 1.0, 3.0, 5.0, 9.0]; // sorted: 1 3 5 7 9
    for (p, want) in [(0.0, 1.0), (0.05, 1.4), (0.5, 5.0), (0.95, 8.6), (1.0, 9.0), (0.3, 3.4)] {
        let got = quantile(&x, p).unwrap().unwrap();
        assert!((got - want).abs() < 1e-12, "p {p}: {got} vs {want}");
    }
    assert_eq!(quantile(&[2.0], 0.95).unwrap(), Some(2.0));
    assert_eq!(quantile(&[], 0.5).unwrap(), None);
}

#[test]
fn a_nan_sample_or_a_p_outside_0_1_is_an_error_naming_it() {
    let message = quantile(&[1.0, f64::NAN], 0.5).unwrap_err().to_string();
    assert!(message.contains("value 1 is NaN"), "{message}");
    let message = quantile(&[1.0], 1.5).unwrap_err().to_string();
    assert!(message.contains("p must be in [0, 1], got 1.5"), "{message}");
}
