//! Stage 3 for centralized RMPflow on the CPU (twin of `shaders/cg.wgsl`): each copy's coupled
//! root system (SPEC §4) by block-Jacobi preconditioned conjugate gradients (blocks per
//! robot, or per group of a formation's robots: `precondition.rs`), matrix-free, with
//! the shader's rounds and stopping rule; products and dot products split over threads in
//! fixed chunks.

use nalgebra::SVector;
use rayon::prelude::*;

use super::neighbours::Contact;
use super::precondition::{factor_groups, precondition_groups};
use super::resolve::Block;
use super::{chunk_total, coupling, par_sum, CgState, CpuBatch, RobotRmp, Slot, CHUNK};
use crate::batch::lanczos::{condition, LANCZOS_ROUNDS};
use crate::batch::layout::{BatchLayout, ENTRY_UNARY, NO_HELD};
use crate::neighbours::NeighbourLists;
use crate::real::Real;

/// The relative residual `|f − M a| / |f|`, in f64, at which refinement stops.
const REFINED_TOLERANCE: f64 = 1e-12;

type V<T, const D: usize> = SVector<T, D>;

/// The solver's vectors for one copy, kept between solves (no allocation in a step).
pub(super) struct Work<T: Real, const D: usize> {
    r: Vec<V<T, D>>,
    z: Vec<V<T, D>>,
    p: Vec<V<T, D>>,
    q: Vec<V<T, D>>,
    partial: Vec<T>,
    rz_partial: Vec<T>,
    /// Each robot's own block, factored once per solve ([`Block`]), and the listed pairs'
    /// couplings gathered row by row ([`RootMetric`]).
    blocks: Vec<Block<T, D>>,
    offsets: Vec<u32>,
    listed: Vec<(u32, Contact<T, D>)>,
    /// `(α_j, β_j)` of the current solve's first rounds, for the condition estimate.
    rounds: Vec<(T, T)>,
    /// Refinement in f64: the accumulated answer, the residual `f − M a`, a product, and
    /// the partial sums of their norms.
    x64: Vec<V<f64, D>>,
    r64: Vec<V<f64, D>>,
    q64: Vec<V<f64, D>>,
    partial64: Vec<f64>,
    /// The preconditioner's factored group blocks of the copy being solved.
    factors: Vec<T>,
}

impl<T: Real, const D: usize> Work<T, D> {
    /// Vectors for `layout`'s robots, room for their dot products' partial sums and for its
    /// group factors.
    pub(super) fn new(layout: &BatchLayout) -> Self {
        let robots = layout.robots;
        let zeros = vec![V::<T, D>::zeros(); robots];
        let zeros64 = vec![V::<f64, D>::zeros(); robots];
        let chunks = robots.div_ceil(CHUNK).max(1);
        let offsets = listed_offsets(layout);
        Self {
            r: zeros.clone(),
            z: zeros.clone(),
            p: zeros.clone(),
            q: zeros,
            partial: vec![T::zero(); chunks],
            rz_partial: vec![T::zero(); chunks],
            blocks: Vec::new(),
            listed: Vec::new(),
            offsets,
            rounds: Vec::with_capacity(LANCZOS_ROUNDS),
            x64: zeros64.clone(),
            r64: zeros64.clone(),
            q64: zeros64,
            partial64: vec![0.0; chunks],
            factors: vec![T::zero(); *layout.factor_offsets.last().unwrap_or(&0) as usize],
        }
    }

    /// Bytes held.
    pub(super) fn bytes(&self) -> usize {
        std::mem::size_of_val(&self.r[..]) * 4
            + std::mem::size_of_val(&self.partial[..]) * 2
            + std::mem::size_of_val(&self.blocks[..])
            + self.offsets.capacity() * 4
            + self.listed.capacity() * std::mem::size_of::<(u32, Contact<T, D>)>()
            + std::mem::size_of_val(&self.x64[..]) * 3
            + std::mem::size_of_val(&self.partial64[..])
            + std::mem::size_of_val(&self.factors[..])
    }
}

/// A copy's neighbour lists with the coupling of each entry.
type Neighbours<'a, T, const D: usize> = Option<(&'a NeighbourLists, &'a [Contact<T, D>])>;

/// Copy `b`'s root metric as its products read it: each robot's own block, its listed pairs'
/// couplings gathered once per solve into one compact row per robot (`offsets`, the robot at
/// the other end and the coupling, in the CSR's order), then its neighbours'.
struct RootMetric<'a, T: Real, const D: usize> {
    rmps: &'a [RobotRmp<T, D>],
    offsets: &'a [u32],
    listed: &'a [(u32, Contact<T, D>)],
    neighbours: Neighbours<'a, T, D>,
    held: &'a [u32],
}

/// Where each robot's row of listed pair couplings starts (its CSR entries less its unary
/// ones): the same for every copy of the layout.
fn listed_offsets(layout: &BatchLayout) -> Vec<u32> {
    let rows = (0..layout.robots).map(|i| {
        let entries = &layout.entries[layout.offsets[i] as usize..layout.offsets[i + 1] as usize];
        entries.iter().filter(|&&e| e & ENTRY_UNARY == 0).count() as u32
    });
    std::iter::once(0)
        .chain(rows.scan(0, |total, row| {
            *total += row;
            Some(*total)
        }))
        .collect()
}

/// Gathers copy `b`'s listed pair couplings `−μ n nᵀ` row by row into `listed` (rows at
/// `offsets`), in parallel over chunks of [`CHUNK`] robots.
fn gather_listed<T: Real, const D: usize>(
    layout: &BatchLayout,
    slots: &[Slot<T, D>],
    b: usize,
    offsets: &[u32],
    listed: &mut [(u32, Contact<T, D>)],
) {
    let mut rows = Vec::with_capacity(layout.robots.div_ceil(CHUNK));
    let mut rest = listed;
    for start in (0..layout.robots).step_by(CHUNK) {
        let end = (start + CHUNK).min(layout.robots);
        let (chunk, tail) = rest.split_at_mut((offsets[end] - offsets[start]) as usize);
        rows.push((start..end, chunk));
        rest = tail;
    }
    rows.into_par_iter().for_each(|(robots, chunk)| {
        let couplings =
            robots.flat_map(|i| &layout.entries[layout.offsets[i] as usize..layout.offsets[i + 1] as usize]);
        let gathered = couplings.filter_map(|&entry| coupling(layout, slots, b, entry));
        for (out, (other, s)) in chunk.iter_mut().zip(gathered) {
            *out = (other as u32, Contact { mu: s.mu[0], n: s.n });
        }
    });
}

impl<T: Real, const D: usize> RootMetric<'_, T, D> {
    /// `q = M p` in scalar `U` (the metric's entries widened from `T`): own blocks plus the
    /// pair couplings `−μ n nᵀ p_other`, the listed pairs' and then the neighbours'; a held
    /// coordinate's row is zero (its own block's diagonal is applied to `p`'s zero there).
    /// Returns `pᵀ q`, summed as [`par_sum`] sums (chunk by chunk into `partial`).
    fn product<U: Real>(&self, p: &[V<U, D>], q: &mut [V<U, D>], partial: &mut [U]) -> U {
        let widen = |v: T| U::of(v.to_f64());
        let row = |i: usize| {
            let mut sum = self.rmps[i].m.map(widen) * p[i];
            for (other, c) in &self.listed[self.offsets[i] as usize..self.offsets[i + 1] as usize] {
                let n = c.n.map(widen);
                sum -= n * (widen(c.mu) * n.dot(&p[*other as usize]));
            }
            if let Some((lists, contacts)) = self.neighbours {
                let start = lists.offsets[i] as usize;
                for (&j, c) in lists.of(i).iter().zip(&contacts[start..]) {
                    let n = c.n.map(widen);
                    sum -= n * (widen(c.mu) * n.dot(&p[j as usize]));
                }
            }
            if let Some(&c) = self.held.get(i).filter(|&&c| c != NO_HELD) {
                sum[c as usize] = U::zero(); // a held coordinate's row of the restricted system
            }
            sum
        };
        let chunks = q.len().div_ceil(CHUNK);
        q.par_chunks_mut(CHUNK).zip(partial[..chunks].par_iter_mut()).enumerate().for_each(|(c, (chunk, part))| {
            *part = U::zero();
            for (k, q) in chunk.iter_mut().enumerate() {
                let i = c * CHUNK + k;
                *q = row(i);
                *part += p[i].dot(q);
            }
        });
        chunk_total(&partial[..chunks])
    }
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
    /// Solves every copy's root system by mixed-precision iterative refinement (SPEC §4.2): the
    /// residual `f − M a` and the answer are kept in f64, each correction is solved in `T` by
    /// preconditioned CG (in f64 the first solve already meets the tolerance), until the
    /// residual reaches `REFINED_TOLERANCE` or stops shrinking. Robots whose own block is not
    /// positive definite are flagged (their preconditioner block is zero).
    pub(super) fn cg_solve(&mut self) {
        let n = self.layout.robots;
        let epsilon = self.layout.evaluation_epsilon(T::default_epsilon().to_f64());
        for b in 0..self.layout.batch {
            let rmps = &self.rmps[b * n..(b + 1) * n];
            factor_groups(&self.layout, &self.slots, rmps, b, &mut self.work.factors);
            let Work { x64, r64, partial64, blocks, offsets, listed, .. } = &mut self.work;
            // Sized at the first solve: a forest run never holds them.
            blocks.resize(n, Block::Zero);
            blocks.par_iter_mut().zip(rmps).with_min_len(CHUNK).for_each(|(k, m)| *k = Block::of(&m.m));
            listed.resize(offsets.last().map_or(0, |&o| o as usize), (0, Contact::default()));
            gather_listed(&self.layout, &self.slots, b, offsets, listed);
            x64.par_iter_mut().with_min_len(CHUNK).for_each(|x| *x = V::zeros());
            r64.par_iter_mut().zip(rmps).with_min_len(CHUNK).for_each(|(r, m)| *r = m.f.map(|v| v.to_f64()));
            let ff = par_sum(partial64, n, |i| r64[i].norm_squared());
            let (mut rr, mut total, mut kappa) = (ff, CgState::<T>::default(), T::one());
            for refinement in 0..self.run.refinements.max(1) {
                // The correction's right-hand side, scaled to unit size for T's range (the first
                // solve runs even for f = 0: it flags robots whose own block is singular).
                let scale = if rr > 0.0 { rr.sqrt() } else { 1.0 };
                if rr == 0.0 && refinement > 0 {
                    break;
                }
                let Work { r, r64, .. } = &mut self.work;
                r.par_iter_mut()
                    .zip(r64.par_iter())
                    .with_min_len(CHUNK)
                    .for_each(|(r, r64)| *r = (r64 / scale).map(T::of));
                self.work.rounds.clear();
                let s = self.pcg(b);
                // Each correction's own estimate; later corrections' right-hand sides are the
                // modes the earlier ones left, which shows the small eigenvalues the first
                // (stopped at T's tolerance) may not have reached.
                kappa = kappa.max(condition(&self.work.rounds));
                if refinement == 0 {
                    total = s;
                } else {
                    total.iterations += s.iterations;
                }
                let rmps = &self.rmps[b * n..(b + 1) * n];
                let Work { x64, r64, q64, partial64, offsets, listed, .. } = &mut self.work;
                let a = &self.a[b * n..(b + 1) * n];
                x64.par_iter_mut().zip(a).with_min_len(CHUNK).for_each(|(x, a)| *x += a.map(|v| v.to_f64()) * scale);
                let neighbours = self.neighbourhood.as_ref().map(|nb| (&nb.lists[b], &nb.contacts[b][..]));
                let metric = RootMetric { rmps, offsets, listed, neighbours, held: &self.layout.held };
                metric.product(x64, q64, partial64);
                r64.par_iter_mut()
                    .zip(q64.par_iter().zip(rmps))
                    .with_min_len(CHUNK)
                    .for_each(|(r, (q, m))| *r = m.f.map(|v| v.to_f64()) - q);
                let next = par_sum(partial64, n, |i| r64[i].norm_squared());
                let shrunk = next < 0.25 * rr;
                rr = next;
                if !shrunk || rr <= REFINED_TOLERANCE * REFINED_TOLERANCE * ff || rr.is_nan() {
                    break;
                }
            }
            let Work { x64, .. } = &self.work;
            let x = &mut self.a[b * n..(b + 1) * n];
            x.par_iter_mut().zip(x64.par_iter()).with_min_len(CHUNK).for_each(|(x, x64)| *x = x64.map(T::of));
            // Converged: the refined residual meets the solver's own tolerance or the target.
            let tolerance = self.run.cg_tolerance.unwrap_or_else(T::cg_tolerance).max(REFINED_TOLERANCE);
            total.converged = rr <= tolerance * tolerance * ff;
            total.residual = if ff > 0.0 { (rr / ff).sqrt() } else { 0.0 };
            total.condition = kappa;
            total.robot = largest(x);
            let worst = &mut self.cg[b];
            worst.rounds = worst.rounds.max(total.iterations);
            if worst.solve.as_ref().is_none_or(|w| total.bound(epsilon) > w.bound(epsilon)) {
                worst.solve = Some(total);
            }
        }
    }

    /// One preconditioned CG solve of copy `b`'s `M y = r` (`r` in the work vectors) into
    /// its accelerations, to the tolerance of `T`, keeping its rounds' coefficients for the
    /// condition estimate.
    fn pcg(&mut self, b: usize) -> CgState<T> {
        let tolerance = self.run.cg_tolerance.unwrap_or_else(T::cg_tolerance);
        let tolerance2 = T::of(tolerance * tolerance);
        let n = self.layout.robots;
        let rmps = &self.rmps[b * n..(b + 1) * n];
        let Work { r, z, p, q, partial, rz_partial, rounds, factors, blocks, offsets, listed, .. } = &mut self.work;
        let x = &mut self.a[b * n..(b + 1) * n];
        x.par_iter_mut().with_min_len(CHUNK).for_each(|x| *x = V::zeros());
        let flags = &mut self.singular[b * n..(b + 1) * n];
        z.par_iter_mut()
            .zip(flags.par_iter_mut())
            .zip(blocks.par_iter().zip(r.par_iter()))
            .with_min_len(CHUNK)
            .for_each(|((z, flag), (block, r))| match block.solve(r) {
                Some(v) => *z = v,
                None => (*z, *flag) = (V::zeros(), true),
            });
        precondition_groups(&self.layout, factors, r, z);
        p.copy_from_slice(z);
        let ff = par_sum(partial, n, |i| r[i].dot(&r[i]));
        let mut s = CgState { rz: par_sum(partial, n, |i| r[i].dot(&z[i])), rr: ff, ff, ..Default::default() };
        s.converged = ff <= tolerance2 * ff;
        let neighbours = self.neighbourhood.as_ref().map(|nb| (&nb.lists[b], &nb.contacts[b][..]));
        let metric = RootMetric { rmps, offsets, listed, neighbours, held: &self.layout.held };
        let grouped = self.layout.groups.windows(2).any(|w| w[1] - w[0] >= 2);
        let chunks = n.div_ceil(CHUNK);
        while !s.converged && (s.iterations as usize) < self.run.cg_max_rounds {
            let pq = metric.product(p, q, partial);
            let alpha = if pq <= T::zero() { T::zero() } else { s.rz / pq };
            // x += α p, r −= α q and z = P⁻¹ r in one pass, with rᵀr and rᵀz summed chunk by
            // chunk as `par_sum` sums them.
            let vectors = x.par_chunks_mut(CHUNK).zip(r.par_chunks_mut(CHUNK)).zip(z.par_chunks_mut(CHUNK));
            let sums = partial[..chunks].par_iter_mut().zip(rz_partial[..chunks].par_iter_mut());
            vectors.zip(sums).enumerate().for_each(|(c, (((x, r), z), (rr, rz)))| {
                (*rr, *rz) = (T::zero(), T::zero());
                for k in 0..x.len() {
                    let i = c * CHUNK + k;
                    x[k] += p[i] * alpha;
                    r[k] -= q[i] * alpha;
                    z[k] = blocks[i].solve(&r[k]).unwrap_or_else(V::zeros);
                    *rz += r[k].dot(&z[k]);
                    *rr += r[k].dot(&r[k]);
                }
            });
            s.rr = chunk_total(&partial[..chunks]);
            let mut rz = chunk_total(&rz_partial[..chunks]);
            if grouped {
                precondition_groups(&self.layout, factors, r, z);
                rz = par_sum(partial, n, |i| r[i].dot(&z[i]));
            }
            s.iterations += 1;
            let beta = if s.rz == T::zero() { T::zero() } else { rz / s.rz };
            if rounds.len() < LANCZOS_ROUNDS {
                rounds.push((alpha, beta));
            }
            s.rz = rz;
            s.converged = s.rr <= tolerance2 * s.ff;
            p.par_iter_mut().zip(z.par_iter()).with_min_len(CHUNK).for_each(|(p, z)| *p = z + *p * beta);
        }
        s
    }
}
