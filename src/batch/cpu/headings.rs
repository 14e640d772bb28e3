//! Robots with headings in the CPU pipeline (twin of `shaders/headed.wgsl` and
//! `shaders/drive.wgsl`): a look-ahead robot's own RMP joins its point's in the reduction, and
//! its heading and turn rate step with the integrator (`docs/math.md` §4.5); a unicycle is
//! driven from the step's start at its end (§4.4). Each robot's `(θ, v, ω)` is `headings`, and
//! RK4's start and sums of `(θ, ω)` are `turns`.

use rayon::prelude::*;

use super::integrate::clip;
use super::{CpuBatch, CHUNK};
use crate::real::Real;

/// Where in a step the look-ahead robots' `(θ, ω)` move, as the integrator moves `(x, v)`.
#[derive(Clone, Copy)]
pub(super) enum Turn<T> {
    /// `ω += θ̈ dt; θ += ω dt`.
    Euler,
    /// RK4 keeps the start and clears the sums.
    Begin,
    /// RK4 adds `weight` times the stage's rates to the sums and moves to `start + h` rates.
    Stage { weight: T, h: T },
    /// RK4's end, `start + (sums + rates) dt/6`.
    Finish { sixth: T },
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Adds each look-ahead robot's own RMP at its heading and turn rate to its point's, and
    /// its own leaves' kinetic energy to the robot's where `energy` is recorded.
    pub(super) fn add_own_rmps(&mut self, energy: bool) {
        if !self.layout.kinds.iter().any(|k| k.look_ahead().is_some()) {
            return;
        }
        let (kinds, n) = (&self.layout.kinds, self.layout.robots);
        let robots = self.rmps.par_iter_mut().zip(self.robot_energy.par_iter_mut());
        let states = self.headings.par_iter().zip(self.v.par_iter());
        robots.zip(states).enumerate().with_min_len(CHUNK).for_each(|(k, ((rmp, e), (heading, v)))| {
            let Some(robot) = kinds[k % n].look_ahead() else { return };
            let own = robot.own(heading[0], heading[2], [v[0], v[1]]);
            for a in 0..2 {
                rmp.f[a] += own.f[a];
                for b in 0..2 {
                    rmp.m[(a, b)] += own.m[a][b];
                }
            }
            if energy {
                *e += own.kinetic;
            }
        });
    }

    /// Moves each look-ahead robot's `(θ, ω)` by `turn`, with `θ̈` from its point's velocity
    /// and acceleration (clipped as the integrator clips it) before the integrator moves them.
    pub(super) fn turn(&mut self, turn: Turn<T>) {
        if !self.layout.kinds.iter().any(|k| k.look_ahead().is_some()) {
            return;
        }
        let (kinds, n, dt, max_accel) =
            (&self.layout.kinds, self.layout.robots, T::of(self.run.dt), self.run.limits.max_accel);
        let states = self.headings.par_iter_mut().zip(self.turns.par_iter_mut());
        let rates = self.v.par_iter().zip(self.a.par_iter());
        states.zip(rates).enumerate().with_min_len(CHUNK).for_each(|(k, ((drive, turns), (v, a)))| {
            let Some(robot) = kinds[k % n].look_ahead() else { return };
            let mut a = *a;
            clip(&mut a, max_accel, &mut false);
            let (theta, omega) = (drive[0], drive[2]);
            let rate = [omega, robot.heading_acceleration(theta, omega, [v[0], v[1]], [a[0], a[1]])];
            match turn {
                Turn::Euler => {
                    drive[2] = omega + rate[1] * dt;
                    drive[0] = theta + drive[2] * dt;
                }
                Turn::Begin => *turns = [theta, omega, T::zero(), T::zero()],
                Turn::Stage { weight, h } => {
                    turns[2] += rate[0] * weight;
                    turns[3] += rate[1] * weight;
                    (drive[0], drive[2]) = (turns[0] + rate[0] * h, turns[1] + rate[1] * h);
                }
                Turn::Finish { sixth } => {
                    (drive[0], drive[2]) =
                        (turns[0] + (turns[2] + rate[0]) * sixth, turns[1] + (turns[3] + rate[1]) * sixth);
                }
            }
        });
    }

    /// At a step's end: each look-ahead robot's forward speed `v`, and each unicycle driven.
    pub(super) fn end_headings(&mut self) {
        if self.layout.kinds.is_empty() {
            return;
        }
        let (dt, kinds, n) = (T::of(self.run.dt), &self.layout.kinds, self.layout.robots);
        let states = self.x.par_iter_mut().zip(self.v.par_iter_mut()).zip(self.start.par_iter());
        let kept = self.headings.par_iter_mut().zip(self.limited.par_iter_mut());
        states.zip(kept).enumerate().with_min_len(CHUNK).for_each(|(k, (((x, v), start), (drive, limited)))| {
            if let Some(robot) = kinds[k % n].look_ahead() {
                drive[1] = robot.commands(drive[0], drive[2], [v[0], v[1]])[0];
            }
            let Some(robot) = kinds[k % n].unicycle() else { return };
            let d = robot.drive([start[0][0], start[0][1]], drive[0], [v[0], v[1]], dt);
            (x[0], x[1], v[0], v[1]) = (d.point[0], d.point[1], d.velocity[0], d.velocity[1]);
            *drive = [d.heading, d.commands[0], d.commands[1]];
            *limited |= d.clipped;
        });
    }
}
