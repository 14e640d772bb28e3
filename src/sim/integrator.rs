//! The reference's step: semi-implicit Euler and RK4 on the exact tree's accelerations, with
//! optional per-robot limits (SPEC §6), and each look-ahead robot's heading and turn rate
//! stepped beside its point (`docs/math.md` §4.5).

use nalgebra::DVector;

use super::{Integrator, Limits, Policy, SimConfig};
use crate::error::Result;
use crate::team::{LookAheadRobot, RobotKind};

/// The outcome of one step.
pub(crate) struct Step {
    pub q: DVector<f64>,
    pub qd: DVector<f64>,
    /// Each robot's `(θ, v, ω)` after the step: a look-ahead robot's stepped, the others' as
    /// they were (empty where no robot has a heading).
    pub headings: Vec<[f64; 3]>,
    /// The acceleration at the start of the step.
    pub acceleration: DVector<f64>,
    /// Whether a limit clipped anything during the step.
    pub limited: bool,
}

/// The look-ahead robots of `kinds`, with their indices.
fn look_aheads(kinds: &[RobotKind]) -> impl Iterator<Item = (usize, LookAheadRobot)> + '_ {
    kinds.iter().enumerate().filter_map(|(r, k)| Some((r, k.look_ahead()?)))
}

/// `headings` moved on by `h` times the rates `(ω, θ̈)` of its look-ahead robots.
fn moved(kinds: &[RobotKind], headings: &[[f64; 3]], rates: &[[f64; 2]], h: f64) -> Vec<[f64; 3]> {
    let mut out = headings.to_vec();
    for (r, _) in look_aheads(kinds) {
        out[r][0] += h * rates[r][0];
        out[r][2] += h * rates[r][1];
    }
    out
}

impl Integrator {
    /// One step of `config.dt` from `(q, q̇)` and `headings` at time `t`, with `config`'s limits.
    pub(crate) fn step(
        self,
        policy: &dyn Policy,
        config: &SimConfig,
        (q, qd, headings): (&DVector<f64>, &DVector<f64>, &[[f64; 3]]),
        t: f64,
    ) -> Result<Step> {
        let (limits, dim, dt) = (&config.limits, config.dim, config.dt);
        let kinds = policy.kinds();
        let mut limited = false;
        // The accelerations at a state, and each look-ahead robot's (ω, θ̈) there.
        let mut accel = |q: &DVector<f64>, qd: &DVector<f64>, h: &[[f64; 3]], t: f64| -> Result<_> {
            let mut a = policy.acceleration_with(q, qd, h, t)?;
            limited |= Limits::clip(&mut a, dim, limits.max_accel);
            let mut turns = vec![[0.0; 2]; h.len()];
            for (r, robot) in look_aheads(kinds) {
                let (pd, pdd) = ([qd[2 * r], qd[2 * r + 1]], [a[2 * r], a[2 * r + 1]]);
                turns[r] = [h[r][2], robot.heading_acceleration(h[r][0], h[r][2], pd, pdd)];
            }
            Ok((a, turns))
        };
        let (a0, w0) = accel(q, qd, headings, t)?;
        let (q1, mut qd1, mut headings1) = match self {
            Integrator::Euler => {
                let mut v = qd + &a0 * dt;
                limited |= Limits::clip(&mut v, dim, limits.max_speed);
                // ω += θ̈ dt, then θ += ω dt, as v and x.
                let mut h = headings.to_vec();
                for (r, _) in look_aheads(kinds) {
                    h[r][2] += dt * w0[r][1];
                    h[r][0] += dt * h[r][2];
                }
                (q + &v * dt, v, h)
            }
            Integrator::Rk4 => {
                let half = 0.5 * dt;
                let (x2, v2, h2) = (q + qd * half, qd + &a0 * half, moved(kinds, headings, &w0, half));
                let (a2, w2) = accel(&x2, &v2, &h2, t + half)?;
                let (x3, v3, h3) = (q + &v2 * half, qd + &a2 * half, moved(kinds, headings, &w2, half));
                let (a3, w3) = accel(&x3, &v3, &h3, t + half)?;
                let (x4, v4, h4) = (q + &v3 * dt, qd + &a3 * dt, moved(kinds, headings, &w3, dt));
                let (a4, w4) = accel(&x4, &v4, &h4, t + dt)?;
                let x = q + (qd + &v2 * 2.0 + &v3 * 2.0 + &v4) * (dt / 6.0);
                let v = qd + (&a0 + &a2 * 2.0 + &a3 * 2.0 + &a4) * (dt / 6.0);
                let mut h = headings.to_vec();
                for (r, _) in look_aheads(kinds) {
                    for (c, k) in [(0, 0), (2, 1)] {
                        h[r][c] += (w0[r][k] + 2.0 * w2[r][k] + 2.0 * w3[r][k] + w4[r][k]) * (dt / 6.0);
                    }
                }
                (x, v, h)
            }
        };
        limited |= Limits::clip(&mut qd1, dim, limits.max_speed);
        for (r, robot) in look_aheads(kinds) {
            headings1[r][1] = robot.commands(headings1[r][0], headings1[r][2], [qd1[2 * r], qd1[2 * r + 1]])[0];
        }
        Ok(Step { q: q1, qd: qd1, headings: headings1, acceleration: a0, limited })
    }
}
