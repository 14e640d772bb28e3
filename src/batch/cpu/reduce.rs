//! Stage 2 on the CPU (twin of `shaders/reduce.wgsl`): robot `i` of copy `b` sums
//! `Jᵀ(f − M J̇ẋ)` and `JᵀMJ` over its CSR range, in the range's fixed order.

use nalgebra::{SMatrix, SVector};

use super::{par_each, CpuBatch, RobotRmp};
use crate::batch::layout::entry_slot;
use crate::real::Real;

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Every robot's RMP from its slots, then from its neighbour pairs.
    pub(super) fn reduce(&mut self) {
        let layout = &self.layout;
        let (n, batch, p, u) = (layout.robots, layout.batch, layout.pairs.len(), layout.unaries.len());
        let slots = &self.slots;
        par_each(&mut self.rmps, |k, rmp| {
            let (b, i) = (k / n, k % n);
            let (mut f, mut m) = (SVector::<T, D>::zeros(), SMatrix::<T, D, D>::zeros());
            for &entry in &layout.entries[layout.offsets[i] as usize..layout.offsets[i + 1] as usize] {
                let (slot, end) = entry_slot(entry, b, batch, p, u);
                let s = &slots[slot];
                f += s.f[end];
                m += s.n * s.n.transpose() * s.mu[end];
                for c in 0..D {
                    m[(c, c)] += s.lambda;
                }
            }
            *rmp = RobotRmp { f, m };
        });
        self.reduce_neighbours();
    }
}
