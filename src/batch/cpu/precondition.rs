//! The centralized preconditioner's group blocks on the CPU (twin of `factor` and
//! `precondition_groups` in `shaders/cg.wgsl`; SPEC §4.1): each group of two or more robots of
//! one formation has its block of the root metric — own blocks and the pair couplings
//! `−μ n nᵀ` among them — assembled and factored by dense Cholesky once per solve, and
//! `z = P⁻¹ r` solved with it in every round. A block that is not positive definite keeps a
//! zero first pivot, and its robots keep their own blocks' `z`.

use nalgebra::SVector;
use rayon::prelude::*;

use super::{coupling, RobotRmp, Slot, CHUNK};
use crate::batch::groups::GROUP_MAX;
use crate::batch::layout::BatchLayout;
use crate::real::Real;

type V<T, const D: usize> = SVector<T, D>;

/// Factors `a` (`n×n`, row-major, lower triangle read) in place into `L` with `L Lᵀ = a`;
/// false when a pivot keeps no more than [`Real::pivot_min`] of the largest diagonal entry.
fn cholesky<T: Real>(a: &mut [T], n: usize) -> bool {
    let scale = (0..n).fold(T::zero(), |s, i| s.max(a[i * n + i].abs()));
    for j in 0..n {
        let mut pivot = a[j * n + j];
        for k in 0..j {
            pivot -= a[j * n + k] * a[j * n + k];
        }
        if !(pivot > T::pivot_min() * scale && scale > T::zero()) {
            return false;
        }
        let l = pivot.sqrt();
        a[j * n + j] = l;
        for i in j + 1..n {
            let mut sum = a[i * n + j];
            for k in 0..j {
                sum -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = sum / l;
        }
    }
    true
}

/// Assembles and factors copy `b`'s group blocks into `factors` (one copy's table).
pub(super) fn factor_groups<T: Real, const D: usize>(
    layout: &BatchLayout,
    slots: &[Slot<T, D>],
    rmps: &[RobotRmp<T, D>],
    b: usize,
    factors: &mut [T],
) {
    for (g, w) in layout.groups.windows(2).enumerate() {
        let (start, end) = (w[0] as usize, w[1] as usize);
        if end - start < 2 {
            continue;
        }
        let n = (end - start) * D;
        let block = &mut factors[layout.factor_offsets[g] as usize..layout.factor_offsets[g + 1] as usize];
        block.iter_mut().for_each(|v| *v = T::zero());
        for (a, rmp) in rmps.iter().enumerate().take(end).skip(start) {
            let row = (a - start) * D;
            for (u, v) in (0..D).flat_map(|u| (0..D).map(move |v| (u, v))) {
                block[(row + u) * n + row + v] = rmp.m[(u, v)];
            }
            for &entry in &layout.entries[layout.offsets[a] as usize..layout.offsets[a + 1] as usize] {
                let Some((other, s)) = coupling(layout, slots, b, entry) else { continue };
                if other < start || other >= a {
                    continue; // outside the group, or above the diagonal
                }
                let col = (other - start) * D;
                let (held_a, held_other) = (layout.held[a], layout.held[other]);
                for (u, v) in (0..D).flat_map(|u| (0..D).map(move |v| (u, v))) {
                    if u as u32 == held_a || v as u32 == held_other {
                        continue; // a held coordinate's row and column (`team::hold`)
                    }
                    block[(row + u) * n + col + v] -= s.mu[0] * s.n[u] * s.n[v];
                }
            }
        }
        if !cholesky(block, n) {
            block[0] = T::zero(); // not positive definite: its robots keep their own blocks
        }
    }
}

/// `z = P⁻¹ r` for the groups of two or more robots whose block was factored (the others'
/// `z` is left as their own blocks gave it), in parallel over the CPU's chunks of robots,
/// which hold whole groups.
pub(super) fn precondition_groups<T: Real, const D: usize>(
    layout: &BatchLayout,
    factors: &[T],
    r: &[V<T, D>],
    z: &mut [V<T, D>],
) {
    let groups = &layout.groups;
    z.par_chunks_mut(CHUNK).enumerate().for_each(|(c, chunk)| {
        let first = groups.partition_point(|&s| (s as usize) < c * CHUNK);
        for g in first..groups.len() - 1 {
            let (start, end) = (groups[g] as usize, groups[g + 1] as usize);
            if start >= (c + 1) * CHUNK {
                break;
            }
            let l = &factors[layout.factor_offsets[g] as usize..layout.factor_offsets[g + 1] as usize];
            if end - start < 2 || l[0] == T::zero() {
                continue;
            }
            let n = (end - start) * D;
            // L y = r, then Lᵀ x = y, in place.
            let mut x = [T::zero(); GROUP_MAX * 3];
            for i in 0..n {
                let mut sum = r[start + i / D][i % D];
                for k in 0..i {
                    sum -= l[i * n + k] * x[k];
                }
                x[i] = sum / l[i * n + i];
            }
            for i in (0..n).rev() {
                let mut sum = x[i];
                for k in i + 1..n {
                    sum -= l[k * n + i] * x[k];
                }
                x[i] = sum / l[i * n + i];
            }
            for (a, z) in chunk[start - c * CHUNK..end - c * CHUNK].iter_mut().enumerate() {
                *z = V::from_fn(|u, _| x[a * D + u]);
            }
        }
    });
}
