//! The damper leaf on one robot (SPEC §3.7).

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, OVector};

use super::Leaf;
use crate::real::Real;
use crate::rmp::Rmp;

/// `G = c I`, `B = η I`, `Φ = 0`: `M = c I`, `f = −η ż` (SPEC §3.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damper {
    /// Dimension of the robot's space.
    pub dim: usize,
    /// Metric `c`.
    pub c: f64,
    /// Damping `η`.
    pub eta: f64,
}

impl Damper {
    /// `f = −η ż` in any scalar and dimension (`M = c I`).
    pub fn force_in<T: Real, D: Dim>(&self, zd: &OVector<T, D>) -> OVector<T, D>
    where
        DefaultAllocator: Allocator<D>,
    {
        -(zd * T::of(self.eta))
    }
}

impl Leaf for Damper {
    fn dim(&self) -> usize {
        self.dim
    }
    fn rmp(&self, _z: &DVector<f64>, zd: &DVector<f64>) -> Rmp {
        Rmp { f: self.force_in(zd), m: DMatrix::from_diagonal_element(self.dim, self.dim, self.c) }
    }
    fn metric(&self, _z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(self.dim, self.dim, self.c)
    }
    fn damping(&self, _z: &DVector<f64>, _zd: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_diagonal_element(self.dim, self.dim, self.eta)
    }
    fn potential(&self, _z: &DVector<f64>) -> f64 {
        0.0
    }
    fn potential_gradient(&self, z: &DVector<f64>) -> DVector<f64> {
        DVector::zeros(z.len())
    }
}
