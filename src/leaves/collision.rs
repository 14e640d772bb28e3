//! Pairwise collision avoidance and static obstacles (SPEC §3.2).

use super::{ScalarGds, ScalarTerms};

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
    fn w(z: f64) -> (f64, f64) {
        let z = z.max(COLLISION_Z_MIN);
        (z.powi(-4), -4.0 * z.powi(-5))
    }
}

impl ScalarGds for Collision {
    fn terms(&self, z: f64, zd: f64) -> ScalarTerms {
        let (w, dw) = Self::w(z);
        let closing = zd.min(0.0);
        let u = self.epsilon + closing * zd;
        let g = w * u;
        ScalarTerms { g, dg_dz: dw * u, dg_dzd: w * 2.0 * closing, dphi: self.alpha * w * dw, b: self.eta * g }
    }
    fn potential(&self, z: f64) -> f64 {
        let (w, _) = Self::w(z);
        0.5 * self.alpha * w * w
    }
}
