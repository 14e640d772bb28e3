//! Goals of the attractor leaves (SPEC §3.5): fixed, circling, or cycling through points.

use nalgebra::DVector;

/// Where a goal attractor pulls its robot, as a function of time (and, for cycling goals,
/// of which point of the cycle is current).
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// A fixed point.
    Fixed(DVector<f64>),
    /// A point moving on a circle in the first two coordinates:
    /// `g(t) = c + R (cos(ωt + φ), sin(ωt + φ), 0…)`.
    Circle {
        /// The centre `c`.
        center: DVector<f64>,
        /// The radius `R`.
        radius: f64,
        /// The angular rate `ω` in rad/s.
        omega: f64,
        /// The phase `φ` in rad.
        phase: f64,
    },
    /// A sequence of points visited in turn; the simulator advances `current` when every
    /// goal of the same `group` is within `tolerance` of its current point.
    Cycle {
        /// The points, visited in order and then from the first again.
        points: Vec<DVector<f64>>,
        /// How close counts as arrived, in metres.
        tolerance: f64,
        /// Goals of one group advance together; `None` advances alone.
        group: Option<String>,
        /// Index of the current point.
        current: usize,
    },
}

impl Goal {
    /// `g(t)`.
    pub fn position(&self, t: f64) -> DVector<f64> {
        match self {
            Goal::Fixed(p) => p.clone(),
            Goal::Circle { center, .. } => center + self.circle_derivative(t, 0),
            Goal::Cycle { points, current, .. } => points[*current].clone(),
        }
    }

    /// `ġ(t)`.
    pub fn velocity(&self, t: f64) -> DVector<f64> {
        self.circle_derivative(t, 1)
    }

    /// `g̈(t)`.
    pub fn acceleration(&self, t: f64) -> DVector<f64> {
        self.circle_derivative(t, 2)
    }

    /// The `order`-th time derivative of a circling goal's offset from its centre,
    /// `R ω^k (cos(ωt + φ + kπ/2), sin(ωt + φ + kπ/2))`; zero for goals that do not move.
    fn circle_derivative(&self, t: f64, order: i32) -> DVector<f64> {
        let mut v = DVector::zeros(self.dim());
        if let Goal::Circle { radius, omega, phase, .. } = self {
            let angle = omega * t + phase + order as f64 * std::f64::consts::FRAC_PI_2;
            let scale = radius * omega.powi(order);
            v[0] = scale * angle.cos();
            v[1] = scale * angle.sin();
        }
        v
    }

    /// The dimension of the space the goal lives in.
    pub fn dim(&self) -> usize {
        match self {
            Goal::Fixed(p) => p.len(),
            Goal::Circle { center, .. } => center.len(),
            Goal::Cycle { points, .. } => points[0].len(),
        }
    }

    /// Whether the goal never moves, so the Lyapunov monitor of SPEC §6 applies.
    pub fn is_static(&self) -> bool {
        match self {
            Goal::Fixed(_) => true,
            Goal::Circle { omega, .. } => *omega == 0.0,
            Goal::Cycle { points, .. } => points.len() == 1,
        }
    }
}
