//! Stacks robots' maps into the shared space: the root → robot and root → pair edges of the
//! paper's tree (SPEC §4), for homogeneous and heterogeneous teams alike.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use super::TaskMap;

/// `ψ(x) = (ψ_1(x[o_1..]), ψ_2(x[o_2..]), …)`: each part reads a slice of the parent
/// starting at its offset, of its map's parent dimension; outputs are concatenated.
/// With identity parts this is a selection map (`J̇ = 0`).
#[derive(Clone)]
pub struct Stack {
    parent_dim: usize,
    parts: Vec<(usize, Arc<dyn TaskMap>)>,
}

impl Stack {
    /// A stack over a parent of dimension `parent_dim`; `parts` are `(offset, map)`.
    ///
    /// Returns `None` when a part reads past the end of the parent.
    pub fn new(parent_dim: usize, parts: Vec<(usize, Arc<dyn TaskMap>)>) -> Option<Self> {
        parts.iter().all(|(o, m)| o + m.parent_dim() <= parent_dim).then_some(Self { parent_dim, parts })
    }

    fn each<'a>(&'a self, x: &'a DVector<f64>) -> impl Iterator<Item = (usize, &'a dyn TaskMap, DVector<f64>)> + 'a {
        self.parts.iter().map(move |(o, m)| (*o, m.as_ref(), x.rows(*o, m.parent_dim()).into_owned()))
    }

    fn concat(pieces: impl Iterator<Item = DVector<f64>>) -> DVector<f64> {
        let all: Vec<f64> = pieces.flat_map(|p| p.iter().copied().collect::<Vec<_>>()).collect();
        DVector::from_vec(all)
    }
}

impl TaskMap for Stack {
    fn parent_dim(&self) -> usize {
        self.parent_dim
    }
    fn child_dim(&self) -> usize {
        self.parts.iter().map(|(_, m)| m.child_dim()).sum()
    }
    fn psi(&self, x: &DVector<f64>, t: f64) -> DVector<f64> {
        Self::concat(self.each(x).map(|(_, m, xi)| m.psi(&xi, t)))
    }
    fn jacobian(&self, x: &DVector<f64>, t: f64) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(self.child_dim(), self.parent_dim);
        let mut row = 0;
        for (o, m, xi) in self.each(x) {
            j.view_mut((row, o), (m.child_dim(), m.parent_dim())).copy_from(&m.jacobian(&xi, t));
            row += m.child_dim();
        }
        j
    }
    fn velocity(&self, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> DVector<f64> {
        Self::concat(self.each(x).map(|(o, m, xi)| m.velocity(&xi, &xd.rows(o, m.parent_dim()).into_owned(), t)))
    }
    fn curvature(&self, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> DVector<f64> {
        Self::concat(self.each(x).map(|(o, m, xi)| m.curvature(&xi, &xd.rows(o, m.parent_dim()).into_owned(), t)))
    }
}
