//! A ground robot's map into a 3-D team's space (`team::RobotKind::Ground`): its plane, seen at
//! a fixed height.

use nalgebra::{DMatrix, DVector};

use super::TaskMap;

/// `ψ(x, y) = (x, y, h)`: `J = [I₂; 0]`, `J̇ = 0`.
#[derive(Debug, Clone, Copy)]
pub struct Plane {
    /// `h`, metres.
    pub height: f64,
}

impl TaskMap for Plane {
    fn parent_dim(&self) -> usize {
        2
    }
    fn child_dim(&self) -> usize {
        3
    }
    fn psi(&self, x: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::from_vec(vec![x[0], x[1], self.height])
    }
    fn jacobian(&self, _x: &DVector<f64>, _t: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    }
    fn curvature(&self, _x: &DVector<f64>, _xd: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::zeros(3)
    }
}
