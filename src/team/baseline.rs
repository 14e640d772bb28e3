//! The degree-normalized potential-based formation controller of SPEC §3.8, a baseline that is
//! not an RMP (RMPb with linear `E` and `c = α = 1` reproduces it exactly, SPEC §8.1).

use nalgebra::DVector;

use super::{Subtask, Team};
use crate::error::{Error, Result};
use crate::leaves::{DistanceB, Energy};

/// `a_i = −(1/D_i) Σ_{j:(i,j)∈E} ((|x_i − x_j| − d_ij) n_ij + η v_i)` (SPEC §3.8).
#[derive(Debug, Clone)]
pub struct PotentialController {
    dim: usize,
    robots: usize,
    /// Undirected edges `(i, j, d_ij)`.
    edges: Vec<(usize, usize, f64)>,
    eta: f64,
}

impl PotentialController {
    /// A controller over `robots` robots in `R^dim` with the given edges and damping `η`.
    pub fn new(dim: usize, robots: usize, edges: Vec<(usize, usize, f64)>, eta: f64) -> Result<Self> {
        for &(i, j, _) in &edges {
            if let Some(&index) = [i, j].iter().find(|&&r| r >= robots) {
                return Err(Error::RobotIndex { what: format!("potential controller edge {i}-{j}"), index, robots });
            }
        }
        Ok(Self { dim, robots, edges, eta })
    }

    /// The team of distance RMPb leaves (linear `E`, `c = α = 1`, this `η`) whose RMPflow gives
    /// exactly this controller's accelerations (SPEC §3.8, §8.1), for backends that run leaves.
    pub fn as_rmpb_team(&self) -> Result<Team> {
        let mut team = Team::new(self.dim, self.robots)?;
        for &(i, j, length) in &self.edges {
            let leaf = DistanceB { dim: self.dim, c: 1.0, alpha: 1.0, eta: self.eta, length, energy: Energy::Linear };
            team.push(Subtask::DistanceB { pair: [i, j], leaf })?;
        }
        Ok(team)
    }

    /// The edges `(i, j, d_ij)`.
    pub fn edges(&self) -> &[(usize, usize, f64)] {
        &self.edges
    }

    /// The accelerations of all robots at `(q, q̇)`.
    pub fn acceleration(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DVector<f64> {
        let d = self.dim;
        let mut a = DVector::zeros(d * self.robots);
        let mut degree = vec![0usize; self.robots];
        for &(i, j, length) in &self.edges {
            let r = q.rows(i * d, d) - q.rows(j * d, d);
            let g = crate::taskmap::PairGeometry::new(r, DVector::zeros(d), 1.0, length);
            let pull = &g.n * g.z;
            for (robot, sign) in [(i, 1.0), (j, -1.0)] {
                let damping = qd.rows(robot * d, d) * self.eta;
                let mut ar = a.rows_mut(robot * d, d);
                ar -= &pull * sign + damping;
                degree[robot] += 1;
            }
        }
        for (robot, &deg) in degree.iter().enumerate() {
            if deg > 0 {
                let mut ar = a.rows_mut(robot * d, d);
                ar /= deg as f64;
            }
        }
        a
    }
}
