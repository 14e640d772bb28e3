//! Cycling goals on the CPU (twin of the goal passes of `shaders/integrate.wgsl`): which have
//! arrived, and the advance of every goal of a group once all of its members have.

use super::CpuBatch;
use crate::batch::layout::{GoalPath, NO_GROUP};
use crate::real::Real;

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Marks the cycling goals whose robot is within tolerance of the current point.
    pub(super) fn goals_arrived(&mut self) {
        let (n, u_count) = (self.layout.robots, self.layout.unaries.len());
        for b in 0..self.layout.batch {
            for &u in &self.cycle_goals {
                let leaf = &self.layout.unaries_of(b)[u];
                if let GoalPath::Cycle { start, tolerance, .. } = leaf.goal {
                    let point = &self.layout.cycle_points[(start + self.cycle_current[b * u_count + u]) as usize];
                    let x = &self.x[b * n + leaf.robot as usize];
                    let dist2 = (0..D).fold(T::zero(), |s, c| s + (x[c] - T::of(point[c])).powi(2));
                    self.arrived[b * u_count + u] = dist2.sqrt() <= T::of(tolerance);
                }
            }
        }
    }

    /// Advances each arrived cycle whose group has arrived as a whole.
    pub(super) fn goals_advance(&mut self) {
        let u_count = self.layout.unaries.len();
        for b in 0..self.layout.batch {
            let arrived = &self.arrived[b * u_count..(b + 1) * u_count];
            for &u in &self.cycle_goals {
                if let GoalPath::Cycle { len, group, .. } = self.layout.unaries[u].goal {
                    let group_arrived = group == NO_GROUP || self.groups[group as usize].iter().all(|&o| arrived[o]);
                    if arrived[u] && group_arrived {
                        let k = b * u_count + u;
                        self.cycle_current[k] = (self.cycle_current[k] + 1) % len;
                        self.advances[k] += 1;
                    }
                }
            }
        }
    }
}
