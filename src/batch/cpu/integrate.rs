//! Stage 4 on the CPU (twin of `shaders/integrate.wgsl` and `shaders/rk4.wgsl`): semi-implicit
//! Euler and RK4 with the speed and acceleration limits (SPEC §6), robot by robot in parallel;
//! the robots with headings are stepped beside them (`headings.rs`).

use nalgebra::SVector;
use rayon::prelude::*;

use super::headings::Turn;
use super::{CpuBatch, CHUNK};
use crate::real::Real;

/// Scales `v` down to `limit`, raising `flag` when it clips.
pub(super) fn clip<T: Real, const D: usize>(v: &mut SVector<T, D>, limit: Option<f64>, flag: &mut bool) {
    if let Some(limit) = limit {
        let (norm, limit) = (v.norm(), T::of(limit));
        if norm > limit {
            *flag = true;
            *v *= limit / norm;
        }
    }
}

/// One robot's state and RK4 buffers, as a pass of the integrator sees them.
struct Robot<'a, T: Real, const D: usize> {
    x: &'a mut SVector<T, D>,
    v: &'a mut SVector<T, D>,
    start: &'a mut [SVector<T, D>; 2],
    sums: &'a mut [SVector<T, D>; 2],
    /// The acceleration, clipped to the limit.
    a: SVector<T, D>,
    limited: &'a mut bool,
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Runs `pass` on every robot in parallel.
    fn each_robot(&mut self, pass: impl Fn(Robot<'_, T, D>) + Sync) {
        let max_accel = self.run.limits.max_accel;
        let states = self.x.par_iter_mut().zip(self.v.par_iter_mut());
        let buffers = self.start.par_iter_mut().zip(self.sums.par_iter_mut());
        let rates = self.a.par_iter().zip(self.limited.par_iter_mut());
        states.zip(buffers).zip(rates).with_min_len(CHUNK).for_each(|(((x, v), (start, sums)), (a, limited))| {
            let mut a = *a;
            clip(&mut a, max_accel, limited);
            pass(Robot { x, v, start, sums, a, limited });
        });
    }

    /// `v += a dt; x += v dt`, with the limits.
    pub(super) fn euler(&mut self) {
        self.clock.step += 1;
        let (dt, max_speed) = (T::of(self.run.dt), self.run.limits.max_speed);
        let headings = !self.layout.kinds.is_empty();
        self.turn(Turn::Euler);
        self.each_robot(|r| {
            if headings {
                r.start[0] = *r.x;
            }
            *r.v += r.a * dt;
            clip(r.v, max_speed, r.limited);
            *r.x += *r.v * dt;
        });
        self.end_headings();
    }

    /// Saves the step's start and clears RK4's sums.
    pub(super) fn rk4_begin(&mut self) {
        self.turn(Turn::Begin);
        self.each_robot(|r| {
            *r.start = [*r.x, *r.v];
            *r.sums = [SVector::zeros(); 2];
        });
    }

    /// After RK4's first three evaluations: adds `weight` times the stage's rates to the sums and
    /// moves to the next stage point, `next` of a step from the start.
    pub(super) fn rk4_stage(&mut self, weight: T, next: f32) {
        self.clock.fraction = next;
        let h = T::of(next as f64 * self.run.dt);
        self.turn(Turn::Stage { weight, h });
        self.each_robot(|r| {
            r.sums[0] += *r.v * weight;
            r.sums[1] += r.a * weight;
            (*r.x, *r.v) = (r.start[0] + *r.v * h, r.start[1] + r.a * h);
        });
    }

    /// After RK4's fourth evaluation: the step's end, with the speed limit.
    pub(super) fn rk4_finish(&mut self) {
        (self.clock.step, self.clock.fraction) = (self.clock.step + 1, 0.0);
        let (sixth, max_speed) = (T::of(self.run.dt / 6.0), self.run.limits.max_speed);
        self.turn(Turn::Finish { sixth });
        self.each_robot(|r| {
            *r.x = r.start[0] + (r.sums[0] + *r.v) * sixth;
            *r.v = r.start[1] + (r.sums[1] + r.a) * sixth;
            clip(r.v, max_speed, r.limited);
        });
        self.end_headings();
    }
}
