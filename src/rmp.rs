//! RMPs in natural form `[f, M]` and canonical form `(a, M)`, and `resolve` (SPEC §1).

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

/// An RMP in natural form `[f, M]`: a force-like vector and a metric (SPEC §1).
#[derive(Debug, Clone, PartialEq)]
pub struct Rmp {
    /// The natural-form force `f = M a`.
    pub f: DVector<f64>,
    /// The inertia matrix `M`.
    pub m: DMatrix<f64>,
}

/// An RMP in canonical form `(a, M)` with `a = M⁺ f`.
#[derive(Debug, Clone, PartialEq)]
pub struct CanonicalRmp {
    /// The desired acceleration.
    pub a: DVector<f64>,
    /// The inertia matrix.
    pub m: DMatrix<f64>,
}

impl Rmp {
    /// The zero RMP of dimension `dim`, the neutral element of the pullback sum.
    pub fn zeros(dim: usize) -> Self {
        Self { f: DVector::zeros(dim), m: DMatrix::zeros(dim, dim) }
    }

    /// Returns [`Error::NonFinite`] naming `what` when `f` or `M` holds a NaN or infinity.
    pub fn ensure_finite(&self, what: impl Fn() -> String) -> Result<()> {
        crate::error::ensure_finite(self.f.as_slice(), || format!("force of {}", what()))?;
        crate::error::ensure_finite(self.m.as_slice(), || format!("metric of {}", what()))
    }

    /// The dimension of the space this RMP lives on.
    pub fn dim(&self) -> usize {
        self.f.len()
    }

    /// `a = M⁻¹ f` by Cholesky; `a = 0` for `M = 0` (the pseudo-inverse's answer: nothing acts
    /// on this node, SPEC §3.2.1); any other metric that is not positive definite is
    /// [`Error::SingularMetric`] naming `node`.
    ///
    /// ```
    /// use nalgebra::{DMatrix, DVector};
    /// use swarm_rmp::Rmp;
    /// let rmp = Rmp { f: DVector::from_vec(vec![2.0, 3.0]), m: DMatrix::from_diagonal_element(2, 2, 4.0) };
    /// assert_eq!(rmp.resolve("root").unwrap(), DVector::from_vec(vec![0.5, 0.75]));
    /// assert_eq!(Rmp::zeros(2).resolve("root").unwrap(), DVector::zeros(2));
    /// let rank_one = Rmp { f: DVector::zeros(2), m: DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]) };
    /// assert!(rank_one.resolve("root").is_err());
    /// ```
    pub fn resolve(&self, node: &str) -> Result<DVector<f64>> {
        let singular = || Error::SingularMetric { node: node.to_string(), cause: None };
        if !self.m.iter().chain(self.f.iter()).all(|v| v.is_finite()) {
            return Err(Error::NonFinite { what: format!("RMP at {node}") });
        }
        if self.m.iter().all(|&v| v == 0.0) {
            return Ok(DVector::zeros(self.dim()));
        }
        let chol = self.m.clone().cholesky().ok_or_else(singular)?;
        // A Cholesky factor with a tiny pivot is numerically singular: reject it too.
        let diag = chol.l_dirty().diagonal();
        let (lo, hi) = diag.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), d| (lo.min(*d), hi.max(*d)));
        if lo <= hi * 1e-12 {
            return Err(singular());
        }
        Ok(chol.solve(&self.f))
    }

    /// `a = M⁺ f` with the Moore–Penrose pseudo-inverse, singular values below
    /// `tolerance · σ_max` treated as zero. For users who want the paper's `M⁺` on a
    /// metric they know to be singular.
    pub fn resolve_pseudo_inverse(&self, tolerance: f64) -> Result<DVector<f64>> {
        let svd = self.m.clone().svd(true, true);
        let eps = tolerance * svd.singular_values.max();
        svd.solve(&self.f, eps)
            .map_err(|message| Error::Invalid { what: "pseudo-inverse".into(), message: message.into() })
    }

    /// The canonical form `(M⁻¹ f, M)`.
    pub fn to_canonical(&self, node: &str) -> Result<CanonicalRmp> {
        Ok(CanonicalRmp { a: self.resolve(node)?, m: self.m.clone() })
    }
}

impl CanonicalRmp {
    /// The natural form `[M a, M]`.
    pub fn to_natural(&self) -> Rmp {
        Rmp { f: &self.m * &self.a, m: self.m.clone() }
    }
}

impl std::ops::AddAssign<&Rmp> for Rmp {
    fn add_assign(&mut self, other: &Rmp) {
        self.f += &other.f;
        self.m += &other.m;
    }
}
