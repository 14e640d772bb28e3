//! Distance preservation: RMPa on the 1-D distance space (SPEC §3.3) and RMPb on the product
//! space of the pair (SPEC §3.4).

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, OVector};

use super::{Leaf, ScalarGds, ScalarTerms};
use crate::real::{Lanes, Real};
use crate::rmp::Rmp;
use crate::taskmap::PairGeometry;

/// Distance preservation RMPa on `z = ρ − d_ij` (SPEC §3.3): `G = c`, `Φ = ½ α z²`, `B = η`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceA {
    /// Metric `c`.
    pub c: f64,
    /// Stiffness `α`.
    pub alpha: f64,
    /// Damping `η`.
    pub eta: f64,
}

impl DistanceA {
    /// The GDS parts at `z` in any scalar (SPEC §3.3; nothing depends on `ż`).
    pub fn terms_in<T: Lanes>(&self, z: T) -> ScalarTerms<T> {
        ScalarTerms {
            g: T::lanes(self.c),
            dg_dz: T::zero(),
            dg_dzd: T::zero(),
            dphi: T::lanes(self.alpha) * z,
            b: T::lanes(self.eta),
            phi: T::lanes(0.5 * self.alpha) * z * z,
        }
    }
}

impl DistanceA {
    /// `Φ = ½ α z²` in any scalar.
    pub fn potential_in<T: Real>(&self, z: T) -> T {
        self.terms_in(z).phi
    }
}

impl ScalarGds for DistanceA {
    fn terms(&self, z: f64, _zd: f64) -> ScalarTerms {
        self.terms_in(z)
    }
    fn potential(&self, z: f64) -> f64 {
        self.potential_in(z)
    }
}

/// The distance energy `E` of RMPb (SPEC §3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Energy {
    /// `E(s) = (s − d)²`.
    Linear,
    /// `E(s) = (s² − d²)²`.
    Squared,
}

impl Energy {
    /// `(E(ρ), E'(ρ))` for target length `d`.
    pub fn value_and_slope<T: Real>(self, rho: T, d: T) -> (T, T) {
        match self {
            Energy::Linear => ((rho - d) * (rho - d), T::of(2.0) * (rho - d)),
            Energy::Squared => {
                let e = rho * rho - d * d;
                (e * e, T::of(4.0) * rho * e)
            }
        }
    }
}

/// Distance preservation RMPb on `y = (x_i, x_j) ∈ R^{2d}` (SPEC §3.4):
/// `G = c I`, `B = η I`, `Φ = ½ α E(|x_i − x_j|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceB {
    /// Dimension `d` of one robot's position.
    pub dim: usize,
    /// Metric `c`.
    pub c: f64,
    /// Stiffness `α`.
    pub alpha: f64,
    /// Damping `η`.
    pub eta: f64,
    /// Target length `d_ij`.
    pub length: f64,
    /// Which energy `E`.
    pub energy: Energy,
}

impl DistanceB {
    fn geometry(&self, z: &DVector<f64>) -> PairGeometry<f64> {
        let d = self.dim;
        PairGeometry::new(z.rows(0, d) - z.rows(d, d), DVector::zeros(d), 1.0, 0.0)
    }

    /// `∇_{x_i} Φ = ½ α E'(ρ) n` for `r = x_i − x_j`; `∇_{x_j} Φ` is its negative.
    pub fn gradient_on_first<T: Real, D: Dim>(&self, geometry: &PairGeometry<T, D>) -> OVector<T, D>
    where
        DefaultAllocator: Allocator<D>,
    {
        let (_, slope) = self.energy.value_and_slope(geometry.rho, T::of(self.length));
        &geometry.n * (T::of(0.5 * self.alpha) * slope)
    }

    /// `Φ = ½ α E(ρ)` at distance `ρ`.
    pub fn potential_in<T: Real>(&self, rho: T) -> T {
        T::of(0.5 * self.alpha) * self.energy.value_and_slope(rho, T::of(self.length)).0
    }
}

impl Leaf for DistanceB {
    fn dim(&self) -> usize {
        2 * self.dim
    }
    fn rmp(&self, z: &DVector<f64>, zd: &DVector<f64>) -> Rmp {
        Rmp {
            f: -self.potential_gradient(z) - self.eta * zd,
            m: DMatrix::from_diagonal_element(2 * self.dim, 2 * self.dim, self.c),
        }
    }
    fn metric(&self, _z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(2 * self.dim, 2 * self.dim, self.c)
    }
    fn damping(&self, _z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(2 * self.dim, 2 * self.dim, self.eta)
    }
    fn potential(&self, z: &DVector<f64>) -> f64 {
        self.potential_in(self.geometry(z).rho)
    }
    fn potential_gradient(&self, z: &DVector<f64>) -> DVector<f64> {
        let gi = self.gradient_on_first(&self.geometry(z));
        let mut g = DVector::zeros(2 * self.dim);
        g.rows_mut(0, self.dim).copy_from(&gi);
        g.rows_mut(self.dim, self.dim).copy_from(&-gi);
        g
    }
}
