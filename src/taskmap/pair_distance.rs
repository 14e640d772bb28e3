//! The pairwise distance map of SPEC §3.1, `z = |x_i − x_j|/s − o`, shared by the collision
//! (§3.2) and distance-preservation RMPa (§3.3) leaves, and its static-obstacle variant.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DMatrix, DVector, DefaultAllocator, Dim, Dyn, OVector, SimdBool};

use super::TaskMap;
use crate::real::Lanes;

/// Below this distance two points count as coincident: the direction `n` is then the first
/// coordinate axis and divisions use `RHO_MIN` in place of `ρ`, so nothing is inf or NaN.
/// Every backend follows this rule.
pub const RHO_MIN: f64 = 1e-9;

/// The scalar quantities of SPEC §3.1 for one pair, from `r = x_i − x_j` and `ṙ = v_i − v_j`,
/// in any scalar and with vectors of any dimension (`Dyn` for the reference, `Const<d>` for
/// the batched CPU backend).
#[derive(Debug, Clone, PartialEq)]
pub struct PairGeometry<T: Lanes = f64, D: Dim = Dyn>
where
    DefaultAllocator: Allocator<D>,
{
    /// `ρ = |r|`.
    pub rho: T,
    /// `n = r/ρ` (the first axis when the points coincide).
    pub n: OVector<T, D>,
    /// `ṙ`.
    pub rd: OVector<T, D>,
    /// The scale `s`.
    pub scale: T,
    /// `z = ρ/s − o`.
    pub z: T,
    /// `ż = nᵀṙ/s`.
    pub zd: T,
    /// `J̇ẋ = (|ṙ|² − (nᵀṙ)²)/(ρ s)`.
    pub curvature: T,
    /// `1/(ρ s)`, with `ρ` at least `RHO_MIN`: the division every curvature shares.
    pub inv_rho_scale: T,
    /// `1/s`.
    pub inv_scale: T,
}

impl<T: Lanes, D: Dim> PairGeometry<T, D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The geometry of a pair with `r = x_i − x_j`, `ṙ = v_i − v_j`, scale `s` and offset `o`.
    pub fn new(r: OVector<T, D>, rd: OVector<T, D>, scale: T, offset: T) -> Self {
        let rho = r.norm();
        let rho_min = T::lanes(RHO_MIN);
        let inv_rho = T::one() / rho.at_least(rho_min);
        let coincident = rho.simd_lt(rho_min);
        let n = if coincident.none() {
            &r * inv_rho
        } else {
            let mut axis = OVector::<T, D>::zeros_generic(r.shape_generic().0, Const::<1>);
            axis[0] = T::one();
            (&r * inv_rho).zip_map(&axis, |along, axis| axis.select(coincident, along))
        };
        let nrd = n.dot(&rd);
        let inv_scale = T::one() / scale;
        let inv_rho_scale = inv_rho * inv_scale;
        let curvature = (rd.norm_squared() - nrd * nrd).at_least(T::zero()) * inv_rho_scale;
        Self {
            rho,
            n,
            scale,
            z: rho * inv_scale - offset,
            zd: nrd * inv_scale,
            curvature,
            rd,
            inv_rho_scale,
            inv_scale,
        }
    }

    /// The same pair seen from robot `j`: `r → −r`, `ṙ → −ṙ` (so `n → −n`, also for
    /// coincident points, keeping the pair's forces opposite).
    pub fn mirrored(&self) -> Self {
        Self { n: -&self.n, rd: -&self.rd, ..self.clone() }
    }

    /// Robot `i`'s copy in the RMP-forest (SPEC §5): `ż^i = nᵀv_i/s` (neighbour held still).
    pub fn own_rate(&self, vi: &OVector<T, D>) -> T {
        self.n.dot(vi) * self.inv_scale
    }

    /// Robot `i`'s copy in the forest (SPEC §5): `J̇^i v_i = (ṙᵀv_i − (nᵀṙ)(nᵀv_i))/(ρ s)`,
    /// with the true motion of the neighbour.
    pub fn own_curvature(&self, vi: &OVector<T, D>) -> T {
        let nvi = self.n.dot(vi);
        (self.rd.dot(vi) - self.n.dot(&self.rd) * nvi) * self.inv_rho_scale
    }
}

/// `z = |x_i − x_j|/s − o` on the pair space `(x_i, x_j) ∈ R^{2d}` (SPEC §3.1).
#[derive(Debug, Clone, Copy)]
pub struct PairDistance {
    /// Dimension `d` of one robot's position.
    pub dim: usize,
    /// The scale `s`.
    pub scale: f64,
    /// The offset `o`.
    pub offset: f64,
}

impl PairDistance {
    fn geometry(&self, x: &DVector<f64>, xd: &DVector<f64>) -> PairGeometry<f64> {
        let d = self.dim;
        let r = x.rows(0, d) - x.rows(d, d);
        let rd = xd.rows(0, d) - xd.rows(d, d);
        PairGeometry::new(r, rd, self.scale, self.offset)
    }
}

impl TaskMap for PairDistance {
    fn parent_dim(&self) -> usize {
        2 * self.dim
    }
    fn child_dim(&self) -> usize {
        1
    }
    fn psi(&self, x: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::from_element(1, self.geometry(x, x).z)
    }
    fn jacobian(&self, x: &DVector<f64>, _t: f64) -> DMatrix<f64> {
        let g = self.geometry(x, x);
        let mut j = DMatrix::zeros(1, 2 * self.dim);
        for k in 0..self.dim {
            j[(0, k)] = g.n[k] / self.scale;
            j[(0, self.dim + k)] = -g.n[k] / self.scale;
        }
        j
    }
    fn curvature(&self, x: &DVector<f64>, xd: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::from_element(1, self.geometry(x, xd).curvature)
    }
}

/// `z = |x − c|/s − 1` on `R^d`: distance to a static obstacle of radius `s` at `c` (SPEC §3.2).
#[derive(Debug, Clone)]
pub struct PointDistance {
    /// The obstacle's centre `c`.
    pub center: DVector<f64>,
    /// The obstacle's radius, the scale `s`.
    pub radius: f64,
}

impl PointDistance {
    /// The pair geometry of a robot at `x` moving at `xd` against the obstacle (`v_j = 0`).
    pub fn geometry(&self, x: &DVector<f64>, xd: &DVector<f64>) -> PairGeometry<f64> {
        PairGeometry::new(x - &self.center, xd.clone(), self.radius, 1.0)
    }
}

impl TaskMap for PointDistance {
    fn parent_dim(&self) -> usize {
        self.center.len()
    }
    fn child_dim(&self) -> usize {
        1
    }
    fn psi(&self, x: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::from_element(1, self.geometry(x, x).z)
    }
    fn jacobian(&self, x: &DVector<f64>, _t: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(1, self.center.len(), (self.geometry(x, x).n / self.radius).as_slice())
    }
    fn curvature(&self, x: &DVector<f64>, xd: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::from_element(1, self.geometry(x, xd).curvature)
    }
}
