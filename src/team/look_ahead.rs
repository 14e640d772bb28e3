//! A look-ahead robot (`docs/math.md` §4.5): configuration `(x, y, θ)`, seen by the team through
//! the point `p = (x, y) + l u(θ)`, `u = (cos θ, sin θ)`, with two leaves of its own, as
//! `examples/heterogeneous.rs` has them: a damper on its axle `(x, y)` (metric `c_a`, damping
//! `η_a`: the axle resists moving) and one on its heading `θ` (`c_h`, `η_h`: turning is cheap),
//! so that the tree steers it by turning, like a unicycle.
//!
//! Every backend resolves it in the chart `(p, θ)`, where the team's leaves see `p` directly and
//! the axle is `a(p, θ) = p − l u(θ)`, with `J_a = [I₂ | −l n]` (`n = u′ = (−sin θ, cos θ)`) and
//! `J̇_a q̇ = l θ̇² u`. Its heading couples only to its own `p`, so eliminating `θ̈` from the 3×3
//! system leaves the team a 2×2 RMP of the robot's own to add to `p`'s ([`LookAheadRobot::own`]),
//! and `θ̈` follows from the resolved `p̈` ([`LookAheadRobot::heading_acceleration`]).

use crate::real::Real;

/// A look-ahead robot's distance, own leaves and start heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookAheadRobot {
    /// Its heading `θ` at the start, rad (its position is its look-ahead point's).
    pub heading: f64,
    /// Distance `l` of the point the team sees ahead of the axle, m.
    pub look_ahead: f64,
    /// Metric `c_a` of its axle damper.
    pub axle_metric: f64,
    /// Damping `η_a` of its axle damper.
    pub axle_damping: f64,
    /// Metric `c_h` of its heading damper.
    pub turn_metric: f64,
    /// Damping `η_h` of its heading damper.
    pub turn_damping: f64,
}

impl Default for LookAheadRobot {
    /// `examples/heterogeneous.rs`'s robot, facing `+x`: `l` = 0.1 m, axle `c_a` = 1,
    /// `η_a` = 0.01, heading `c_h` = 0.01, `η_h` = 0.05.
    fn default() -> Self {
        Self {
            heading: 0.0,
            look_ahead: 0.1,
            axle_metric: 1.0,
            axle_damping: 0.01,
            turn_metric: 0.01,
            turn_damping: 0.05,
        }
    }
}

/// The robot's own RMP on its look-ahead point, `θ̈` eliminated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnRmp<T> {
    /// Its metric, `c_a I − (c_a² l² / m) n nᵀ` with `m = c_a l² + c_h` (row-major).
    pub m: [[T; 2]; 2],
    /// Its force, `g + (c_a l / m) f_θ n`.
    pub f: [T; 2],
    /// The kinetic energy of its own leaves, `½ c_a |ȧ|² + ½ c_h θ̇²`.
    pub kinetic: T,
}

impl LookAheadRobot {
    /// `(u, n, ȧ, f_θ, m)` at heading `theta`, turn rate `omega` and point velocity `pd`: the
    /// axle's velocity `ȧ = ṗ − l θ̇ n`, the heading's force `f_θ = l η_a nᵀȧ − η_h θ̇` and its
    /// metric `m = c_a l² + c_h`.
    fn terms<T: Real>(&self, theta: T, omega: T, pd: [T; 2]) -> ([T; 2], [T; 2], [T; 2], T, T) {
        let (l, c_a) = (T::of(self.look_ahead), T::of(self.axle_metric));
        let (s, c) = theta.sin_cos();
        let (u, n) = ([c, s], [-s, c]);
        let axle = [pd[0] - l * omega * n[0], pd[1] - l * omega * n[1]];
        let f_theta =
            l * T::of(self.axle_damping) * (n[0] * axle[0] + n[1] * axle[1]) - T::of(self.turn_damping) * omega;
        (u, n, axle, f_theta, c_a * l * l + T::of(self.turn_metric))
    }

    /// Its own RMP on `p` at heading `theta`, turn rate `omega` and point velocity `pd`: the
    /// axle damper pulled back through `a(p, θ)` and the heading damper, `θ̈` eliminated.
    pub fn own<T: Real>(&self, theta: T, omega: T, pd: [T; 2]) -> OwnRmp<T> {
        let (l, c_a, eta_a) = (T::of(self.look_ahead), T::of(self.axle_metric), T::of(self.axle_damping));
        let (u, n, axle, f_theta, m) = self.terms(theta, omega, pd);
        // The axle damper's force less its metric times J̇_a q̇: g = −η_a ȧ − c_a l θ̇² u.
        let bend = c_a * l * omega * omega;
        let g = [-eta_a * axle[0] - bend * u[0], -eta_a * axle[1] - bend * u[1]];
        let (k, w) = (c_a * c_a * l * l / m, c_a * l * f_theta / m);
        OwnRmp {
            m: [[c_a - k * n[0] * n[0], -k * n[0] * n[1]], [-k * n[1] * n[0], c_a - k * n[1] * n[1]]],
            f: [g[0] + w * n[0], g[1] + w * n[1]],
            kinetic: T::of(0.5)
                * (c_a * (axle[0] * axle[0] + axle[1] * axle[1]) + T::of(self.turn_metric) * omega * omega),
        }
    }

    /// `θ̈ = (f_θ + c_a l nᵀ p̈) / m`, from the point's resolved acceleration `pdd`.
    pub fn heading_acceleration<T: Real>(&self, theta: T, omega: T, pd: [T; 2], pdd: [T; 2]) -> T {
        let (l, c_a) = (T::of(self.look_ahead), T::of(self.axle_metric));
        let (_, n, _, f_theta, m) = self.terms(theta, omega, pd);
        (f_theta + c_a * l * (n[0] * pdd[0] + n[1] * pdd[1])) / m
    }

    /// The unicycle's commands it amounts to: the axle's forward speed `uᵀȧ = uᵀṗ`, and `θ̇`.
    pub fn commands<T: Real>(&self, theta: T, omega: T, pd: [T; 2]) -> [T; 2] {
        let (s, c) = theta.sin_cos();
        [c * pd[0] + s * pd[1], omega]
    }
}
