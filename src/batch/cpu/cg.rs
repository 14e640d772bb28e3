//! Stage 3 for centralized RMPflow on the CPU (twin of `shaders/cg.wgsl`): each copy's coupled
//! root system (SPEC §4) by block-Jacobi preconditioned conjugate gradients, matrix-free, with
//! the shader's rounds and stopping rule; products and dot products split over threads in
//! fixed chunks.

use nalgebra::SVector;
use rayon::prelude::*;

use super::resolve::solve_block;
use super::{par_each, par_sum, CgState, CpuBatch, RobotRmp, Slot, CHUNK};
use crate::batch::CgReport;
use crate::batch::lanczos::{condition, LANCZOS_ROUNDS};
use crate::batch::layout::{entry_slot, BatchLayout, ENTRY_UNARY};
use crate::real::Real;

type V<T, const D: usize> = SVector<T, D>;

/// The solver's vectors for one copy, kept between solves (no allocation in a step).
pub(super) struct Work<T: Real, const D: usize> {
    r: Vec<V<T, D>>,
    z: Vec<V<T, D>>,
    p: Vec<V<T, D>>,
    q: Vec<V<T, D>>,
    partial: Vec<T>,
    /// `(α_j, β_j)` of the first rounds, for the condition estimate.
    rounds: Vec<(T, T)>,
}

impl<T: Real, const D: usize> Work<T, D> {
    /// Vectors for `robots` robots, and room for their dot products' partial sums.
    pub(super) fn new(robots: usize) -> Self {
        let zeros = vec![V::<T, D>::zeros(); robots];
        Self {
            r: zeros.clone(),
            z: zeros.clone(),
            p: zeros.clone(),
            q: zeros,
            partial: vec![T::zero(); robots.div_ceil(CHUNK).max(1)],
            rounds: Vec::with_capacity(LANCZOS_ROUNDS),
        }
    }

    /// Bytes held.
    pub(super) fn bytes(&self) -> usize {
        std::mem::size_of_val(&self.r[..]) * 4 + std::mem::size_of_val(&self.partial[..])
    }
}

/// `q = M p` for copy `b`: own blocks plus the pair couplings `−μ n nᵀ p_other`.
fn matvec<T: Real, const D: usize>(
    layout: &BatchLayout,
    slots: &[Slot<T, D>],
    rmps: &[RobotRmp<T, D>],
    b: usize,
    p: &[V<T, D>],
    q: &mut [V<T, D>],
) {
    par_each(q, |i, q| {
        let mut sum = rmps[i].m * p[i];
        for &entry in &layout.entries[layout.offsets[i] as usize..layout.offsets[i + 1] as usize] {
            if entry & ENTRY_UNARY != 0 {
                continue;
            }
            let leaf = &layout.pairs[entry as usize / 2];
            let other = if entry % 2 == 0 { leaf.j } else { leaf.i } as usize;
            let (slot, _) = entry_slot(entry, b, layout.batch, layout.pairs.len(), layout.unaries.len());
            let s = &slots[slot];
            sum -= s.n * (s.mu[0] * s.n.dot(&p[other]));
        }
        *q = sum;
    });
}

/// The robot with the largest acceleration (the first of equals): where an ill-conditioned
/// solve's error goes.
fn largest<T: Real, const D: usize>(a: &[V<T, D>]) -> u32 {
    let mut best = (0, T::zero());
    for (i, a) in a.iter().enumerate() {
        let size = a.norm_squared();
        if size > best.1 {
            best = (i, size);
        }
    }
    best.0 as u32
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Solves every copy's root system; robots whose own block is not positive definite are
    /// flagged (their preconditioner block is zero).
    pub(super) fn cg_solve(&mut self) {
        let tolerance = self.run.cg_tolerance.unwrap_or_else(T::cg_tolerance);
        let tolerance2 = T::of(tolerance * tolerance);
        let n = self.layout.robots;
        for b in 0..self.layout.batch {
            let rmps = &self.rmps[b * n..(b + 1) * n];
            let Work { r, z, p, q, partial, rounds } = &mut self.work;
            rounds.clear();
            let x = &mut self.a[b * n..(b + 1) * n];
            x.par_iter_mut().for_each(|x| *x = V::zeros());
            r.par_iter_mut().zip(rmps).for_each(|(r, m)| *r = m.f);
            let flags = &mut self.singular[b * n..(b + 1) * n];
            z.par_iter_mut().zip(flags.par_iter_mut()).zip(rmps.par_iter().zip(r.par_iter())).for_each(
                |((z, flag), (m, r))| match solve_block(&m.m, r) {
                    Some(v) => *z = v,
                    None => (*z, *flag) = (V::zeros(), true),
                },
            );
            p.copy_from_slice(z);
            let ff = par_sum(partial, n, |i| r[i].dot(&r[i]));
            let mut s = CgState { rz: par_sum(partial, n, |i| r[i].dot(&z[i])), rr: ff, ff, ..Default::default() };
            s.converged = ff <= tolerance2 * ff;
            while !s.converged && (s.iterations as usize) < self.run.cg_max_rounds {
                matvec(&self.layout, &self.slots, rmps, b, p, q);
                let pq = par_sum(partial, n, |i| p[i].dot(&q[i]));
                let alpha = if pq <= T::zero() { T::zero() } else { s.rz / pq };
                let vectors = x.par_iter_mut().zip(r.par_iter_mut()).zip(z.par_iter_mut());
                vectors.zip(p.par_iter().zip(q.par_iter().zip(rmps))).with_min_len(CHUNK).for_each(
                    |(((x, r), z), (p, (q, m)))| {
                        *x += p * alpha;
                        *r -= q * alpha;
                        *z = solve_block(&m.m, r).unwrap_or_else(V::zeros);
                    },
                );
                let rz = par_sum(partial, n, |i| r[i].dot(&z[i]));
                s.rr = par_sum(partial, n, |i| r[i].dot(&r[i]));
                s.iterations += 1;
                let beta = if s.rz == T::zero() { T::zero() } else { rz / s.rz };
                if rounds.len() < LANCZOS_ROUNDS {
                    rounds.push((alpha, beta));
                }
                s.rz = rz;
                s.converged = s.rr <= tolerance2 * s.ff;
                p.par_iter_mut().zip(z.par_iter()).with_min_len(CHUNK).for_each(|(p, z)| *p = z + *p * beta);
            }
            // The true residual |f − M a|², which the recursively updated r drifts from in
            // rounding: the larger of the two is reported (a NaN too).
            matvec(&self.layout, &self.slots, rmps, b, x, q);
            let true_rr = par_sum(partial, n, |i| (rmps[i].f - q[i]).norm_squared());
            if true_rr.partial_cmp(&s.rr) != Some(std::cmp::Ordering::Less) {
                s.rr = true_rr;
            }
            s.condition = condition(rounds);
            s.robot = largest(x);
            let worst = &mut self.cg[b];
            worst.rounds = worst.rounds.max(s.iterations);
            let bound = |s: &CgState<T>| CgReport::bound(s.converged, s.residual(), s.condition.to_f64(), T::default_epsilon().to_f64());
            if worst.solve.as_ref().map_or(true, |w| bound(&s) > bound(w)) {
                worst.solve = Some(s);
            }
        }
    }
}
