//! The centralized root metric as a block-sparse matrix (d×d blocks, SPEC §4) and its exact
//! solve: reverse Cuthill–McKee ordering of the robots, then a sparse Cholesky factorization.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use nalgebra::{DMatrix, DVector};
use nalgebra_sparse::factorization::CscCholesky;
use nalgebra_sparse::{CooMatrix, CscMatrix};

use crate::error::{Error, Result};

/// A symmetric block-sparse matrix over `n` robots with `d×d` blocks.
#[derive(Debug, Clone)]
pub(crate) struct BlockSparse {
    d: usize,
    diag: Vec<DMatrix<f64>>,
    /// Blocks `(a, b)` with `a < b`; `(b, a)` is the transpose.
    off: BTreeMap<(usize, usize), DMatrix<f64>>,
}

impl BlockSparse {
    pub fn new(d: usize, n: usize) -> Self {
        Self { d, diag: vec![DMatrix::zeros(d, d); n], off: BTreeMap::new() }
    }

    /// Adds `block` at block position `(a, b)` (and its transpose at `(b, a)` when `a ≠ b`,
    /// so callers add each unordered off-diagonal pair once).
    pub fn add(&mut self, a: usize, b: usize, block: &DMatrix<f64>) {
        use std::cmp::Ordering::*;
        match a.cmp(&b) {
            Equal => self.diag[a] += block,
            Less => *self.off.entry((a, b)).or_insert_with(|| DMatrix::zeros(self.d, self.d)) += block,
            Greater => *self.off.entry((b, a)).or_insert_with(|| DMatrix::zeros(self.d, self.d)) += block.transpose(),
        }
    }

    /// Holds robot `a`'s coordinate `c` (`kind.rs`): its row and column cleared in every
    /// block, its own block's diagonal entry [`super::kind::hold`]'s, its force `f_a` zero.
    pub fn hold(&mut self, a: usize, c: usize, f_a: &mut [f64]) {
        for (&(i, j), block) in self.off.iter_mut() {
            if i == a {
                block.row_mut(c).fill(0.0);
            } else if j == a {
                block.column_mut(c).fill(0.0);
            }
        }
        super::kind::hold(&mut self.diag[a], f_a, c);
    }

    /// Solves `M a = f`. A robot whose block is zero, with no coupling, does not accelerate
    /// (the zero-metric rule, SPEC §3.2.1) and is left out of the system. A robot whose own
    /// block is otherwise not positive definite is named in the error; otherwise a failed
    /// factorization names the team's root.
    pub fn solve(&self, f: &DVector<f64>) -> Result<DVector<f64>> {
        let zero = |block: &DMatrix<f64>| block.iter().all(|&v| v == 0.0);
        let mut coupled = vec![false; self.diag.len()];
        for (&(a, b), block) in &self.off {
            if !zero(block) {
                (coupled[a], coupled[b]) = (true, true);
            }
        }
        for (r, block) in self.diag.iter().enumerate() {
            if (coupled[r] || !zero(block)) && block.clone().cholesky().is_none() {
                return Err(Error::SingularMetric {
                    node: format!("robot {r} (its block of the root metric)"),
                    cause: None,
                });
            }
        }
        let order: Vec<usize> =
            self.reverse_cuthill_mckee().into_iter().filter(|&r| coupled[r] || !zero(&self.diag[r])).collect();
        if order.is_empty() {
            return Ok(DVector::zeros(f.len()));
        }
        let mut position = vec![usize::MAX; self.diag.len()];
        for (k, &r) in order.iter().enumerate() {
            position[r] = k;
        }
        let (d, n) = (self.d, order.len());
        let mut coo = CooMatrix::new(d * n, d * n);
        let mut put = |a: usize, b: usize, block: &DMatrix<f64>| {
            for u in 0..d {
                for v in 0..d {
                    coo.push(position[a] * d + u, position[b] * d + v, block[(u, v)]);
                }
            }
        };
        for &r in &order {
            put(r, r, &self.diag[r]);
        }
        for (&(a, b), block) in self.off.iter().filter(|(_, block)| !zero(block)) {
            put(a, b, block);
            put(b, a, &block.transpose());
        }
        let chol = CscCholesky::factor(&CscMatrix::from(&coo))
            .map_err(|_| Error::SingularMetric { node: "root (the team's coupled metric)".into(), cause: None })?;
        let mut rhs = DMatrix::zeros(d * n, 1);
        for &r in &order {
            for u in 0..d {
                rhs[(position[r] * d + u, 0)] = f[r * d + u];
            }
        }
        let x = chol.solve(&rhs);
        let mut a = DVector::zeros(f.len());
        for &r in &order {
            for u in 0..d {
                a[r * d + u] = x[(position[r] * d + u, 0)];
            }
        }
        Ok(a)
    }

    /// A bandwidth-reducing order of the robots: breadth-first from a least-connected robot of
    /// each component, neighbours by increasing degree, reversed (so Cholesky fill stays small).
    fn reverse_cuthill_mckee(&self) -> Vec<usize> {
        let n = self.diag.len();
        let mut neighbours = vec![BTreeSet::new(); n];
        for &(a, b) in self.off.keys() {
            neighbours[a].insert(b);
            neighbours[b].insert(a);
        }
        let degree = |r: usize| neighbours[r].len();
        let mut by_degree: Vec<usize> = (0..n).collect();
        by_degree.sort_by_key(|&r| degree(r));
        let mut seen = vec![false; n];
        let mut order = Vec::with_capacity(n);
        for &start in &by_degree {
            if seen[start] {
                continue;
            }
            seen[start] = true;
            let mut queue = VecDeque::from([start]);
            while let Some(r) = queue.pop_front() {
                order.push(r);
                let mut next: Vec<usize> = neighbours[r].iter().copied().filter(|&s| !seen[s]).collect();
                next.sort_by_key(|&s| degree(s));
                for s in next {
                    seen[s] = true;
                    queue.push_back(s);
                }
            }
        }
        order.reverse();
        order
    }
}
