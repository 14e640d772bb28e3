//! The run's metrics on the CPU (twin of `shaders/metrics.wgsl`): closest approach over pair
//! leaves, sticky collision flags, relative edge errors, the jerk of the accelerations at each
//! step's start, and the Lyapunov monitor of SPEC §6 from the leaves' energies.

use rayon::prelude::*;

use super::evaluate::chunks;
use super::{CpuBatch, CHUNK};
use crate::batch::layout::{PairKind, UnaryKind};
use crate::real::Real;

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// One observation of every copy's state.
    pub(super) fn observe(&mut self) {
        let closest = self.observe_neighbours();
        let layout = &self.layout;
        let (n, p_count, per_copy) = (layout.robots, layout.pairs.len(), layout.leaves_per_copy());
        for b in 0..layout.batch {
            let x = &self.x[b * n..(b + 1) * n];
            let flags = &mut self.collided[b * per_copy..(b + 1) * per_copy];
            let (pair_flags, unary_flags) = flags.split_at_mut(p_count);
            let (low, high) = layout
                .pairs_of(b)
                .par_iter()
                .zip(pair_flags.par_iter_mut())
                .with_min_len(CHUNK)
                .map(|(leaf, collided)| {
                    let rho = (x[leaf.i as usize] - x[leaf.j as usize]).norm();
                    let edge = match &leaf.kind {
                        PairKind::Collision(_) => {
                            *collided |= rho < T::of(leaf.scale);
                            -T::one()
                        }
                        PairKind::DistanceA(_) => (rho - T::of(leaf.offset)).abs() / T::of(leaf.offset),
                        PairKind::DistanceB(l) => (rho - T::of(l.length)).abs() / T::of(l.length),
                    };
                    (rho, edge)
                })
                .reduce(|| (T::of(f64::INFINITY), -T::one()), |a, c| (a.0.min(c.0), a.1.max(c.1)));
            for (leaf, collided) in layout.unaries_of(b).iter().zip(unary_flags) {
                if let UnaryKind::Obstacle(_) = leaf.kind {
                    let center = nalgebra::SVector::<T, D>::from_fn(|c, _| T::of(leaf.center[c]));
                    *collided |= (x[leaf.robot as usize] - center).norm() < T::of(leaf.radius);
                }
            }
            let m = &mut self.metrics[b];
            m.min_distance = m.min_distance.min(low).min(closest.get(b).copied().unwrap_or(low));
            m.edge_max = m.edge_max.max(high);
            m.edge_sum += high.max(T::zero());
            m.edge_final = high;
            m.observations += 1;
        }
    }

    /// `|a − a_prev|² / dt` per robot after a step's first evaluation (from the second step on).
    pub(super) fn observe_jerk(&mut self) {
        let (dt, counting) = (T::of(self.run.dt), self.clock.step > 0);
        let robots = self.jerk.par_iter_mut().zip(self.previous.par_iter_mut()).zip(self.a.par_iter());
        robots.with_min_len(CHUNK).for_each(|((jerk, previous), a)| {
            let change = (a - *previous).norm_squared();
            *previous = *a;
            if counting {
                *jerk += change / dt;
            }
        });
    }

    /// `V` of every copy from its leaves' energies (the first evaluation of a step), added chunk
    /// by chunk in order, and the largest rise so far.
    pub(super) fn monitor(&mut self) {
        let pc = chunks(self.layout.pairs.len());
        let n = self.layout.robots;
        for (b, m) in self.monitors.iter_mut().enumerate() {
            let pairs = self.pair_energy[b * pc..(b + 1) * pc].iter();
            let neighbours = self.neighbourhood.as_ref().map_or(&[][..], |nb| &nb.energy[b * n..(b + 1) * n]);
            let robots = &self.robot_energy[b * n..(b + 1) * n];
            let v = pairs.chain(robots).chain(neighbours).fold(T::zero(), |s, e| s + *e);
            match m.last {
                None => m.initial = Some(v),
                Some(last) => m.max_increase = Some(m.max_increase.unwrap_or(T::zero()).max(v - last).max(T::zero())),
            }
            m.last = Some(v);
        }
    }
}
