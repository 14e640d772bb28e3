//! Pairwise collision avoidance and static obstacles (SPEC §3.2).

use super::{ScalarGds, ScalarTerms};
use crate::real::Real;

/// `z` is floored here before `w = z⁻⁴` is taken: at or inside the safety distance the leaf
/// acts as if the pair were just outside it (`ρ = 1.01 s`), so it stays finite. Reports count
/// every `ρ < s` as a collision. Every backend follows this rule.
pub const COLLISION_Z_MIN: f64 = 0.01;

/// The collision-avoidance GDS on `z = ρ/d_S − 1` (SPEC §3.2):
/// `G = w u`, `w = z⁻⁴`, `u = ε + min(0, ż) ż`, `Φ = ½ α w²`, `B = η G`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Barrier gain `α` (paper: 1e-5).
    pub alpha: f64,
    /// Metric floor `ε` (paper: 1e-8).
    pub epsilon: f64,
    /// Damping `η`.
    pub eta: f64,
}

impl Collision {
    /// `(w, w')` with the documented floor on `z`.
    fn w<T: Real>(z: T) -> (T, T) {
        let z = z.max(T::of(COLLISION_Z_MIN));
        let w = T::one() / (z * z * z * z);
        (w, T::of(-4.0) * w / z)
    }

    /// The GDS parts at `(z, ż)` in any scalar (SPEC §3.2).
    pub fn terms_in<T: Real>(&self, z: T, zd: T) -> ScalarTerms<T> {
        let (w, dw) = Self::w(z);
        let closing = zd.min(T::zero());
        let u = T::of(self.epsilon) + closing * zd;
        let g = w * u;
        let (alpha, eta) = (T::of(self.alpha), T::of(self.eta));
        let half = T::of(0.5);
        ScalarTerms {
            g,
            dg_dz: dw * u,
            dg_dzd: w * T::of(2.0) * closing,
            dphi: alpha * w * dw,
            b: eta * g,
            phi: half * alpha * w * w,
        }
    }
}

impl Collision {
    /// `Φ = ½ α w²` in any scalar, with the floor on `z`.
    pub fn potential_in<T: Real>(&self, z: T) -> T {
        self.terms_in(z, T::zero()).phi
    }
}

impl ScalarGds for Collision {
    fn terms(&self, z: f64, zd: f64) -> ScalarTerms {
        self.terms_in(z, zd)
    }
    fn potential(&self, z: f64) -> f64 {
        self.potential_in(z)
    }
}
