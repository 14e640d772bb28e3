//! The anticipatory weight of the gyroscopic pair force (`docs/math.md` §3.2.4): instead of
//! turning every pair within the cutoff, the force turns the pairs on a collision course, from
//! as far as `reach`, to the side that widens their predicted miss. Any scalar weight of the
//! pair's state keeps the force workless, so the stability argument of §3.2.3 is unchanged.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, SimdBool};

use crate::real::{Lanes, Precision, Real};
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

    /// Whether [`Anticipation::weight`] can be non-zero for a pair at `ρ² = rho2` closing at
    /// `closing = −rᵀṙ` with `|ṙ|² = speed2`, its scale at most `scale` (the reach is the
    /// caller's test): it must be closing, its closest approach `t* = −rᵀṙ/|ṙ|²` sooner than
    /// `T`, and its predicted miss, `|p|² = ρ² − (rᵀṙ)²/|ṙ|²`, nearer than `m s`; otherwise
    /// the weight is exactly zero. No square root and no division: the two bounds are taken
    /// across, each widened by `256 ε` relative (and the miss's by `256 ε ρ²`), well beyond the
    /// rounding of either side (`docs/math.md` §3.2.4). The time's bound is used only where
    /// the pair closes within 60° of head-on (`4 (rᵀṙ)² ≥ ρ² |ṙ|²`), where `rᵀṙ` has no
    /// cancellation; a grazing pair is left to the miss's bound.
    pub fn may_act<T: Lanes>(&self, rho2: T, closing: T, speed2: T, scale: f64) -> T::SimdBool {
        let epsilon = match T::Element::PRECISION {
            Precision::F32 => f32::EPSILON as f64,
            Precision::F64 => f64::EPSILON,
        };
        let wide = T::lanes(256.0 * epsilon);
        let head_on = (T::lanes(4.0) * closing * closing).simd_ge(rho2 * speed2);
        let later = head_on & closing.simd_ge(T::lanes(self.horizon) * speed2 * (T::one() + wide));
        let miss2 = T::lanes((MISS * scale) * (MISS * scale));
        let near = (rho2 * speed2 - closing * closing).simd_lt(speed2 * (miss2 * (T::one() + wide) + wide * rho2));
        closing.simd_gt(T::zero()) & !later & near
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::{Anticipation, MISS};
    use crate::taskmap::PairGeometry;

    /// Where `may_act` says no, the weight is exactly zero: on random pairs and on pairs built
    /// within 32 ulps either side of the two bounds (`t* = T`, `|p| = m s`), where a bound
    /// without its margin would fail; and the test does rule pairs out, most of the random
    /// ones; in `f64` and in `f32`.
    #[test]
    fn may_act_is_false_only_where_the_weight_is_zero() {
        let a = Anticipation { horizon: 2.0, reach: 1.5 };
        let mut rng = crate::workload::Rng::seeded(7);
        let mut uniform = move || rng.uniform();
        let (mut ruled_out, mut total) = (0, 0);
        let mut check = |r: Vector2<f64>, rd: Vector2<f64>, s: f64| {
            let g = PairGeometry::new(r, rd, s, 1.0);
            let weight = a.weight(&g);
            let acts = a.may_act(r.norm_squared(), -r.dot(&rd), rd.norm_squared(), s);
            assert!(acts || weight == 0.0, "r {r:?}, ṙ {rd:?}, s {s}: weight {weight} where may_act says no");
            let (r32, rd32) = (r.map(|c| c as f32), rd.map(|c| c as f32));
            let weight32 = a.weight(&PairGeometry::new(r32, rd32, s as f32, 1.0));
            let acts32 = a.may_act(r32.norm_squared(), -r32.dot(&rd32), rd32.norm_squared(), s);
            assert!(acts32 || weight32 == 0.0, "f32: r {r:?}, ṙ {rd:?}, s {s}: weight {weight32}");
            total += 1;
            ruled_out += !acts as usize;
        };
        for _ in 0..200_000 {
            let (rho, angle) = (0.1 + 1.4 * uniform(), std::f64::consts::TAU * uniform());
            let (speed, heading) = (2.0 * uniform(), std::f64::consts::TAU * uniform());
            let r = Vector2::new(angle.cos(), angle.sin()) * rho;
            check(r, Vector2::new(heading.cos(), heading.sin()) * speed, 0.1 + 0.2 * uniform());
        }
        for _ in 0..20_000 {
            let (s, speed) = (0.1 + 0.2 * uniform(), 0.05 + 2.0 * uniform());
            let side = 1.0 + (uniform() - 0.5) * 64.0 * f64::EPSILON;
            // Closest approach `p` at time `t*` along `u`: `r = p − t* ṙ`, `p ⊥ ṙ`.
            let heading = std::f64::consts::TAU * uniform();
            let u = Vector2::new(heading.cos(), heading.sin());
            let across = Vector2::new(-u[1], u[0]);
            let (miss, time) = match uniform() < 0.5 {
                true => (MISS * s * side, 0.5 * a.horizon * uniform()),
                false => (MISS * s * uniform(), a.horizon * side),
            };
            let rd = u * speed;
            check(across * miss - rd * time, rd, s);
        }
        assert!(ruled_out * 2 > total, "{ruled_out} of {total} ruled out");
    }
}
