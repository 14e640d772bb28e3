//! Stage 3 for the RMP-forest on the CPU (twin of `shaders/resolve.wgsl`): one `d×d` Cholesky
//! solve per robot (SPEC §5). A robot on which no leaf acts (`M_i = 0`) does not accelerate
//! (SPEC §3.2.1); any other metric that is not positive definite gives zero and a raised flag.

use nalgebra::{SMatrix, SVector};

use rayon::prelude::*;

use super::{CpuBatch, CHUNK};
use crate::real::Real;

/// Solves `m a = f` by Cholesky; `a = 0` when `m = 0` (the zero-metric rule, SPEC §3.2.1);
/// `None` when `m` is otherwise not positive definite: some pivot keeps no more than
/// [`Real::pivot_min`] of the largest diagonal entry (the shaders' `solve_block`).
pub(crate) fn solve_block<T: Real, const D: usize>(m: &SMatrix<T, D, D>, f: &SVector<T, D>) -> Option<SVector<T, D>> {
    if m.iter().all(|&v| v == T::zero()) {
        return Some(SVector::zeros());
    }
    let scale = m.diagonal().iter().fold(T::zero(), |s, &x| s.max(x.abs()));
    let chol = m.cholesky()?;
    let pivots_ok = chol.l_dirty().diagonal().iter().all(|&l| l * l > T::pivot_min() * scale);
    (scale > T::zero() && pivots_ok).then(|| chol.solve(f))
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// `a_i = M_i⁻¹ f_i` for every robot of every copy.
    pub(super) fn resolve(&mut self) {
        let rmps = &self.rmps;
        let robots = self.a.par_iter_mut().zip(self.singular.par_iter_mut()).zip(rmps.par_iter());
        robots.with_min_len(CHUNK).for_each(|((a, singular), rmp)| match solve_block(&rmp.m, &rmp.f) {
            Some(x) => *a = x,
            None => (*a, *singular) = (SVector::zeros(), true),
        });
    }
}
