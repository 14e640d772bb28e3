//! Goal attractors on `z = x_i − g(t)`: the soft-normalized RMPa (SPEC §3.5) and the PD
//! RMPb (SPEC §3.6).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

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
    /// `γ = e^{−r²/2σ²}` at distance `r` from the goal: exactly zero, not computed, where the
    /// exponential rounds to zero ([`Real::EXP_ROUNDS_TO_ZERO`]; `r > 3.86 m` with `σ = 0.1` in
    /// `f64`), the same bits as libm's.
    fn gamma<T: Real>(&self, r: T) -> T {
        let sigma = T::of(self.sigma);
        let exponent = -r * r / (T::of(2.0) * sigma * sigma);
        if exponent < T::of(T::EXP_ROUNDS_TO_ZERO) {
            T::zero()
        } else {
            exponent.exp()
        }
    }

    /// `w(r) = γ w_u + (1 − γ) w_l` from `γ`.
    fn weight<T: Real>(&self, gamma: T) -> T {
        gamma * T::of(self.w_u) + (T::one() - gamma) * T::of(self.w_l)
    }

    /// `tanh(α r)/r`, finite at `r = 0` (its limit there is `α`): [`tanh_over`].
    fn soft_normalizer<T: Real>(&self, r: T) -> T {
        tanh_over(T::of(self.alpha), r)
    }

    /// `∇Φ = β w tanh(α|z|) z/|z|` in any scalar and dimension.
    pub fn potential_gradient_in<T: Real, D: Dim>(&self, z: &OVector<T, D>) -> OVector<T, D>
    where
        DefaultAllocator: Allocator<D>,
    {
        let r = z.norm();
        z * (T::of(self.beta) * self.weight(self.gamma(r)) * self.soft_normalizer(r))
    }

    /// `(f, w)` with `M = w I` (SPEC §3.5) in any scalar and dimension:
    /// `f = −∇Φ − η w ż − ξ`, `ξ = (∇w·ż) ż − ½ |ż|² ∇w`.
    pub fn force_in<T: Real, D: Dim>(&self, z: &OVector<T, D>, zd: &OVector<T, D>) -> (OVector<T, D>, T)
    where
        DefaultAllocator: Allocator<D>,
    {
        let r = z.norm();
        let gamma = self.gamma(r);
        let w = self.weight(gamma);
        // ∇w(z) = −(w_u − w_l) γ z / σ².
        let grad_w = z * (-T::of(self.w_u - self.w_l) * gamma / T::of(self.sigma * self.sigma));
        let xi = zd * grad_w.dot(zd) - &grad_w * (T::of(0.5) * zd.norm_squared());
        let grad_phi = z * (T::of(self.beta) * w * self.soft_normalizer(r));
        (-grad_phi - zd * (T::of(self.eta) * w) - xi, w)
    }

    /// The spacing of the bump integral's knots, `min(σ, 1/α)/8`: an eighth of the scale of
    /// the Gaussian and of the `tanh`, where quintic Hermite interpolation between knots is
    /// exact to about 1e-8 of the integral's full value.
    pub fn bump_panel(&self) -> f64 {
        self.sigma.min(1.0 / self.alpha.max(1e-300)) / 8.0
    }

    /// The bump integrand `e^{−s²/2σ²} tanh(α s)` and its slope.
    fn bump_integrand(&self, s: f64) -> (f64, f64) {
        let (gauss, tanh) = ((-s * s / (2.0 * self.sigma * self.sigma)).exp(), (self.alpha * s).tanh());
        (gauss * tanh, gauss * (self.alpha * (1.0 - tanh * tanh) - s / (self.sigma * self.sigma) * tanh))
    }

    /// The knots of the bump integral `I(r) = ∫₀^r e^{−s²/2σ²} tanh(α s) ds`: `I, I', I''` at
    /// `r = k h` for `k = 0..=K`, `h` = [`GoalA::bump_panel`], `K h ≥ 9σ`; `I` by 5-point
    /// Gauss–Legendre on each panel (exact to rounding at this width). Beyond `9σ` the integrand
    /// is below `e^{−40.5} ≈ 2.6·10⁻¹⁸`, so `I` is constant there to double precision (SPEC §6).
    pub fn bump_knots<T: Real>(&self) -> Vec<T> {
        let h = self.bump_panel();
        let panels = (BUMP_EXTENT * self.sigma / h).ceil() as usize;
        let mut integral = 0.0;
        let mut knots = Vec::with_capacity(3 * (panels + 1));
        for k in 0..=panels {
            let a = k as f64 * h;
            let (f, slope) = self.bump_integrand(a);
            knots.extend([integral, f, slope].map(T::of));
            let (mid, half) = (a + 0.5 * h, 0.5 * h);
            integral +=
                GAUSS_LEGENDRE_5.iter().map(|&(x, w)| w * self.bump_integrand(mid + half * x).0).sum::<f64>() * half;
        }
        knots
    }

    /// `Φ(r) = (β w_l/α) ln cosh(α r) + β (w_u − w_l) I(r)` (SPEC §6): the `ln cosh` part in
    /// closed form (without overflow), `I` by quintic Hermite interpolation between its `knots`
    /// ([`GoalA::bump_knots`]) and constant beyond the last, so that the cost is small and fixed
    /// whatever `r`.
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
        let last = knots.len() / 3 - 1;
        let bump = if r >= h * T::of(last as f64) {
            knots[3 * last]
        } else {
            let k = ((r / h).floor().to_f64() as usize).min(last - 1);
            let t = r / h - T::of(k as f64);
            let (p, q) = (&knots[3 * k..3 * k + 3], &knots[3 * k + 3..3 * k + 6]);
            quintic_hermite(t, h, [p[0], p[1], p[2]], [q[0], q[1], q[2]])
        };
        outer + beta * T::of(self.w_u - self.w_l) * bump
    }
}

/// `tanh(α r)/r` to within a few ulps, without libm's `tanh` (whose `expm1` was a sixth of a
/// Monte Carlo rollout's time), and without dividing by `r` near 0.
///
/// For `x = α r ≤ 0.625`: `α P(x²)/Q(x²)`, the convergent of Lambert's continued fraction
/// `tanh x = x/(1 + x²/(3 + x²/(5 + …)))` truncated at `x²/15`, multiplied out to one quotient
/// of integer polynomials; its relative error on `[0, 0.625]` is below `5·10⁻¹⁶`. Beyond,
/// `(1 − e)/(1 + e)/r` with `e = e^{−2x}`, whose subtraction loses nothing there
/// (`tanh x > 0.55`); from `2x` beyond [`Real::ONE_ABSORBS_EXP_BEYOND`] on (`x > 19` in
/// `f64`) that quotient is `1/1` to the bit, so it is `1/r` without the exponential.
pub fn tanh_over<T: Real>(alpha: T, r: T) -> T {
    let x = alpha * r;
    if x <= T::of(0.625) {
        let y = x * x;
        let c = |v: f64| T::of(v);
        let p = c(2027025.0) + y * (c(270270.0) + y * (c(6930.0) + y * c(36.0)));
        let q = c(2027025.0) + y * (c(945945.0) + y * (c(51975.0) + y * (c(630.0) + y)));
        alpha * p / q
    } else if x + x > T::of(T::ONE_ABSORBS_EXP_BEYOND) {
        T::one() / r
    } else {
        let e = (-(x + x)).exp();
        (T::one() - e) / (T::one() + e) / r
    }
}

/// The quintic through `(value, slope, curvature)` at `t = 0` and `t = 1` of a panel of width
/// `h`, at `t`.
fn quintic_hermite<T: Real>(t: T, h: T, start: [T; 3], end: [T; 3]) -> T {
    let c = |x: f64| T::of(x);
    let (t2, t3) = (t * t, t * t * t);
    let (t4, t5) = (t3 * t, t3 * t2);
    let h00 = T::one() - c(10.0) * t3 + c(15.0) * t4 - c(6.0) * t5;
    let h10 = t - c(6.0) * t3 + c(8.0) * t4 - c(3.0) * t5;
    let h20 = c(0.5) * t2 - c(1.5) * t3 + c(1.5) * t4 - c(0.5) * t5;
    let h01 = c(10.0) * t3 - c(15.0) * t4 + c(6.0) * t5;
    let h11 = -c(4.0) * t3 + c(7.0) * t4 - c(3.0) * t5;
    let h21 = c(0.5) * t3 - t4 + c(0.5) * t5;
    h00 * start[0]
        + h10 * h * start[1]
        + h20 * h * h * start[2]
        + h01 * end[0]
        + h11 * h * end[1]
        + h21 * h * h * end[2]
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
        DMatrix::from_diagonal_element(self.dim, self.dim, self.weight(self.gamma(z.norm())))
    }
    fn damping(&self, z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(self.dim, self.dim, self.eta * self.weight(self.gamma(z.norm())))
    }
    /// `Φ(z) = ∫₀^{|z|} β w(s) tanh(α s) ds`, the radial potential whose gradient is `∇Φ`, by
    /// the split of SPEC §6 ([`GoalA::potential_in`]), with the knots of its `(σ, α)` built once.
    fn potential(&self, z: &DVector<f64>) -> f64 {
        self.potential_in(z.norm(), &bump_knots_cached(self))
    }
    fn potential_gradient(&self, z: &DVector<f64>) -> DVector<f64> {
        self.potential_gradient_in(z)
    }
}

/// Bump-integral knots by the bits of `(σ, α)`.
type KnotCache = Mutex<HashMap<(u64, u64), Arc<Vec<f64>>>>;

/// The knots of `goal`'s `(σ, α)`, built on first use and shared afterwards.
pub(crate) fn bump_knots_cached(goal: &GoalA) -> Arc<Vec<f64>> {
    static CACHE: OnceLock<KnotCache> = OnceLock::new();
    let key = (goal.sigma.to_bits(), goal.alpha.to_bits());
    let mut cache = CACHE.get_or_init(Default::default).lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    cache.entry(key).or_insert_with(|| Arc::new(goal.bump_knots())).clone()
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

#[cfg(test)]
mod tests {
    use super::tanh_over;
    use crate::real::Real;

    /// Against libm's `tanh(α r)/r` (itself within an ulp or so) on both branches and across
    /// their join: the two agree to 4 ulps of the result (the quotient's own rounding is about
    /// 2 ulps, libm's 1), and the limit `α` at `r = 0` is exact.
    #[test]
    fn tanh_over_matches_libm_on_both_branches() {
        for alpha in [0.5f64, 1.0, 3.0] {
            assert_eq!(tanh_over(alpha, 0.0), alpha);
            for k in 1..=4000 {
                let r = k as f64 * 1e-3 / alpha;
                let (got, want) = (tanh_over(alpha, r), (alpha * r).tanh() / r);
                assert!((got - want).abs() <= 4.0 * f64::EPSILON * want, "α = {alpha}, r = {r}: {got} vs {want}");
            }
        }
        assert!((tanh_over(1.0f64, 1e-9) - 1.0).abs() <= f64::EPSILON);
    }

    /// The exponentials the goal skips are those whose result the formula cannot see: beyond
    /// each scalar's thresholds, on a fine grid from the threshold to far past it, libm's
    /// `e^x` is exactly zero, and `(1 − e)/(1 + e)` with `e = e^{−a}` is exactly 1 (so
    /// `tanh_over` gives the bits of its full formula there).
    #[test]
    fn the_skipped_exponentials_change_no_bit() {
        fn check<T: Real>(up_to: f64) {
            let (zero, one) = (T::EXP_ROUNDS_TO_ZERO, T::ONE_ABSORBS_EXP_BEYOND);
            for k in 0..=200_000 {
                let t = k as f64 / 200_000.0 * up_to;
                assert_eq!(T::of(zero - t).exp(), T::zero(), "e^{} in {}", zero - t, T::PRECISION);
                let e = T::of(-(one + t)).exp();
                assert_eq!((T::one() - e) / (T::one() + e), T::one(), "a = {} in {}", one + t, T::PRECISION);
            }
            // Just inside the thresholds the exponential is still visible (so neither is a
            // bound that skips too little to matter by accident of the test's range).
            assert!(T::of(zero + 2.0).exp() > T::zero(), "e^{} in {}", zero + 2.0, T::PRECISION);
            let e = T::of(-(one - 2.0)).exp();
            assert!((T::one() - e) / (T::one() + e) < T::one(), "a = {} in {}", one - 2.0, T::PRECISION);
        }
        check::<f64>(1e4);
        check::<f32>(1e3);
        for r in [19.5f64, 20.0, 50.0, 1e3, 1e6] {
            let e = (-(r + r)).exp();
            assert_eq!(tanh_over(1.0, r).to_bits(), ((1.0 - e) / (1.0 + e) / r).to_bits(), "r = {r}");
        }
    }
}
