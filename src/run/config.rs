//! How a run is stepped and where: its configuration (step, steps, integrator, limits, what it
//! keeps), the backend that resolves it, and the check that stops a diverging state.

use nalgebra::DVector;

use crate::error::Result;

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Semi-implicit Euler: `v += a dt; x += v dt`.
    Euler,
    /// Classical fourth-order Runge–Kutta on `(x, v)`.
    Rk4,
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Integrator::Euler => "euler",
            Integrator::Rk4 => "rk4",
        })
    }
}

/// Per-robot speed and acceleration limits (the Robotarium used 0.2–0.4 m/s). A limit voids the
/// stability guarantee; runs report when one was active.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Limits {
    /// Largest speed of one robot, m/s.
    pub max_speed: Option<f64>,
    /// Largest acceleration of one robot, m/s².
    pub max_accel: Option<f64>,
}

impl Limits {
    /// Scales each robot's block of `v` down to norm `limit`; returns whether any was clipped.
    pub(crate) fn clip(v: &mut DVector<f64>, dim: usize, limit: Option<f64>) -> bool {
        let Some(limit) = limit else { return false };
        let mut clipped = false;
        for r in 0..v.len() / dim {
            let mut block = v.rows_mut(r * dim, dim);
            let norm = block.norm();
            if norm > limit {
                block *= limit / norm;
                clipped = true;
            }
        }
        clipped
    }
}

/// Where a team is resolved and stepped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Backend {
    /// The exact `f64` RMP-tree, general and readable: the oracle the others are tested against.
    Reference,
    /// The batched pipeline on the CPU in `f64`, multi-threaded (`crate::batch::cpu`).
    #[default]
    Cpu,
    /// The batched pipeline on a GPU in `f32` (`crate::batch::gpu`).
    Gpu,
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Backend::Reference => "reference",
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        })
    }
}

/// How to step a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Dimension `d` of each robot's position.
    pub dim: usize,
    /// Time step in seconds.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// The integrator.
    pub integrator: Integrator,
    /// Optional speed and acceleration limits.
    pub limits: Limits,
    /// Keep every `every`-th state in the trajectory (the final state is always kept).
    pub every: usize,
    /// Keep every `plot_every`-th state in the plot track (the final state is always kept),
    /// whatever `every` is: the plot is thinned by its geometry, not by the trajectory's rate.
    pub plot_every: usize,
    /// A robot farther than this from the origin (metres), or a non-finite state, means the
    /// integration diverged: the run stops with [`crate::Error::Diverged`]. `None`: only
    /// non-finite states.
    pub divergence_bound: Option<f64>,
}

impl SimConfig {
    /// Whether the state after step `k` goes into the trajectory.
    pub fn keeps_sample(&self, k: usize) -> bool {
        k.is_multiple_of(self.every.max(1)) || k == self.steps
    }

    /// Whether the state after step `k` goes into the plot track.
    pub fn keeps_track(&self, k: usize) -> bool {
        k.is_multiple_of(self.plot_every.max(1)) || k == self.steps
    }

    /// The next step after `k` whose state is kept in the trajectory or the plot track.
    pub fn next_kept(&self, k: usize) -> usize {
        let next = |every: usize| (k / every.max(1) + 1) * every.max(1);
        next(self.every).min(next(self.plot_every)).min(self.steps)
    }
}

/// Time `t` written to the digits of a step `dt` (`0.03 × 667` reads `20.01`, not
/// `20.009999999999998`), without trailing zeros.
pub fn time_to_step_digits(t: f64, dt: f64) -> String {
    let digits = (-dt.log10().floor()).clamp(0.0, 9.0) as usize + 1;
    let text = format!("{t:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// Checks a state against `config`'s divergence bound after `step` steps: a non-finite
/// position or velocity, or a robot beyond the bound, is [`crate::Error::Diverged`] naming the
/// step, the time and the robot.
pub fn check_divergence(config: &SimConfig, q: &DVector<f64>, qd: &DVector<f64>, step: usize) -> Result<()> {
    let d = config.dim;
    for r in 0..q.len() / d {
        let (x, v) = (q.rows(r * d, d), qd.rows(r * d, d));
        let what = if !x.iter().chain(v.iter()).all(|c| c.is_finite()) {
            "state is not finite".to_string()
        } else {
            match config.divergence_bound {
                Some(bound) if x.norm() > bound => {
                    format!("position is {:.3e} m from the origin (bound {bound:.3e} m)", x.norm())
                }
                _ => continue,
            }
        };
        return Err(crate::Error::Diverged {
            step,
            time: step as f64 * config.dt,
            robot: r,
            what,
            dt: config.dt,
            cause: None,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn times_are_written_to_the_digits_of_the_step() {
        assert_eq!(super::time_to_step_digits(667.0 * 0.03, 0.03), "20.01");
        assert_eq!(super::time_to_step_digits(60.0, 0.01), "60");
        assert_eq!(super::time_to_step_digits(0.5, 0.25), "0.5");
        assert_eq!(super::time_to_step_digits(12.0, 5.0), "12");
    }
}
