//! Stage 3 for the RMP-forest on the CPU (twin of `shaders/resolve.wgsl`): one `d×d` Cholesky
//! solve per robot (SPEC §5). A robot on which no leaf acts (`M_i = 0`) does not accelerate
//! (SPEC §3.2.1); any other metric that is not positive definite gives zero and a raised flag.

use nalgebra::{Cholesky, Const, SMatrix, SVector};

use rayon::prelude::*;

use super::{CpuBatch, CHUNK};
use crate::real::Real;

/// A robot's own block `M_i`, factored once for every solve with it.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Block<T: Real, const D: usize> {
    /// `M_i = 0`: the robot does not accelerate (SPEC §3.2.1).
    Zero,
    /// Not positive definite: zero, and a raised flag.
    Singular,
    /// Positive definite, with its Cholesky factor.
    Factor(Cholesky<T, Const<D>>),
}

impl<T: Real, const D: usize> Block<T, D> {
    /// Factors `m` by Cholesky: singular when some pivot keeps no more than
    /// [`Real::pivot_min`] of the largest diagonal entry (the shaders' `solve_block`).
    pub(crate) fn of(m: &SMatrix<T, D, D>) -> Self {
        if m.iter().all(|&v| v == T::zero()) {
            return Block::Zero;
        }
        let scale = m.diagonal().iter().fold(T::zero(), |s, &x| s.max(x.abs()));
        match m.cholesky() {
            Some(chol)
                if scale > T::zero() && chol.l_dirty().diagonal().iter().all(|&l| l * l > T::pivot_min() * scale) =>
            {
                Block::Factor(chol)
            }
            _ => Block::Singular,
        }
    }

    /// `M_i⁻¹ f`; `None` when singular.
    pub(crate) fn solve(&self, f: &SVector<T, D>) -> Option<SVector<T, D>> {
        match self {
            Block::Zero => Some(SVector::zeros()),
            Block::Singular => None,
            Block::Factor(chol) => Some(chol.solve(f)),
        }
    }
}

/// Solves `m a = f` by Cholesky ([`Block::of`]); `a = 0` when `m = 0` (the zero-metric rule,
/// SPEC §3.2.1); `None` when `m` is otherwise not positive definite.
pub(crate) fn solve_block<T: Real, const D: usize>(m: &SMatrix<T, D, D>, f: &SVector<T, D>) -> Option<SVector<T, D>> {
    Block::of(m).solve(f)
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
