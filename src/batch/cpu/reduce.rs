//! Stage 2 on the CPU (twin of `shaders/reduce.wgsl`): robot `i` of copy `b` sums
//! `Jᵀ(f − M J̇ẋ)` and `JᵀMJ` over its CSR range, in the range's fixed order: its pair leaves'
//! slots and its own unary leaves, evaluated here; then its neighbour pairs; a ground robot's
//! then holds its height (`team::hold`, the reference's own), and a look-ahead robot's own RMP
//! joins (`headings.rs`).

use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;

use super::unary::UnaryInputs;
use super::{CpuBatch, RobotRmp, CHUNK};
use crate::batch::layout::{ENTRY_UNARY, NO_HELD};
use crate::real::Real;
use crate::team::hold;

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Every robot's RMP from its slots and unary leaves (with their energy, when recorded),
    /// then from its neighbour pairs.
    pub(super) fn reduce(&mut self) {
        let energy = self.recording();
        let layout = &self.layout;
        let (n, p) = (layout.robots, layout.pairs.len());
        let unaries = UnaryInputs {
            layout,
            tables: &self.unary_tables,
            x: super::evaluate::seen(layout, &self.x, &self.sensed),
            v: &self.v,
            knots: &self.knots,
            cycle_current: &self.cycle_current,
            time: T::of(self.clock.time(&self.run)),
        };
        let slots = &self.slots;
        let robots = self.rmps.par_chunks_mut(CHUNK).zip(self.robot_energy.par_chunks_mut(CHUNK));
        robots.enumerate().for_each(|(c, (rmps, energies))| {
            for (o, (rmp, robot_energy)) in rmps.iter_mut().zip(energies).enumerate() {
                let k = c * CHUNK + o;
                let (b, i) = (k / n, k % n);
                let (mut f, mut m, mut e) = (SVector::<T, D>::zeros(), SMatrix::<T, D, D>::zeros(), T::zero());
                for &entry in &layout.entries[layout.offsets[i] as usize..layout.offsets[i + 1] as usize] {
                    let (s, end) = if entry & ENTRY_UNARY != 0 {
                        let (s, energy) = unaries.term(b, (entry & !ENTRY_UNARY) as usize, energy);
                        e += energy;
                        (s, 0)
                    } else {
                        (slots[b * p + entry as usize / 2], entry as usize % 2)
                    };
                    f += s.f[end];
                    m += s.n * s.n.transpose() * s.mu[end];
                    for c in 0..D {
                        m[(c, c)] += s.lambda;
                    }
                }
                *rmp = RobotRmp { f, m };
                if energy {
                    *robot_energy = e;
                }
            }
        });
        self.reduce_neighbours();
        if self.layout.held.iter().any(|&c| c != NO_HELD) {
            let (held, n) = (&self.layout.held, self.layout.robots);
            self.rmps.par_iter_mut().enumerate().with_min_len(CHUNK).for_each(|(k, rmp)| {
                if held[k % n] != NO_HELD {
                    hold(&mut rmp.m, rmp.f.as_mut_slice(), held[k % n] as usize);
                }
            });
        }
        self.add_own_rmps(energy);
    }
}
