//! Goal attractors on `z = x_i − g(t)`: the soft-normalized RMPa (SPEC §3.5) and the PD
//! RMPb (SPEC §3.6).

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, OVector};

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
    fn weight_gradient<T: Real, D: Dim>(&self, z: &OVector<T, D>) -> OVector<T, D>
    where
        DefaultAllocator: Allocator<D>,
    {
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

    /// `∇Φ = β w tanh(α|z|) z/|z|` in any scalar and dimension.
    pub fn potential_gradient_in<T: Real, D: Dim>(&self, z: &OVector<T, D>) -> OVector<T, D>
    where
        DefaultAllocator: Allocator<D>,
    {
        let r = z.norm();
        z * (T::of(self.beta) * self.weight(r) * self.soft_normalizer(r))
    }

    /// `(f, w)` with `M = w I` (SPEC §3.5) in any scalar and dimension:
    /// `f = −∇Φ − η w ż − ξ`, `ξ = (∇w·ż) ż − ½ |ż|² ∇w`.
    pub fn force_in<T: Real, D: Dim>(&self, z: &OVector<T, D>, zd: &OVector<T, D>) -> (OVector<T, D>, T)
    where
        DefaultAllocator: Allocator<D>,
    {
        let w = self.weight(z.norm());
        let grad_w = self.weight_gradient(z);
        let xi = zd * grad_w.dot(zd) - &grad_w * (T::of(0.5) * zd.norm_squared());
        (-self.potential_gradient_in(z) - zd * (T::of(self.eta) * w) - xi, w)
    }

    /// The width of the bump integral's panels, `min(σ/2, 1/(2α))`: each panel spans at most
    /// half the scale of the Gaussian and of the `tanh`, where 5-point Gauss–Legendre is exact
    /// to about 1e-11 relative.
    pub fn bump_panel(&self) -> f64 {
        (0.5 * self.sigma).min(0.5 / self.alpha.max(1e-300))
    }

    /// `∫ e^{−s²/2σ²} tanh(α s) ds` over `[a, b]` by 5-point Gauss–Legendre.
    fn bump_panel_integral<T: Real>(&self, a: T, b: T) -> T {
        let two_s2 = T::of(2.0 * self.sigma * self.sigma);
        let (mid, half) = ((a + b) * T::of(0.5), (b - a) * T::of(0.5));
        let h = |s: T| (-s * s / two_s2).exp() * (T::of(self.alpha) * s).tanh();
        let sum = GAUSS_LEGENDRE_5.iter().fold(T::zero(), |acc, &(x, w)| acc + T::of(w) * h(mid + half * T::of(x)));
        sum * half
    }

    /// The knots of the bump integral `I(r) = ∫₀^r e^{−s²/2σ²} tanh(α s) ds`: `I(k h)` for
    /// `k = 0..=K`, `h` = [`GoalA::bump_panel`], `K h ≥ 9σ`. Beyond `9σ` the integrand is below
    /// `e^{−40.5} ≈ 2.6·10⁻¹⁸`, so `I` is constant there to double precision (SPEC §6).
    pub fn bump_knots<T: Real>(&self) -> Vec<T> {
        let h = self.bump_panel();
        let panels = (BUMP_EXTENT * self.sigma / h).ceil() as usize;
        let mut knots = vec![T::zero()];
        for k in 0..panels {
            let (a, b) = (T::of(k as f64 * h), T::of((k + 1) as f64 * h));
            knots.push(knots[k] + self.bump_panel_integral(a, b));
        }
        knots
    }

    /// `Φ(r) = (β w_l/α) ln cosh(α r) + β (w_u − w_l) I(r)` (SPEC §6): the `ln cosh` part in
    /// closed form (without overflow), `I` from its `knots` ([`GoalA::bump_knots`]) and one
    /// short panel, so that the cost is fixed whatever `r`.
    pub fn potential_in<T: Real>(&self, r: T, knots: &[T]) -> T {
        let (alpha, beta) = (T::of(self.alpha), T::of(self.beta));
        let ar = (alpha * r).abs();
        // ln cosh x = |x| + ln(1 + e^{−2|x|}) − ln 2; below 1e-4, x²/2 to within x⁴/12.
        let ln_cosh = if ar < T::of(1e-4) {
            ar * ar * T::of(0.5)
        } else {
            ar + (-(ar + ar)).exp().ln_1p() - T::of(std::f64::consts::LN_2)
        };
        let outer = if self.alpha > 0.0 { beta * T::of(self.w_l) / alpha * ln_cosh } else { T::zero() };
        let h = T::of(self.bump_panel());
        let last = knots.len() - 1;
        let end = r.min(h * T::of(last as f64));
        let k = ((end / h).floor().to_f64() as usize).min(last);
        let bump = if k == last { knots[last] } else { knots[k] + self.bump_panel_integral(h * T::of(k as f64), end) };
        outer + beta * T::of(self.w_u - self.w_l) * bump
    }
}

/// Nodes and weights of 5-point Gauss–Legendre on `[−1, 1]`.
const GAUSS_LEGENDRE_5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// The bump integral is integrated out to this many `σ` (SPEC §6).
const BUMP_EXTENT: f64 = 9.0;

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
    /// `Φ(z) = ∫₀^{|z|} β w(s) tanh(α s) ds`, the radial potential whose gradient is `∇Φ`, by
    /// the split of SPEC §6 ([`GoalA::potential_in`]); the knots are built on each call here, so
    /// the cost is bounded (`9σ/h` panels) whatever `|z|`.
    fn potential(&self, z: &DVector<f64>) -> f64 {
        self.potential_in(z.norm(), &self.bump_knots())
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
    /// `f = −α z − η ż` in any scalar and dimension (`M = c I`).
    pub fn force_in<T: Real, D: Dim>(&self, z: &OVector<T, D>, zd: &OVector<T, D>) -> OVector<T, D>
    where
        DefaultAllocator: Allocator<D>,
    {
        -(z * T::of(self.alpha)) - zd * T::of(self.eta)
    }

    /// `Φ = ½ α |z|²` from `|z|²`.
    pub fn potential_in<T: Real>(&self, z2: T) -> T {
        T::of(0.5 * self.alpha) * z2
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
        self.potential_in(z.norm_squared())
    }
    fn potential_gradient(&self, z: &DVector<f64>) -> DVector<f64> {
        self.alpha * z
    }
}
