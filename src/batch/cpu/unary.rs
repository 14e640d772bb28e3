//! The unary leaves on the CPU (twin of `shaders/unary_term.wgsl`): each robot's own leaves
//! (SPEC §3.2, §3.5–§3.7) at its state, with the reference's leaf formulas, evaluated where the
//! reduction gathers them; the same in both frameworks.

use nalgebra::SVector;

use super::unary_table::{self, UnaryTable};
use super::Slot;
use crate::batch::layout::{BatchLayout, GoalPath, Unary, UnaryKind};
use crate::real::Real;
use crate::taskmap::PairGeometry;

use super::evaluate::along_n;

type V<T, const D: usize> = SVector<T, D>;

pub(crate) fn point<T: Real, const D: usize>(p: &[f64; 3]) -> V<T, D> {
    SVector::from_fn(|k, _| T::of(p[k]))
}

/// What the unary leaves read: the layout's tables and the copies' states at the stage time.
pub(super) struct UnaryInputs<'a, T: Real, const D: usize> {
    pub layout: &'a BatchLayout,
    pub tables: &'a [UnaryTable],
    pub x: &'a [V<T, D>],
    pub v: &'a [V<T, D>],
    pub knots: &'a [T],
    pub cycle_current: &'a [u32],
    pub time: T,
}

impl<T: Real, const D: usize> UnaryInputs<'_, T, D> {
    /// Unary leaf `u` of copy `b` at its robot's state: its pullback (on the slot's first end)
    /// and, when `energy`, its energy.
    pub fn term(&self, b: usize, u: usize, energy: bool) -> (Slot<T, D>, T) {
        let leaf = &unary_table::of(self.tables, b).get(u);
        let r = b * self.layout.robots + leaf.robot as usize;
        let current = self.cycle_current[b * self.layout.unaries.len() + u];
        let goal = goal_motion(leaf, &self.layout.cycle_points, current, self.time);
        unary_slot(leaf, self.x[r], self.v[r], goal, goal_knots(&leaf.kind, self.knots), energy)
    }
}

/// A unary leaf's slot (SPEC §3.2, §3.5–§3.7), the same in both frameworks; `goal` is
/// `(g, ġ, g̈)`.
pub(crate) fn unary_slot<T: Real, const D: usize>(
    leaf: &Unary,
    x: V<T, D>,
    v: V<T, D>,
    goal: [V<T, D>; 3],
    knots: &[T],
    energy: bool,
) -> (Slot<T, D>, T) {
    let half = T::of(0.5);
    let none = V::<T, D>::zeros();
    let slot = |f, lambda, e| (Slot { f: [f, none], mu: [T::zero(); 2], lambda, n: none }, e);
    let [g, gd, gdd] = goal;
    let (z, zd) = (x - g, v - gd);
    match &leaf.kind {
        UnaryKind::Damper(d) => {
            let c = T::of(d.c);
            slot(d.force_in(&v), c, if energy { half * c * v.norm_squared() } else { T::zero() })
        }
        UnaryKind::Obstacle(c) => {
            let geometry = PairGeometry::new(x - point::<T, D>(&leaf.center), v, T::of(leaf.radius), T::one());
            let (a, mu, e) = along_n(c.terms_in(geometry.z, geometry.zd), &geometry);
            let slot = Slot { f: [geometry.n * a, none], mu: [mu, T::zero()], lambda: T::zero(), n: geometry.n };
            (slot, if energy { e } else { T::zero() })
        }
        // The curvature term of z = x − g(t) is −g̈, so f − M(−g̈) = f + λ g̈.
        UnaryKind::GoalB(leaf) => {
            let c = T::of(leaf.c);
            let e = half * c * zd.norm_squared() + leaf.potential_in(z.norm_squared());
            slot(leaf.force_in(&z, &zd) + gdd * c, c, if energy { e } else { T::zero() })
        }
        UnaryKind::GoalA { leaf, .. } => {
            let (f, w) = leaf.force_in(&z, &zd);
            let e = if energy { half * w * zd.norm_squared() + leaf.potential_in(z.norm(), knots) } else { T::zero() };
            slot(f + gdd * w, w, e)
        }
    }
}

/// `g(t)`, `ġ(t)`, `g̈(t)` of a unary leaf's goal, `current` its cycle's point.
pub(crate) fn goal_motion<T: Real, const D: usize>(
    leaf: &Unary,
    cycle_points: &[[f64; 3]],
    current: u32,
    t: T,
) -> [V<T, D>; 3] {
    let zero = V::<T, D>::zeros();
    match leaf.goal {
        GoalPath::Circle { omega, phase } => {
            let angle = T::of(omega) * t + T::of(phase);
            let (cos, sin) = (angle.cos(), angle.sin());
            let dir = V::<T, D>::from_fn(|c, _| [cos, sin, T::zero()][c]);
            let side = V::<T, D>::from_fn(|c, _| [-sin, cos, T::zero()][c]);
            let (r, w) = (T::of(leaf.radius), T::of(omega));
            [point::<T, D>(&leaf.center) + dir * r, side * (r * w), dir * -(r * w * w)]
        }
        GoalPath::Cycle { start, .. } => [point(&cycle_points[(start + current) as usize]), zero, zero],
        GoalPath::Fixed | GoalPath::None => [point(&leaf.center), zero, zero],
    }
}

/// The bump-integral knots of a goal RMPa leaf (the one leaf whose potential needs them);
/// none for the others.
pub(crate) fn goal_knots<'a, T: Real>(kind: &UnaryKind, knots: &'a [T]) -> &'a [T] {
    match kind {
        UnaryKind::GoalA { knots: start, knot_count, .. } => &knots[*start as usize..(*start + *knot_count) as usize],
        _ => &[],
    }
}
