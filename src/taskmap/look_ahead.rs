//! The look-ahead point of a unicycle-like robot: how a robot with heading reaches the
//! shared space of the team (paper appendix "On Heterogeneous Robotic Teams", SPEC §4).

use nalgebra::{DMatrix, DVector};

use super::TaskMap;

/// `ψ(x, y, θ) = (x + l cos θ, y + l sin θ)`: the point a distance `l` ahead of the robot.
#[derive(Debug, Clone, Copy)]
pub struct LookAhead {
    /// The look-ahead distance `l` in metres.
    pub distance: f64,
}

impl TaskMap for LookAhead {
    fn parent_dim(&self) -> usize {
        3
    }
    fn child_dim(&self) -> usize {
        2
    }
    fn psi(&self, q: &DVector<f64>, _t: f64) -> DVector<f64> {
        let l = self.distance;
        DVector::from_vec(vec![q[0] + l * q[2].cos(), q[1] + l * q[2].sin()])
    }
    fn jacobian(&self, q: &DVector<f64>, _t: f64) -> DMatrix<f64> {
        let l = self.distance;
        DMatrix::from_row_slice(2, 3, &[1.0, 0.0, -l * q[2].sin(), 0.0, 1.0, l * q[2].cos()])
    }
    fn curvature(&self, q: &DVector<f64>, qd: &DVector<f64>, _t: f64) -> DVector<f64> {
        let (l, w2) = (self.distance, qd[2] * qd[2]);
        DVector::from_vec(vec![-l * q[2].cos() * w2, -l * q[2].sin() * w2])
    }
}
