//! The reference's step: semi-implicit Euler and RK4 on the exact tree's accelerations, with
//! optional per-robot limits (SPEC §6).

use nalgebra::DVector;

use super::{Integrator, Limits, Policy, SimConfig};
use crate::error::Result;

/// The outcome of one step.
pub(crate) struct Step {
    pub q: DVector<f64>,
    pub qd: DVector<f64>,
    /// The acceleration at the start of the step.
    pub acceleration: DVector<f64>,
    /// Whether a limit clipped anything during the step.
    pub limited: bool,
}

impl Integrator {
    /// One step of `config.dt` from `(q, q̇)` at time `t`, with `config`'s limits.
    pub(crate) fn step(
        self,
        policy: &dyn Policy,
        config: &SimConfig,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        t: f64,
    ) -> Result<Step> {
        let (limits, dim, dt) = (&config.limits, config.dim, config.dt);
        let mut limited = false;
        let mut accel = |q: &DVector<f64>, qd: &DVector<f64>, t: f64| -> Result<DVector<f64>> {
            let mut a = policy.acceleration(q, qd, t)?;
            limited |= Limits::clip(&mut a, dim, limits.max_accel);
            Ok(a)
        };
        let a0 = accel(q, qd, t)?;
        let (q1, mut qd1) = match self {
            Integrator::Euler => {
                let mut v = qd + &a0 * dt;
                limited |= Limits::clip(&mut v, dim, limits.max_speed);
                (q + &v * dt, v)
            }
            Integrator::Rk4 => {
                let h = 0.5 * dt;
                let (x2, v2) = (q + qd * h, qd + &a0 * h);
                let a2 = accel(&x2, &v2, t + h)?;
                let (x3, v3) = (q + &v2 * h, qd + &a2 * h);
                let a3 = accel(&x3, &v3, t + h)?;
                let (x4, v4) = (q + &v3 * dt, qd + &a3 * dt);
                let a4 = accel(&x4, &v4, t + dt)?;
                let x = q + (qd + &v2 * 2.0 + &v3 * 2.0 + &v4) * (dt / 6.0);
                let v = qd + (&a0 + &a2 * 2.0 + &a3 * 2.0 + &a4) * (dt / 6.0);
                (x, v)
            }
        };
        limited |= Limits::clip(&mut qd1, dim, limits.max_speed);
        Ok(Step { q: q1, qd: qd1, acceleration: a0, limited })
    }
}
