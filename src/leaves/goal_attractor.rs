//! Goal attractors on `z = x_i − g(t)`: the soft-normalized RMPa (SPEC §3.5) and the PD
//! RMPb (SPEC §3.6).

use nalgebra::{DMatrix, DVector};

use super::Leaf;
use crate::real::Real;
use crate::rmp::Rmp;

/// Goal attractor RMPa (SPEC §3.5): `G = w(z) I` with `w = γ w_u + (1 − γ) w_l`,
/// `γ = exp(−|z|²/(2σ²))`, `∇Φ = β w tanh(α|z|) z/|z|`, `B = η w I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalA {
    /// Dimension of the robot's space.
    pub dim: usize,
    /// Metric weight near the goal, `w_u`.
    pub w_u: f64,
    /// Metric weight far from the goal, `w_l`.
    pub w_l: f64,
    /// Width `σ` of the metric's bump.
    pub sigma: f64,
    /// Potential gain `β`.
    pub beta: f64,
    /// Soft-normalization sharpness `α`.
    pub alpha: f64,
    /// Damping `η`.
    pub eta: f64,
}

impl GoalA {
    /// `w(r)` at distance `r` from the goal.
    fn weight<T: Real>(&self, r: T) -> T {
        let sigma = T::of(self.sigma);
        let gamma = (-r * r / (T::of(2.0) * sigma * sigma)).exp();
        gamma * T::of(self.w_u) + (T::one() - gamma) * T::of(self.w_l)
    }

    /// `∇w(z) = −(w_u − w_l) γ z / σ²`.
    fn weight_gradient<T: Real>(&self, z: &DVector<T>) -> DVector<T> {
        let s2 = T::of(self.sigma * self.sigma);
        let gamma = (-z.norm_squared() / (T::of(2.0) * s2)).exp();
        z * (-T::of(self.w_u - self.w_l) * gamma / s2)
    }

    /// `tanh(α r)/r`, continued by its limit `α` at `r = 0` (no division by zero).
    fn soft_normalizer<T: Real>(&self, r: T) -> T {
        let alpha = T::of(self.alpha);
        let ar = alpha * r;
        if ar < T::of(1e-6) {
            alpha * (T::one() - ar * ar / T::of(3.0))
        } else {
            ar.tanh() / r
        }
    }

    /// `∇Φ = β w tanh(α|z|) z/|z|` in any scalar.
    pub fn potential_gradient_in<T: Real>(&self, z: &DVector<T>) -> DVector<T> {
        let r = z.norm();
        z * (T::of(self.beta) * self.weight(r) * self.soft_normalizer(r))
    }

    /// `(f, w)` with `M = w I` (SPEC §3.5) in any scalar:
    /// `f = −∇Φ − η w ż − ξ`, `ξ = (∇w·ż) ż − ½ |ż|² ∇w`.
    pub fn force_in<T: Real>(&self, z: &DVector<T>, zd: &DVector<T>) -> (DVector<T>, T) {
        let w = self.weight(z.norm());
        let grad_w = self.weight_gradient(z);
        let xi = zd * grad_w.dot(zd) - &grad_w * (T::of(0.5) * zd.norm_squared());
        (-self.potential_gradient_in(z) - zd * (T::of(self.eta) * w) - xi, w)
    }
}

/// `∫₀^r h(s) ds` by 5-point Gauss–Legendre on panels of at most `panel` width.
fn integrate(h: impl Fn(f64) -> f64, r: f64, panel: f64) -> f64 {
    const X: [f64; 5] =
        [0.0, -0.538_469_310_105_683_1, 0.538_469_310_105_683_1, -0.906_179_845_938_664, 0.906_179_845_938_664];
    const W: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let panels = ((r / panel).ceil() as usize).max(1);
    let h_width = r / panels as f64;
    (0..panels)
        .map(|k| {
            let mid = (k as f64 + 0.5) * h_width;
            X.iter().zip(W).map(|(x, w)| w * h(mid + 0.5 * h_width * x)).sum::<f64>() * 0.5 * h_width
        })
        .sum()
}

impl Leaf for GoalA {
    fn dim(&self) -> usize {
        self.dim
    }
    fn rmp(&self, z: &DVector<f64>, zd: &DVector<f64>) -> Rmp {
        let (f, w) = self.force_in(z, zd);
        Rmp { f, m: DMatrix::from_diagonal_element(self.dim, self.dim, w) }
    }
    fn metric(&self, z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(self.dim, self.dim, self.weight(z.norm()))
    }
    fn damping(&self, z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(self.dim, self.dim, self.eta * self.weight(z.norm()))
    }
    /// `Φ(z) = ∫₀^{|z|} β w(s) tanh(α s) ds`, the radial potential whose gradient is `∇Φ`
    /// (no closed form: Gauss–Legendre on panels of σ/8, exact to ~1e-12 for smooth `w`).
    fn potential(&self, z: &DVector<f64>) -> f64 {
        let panel = (self.sigma / 8.0).min(0.25 / self.alpha.max(1e-12));
        integrate(|s| self.beta * self.weight(s) * (self.alpha * s).tanh(), z.norm(), panel)
    }
    fn potential_gradient(&self, z: &DVector<f64>) -> DVector<f64> {
        self.potential_gradient_in(z)
    }
}

/// Goal attractor RMPb, a PD controller (SPEC §3.6): `G = c I`, `Φ = ½ α |z|²`, `B = η I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalB {
    /// Dimension of the robot's space.
    pub dim: usize,
    /// Metric `c`.
    pub c: f64,
    /// Stiffness `α`.
    pub alpha: f64,
    /// Damping `η`.
    pub eta: f64,
}

impl GoalB {
    /// `f = −α z − η ż` in any scalar (`M = c I`).
    pub fn force_in<T: Real>(&self, z: &DVector<T>, zd: &DVector<T>) -> DVector<T> {
        -(z * T::of(self.alpha)) - zd * T::of(self.eta)
    }
}

impl Leaf for GoalB {
    fn dim(&self) -> usize {
        self.dim
    }
    fn rmp(&self, z: &DVector<f64>, zd: &DVector<f64>) -> Rmp {
        Rmp { f: self.force_in(z, zd), m: DMatrix::from_diagonal_element(self.dim, self.dim, self.c) }
    }
    fn metric(&self, _z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(self.dim, self.dim, self.c)
    }
    fn damping(&self, _z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(self.dim, self.dim, self.eta)
    }
    fn potential(&self, z: &DVector<f64>) -> f64 {
        0.5 * self.alpha * z.norm_squared()
    }
    fn potential_gradient(&self, z: &DVector<f64>) -> DVector<f64> {
        self.alpha * z
    }
}
