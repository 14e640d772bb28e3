//! The goal-offset map `z = x − g(t)` of the goal attractors (SPEC §3.5), time-varying for
//! moving goals.

use nalgebra::{DMatrix, DVector};

use super::TaskMap;
use crate::goal::Goal;

/// `ψ(x, t) = x − g(t)`, `J = I`, `ż = ẋ − ġ`, curvature term `−g̈` (SPEC §3.5).
#[derive(Debug, Clone)]
pub struct GoalOffset(pub Goal);

impl TaskMap for GoalOffset {
    fn parent_dim(&self) -> usize {
        self.0.dim()
    }
    fn child_dim(&self) -> usize {
        self.0.dim()
    }
    fn psi(&self, x: &DVector<f64>, t: f64) -> DVector<f64> {
        x - self.0.position(t)
    }
    fn jacobian(&self, _x: &DVector<f64>, _t: f64) -> DMatrix<f64> {
        DMatrix::identity(self.0.dim(), self.0.dim())
    }
    fn velocity(&self, _x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> DVector<f64> {
        xd - self.0.velocity(t)
    }
    fn curvature(&self, _x: &DVector<f64>, _xd: &DVector<f64>, t: f64) -> DVector<f64> {
        -self.0.acceleration(t)
    }
}
