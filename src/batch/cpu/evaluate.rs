//! Stage 1 on the CPU (twin of `shaders/evaluate.wgsl`): every pair and unary leaf of every
//! copy, evaluated with the reference's own leaf formulas and pulled back into its slot; at a
//! step's start, with the monitor on, also the leaf's energy (its share of the Lyapunov
//! function, SPEC §6).

use nalgebra::SVector;

use rayon::prelude::*;

use super::{goal_knots, CpuBatch, Slot, CHUNK};
use crate::batch::layout::{GoalPath, Pair, PairKind, Unary, UnaryKind};
use crate::leaves::ScalarTerms;
use crate::real::Real;
use crate::taskmap::PairGeometry;
use crate::team::Framework;

type V<T, const D: usize> = SVector<T, D>;

fn point<T: Real, const D: usize>(p: &[f64; 3]) -> V<T, D> {
    SVector::from_fn(|k, _| T::of(p[k]))
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Fills every slot at the current state and stage time. Each copy's slots are evaluated in
    /// chunks of [`CHUNK`]; with the energies asked for, each chunk's sum is kept in its place,
    /// so that the monitor adds a copy's chunks in a fixed order.
    pub(super) fn evaluate(&mut self) {
        let time = T::of(self.clock.time(&self.run));
        let energy = self.run.monitor && self.clock.fraction == 0.0;
        let forest = self.run.framework == Framework::Decentralized;
        let layout = &self.layout;
        let (n, p_count, u_count) = (layout.robots, layout.pairs.len(), layout.unaries.len());
        let (x, v, knots, current) = (&self.x, &self.v, &self.knots, &self.cycle_current);
        let (pair_slots, unary_slots) = self.slots.split_at_mut(layout.batch * p_count);
        let copies = pair_slots.par_chunks_mut(p_count.max(1)).zip(self.pair_energy.par_chunks_mut(chunks(p_count)));
        copies.enumerate().for_each(|(b, (slots, energies))| {
            evaluate_chunks(slots, energies, energy, |p| {
                let leaf = &layout.pairs[p];
                let (i, j) = (b * n + leaf.i as usize, b * n + leaf.j as usize);
                pair_slot(leaf, [x[i], x[j]], [v[i], v[j]], forest, energy)
            })
        });
        let copies = unary_slots.par_chunks_mut(u_count.max(1)).zip(self.unary_energy.par_chunks_mut(chunks(u_count)));
        copies.enumerate().for_each(|(b, (slots, energies))| {
            evaluate_chunks(slots, energies, energy, |u| {
                let leaf = &layout.unaries[u];
                let r = b * n + leaf.robot as usize;
                let goal = goal_motion(leaf, &layout.cycle_points, current[b * u_count + u], time);
                unary_slot(leaf, x[r], v[r], goal, goal_knots(&leaf.kind, knots), energy)
            })
        });
    }
}

/// How many chunks of [`CHUNK`] hold `len` items (at least one).
pub(super) fn chunks(len: usize) -> usize {
    len.div_ceil(CHUNK).max(1)
}

/// Fills one copy's `slots` with `leaf(k)` in parallel chunks, each chunk's energy sum into
/// `energies` when `energy`.
fn evaluate_chunks<T: Real, const D: usize>(
    slots: &mut [Slot<T, D>],
    energies: &mut [T],
    energy: bool,
    leaf: impl Fn(usize) -> (Slot<T, D>, T) + Sync,
) {
    slots.par_chunks_mut(CHUNK).zip(energies.par_iter_mut()).enumerate().for_each(|(c, (chunk, sum))| {
        let mut total = T::zero();
        for (o, slot) in chunk.iter_mut().enumerate() {
            let (s, e) = leaf(c * CHUNK + o);
            *slot = s;
            total += e;
        }
        if energy {
            *sum = total;
        }
    });
}

/// A pair leaf's slot (SPEC §3.1–§3.4), centralized or as the robots' two forest copies (§5).
pub(crate) fn pair_slot<T: Real, const D: usize>(
    leaf: &Pair,
    x: [V<T, D>; 2],
    v: [V<T, D>; 2],
    forest: bool,
    energy: bool,
) -> (Slot<T, D>, T) {
    let half = T::of(0.5);
    let terms: &dyn Fn(T, T) -> ScalarTerms<T> = match &leaf.kind {
        PairKind::DistanceB(rmpb) => {
            // The product-space leaf: M = c I on both robots, no coupling, the same in both
            // frameworks (each copy sees its own velocity through the selection).
            let g = PairGeometry::new(x[0] - x[1], V::<T, D>::zeros(), T::one(), T::zero());
            let grad = rmpb.gradient_on_first(&g);
            let (c, eta) = (T::of(rmpb.c), T::of(rmpb.eta));
            let kinetic = half * c * (v[0].norm_squared() + v[1].norm_squared());
            let slot = Slot { f: [-grad - v[0] * eta, grad - v[1] * eta], mu: [T::zero(); 2], lambda: c, n: g.n };
            return (slot, if energy { kinetic + rmpb.potential_in(g.rho) } else { T::zero() });
        }
        PairKind::Collision(c) => &|z, zd| c.terms_in(z, zd),
        PairKind::DistanceA(a) => &|z, _| a.terms_in(z),
    };
    let s = T::of(leaf.scale);
    let g = PairGeometry::new(x[0] - x[1], v[0] - v[1], s, T::of(leaf.offset));
    if !forest {
        let (a, mu, e) = along_n(terms(g.z, g.zd), &g);
        let e = if energy { e } else { T::zero() };
        return (Slot { f: [g.n * a, g.n * -a], mu: [mu, mu], lambda: T::zero(), n: g.n }, e);
    }
    let mirrored = g.mirrored();
    let ((fi, mi, ki, phi), (fj, mj, kj, _)) =
        (forest_copy(terms, &g, g.zd, &v[0]), forest_copy(terms, &mirrored, g.zd, &v[1]));
    let e = if energy { ki + kj + phi } else { T::zero() };
    (Slot { f: [fi, fj], mu: [mi, mj], lambda: T::zero(), n: g.n }, e)
}

/// One robot's copy of a 1-D pair leaf in the RMP-forest (SPEC §5), seen from its side of the
/// pair (`view`, with the pair's true rate `zd_true`): its force `n (f − M J̇^i v_i)/s`, its
/// metric weight `M/s²` along `n`, its kinetic share `½ G ż^i²`, and `Φ`.
pub(crate) fn forest_copy<T: Real, const D: usize>(
    terms: &dyn Fn(T, T) -> ScalarTerms<T>,
    view: &PairGeometry<T, nalgebra::Const<D>>,
    zd_true: T,
    vi: &V<T, D>,
) -> (V<T, D>, T, T, T) {
    let s = view.scale;
    let zd_own = view.own_rate(vi);
    let t = terms(view.z, zd_own);
    let (f, m) = t.force_and_metric(zd_own, zd_true);
    (view.n * ((f - m * view.own_curvature(vi)) / s), m / (s * s), T::of(0.5) * t.g * zd_own * zd_own, t.phi)
}

/// A 1-D GDS on a distance map pulled back with the pair's true rate (SPEC §3.1, §4): the
/// force along `n`, `(f − M J̇ẋ)/s`, the metric weight `M/s²`, and the leaf's energy
/// `½ G ż² + Φ`. Centralized pairs and static obstacles share it.
pub(crate) fn along_n<T: Real, const D: usize>(
    t: ScalarTerms<T>,
    g: &PairGeometry<T, nalgebra::Const<D>>,
) -> (T, T, T) {
    let (f, m) = t.force_and_metric(g.zd, g.zd);
    let s = g.scale;
    ((f - m * g.curvature) / s, m / (s * s), T::of(0.5) * t.g * g.zd * g.zd + t.phi)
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
