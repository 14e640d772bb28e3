//! Task maps `ψ` between the nodes of an RMP-tree: value, Jacobian and curvature term (SPEC §1).

mod goal_offset;
mod identity;
mod look_ahead;
mod pair_distance;
mod plane;
mod stack;

pub use goal_offset::GoalOffset;
pub use identity::Identity;
pub use look_ahead::LookAhead;
pub use pair_distance::{PairDistance, PairGeometry, PointDistance, RHO_MIN};
pub use plane::Plane;
pub use stack::Stack;

use nalgebra::{DMatrix, DVector};

/// A smooth map `y = ψ(x, t)` from a parent space to a child space, analytic in all its parts.
///
/// `curvature` is what the pullback subtracts: `ÿ − J ẍ`, that is `J̇ ẋ` plus, for a
/// time-varying map, its second time-derivative terms (SPEC §1).
pub trait TaskMap: Send + Sync {
    /// Dimension of the parent space.
    fn parent_dim(&self) -> usize;
    /// Dimension of the child space.
    fn child_dim(&self) -> usize;
    /// `ψ(x, t)`.
    fn psi(&self, x: &DVector<f64>, t: f64) -> DVector<f64>;
    /// `J = ∂ψ/∂x`, `child_dim × parent_dim`.
    fn jacobian(&self, x: &DVector<f64>, t: f64) -> DMatrix<f64>;
    /// `ẏ = J ẋ + ∂ψ/∂t`.
    fn velocity(&self, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> DVector<f64> {
        self.jacobian(x, t) * xd
    }
    /// `J̇ ẋ` plus the time-derivative terms of a time-varying map.
    fn curvature(&self, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> DVector<f64>;
}

/// pushforward (SPEC §1): the child state `(ψ(x), J ẋ)` of a parent state `(x, ẋ)`.
pub fn pushforward(map: &dyn TaskMap, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> (DVector<f64>, DVector<f64>) {
    (map.psi(x, t), map.velocity(x, xd, t))
}
