//! The run's metrics on the CPU (twin of `shaders/metrics.wgsl`): closest approach over pair
//! leaves, sticky collision flags (and the first step with a collision), relative edge errors,
//! the first step at which every goal was reached, the jerk of the accelerations at each
//! step's start, and the Lyapunov monitor of SPEC §6 from the leaves' energies.

use rayon::prelude::*;

use super::evaluate::chunks;
use super::unary::{goal_motion, point};
use super::{CpuBatch, CHUNK};
use crate::batch::layout::{GoalPath, PairKind, UnaryKind};
use crate::real::Real;
use crate::run::GOAL_REACHED;

/// Pairs observed by one task: many, as each costs a few operations.
const OBSERVED: usize = 16 * CHUNK;

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// One observation of every copy's state.
    pub(super) fn observe(&mut self) {
        let closest = self.observe_neighbours();
        let time = T::of(self.clock.time(&self.run));
        let layout = &self.layout;
        let (n, p_count, per_copy) = (layout.robots, layout.pairs.len(), layout.leaves_per_copy());
        for b in 0..layout.batch {
            let x = &self.x[b * n..(b + 1) * n];
            let flags = &mut self.collided[b * per_copy..(b + 1) * per_copy];
            let (pair_flags, unary_flags) = flags.split_at_mut(p_count);
            // Per pair: its distance, its relative edge error and whether it is inside its
            // safety distance now.
            let table = super::pair_table::of(&self.pair_tables, b);
            let observed = |(c, chunk): (usize, &mut [bool])| {
                let (mut low, mut high, mut hit) = (T::of(f64::INFINITY), -T::one(), false);
                for (k, collided) in chunk.iter_mut().enumerate() {
                    let ([i, j], leaf) = table.get(c * OBSERVED + k);
                    let rho = (x[i] - x[j]).norm();
                    match &leaf.kind {
                        PairKind::Collision(_) => {
                            let inside = rho < T::of(leaf.scale);
                            *collided |= inside;
                            hit |= inside;
                        }
                        PairKind::DistanceA(_) => {
                            high = high.max((rho - T::of(leaf.offset)).abs() / T::of(leaf.offset))
                        }
                        PairKind::DistanceB(l) => high = high.max((rho - T::of(l.length)).abs() / T::of(l.length)),
                    }
                    low = low.min(rho);
                }
                (low, high, hit)
            };
            // Minima, maxima and an `or`: the same whatever the chunks.
            let (low, high, mut hit) = pair_flags
                .par_chunks_mut(OBSERVED)
                .enumerate()
                .map(observed)
                .reduce(|| (T::of(f64::INFINITY), -T::one(), false), |a, c| (a.0.min(c.0), a.1.max(c.1), a.2 || c.2));
            // The farthest goal robot from its fixed or circling goal (negative: no such goal),
            // and the robots inside an obstacle: a maximum and an `or`, the same whatever the
            // chunks.
            let table = super::unary_table::of(&self.unary_tables, b);
            let (far, in_obstacle) = unary_flags
                .par_chunks_mut(OBSERVED)
                .enumerate()
                .map(|(c, flags)| {
                    let (mut far, mut hit) = (-T::one(), false);
                    for (leaf, collided) in table.range(c * OBSERVED, flags.len()).zip(flags) {
                        let at = x[leaf.robot as usize];
                        match leaf.kind {
                            UnaryKind::Obstacle(_) => {
                                let inside = (at - point::<T, D>(&leaf.center)).norm() < T::of(leaf.radius);
                                *collided |= inside;
                                hit |= inside;
                            }
                            UnaryKind::GoalA { .. } | UnaryKind::GoalB(_)
                                if !matches!(leaf.goal, GoalPath::Cycle { .. }) =>
                            {
                                let [goal, _, _] = goal_motion::<T, D>(&leaf, &layout.cycle_points, 0, time);
                                far = far.max((at - goal).norm());
                            }
                            _ => {}
                        }
                    }
                    (far, hit)
                })
                .reduce(|| (-T::one(), false), |a, c| (a.0.max(c.0), a.1 || c.1));
            hit |= in_obstacle;
            if let Some(&(_, inside)) = closest.get(b) {
                hit |= inside;
            }
            let m = &mut self.metrics[b];
            let step = self.clock.step;
            if hit && m.first_collision.is_none() {
                m.first_collision = Some(step);
            }
            if far >= T::zero() && far <= T::of(GOAL_REACHED) && m.goals_reached.is_none() {
                m.goals_reached = Some(step);
            }
            m.min_distance = m.min_distance.min(low).min(closest.get(b).map_or(low, |c| c.0));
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
