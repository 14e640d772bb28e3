//! The condition of a centralized solve, estimated from its own conjugate-gradient rounds:
//! preconditioned CG's step lengths `α_j` and direction weights `β_j` are the Lanczos
//! tridiagonal `T` of the preconditioned root metric `P⁻¹M` (Saad, *Iterative Methods for
//! Sparse Linear Systems*, §6.7.3), whose extreme eigenvalues approach those of `P⁻¹M` within
//! a few rounds. `κ̂ = λ_max(T) / λ_min(T)` never exceeds the true condition number, and
//! `κ̂ · |r| / |f|` estimates the relative error the residual allows (SPEC §4.2).
//! Shared by every batched backend; `shaders/cg.wgsl` has the kernel language's twin.

use crate::real::Real;

/// Rounds whose coefficients enter the estimate: the extremes settle long before.
pub const LANCZOS_ROUNDS: usize = 256;
/// Bisection steps for each extreme eigenvalue (halving the Gershgorin interval each time).
const BISECTIONS: usize = 64;

/// `κ̂` from the rounds' `(α_j, β_j)`; infinite where a round broke down (`α_j ≤ 0`, a
/// direction of non-positive curvature) or `T` has a non-positive eigenvalue, 1 without rounds.
pub fn condition<T: Real>(rounds: &[(T, T)]) -> T {
    let k = rounds.len().min(LANCZOS_ROUNDS);
    if k == 0 {
        return T::one();
    }
    // A NaN step length compares as no positive one.
    let positive = |v: T| v.partial_cmp(&T::zero()) == Some(std::cmp::Ordering::Greater);
    if rounds[..k].iter().any(|&(alpha, beta)| !positive(alpha) || beta < T::zero()) {
        return T::of(f64::INFINITY);
    }
    // T's diagonal, its off-diagonal `T[j][j+1]` and that squared, each computed once (the
    // bisections read them some hundred times).
    let (mut diagonal, mut off, mut off2) =
        ([T::zero(); LANCZOS_ROUNDS], [T::zero(); LANCZOS_ROUNDS], [T::zero(); LANCZOS_ROUNDS]);
    for j in 0..k {
        let (alpha, beta) = rounds[j];
        diagonal[j] = if j == 0 { T::one() / alpha } else { T::one() / alpha + rounds[j - 1].1 / rounds[j - 1].0 };
        off[j] = beta.sqrt() / alpha;
        off2[j] = off[j] * off[j];
    }
    // Gershgorin bounds on the spectrum.
    let (mut lo, mut hi) = (T::of(f64::INFINITY), T::of(f64::NEG_INFINITY));
    for j in 0..k {
        let radius = if j > 0 { off[j - 1] } else { T::zero() } + if j + 1 < k { off[j] } else { T::zero() };
        lo = lo.min(diagonal[j] - radius);
        hi = hi.max(diagonal[j] + radius);
    }
    // Sturm counts: how many eigenvalues of T lie below each of two points, their two
    // recurrences in one loop (independent, so that their divisions overlap).
    let below = |x: [T; 2]| {
        let (mut count, mut d) = ([0; 2], [T::one(); 2]);
        for j in 0..k {
            for e in 0..2 {
                let coupling = if j > 0 { off2[j - 1] / d[e] } else { T::zero() };
                d[e] = diagonal[j] - x[e] - coupling;
                if d[e] == T::zero() {
                    d[e] = T::of(-1e-30); // a zero pivot counts as an eigenvalue at x
                }
                if d[e] < T::zero() {
                    count[e] += 1;
                }
            }
        }
        count
    };
    // The smallest x with at least 1 eigenvalue below it, and with k: both bisections at once,
    // each ending when its (a, b) stops moving (every later step would repeat the last).
    let targets = [1, k];
    let (mut a, mut b, mut moving) = ([lo; 2], [hi; 2], [true; 2]);
    for _ in 0..BISECTIONS {
        let mid = [0, 1].map(|e| (a[e] + b[e]) * T::of(0.5));
        let count = below(mid);
        for e in 0..2 {
            if moving[e] {
                let before = (a[e], b[e]);
                if count[e] >= targets[e] {
                    b[e] = mid[e]
                } else {
                    a[e] = mid[e]
                }
                moving[e] = (a[e], b[e]) != before;
            }
        }
        if moving == [false; 2] {
            break;
        }
    }
    let [smallest, largest] = b;
    let kappa = largest / smallest;
    // κ̂ ≥ 1 for a positive definite T; anything else (a NaN among the rounds) is untrusted.
    if smallest > T::zero() && kappa >= T::one() {
        kappa
    } else {
        T::of(f64::INFINITY)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Plain CG on `M` from `x = 0`, recording `(α_j, β_j)` until `|r| ≤ 1e-13 |f|` (the
    /// f64 backend's tolerance) or `3n` rounds.
    fn cg_rounds(m: &DMatrix<f64>, f: &DVector<f64>) -> Vec<(f64, f64)> {
        let mut r = f.clone();
        let mut p = r.clone();
        let mut rr = r.dot(&r);
        let mut out = Vec::new();
        while out.len() < 3 * f.len() && rr > 1e-26 * f.dot(f) {
            let q = m * &p;
            let alpha = rr / p.dot(&q);
            r -= &q * alpha;
            let next = r.dot(&r);
            out.push((alpha, next / rr));
            p = &r + &p * (next / rr);
            rr = next;
        }
        out
    }

    /// On a matrix of known spectrum (eigenvalues 1 to 10^4, log-spaced, in a random
    /// orthogonal basis) the estimate approaches the true condition number from below: within
    /// 1% once CG has converged, well on its way after 10 rounds, and the same in f32 to
    /// 1e-3 from the same coefficients; a breakdown (α ≤ 0) is infinite.
    #[test]
    fn the_estimate_approaches_the_condition_number_from_below() {
        let n = 30;
        let eigenvalues = DVector::from_fn(n, |k, _| 10f64.powf(4.0 * k as f64 / (n - 1) as f64));
        let mut seed = 7u64;
        let mut uniform = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let q = DMatrix::from_fn(n, n, |_, _| uniform()).qr().q();
        let m = &q * DMatrix::from_diagonal(&eigenvalues) * q.transpose();
        let f = DVector::from_fn(n, |_, _| uniform());
        let rounds = cg_rounds(&m, &f);
        let kappa = condition(&rounds);
        assert!(kappa <= 1e4 * (1.0 + 1e-9) && kappa > 0.99e4, "κ̂ = {kappa:e} after {} rounds", rounds.len());
        let few = condition(&rounds[..10]);
        assert!(few <= kappa * (1.0 + 1e-9) && few > 1e2, "κ̂ after 10 rounds = {few:e}");
        let single: Vec<(f32, f32)> = rounds.iter().map(|&(a, b)| (a as f32, b as f32)).collect();
        assert!((condition(&single) as f64 / kappa - 1.0).abs() < 1e-3);
        assert_eq!(condition::<f64>(&[]), 1.0);
        assert!(condition(&[(1.0f64, 0.5), (0.0, 0.1)]).is_infinite());
    }

    /// The estimate as first written: every entry of `T` recomputed where it is read, and all
    /// [`BISECTIONS`] steps of each bisection taken.
    fn condition_in_full<T: Real>(rounds: &[(T, T)]) -> T {
        let k = rounds.len();
        let diagonal = |j: usize| {
            let first = T::one() / rounds[j].0;
            if j == 0 {
                first
            } else {
                first + rounds[j - 1].1 / rounds[j - 1].0
            }
        };
        let off = |j: usize| rounds[j].1.sqrt() / rounds[j].0;
        let (mut lo, mut hi) = (T::of(f64::INFINITY), T::of(f64::NEG_INFINITY));
        for j in 0..k {
            let radius = if j > 0 { off(j - 1) } else { T::zero() } + if j + 1 < k { off(j) } else { T::zero() };
            lo = lo.min(diagonal(j) - radius);
            hi = hi.max(diagonal(j) + radius);
        }
        let below = |x: T| {
            let (mut count, mut d) = (0, T::one());
            for j in 0..k {
                let coupling = if j > 0 { off(j - 1) * off(j - 1) / d } else { T::zero() };
                d = diagonal(j) - x - coupling;
                if d == T::zero() {
                    d = T::of(-1e-30);
                }
                count += usize::from(d < T::zero());
            }
            count
        };
        let bisect = |target: usize| {
            let (mut a, mut b) = (lo, hi);
            for _ in 0..BISECTIONS {
                let mid = (a + b) * T::of(0.5);
                if below(mid) >= target {
                    b = mid
                } else {
                    a = mid
                }
            }
            b
        };
        bisect(k) / bisect(1)
    }

    /// The estimate's tables and its early end of each bisection (once `a` and `b` stop moving)
    /// change no bit: on random rounds of 1 to 60, in f64 and f32, it equals the estimate
    /// written in full.
    #[test]
    fn the_estimate_ends_its_bisections_early_without_changing_a_bit() {
        let mut seed = 11u64;
        let mut uniform = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // Wide rounds (condition numbers to about 10⁸: the bisections for the smallest
        // eigenvalue never reach adjacent floats) and narrow ones (near 1: both do, and end early).
        for (k, wide) in (1..=60).flat_map(|k| [(k, true), (k, false)]) {
            let (spread, offset) = if wide { (4.0, 2.0) } else { (0.05, 0.0) };
            let draw = |u: f64, v: f64| {
                (10f64.powf(spread * u - offset), 10f64.powf(if wide { 2.0 * v - 1.5 } else { v - 4.0 }))
            };
            let rounds: Vec<(f64, f64)> = (0..k).map(|_| draw(uniform(), uniform())).collect();
            let (fast, full) = (condition(&rounds), condition_in_full(&rounds));
            assert!(fast.is_finite() && fast >= 1.0, "k = {k}: κ̂ = {fast}");
            assert_eq!(fast.to_bits(), full.to_bits(), "k = {k}, wide {wide}: {fast} against {full}");
            let single: Vec<(f32, f32)> = rounds.iter().map(|&(a, b)| (a as f32, b as f32)).collect();
            assert_eq!(condition(&single).to_bits(), condition_in_full(&single).to_bits(), "k = {k}, wide {wide}, f32");
        }
    }
}
