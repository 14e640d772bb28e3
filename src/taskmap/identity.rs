//! The identity map, used where a leaf lives on its parent's own space.

use nalgebra::{DMatrix, DVector};

use super::TaskMap;

/// `ψ(x) = x` on `R^dim`.
#[derive(Debug, Clone, Copy)]
pub struct Identity(pub usize);

impl TaskMap for Identity {
    fn parent_dim(&self) -> usize {
        self.0
    }
    fn child_dim(&self) -> usize {
        self.0
    }
    fn psi(&self, x: &DVector<f64>, _t: f64) -> DVector<f64> {
        x.clone()
    }
    fn jacobian(&self, _x: &DVector<f64>, _t: f64) -> DMatrix<f64> {
        DMatrix::identity(self.0, self.0)
    }
    fn curvature(&self, _x: &DVector<f64>, _xd: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::zeros(self.0)
    }
}
