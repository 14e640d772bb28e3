//! Pairwise collision avoidance and static obstacles (SPEC §3.2), with the optional cutoff and
//! its C² taper (SPEC §3.2.1).

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

use super::{Anticipation, ScalarGds, ScalarTerms};
use crate::real::{Lanes, Real};
use crate::taskmap::PairGeometry;

/// `z` is floored here before `w = z⁻⁴` is taken: at or inside the safety distance the leaf
/// acts as if the pair were just outside it (`ρ = 1.01 s`), so it stays finite. Reports count
/// every `ρ < s` as a collision. Every backend follows this rule.
pub const COLLISION_Z_MIN: f64 = 0.01;

/// The collision-avoidance GDS on `z = ρ/d_S − 1` (SPEC §3.2):
/// `G = w u`, `w = z⁻⁴`, `u = ε + γ min(0, ż) ż`, `Φ = ½ α w²`, `B = η G`; with a [`Taper`],
/// `w` is replaced by `w τ` (SPEC §3.2.1). The paper's leaf has `γ = 1`; a smaller closing
/// weight lets the other leaves' metrics lead until contact is near (`docs/math.md` §3.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Barrier gain `α` (paper: 1e-5).
    pub alpha: f64,
    /// Metric floor `ε` (paper: 1e-8).
    pub epsilon: f64,
    /// Damping `η`.
    pub eta: f64,
    /// The closing weight `γ` of the metric's closing-rate term (paper: 1).
    pub closing: f64,
    /// The gyroscopic weight `κ` of the workless pair force `κ τ(ρ) A ṙ` (`docs/math.md`
    /// §3.2.3; paper: 0, none). Pairs only, and only with a cutoff, whose taper `τ` bounds it.
    pub gyroscopic: f64,
    /// The gyroscopic force's anticipatory weight (`docs/math.md` §3.2.4), in place of the
    /// taper: it turns the pairs on a collision course within its reach. `None`: `κ τ(ρ)`.
    pub anticipation: Option<Anticipation>,
    /// The cutoff beyond which the leaf is exactly zero, or `None` (the paper's leaf).
    pub taper: Option<Taper>,
    /// The barrier's frequency bound `Ω`, rad/s (`docs/math.md` §3.2.5): the metric floor
    /// rises to `ε (1 + z_Ω⁶/z⁶)` inside `z_Ω`, so that a pair pressed together oscillates
    /// no faster than `Ω`. `None`: the floor is `ε` throughout (the paper's leaf).
    pub frequency_bound: Option<f64>,
}

/// The linearized barrier's frequency is `ω² = k (α/ε) z⁻⁶` with `k` = 72 for a pair, each
/// robot carrying the leaf's metric and force (`Φ'' = 36 α z⁻¹⁰` over `G = ε z⁻⁴`, twice for
/// the pair's relative motion; `docs/math.md` §3.2.5).
pub const PAIR_BARRIER_FREQUENCY: f64 = 72.0;

/// The cutoff of SPEC §3.2.1 in the leaf's own coordinate `z = ρ/s − 1`: the weight is scaled
/// by `τ = 1 − (6t⁵ − 15t⁴ + 10t³)`, `t = clamp((z − (end − width))/width, 0, 1)`, which is 1
/// up to `end − width`, 0 from `end` on, and twice continuously differentiable throughout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Taper {
    /// `z` at the cutoff, `r_c/s − 1`.
    pub end: f64,
    /// The taper's width in `z`, `h/s`.
    pub width: f64,
    /// The cutoff `r_c` in metres, as given.
    pub cutoff: f64,
}

impl Taper {
    /// The taper of a cutoff `r_c` with taper width `h` (metres) on a map of scale `s`.
    pub fn new(cutoff: f64, taper: f64, scale: f64) -> Self {
        Self { end: cutoff / scale - 1.0, width: taper / scale, cutoff }
    }

    /// `(τ, dτ/dz)` at `z`.
    pub fn factor<T: Lanes>(&self, z: T) -> (T, T) {
        let width = T::lanes(self.width);
        let t = ((z - (T::lanes(self.end) - width)) / width).at_least(T::zero()).at_most(T::one());
        let smooth = t * t * t * (t * (T::lanes(6.0) * t - T::lanes(15.0)) + T::lanes(10.0));
        let one_minus = T::one() - t;
        (T::one() - smooth, T::lanes(-30.0) * t * t * one_minus * one_minus / width)
    }
}

impl Collision {
    /// The paper's leaf, without a cutoff.
    pub fn new(alpha: f64, epsilon: f64, eta: f64) -> Self {
        Self {
            alpha,
            epsilon,
            eta,
            closing: 1.0,
            gyroscopic: 0.0,
            anticipation: None,
            taper: None,
            frequency_bound: None,
        }
    }

    /// `z_Ω⁶ = 72 α / (ε Ω²)`, where the metric floor starts to rise under a frequency bound
    /// `Ω` (§3.2.5); 0 without one.
    pub fn knee6(&self) -> f64 {
        self.frequency_bound.map_or(0.0, |omega| PAIR_BARRIER_FREQUENCY * self.alpha / (self.epsilon * omega * omega))
    }

    /// The gyroscopic pair force on the first robot of the pair `g` (`ṙ = v_i − v_j`; the
    /// second robot takes its negative; §3.2.3): `κ τ(z) A ṙ`, `A ṙ = (ṙ_y, −ṙ_x, 0)` the
    /// clockwise quarter turn in the `(x, y)` plane, or `κ ψ σ A ṙ` with an anticipation
    /// (§3.2.4). `A` is skew-symmetric, so `ṙᵀ A ṙ = 0`: it does no work on the pair. Exactly
    /// zero where `κ = 0`, without a cutoff, and beyond the cutoff (the reach).
    pub fn gyroscopic_force<T: Lanes, D: Dim>(&self, g: &PairGeometry<T, D>) -> OVector<T, D>
    where
        DefaultAllocator: Allocator<D>,
    {
        let rd = &g.rd;
        let k = match self.anticipating() {
            Some(anticipation) => T::lanes(self.gyroscopic) * anticipation.weight(g),
            None => self.gyroscopic_weight(g.z),
        };
        // Exact zeros where the weight is zero (beyond the cutoff), lane by lane.
        let off = k.simd_eq(T::zero());
        let mut f = rd.map(|_| T::zero());
        f[0] = T::zero().select(off, k * rd[1]);
        f[1] = T::zero().select(off, -(k * rd[0]));
        f
    }

    /// Whether the leaf has a gyroscopic pair force: `κ ≠ 0` and a cutoff (§3.2.3).
    pub fn has_gyroscopic(&self) -> bool {
        self.gyroscopic != 0.0 && self.taper.is_some()
    }

    /// The anticipation that weights the gyroscopic force, where the leaf has both (§3.2.4):
    /// then, and only then, the leaf acts beyond its cutoff.
    pub fn anticipating(&self) -> Option<Anticipation> {
        self.anticipation.filter(|_| self.has_gyroscopic())
    }

    /// How far the leaf reaches, metres: its cutoff, or the anticipation's reach where that
    /// is farther (infinite without a cutoff). It does not ask for `κ ≠ 0`, so that copies of
    /// a Monte Carlo batch that vary `κ` share one neighbour search.
    pub fn reach(&self) -> f64 {
        let cutoff = self.taper.map_or(f64::INFINITY, |t| t.cutoff);
        self.anticipation.map_or(cutoff, |a| cutoff.max(a.reach))
    }

    /// `κ τ(z)`, the gyroscopic force's weight at `z` (§3.2.3): zero without a cutoff.
    pub fn gyroscopic_weight<T: Lanes>(&self, z: T) -> T {
        match self.taper {
            Some(taper) if self.has_gyroscopic() => T::lanes(self.gyroscopic) * taper.factor(z).0,
            _ => T::zero(),
        }
    }

    /// `(w, w', 1/z)` with the documented floor on `z`, tapered when the leaf has a cutoff.
    fn w<T: Lanes>(&self, z: T) -> (T, T, T) {
        let inverse = T::one() / z.at_least(T::lanes(COLLISION_Z_MIN));
        let square = inverse * inverse;
        let w = square * square;
        let dw = T::lanes(-4.0) * w * inverse;
        match self.taper {
            None => (w, dw, inverse),
            Some(taper) => {
                let (tau, dtau) = taper.factor(z);
                (w * tau, dw * tau + w * dtau, inverse)
            }
        }
    }

    /// The metric floor and its slope, `(ε, 0)`, or under a frequency bound
    /// `(ε (1 + z_Ω⁶ z⁻⁶), −6 ε z_Ω⁶ z⁻⁷)` on the floored `z` (§3.2.5).
    fn floor<T: Lanes>(&self, inverse: T) -> (T, T) {
        let epsilon = T::lanes(self.epsilon);
        if self.frequency_bound.is_none() {
            return (epsilon, T::zero());
        }
        let cube = inverse * inverse * inverse;
        let rise = T::lanes(self.epsilon * self.knee6()) * cube * cube;
        (epsilon + rise, T::lanes(-6.0) * rise * inverse)
    }

    /// The GDS parts at `(z, ż)` in any scalar (SPEC §3.2, §3.2.1, §3.2.5).
    pub fn terms_in<T: Lanes>(&self, z: T, zd: T) -> ScalarTerms<T> {
        let (w, dw, inverse) = self.w(z);
        let (floor, dfloor) = self.floor(inverse);
        let closing = T::lanes(self.closing) * zd.at_most(T::zero());
        let u = floor + closing * zd;
        let g = w * u;
        let (alpha, eta) = (T::lanes(self.alpha), T::lanes(self.eta));
        let half = T::lanes(0.5);
        // Without a frequency bound the slope of the floor is zero and left out, so the
        // paper's leaf keeps its bits.
        let dg_dz = if self.frequency_bound.is_none() { dw * u } else { dw * u + w * dfloor };
        ScalarTerms {
            g,
            dg_dz,
            dg_dzd: w * T::lanes(2.0) * closing,
            dphi: alpha * w * dw,
            b: eta * g,
            phi: half * alpha * w * w,
        }
    }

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
