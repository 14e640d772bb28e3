//! The gyroscopic pair force of a collision leaf (`docs/math.md` §3.2.3) as an RMP of the
//! general tree: on the pair's stacked positions `(x_i, x_j)`, a force with no metric,
//! `f = (F, −F)`, `F = κ τ(ρ) A ṙ`. It is not a GDS (it has no metric, no potential and does no
//! work), so the tree carries it beside the collision's own leaf.

use nalgebra::{DMatrix, DVector};

use super::{Collision, Leaf};
use crate::rmp::Rmp;
use crate::taskmap::PairGeometry;

/// The gyroscopic force of `leaf` on a pair of robots in `R^dim` kept `scale` apart.
#[derive(Debug, Clone, Copy)]
pub struct GyroscopicPair {
    /// The robots' dimension.
    pub dim: usize,
    /// The pair's map scale `s` (`d_S`).
    pub scale: f64,
    /// The collision leaf whose `κ` and taper it takes.
    pub leaf: Collision,
}

impl GyroscopicPair {
    fn force(&self, z: &DVector<f64>, zd: &DVector<f64>) -> DVector<f64> {
        let d = self.dim;
        let r = z.rows(0, d) - z.rows(d, d);
        let rd = zd.rows(0, d) - zd.rows(d, d);
        let f = self.leaf.gyroscopic_force(&PairGeometry::new(r, rd, self.scale, 1.0));
        let mut both = DVector::zeros(2 * d);
        both.rows_mut(0, d).copy_from(&f);
        both.rows_mut(d, d).copy_from(&-f);
        both
    }
}

impl Leaf for GyroscopicPair {
    fn dim(&self) -> usize {
        2 * self.dim
    }
    fn rmp(&self, z: &DVector<f64>, zd: &DVector<f64>) -> Rmp {
        Rmp { f: self.force(z, zd), m: DMatrix::zeros(2 * self.dim, 2 * self.dim) }
    }
    fn metric(&self, _: &DVector<f64>, _: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::zeros(2 * self.dim, 2 * self.dim)
    }
    fn damping(&self, _: &DVector<f64>, _: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::zeros(2 * self.dim, 2 * self.dim)
    }
    fn potential(&self, _: &DVector<f64>) -> f64 {
        0.0
    }
    fn potential_gradient(&self, _: &DVector<f64>) -> DVector<f64> {
        DVector::zeros(2 * self.dim)
    }
}
