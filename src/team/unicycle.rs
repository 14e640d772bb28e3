//! The Robotarium's unicycle (`docs/math.md` §4.4): a robot with pose `(x, y, θ)` and commands
//! `(v, ω)`, which the team sees through its look-ahead point `p = (x, y) + l (cos θ, sin θ)`.
//! That point moves with `ṗ = R(θ) (v, l ω)`, so the exact feedback linearization the
//! Robotarium uses, `(v, ω) = (cos θ u_x + sin θ u_y, (−sin θ u_x + cos θ u_y) / l)`, gives
//! the point any velocity `u` (`l > 0`). The team's policy and integrator give the point its
//! velocity for the step; the commands are clipped to the robot's limits and held for the step,
//! the pose moves as the Robotarium's simulator moves it (an Euler step), and the point's
//! velocity becomes what the clipped commands give. Every backend calls [`Unicycle::drive`]
//! (the GPU's twin is `drive_unicycle` in `shaders/drive.wgsl`).

use crate::real::Real;

/// A unicycle's look-ahead distance, limits and start heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unicycle {
    /// Its heading `θ` at the start, rad (its position is its look-ahead point's).
    pub heading: f64,
    /// Distance `l` of the point the team sees ahead of the axle, m.
    pub look_ahead: f64,
    /// Largest `|v|`, m/s.
    pub max_speed: f64,
    /// Largest `|ω|`, rad/s.
    pub max_turn: f64,
}

impl Default for Unicycle {
    /// The Robotarium's GRITSBot, facing `+x`: `l` = 0.05 m (its projection distance),
    /// 0.2 m/s, 3.6 rad/s.
    fn default() -> Self {
        Self { heading: 0.0, look_ahead: 0.05, max_speed: 0.2, max_turn: 3.6 }
    }
}

/// One step of a unicycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driven<T> {
    /// The look-ahead point after the step.
    pub point: [T; 2],
    /// The heading after the step.
    pub heading: T,
    /// The point's velocity under the commands, at the step's start heading.
    pub velocity: [T; 2],
    /// The commands held over the step, `(v, ω)`.
    pub commands: [T; 2],
    /// Whether a limit clipped a command.
    pub clipped: bool,
}

/// `x` clipped to `[−limit, limit]`, raising `flag` when it clips.
fn clip<T: Real>(x: T, limit: T, flag: &mut bool) -> T {
    if x > limit {
        *flag = true;
        limit
    } else if x < -limit {
        *flag = true;
        -limit
    } else {
        x
    }
}

impl Unicycle {
    /// From look-ahead point `p` and heading `θ`, the step of `dt` that gives the point
    /// velocity `u` (as near as the limits allow): the commands, clipped, then the pose's Euler
    /// step `x += dt v cos θ, y += dt v sin θ, θ += dt ω`, seen through the look-ahead point.
    pub fn drive<T: Real>(&self, p: [T; 2], theta: T, u: [T; 2], dt: T) -> Driven<T> {
        let l = T::of(self.look_ahead);
        let (s, c) = theta.sin_cos();
        let mut clipped = false;
        let v = clip(c * u[0] + s * u[1], T::of(self.max_speed), &mut clipped);
        let w = clip((-s * u[0] + c * u[1]) / l, T::of(self.max_turn), &mut clipped);
        let velocity = [v * c - l * w * s, v * s + l * w * c];
        let axle = [p[0] - l * c, p[1] - l * s];
        let heading = theta + dt * w;
        let (s1, c1) = heading.sin_cos();
        let point = [axle[0] + dt * v * c + l * c1, axle[1] + dt * v * s + l * s1];
        Driven { point, heading, velocity, commands: [v, w], clipped }
    }
}

/// Each robot's `(θ, v, ω)` at the start, where it has a heading (a unicycle, a look-ahead
/// robot): its start heading, at rest; zeros for a robot without; empty where no robot has a
/// heading.
pub(crate) fn start_headings(kinds: &[super::RobotKind]) -> Vec<[f64; 3]> {
    if kinds.iter().all(|k| k.start_heading().is_none()) {
        return Vec::new();
    }
    kinds.iter().map(|k| [k.start_heading().unwrap_or(0.0), 0.0, 0.0]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unclipped, the feedback linearization is exact: the point's velocity is the asked one.
    #[test]
    fn the_feedback_linearization_gives_the_asked_velocity() {
        let robot = Unicycle::default();
        let (p, theta, u) = ([0.3, -0.2], 0.7_f64, [0.05, 0.08]);
        let d = robot.drive(p, theta, u, 0.033);
        assert!(!d.clipped);
        for c in 0..2 {
            assert!((d.velocity[c] - u[c]).abs() < 1e-15, "{:?} vs {u:?}", d.velocity);
        }
        // The point's displacement over the step is dt u to first order in dt.
        let moved = [(d.point[0] - p[0]) / 0.033, (d.point[1] - p[1]) / 0.033];
        let second_order = 0.033 * d.commands[1].abs() * (d.commands[0].abs() + robot.look_ahead * d.commands[1].abs());
        for c in 0..2 {
            assert!((moved[c] - u[c]).abs() <= second_order, "{moved:?} vs {u:?}");
        }
    }

    /// By hand: facing +y, asked to move the point at 1 m/s along +x, the robot may not drive
    /// sideways (v = 0) and turns at ω = −1/l = −20 rad/s, clipped to −3.6.
    #[test]
    fn commands_are_clipped_to_the_limits() {
        let robot = Unicycle::default();
        let d = robot.drive([0.0, 0.05], std::f64::consts::FRAC_PI_2, [1.0, 0.0], 0.01);
        assert!(d.clipped);
        assert!(d.commands[0].abs() < 1e-15);
        assert_eq!(d.commands[1], -3.6);
        // The point then moves at l ω along −x… turned: R(θ) (0, l ω) = (−l ω, 0)·(sin θ = 1).
        assert!((d.velocity[0] - 0.05 * 3.6).abs() < 1e-15 && d.velocity[1].abs() < 1e-15);
        // The axle stays at the origin; the heading turns by dt ω.
        assert!((d.heading - (std::f64::consts::FRAC_PI_2 - 0.036)).abs() < 1e-15);
        let (s, c) = d.heading.sin_cos();
        assert!((d.point[0] - 0.05 * c).abs() < 1e-15 && (d.point[1] - 0.05 * s).abs() < 1e-15);
    }
}
