//! Stage 4 on the CPU (twin of `shaders/integrate.wgsl`): semi-implicit Euler and RK4 with the
//! speed and acceleration limits (SPEC §6), robot by robot in parallel.

use nalgebra::SVector;
use rayon::prelude::*;

use super::{CpuBatch, CHUNK};
use crate::real::Real;

/// Scales `v` down to `limit`, raising `flag` when it clips.
fn clip<T: Real, const D: usize>(v: &mut SVector<T, D>, limit: Option<f64>, flag: &mut bool) {
    if let Some(limit) = limit {
        let (norm, limit) = (v.norm(), T::of(limit));
        if norm > limit {
            *flag = true;
            *v *= limit / norm;
        }
    }
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// `v += a dt; x += v dt`, with the limits.
    pub(super) fn euler(&mut self) {
        self.clock.step += 1;
        let (dt, limits) = (T::of(self.run.dt), self.run.limits);
        let robots =
            self.x.par_iter_mut().zip(self.v.par_iter_mut()).zip(self.a.par_iter().zip(self.limited.par_iter_mut()));
        robots.with_min_len(CHUNK).for_each(|((x, v), (a, flag))| {
            let mut a = *a;
            clip(&mut a, limits.max_accel, flag);
            *v += a * dt;
            clip(v, limits.max_speed, flag);
            *x += *v * dt;
        });
    }

    /// Saves the step's start and clears RK4's sums.
    pub(super) fn rk4_begin(&mut self) {
        let robots =
            self.start.par_iter_mut().zip(self.sums.par_iter_mut()).zip(self.x.par_iter().zip(self.v.par_iter()));
        robots.with_min_len(CHUNK).for_each(|((start, sums), (x, v))| {
            *start = [*x, *v];
            *sums = [SVector::zeros(); 2];
        });
    }

    /// After RK4's first three evaluations: adds `weight` times the stage's rates to the sums and
    /// moves to the next stage point, `next` of a step from the start.
    pub(super) fn rk4_stage(&mut self, weight: T, next: f32) {
        self.clock.fraction = next;
        let (h, limits) = (T::of(next as f64 * self.run.dt), self.run.limits);
        let robots = self.x.par_iter_mut().zip(self.v.par_iter_mut());
        let buffers = self.start.par_iter().zip(self.sums.par_iter_mut());
        robots.zip(buffers).zip(self.a.par_iter().zip(self.limited.par_iter_mut())).with_min_len(CHUNK).for_each(
            |(((x, v), (start, sums)), (a, flag))| {
                let mut a = *a;
                clip(&mut a, limits.max_accel, flag);
                sums[0] += *v * weight;
                sums[1] += a * weight;
                (*x, *v) = (start[0] + *v * h, start[1] + a * h);
            },
        );
    }

    /// After RK4's fourth evaluation: the step's end, with the speed limit.
    pub(super) fn rk4_finish(&mut self) {
        (self.clock.step, self.clock.fraction) = (self.clock.step + 1, 0.0);
        let (sixth, limits) = (T::of(self.run.dt / 6.0), self.run.limits);
        let robots = self.x.par_iter_mut().zip(self.v.par_iter_mut());
        let buffers = self.start.par_iter().zip(self.sums.par_iter());
        robots.zip(buffers).zip(self.a.par_iter().zip(self.limited.par_iter_mut())).with_min_len(CHUNK).for_each(
            |(((x, v), (start, sums)), (a, flag))| {
                let mut a = *a;
                clip(&mut a, limits.max_accel, flag);
                *x = start[0] + (sums[0] + *v) * sixth;
                *v = start[1] + (sums[1] + a) * sixth;
                clip(v, limits.max_speed, flag);
            },
        );
    }
}
