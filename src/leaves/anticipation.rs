//! The anticipatory weight of the gyroscopic pair force (`docs/math.md` §3.2.4): instead of
//! turning every pair within the cutoff, the force turns the pairs on a collision course, from
//! as far as `reach`, to the side that widens their predicted miss. Any scalar weight of the
//! pair's state keeps the force workless, so the stability argument of §3.2.3 is unchanged.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, SimdBool};

use crate::real::Lanes;
use crate::taskmap::PairGeometry;

/// The reach a collision table's `anticipation_reach` takes when it is not given: metres,
/// ORCA's neighbour range in RVO2's examples.
pub const DEFAULT_REACH: f64 = 1.5;

/// The predicted miss distance below which a pair counts fully as on a collision course, in
/// units of the pair's scale `s` (the weight fades from `|p| = s` to `|p| = MISS s`).
pub const MISS: f64 = 2.0;

/// The width, in units of `s`, over which the side a pair is turned to changes sign.
pub const SIDE: f64 = 0.25;

/// The part of the horizon over which the weight fades in after the closest approach's time
/// `t*` leaves 0.
pub const LEAD_IN: f64 = 0.05;

/// Pairs within `reach` metres whose closest approach comes within `horizon` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anticipation {
    /// The horizon `T`, seconds: the weight is 1 while `t* < T/2`, 0 from `t* = T` on.
    pub horizon: f64,
    /// The reach `R`, metres: the weight is 1 while `ρ < R/2`, 0 from `ρ = R` on.
    pub reach: f64,
}

/// `S(t) = 6t⁵ − 15t⁴ + 10t³` on `t` clamped to `[0, 1]`: 0, then 1, with two continuous
/// derivatives.
fn smoothstep<T: Lanes>(t: T) -> T {
    let t = t.at_least(T::zero()).at_most(T::one());
    t * t * t * (t * (T::lanes(6.0) * t - T::lanes(15.0)) + T::lanes(10.0))
}

impl Anticipation {
    /// `ψ σ` of the pair `g` (`r = ρ n`, `ṙ`, scale `s`; §3.2.4): with `t* = −rᵀṙ/|ṙ|²` the
    /// time of closest approach and `p = r + t* ṙ` the relative position then,
    ///
    /// `ψ = S(t*/(λT)) (1 − S((t* − T/2)/(T/2))) (1 − S((|p| − s)/((m − 1)s))) (1 − S((ρ − R/2)/(R/2)))`
    ///
    /// and `σ = clamp(q/(δs) + 1, −1, 1)`, `q = (Aṙ)ᵀp/|ṙ| = ρ (Aṙ)ᵀn/|ṙ|` the miss's offset
    /// along the turn (`m` [`MISS`], `δ` [`SIDE`], `λ` [`LEAD_IN`]); zero where the pair is
    /// not closing (`rᵀṙ ≥ 0`), in any lanes.
    pub fn weight<T: Lanes, D: Dim>(&self, g: &PairGeometry<T, D>) -> T
    where
        DefaultAllocator: Allocator<D>,
    {
        let rho = g.rho;
        let nrd = g.n.dot(&g.rd);
        let speed2 = g.rd.norm_squared();
        let closing = -(rho * nrd);
        // Lanes not closing, at relative rest or beyond the reach take zero at the end (and a
        // run of them all, at once); the floor keeps their divisions finite meanwhile.
        let off = closing.simd_le(T::zero()) | speed2.simd_le(T::zero()) | rho.simd_ge(T::lanes(self.reach));
        if off.all() {
            return T::zero();
        }
        // One division: every ratio below is a product with `1/|ṙ|`, `1/s` (the geometry's)
        // or a reciprocal of the leaf's constants.
        let speed = speed2.at_least(T::lanes(1e-30)).simd_sqrt();
        let inv_speed = T::one() / speed;
        let time = closing * inv_speed * inv_speed;
        let half = T::lanes(0.5 * self.horizon);
        let soon = smoothstep(time * T::lanes(1.0 / (LEAD_IN * self.horizon)))
            * (T::one() - smoothstep((time - half) * T::lanes(2.0 / self.horizon)));
        let perpendicular = (speed2 - nrd * nrd).at_least(T::zero());
        let miss = rho * perpendicular.simd_sqrt() * inv_speed;
        let course = T::one() - smoothstep((miss * g.inv_scale - T::one()) * T::lanes(1.0 / (MISS - 1.0)));
        let reach = T::lanes(0.5 * self.reach);
        let near = T::one() - smoothstep((rho - reach) * T::lanes(2.0 / self.reach));
        let offset = rho * (g.rd[1] * g.n[0] - g.rd[0] * g.n[1]) * inv_speed;
        let side = (offset * g.inv_scale * T::lanes(1.0 / SIDE) + T::one()).at_least(-T::one()).at_most(T::one());
        T::zero().select(off, soon * course * near * side)
    }
}
