//! What the GPU pipeline reads back and writes: its buffers in the host's scalar and form (the
//! solves' reports, the run's tallies, the stage buffers a test replaces).

use super::buffers::{collided_partners, rmp_entries, PARTNERS};
use super::kernels::robot_workgroups;
use super::precision::GpuReal;
use super::tables::{CgScalars, Monitor, RunMetrics};
use super::GpuBatch;
use crate::batch::backend::{CgReport, StageBuffers, ROBOT_RMP, SLOT};
use crate::batch::report::{CopyTally, Tallies};
use crate::error::Result;
use crate::gpu::read_back;

impl<T: GpuReal> GpuBatch<T> {
    pub(super) fn read<V: bytemuck::Pod>(&self, buffer: &wgpu::Buffer, len: usize) -> Result<Vec<V>> {
        read_back(&self.gpu.device, &self.gpu.queue, buffer, len)
    }

    /// The first `count` flags of a bit set (bit `k % 32` of word `k / 32` is flag `k`).
    pub(super) fn read_flags(&self, buffer: &wgpu::Buffer, count: usize) -> Result<Vec<bool>> {
        let words: Vec<u32> = self.read(buffer, count.div_ceil(32))?;
        Ok((0..count).map(|k| words[k / 32] >> (k % 32) & 1 == 1).collect())
    }

    pub(super) fn read_f64(&self, buffer: &wgpu::Buffer, len: usize) -> Result<Vec<f64>> {
        Ok(self.read::<T>(buffer, len)?.into_iter().map(T::to_f64).collect())
    }

    pub(super) fn write_reals(&self, buffer: &wgpu::Buffer, values: &[f64]) {
        let values: Vec<T> = values.iter().map(|&v| T::of(v)).collect();
        self.gpu.queue.write_buffer(buffer, 0, bytemuck::cast_slice(&values));
    }

    /// Each copy's worst centralized solve since the last `configure`.
    pub(super) fn read_cg(&self) -> Result<Vec<CgReport>> {
        let Some(solve) = &self.buffers.solve else {
            return Err(super::forest_only());
        };
        let scalars: Vec<CgScalars<T>> = self.read(&solve.scalars, self.counts.copies)?;
        let epsilon = self.layout.evaluation_epsilon(T::default_epsilon().to_f64());
        Ok(scalars
            .iter()
            .map(|s| {
                let infinite = |v: T| if v >= T::max_value().expect("a float") { f64::INFINITY } else { v.to_f64() };
                let converged = s.worst_converged != 0 || s.worst_bound == T::zero();
                let (residual, condition) = (s.worst_residual.to_f64(), infinite(s.worst_condition));
                CgReport::new(s.rounds, converged, residual, condition, s.worst_robot, epsilon)
            })
            .collect())
    }

    /// What the run accumulated, every copy's, decoded from the device's form.
    pub(super) fn read_tallies(&self) -> Result<Tallies> {
        let run: Vec<RunMetrics<T>> = self.read(&self.buffers.metrics.run, self.counts.copies)?;
        let monitors: Vec<Monitor<T>> = self.read(&self.buffers.metrics.monitors, self.counts.copies)?;
        // The jerk per copy and workgroup of 64 robots.
        let jerk = self.read_f64(&self.buffers.metrics.jerk, self.counts.copies * robot_workgroups(&self.layout))?;
        let goals = |buffer| -> Result<Vec<u32>> {
            match self.counts.goals {
                0 => Ok(vec![0; self.counts.copies * self.layout.unaries.len()]),
                count => self.read(buffer, count),
            }
        };
        let neighbours = self.buffers.search.is_some();
        let partners: Vec<u32> = match neighbours {
            true => self.read(&self.buffers.metrics.partners, self.counts.robots * (PARTNERS + 1))?,
            false => Vec::new(),
        };
        let observed = |m: &RunMetrics<T>, step: u32| (m.observations > 0 && step != u32::MAX).then_some(step);
        Ok(Tallies {
            copies: (run.iter().zip(&monitors))
                .map(|(m, monitor)| CopyTally {
                    min_distance: m.min_distance.to_f64(),
                    edge_max: m.edge_max.to_f64(),
                    edge_sum: m.edge_sum.to_f64(),
                    edge_final: m.edge_final.to_f64(),
                    observations: m.observations,
                    neighbours_most: m.neighbours_most,
                    neighbours_total: m.neighbours_total[0] as f64 + m.neighbours_total[1] as f64 * 2f64.powi(32),
                    first_collision: observed(m, m.first_collision),
                    goals_reached: observed(m, m.goals_reached),
                    lyapunov_initial: (monitor.count > 0).then_some(monitor.initial.to_f64()),
                    lyapunov_max_increase: (monitor.count > 1).then_some(monitor.max_increase.to_f64()),
                })
                .collect(),
            collided: self
                .read_flags(&self.buffers.metrics.collided, self.counts.copies * self.layout.leaves_per_copy())?,
            neighbour_collisions: match neighbours {
                true => (0..self.counts.copies)
                    .map(|b| collided_partners(&partners, b, self.layout.robots))
                    .collect::<Result<_>>()?,
                false => Vec::new(),
            },
            neighbours,
            jerk,
            limited: self.read_flags(&self.buffers.state.limited, self.counts.robots)?,
            advances: goals(&self.buffers.goals.advances)?,
            cycles: goals(&self.buffers.goals.cycle_current)?,
        })
    }
}

impl<T: GpuReal> StageBuffers for GpuBatch<T> {
    fn slots(&mut self) -> Result<Vec<f64>> {
        self.read_f64(&self.buffers.state.slots, self.counts.slots * SLOT)
    }

    fn set_slots(&mut self, slots: &[f64]) -> Result<()> {
        self.write_reals(&self.buffers.state.slots, slots);
        Ok(())
    }

    fn rmps(&mut self) -> Result<Vec<f64>> {
        let entries = rmp_entries(self.layout.dim);
        let packed = self.read_f64(&self.buffers.state.rmps, self.counts.robots * entries.len())?;
        let mut flat = vec![0.0; self.counts.robots * ROBOT_RMP];
        for (robot, packed) in flat.chunks_exact_mut(ROBOT_RMP).zip(packed.chunks_exact(entries.len())) {
            entries.iter().zip(packed).for_each(|(&e, &v)| robot[e] = v);
        }
        Ok(flat)
    }

    fn set_rmps(&mut self, rmps: &[f64]) -> Result<()> {
        let entries = rmp_entries(self.layout.dim);
        let packed: Vec<f64> =
            rmps.chunks_exact(ROBOT_RMP).flat_map(|robot| entries.iter().map(|&e| robot[e])).collect();
        self.write_reals(&self.buffers.state.rmps, &packed);
        Ok(())
    }
}
