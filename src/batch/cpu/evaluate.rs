//! Stage 1 on the CPU (twin of `shaders/evaluate.wgsl`): every pair leaf of every copy,
//! evaluated with the reference's own leaf formulas and pulled back into its slot; at a step's
//! start, with the monitor on, also the leaf's energy (its share of the Lyapunov function,
//! SPEC §6). Unary leaves are evaluated in the reduction (`unary.rs`).

use nalgebra::{SVector, SimdValue};

use rayon::prelude::*;

use super::{CpuBatch, Slot, CHUNK};
use crate::batch::layout::{BatchLayout, Pair, PairKind};
use crate::leaves::{Collision, ScalarTerms};
use crate::real::{Lanes, Real, Wide};
use crate::taskmap::PairGeometry;
use crate::team::Framework;

type V<T, const D: usize> = SVector<T, D>;

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Fills every pair slot at the current state. Each copy's slots are evaluated in chunks of
    /// [`CHUNK`]; with the energies asked for, each chunk's sum is kept in its place, so that the
    /// monitor adds a copy's chunks in a fixed order.
    pub(super) fn evaluate(&mut self) {
        self.sense();
        let energy = self.recording();
        let forest = self.run.framework == Framework::Decentralized;
        let vector = self.vector_path();
        let (x, v) = (seen(&self.layout, &self.x, &self.sensed), &self.v);
        let (n, p_count) = (self.layout.robots, self.layout.pairs.len());
        let tables = &self.pair_tables;
        let copies = self.slots.par_chunks_mut(p_count.max(1)).zip(self.pair_energy.par_chunks_mut(chunks(p_count)));
        // Small copies go to a task together (a Monte Carlo part runs on one thread).
        let together = (CHUNK / p_count.max(1)).max(1);
        copies.enumerate().with_min_len(together).for_each(|(b, (slots, energies))| {
            let table = super::pair_table::of(tables, b);
            let ends = |p: usize| table.get(p).0.map(|r| b * n + r);
            evaluate_chunks(slots, energies, energy, |start, chunk| {
                // In the chunk's order: runs of `LANES` pairs with one 1-D leaf on the vector
                // path, every other pair alone; the energies added one pair at a time.
                let mut total = T::zero();
                let mut o = 0;
                while o < chunk.len() {
                    let (p, leaf) = (start + o, table.get(start + o).1);
                    let run = vector && o + LANES <= chunk.len() && table.shares_leaf(p, LANES);
                    if run && !matches!(leaf.kind, PairKind::DistanceB(_)) {
                        let group = std::array::from_fn(|k| ends(p + k));
                        let (four, e) = lane_slots(leaf, group, x, v, forest, energy);
                        for k in 0..LANES {
                            chunk[o + k] = four[k];
                            total += e[k];
                        }
                        o += LANES;
                    } else {
                        let [i, j] = ends(p);
                        let (slot, e) = pair_slot(leaf, [x[i], x[j]], [v[i], v[j]], forest, energy);
                        chunk[o] = slot;
                        total += e;
                        o += 1;
                    }
                }
                total
            })
        });
    }
}

/// The positions the leaves see: with sensing noise (`BatchLayout::sensing`), this
/// evaluation's noisy ones (`sensed`), else the true ones.
pub(super) fn seen<'a, T: Real, const D: usize>(
    layout: &BatchLayout,
    x: &'a [V<T, D>],
    sensed: &'a [V<T, D>],
) -> &'a [V<T, D>] {
    if layout.sensing.is_some() {
        sensed
    } else {
        x
    }
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// The positions of this evaluation with its step's sensing noise, where the layout has it
    /// (the noise drawn at the step's first evaluation, and kept for its others).
    fn sense(&mut self) {
        let Some(sensing) = self.layout.sensing else { return };
        let (n, step, sigma) = (self.layout.robots, self.clock.step, T::of(sensing.sigma));
        if self.noise.1 != Some(step) {
            self.noise.0.resize(self.x.len(), V::zeros());
            let robots = self.noise.0.par_iter_mut().enumerate().with_min_len(CHUNK);
            robots.for_each(|(k, noise)| {
                let z = sensing.noise(k / n, k % n, step, D);
                *noise = V::from_fn(|c, _| sigma * T::of(z[c]));
            });
            self.noise.1 = Some(step);
        }
        self.sensed.resize(self.x.len(), V::zeros());
        let robots = self.sensed.par_iter_mut().zip(self.x.par_iter().zip(self.noise.0.par_iter()));
        robots.with_min_len(CHUNK).for_each(|(seen, (x, noise))| *seen = x + noise);
    }
}

/// How many chunks of [`CHUNK`] hold `len` items (at least one).
pub(super) fn chunks(len: usize) -> usize {
    len.div_ceil(CHUNK).max(1)
}

/// Fills one copy's `slots` in parallel chunks with `fill(start, chunk)`, which returns the
/// chunk's energy, kept in `energies` when `energy`.
fn evaluate_chunks<T: Real, const D: usize>(
    slots: &mut [Slot<T, D>],
    energies: &mut [T],
    energy: bool,
    fill: impl Fn(usize, &mut [Slot<T, D>]) -> T + Sync,
) {
    slots.par_chunks_mut(CHUNK).zip(energies.par_iter_mut()).enumerate().for_each(|(c, (chunk, sum))| {
        let total = fill(c * CHUNK, chunk);
        if energy {
            *sum = total;
        }
    });
}

/// The pairs the vector path evaluates at once: [`Wide`]'s lanes.
pub(super) const LANES: usize = 4;

/// The slots of `LANES` pairs that share one 1-D leaf (robots `ends`, indices into `x` and `v`)
/// and their energies, evaluated lane by lane in [`Wide`] with the very formulas of
/// [`pair_slot`] (`T` is `f64`, so the round trip through the lanes is exact): the same bits.
fn lane_slots<T: Real, const D: usize>(
    leaf: &Pair,
    ends: [[usize; 2]; LANES],
    x: &[V<T, D>],
    v: &[V<T, D>],
    forest: bool,
    energy: bool,
) -> ([Slot<T, D>; LANES], [T; LANES]) {
    let (first, second) = (ends.map(|pair| pair[0]), ends.map(|pair| pair[1]));
    let (xs, vs) = ([gather(x, first), gather(x, second)], [gather(v, first), gather(v, second)]);
    let (slot, e) = one_dimensional_leaf(leaf, xs, vs, forest, energy).expect("a 1-D pair leaf");
    let slots = std::array::from_fn(|k| Slot {
        f: slot.f.map(|f| lane_vector(&f, k)),
        mu: slot.mu.map(|m| lane(m, k)),
        lambda: lane(slot.lambda, k),
        n: lane_vector(&slot.n, k),
    });
    (slots, std::array::from_fn(|k| lane(e, k)))
}

/// The vectors `s[at[l]]` as one vector of lanes (exact: `T` is `f64` wherever lanes are used).
#[inline(always)]
pub(super) fn gather<T: Real, const D: usize>(s: &[V<T, D>], at: [usize; LANES]) -> V<Wide, D> {
    V::from_fn(|c, _| Wide::from(std::array::from_fn(|l| s[at[l]][c].to_f64())))
}

/// Lane `l` of `w` in `T`.
#[inline(always)]
pub(super) fn lane<T: Real>(w: Wide, l: usize) -> T {
    T::of(w.extract(l))
}

/// Lane `l` of a vector of lanes.
#[inline(always)]
pub(super) fn lane_vector<T: Real, const D: usize>(w: &V<Wide, D>, l: usize) -> V<T, D> {
    w.map(|c| lane(c, l))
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
    match &leaf.kind {
        PairKind::DistanceB(rmpb) => {
            // The product-space leaf: M = c I on both robots, no coupling, the same in both
            // frameworks (each copy sees its own velocity through the selection).
            let g = PairGeometry::new(x[0] - x[1], V::<T, D>::zeros(), T::one(), T::zero());
            let grad = rmpb.gradient_on_first(&g);
            let (c, eta) = (T::of(rmpb.c), T::of(rmpb.eta));
            let kinetic = half * c * (v[0].norm_squared() + v[1].norm_squared());
            let slot = Slot { f: [-grad - v[0] * eta, grad - v[1] * eta], mu: [T::zero(); 2], lambda: c, n: g.n };
            (slot, if energy { kinetic + rmpb.potential_in(g.rho) } else { T::zero() })
        }
        _ => one_dimensional_leaf(leaf, x, v, forest, energy).expect("a 1-D pair leaf"),
    }
}

/// The slot and energy of a pair leaf that is a 1-D GDS on its distance map (a collision or a
/// distance RMPa), in any lanes; `None` for a distance RMPb.
#[inline(always)]
fn one_dimensional_leaf<L: Lanes, const D: usize>(
    leaf: &Pair,
    x: [V<L, D>; 2],
    v: [V<L, D>; 2],
    forest: bool,
    energy: bool,
) -> Option<(Slot<L, D>, L)> {
    match &leaf.kind {
        PairKind::Collision(c) => {
            let gyroscopic = c.has_gyroscopic().then_some(c);
            Some(one_dimensional(leaf, &|z, zd| c.terms_in(z, zd), gyroscopic, x, v, forest, energy))
        }
        PairKind::DistanceA(a) => Some(one_dimensional(leaf, &|z, _| a.terms_in(z), None, x, v, forest, energy)),
        PairKind::DistanceB(_) => None,
    }
}

/// The slot of a pair leaf that is a 1-D GDS on its distance map, with its `terms` at `(z, ż)`
/// (generic, so that each kind's formulas are inlined), and the `gyroscopic` pair force of a
/// collision leaf that has one (docs/math.md §3.2.3), in both frameworks.
#[inline(always)]
fn one_dimensional<T: Lanes, const D: usize>(
    leaf: &Pair,
    terms: &impl Fn(T, T) -> ScalarTerms<T>,
    gyroscopic: Option<&Collision>,
    x: [V<T, D>; 2],
    v: [V<T, D>; 2],
    forest: bool,
    energy: bool,
) -> (Slot<T, D>, T) {
    let s = T::lanes(leaf.scale);
    let g = PairGeometry::new(x[0] - x[1], v[0] - v[1], s, T::lanes(leaf.offset));
    let (f, mu, e) = if forest {
        let mirrored = g.mirrored();
        let ((fi, mi, ki, phi), (fj, mj, kj, _)) =
            (forest_copy(terms, &g, g.zd, &v[0]), forest_copy(terms, &mirrored, g.zd, &v[1]));
        ([fi, fj], [mi, mj], ki + kj + phi)
    } else {
        let (a, mu, e) = along_n(terms(g.z, g.zd), &g);
        ([g.n * a, g.n * -a], [mu, mu], e)
    };
    let f = match gyroscopic {
        Some(c) => {
            let push = c.gyroscopic_force(&g);
            [f[0] + push, f[1] - push]
        }
        None => f,
    };
    (Slot { f, mu, lambda: T::zero(), n: g.n }, if energy { e } else { T::zero() })
}

/// One robot's copy of a 1-D pair leaf in the RMP-forest (SPEC §5), seen from its side of the
/// pair (`view`, with the pair's true rate `zd_true`): its force `n (f − M J̇^i v_i)/s`, its
/// metric weight `M/s²` along `n`, its kinetic share `½ G ż^i²`, and `Φ`.
#[inline(always)]
pub(crate) fn forest_copy<T: Lanes, const D: usize, F: Fn(T, T) -> ScalarTerms<T> + ?Sized>(
    terms: &F,
    view: &PairGeometry<T, nalgebra::Const<D>>,
    zd_true: T,
    vi: &V<T, D>,
) -> (V<T, D>, T, T, T) {
    let inv = view.inv_scale;
    let zd_own = view.own_rate(vi);
    let t = terms(view.z, zd_own);
    let (f, m) = t.force_and_metric(zd_own, zd_true);
    (view.n * ((f - m * view.own_curvature(vi)) * inv), m * (inv * inv), T::lanes(0.5) * t.g * zd_own * zd_own, t.phi)
}

/// A 1-D GDS on a distance map pulled back with the pair's true rate (SPEC §3.1, §4): the
/// force along `n`, `(f − M J̇ẋ)/s`, the metric weight `M/s²`, and the leaf's energy
/// `½ G ż² + Φ`. Centralized pairs and static obstacles share it.
pub(crate) fn along_n<T: Lanes, const D: usize>(
    t: ScalarTerms<T>,
    g: &PairGeometry<T, nalgebra::Const<D>>,
) -> (T, T, T) {
    let (f, m) = t.force_and_metric(g.zd, g.zd);
    let inv = g.inv_scale;
    ((f - m * g.curvature) * inv, m * (inv * inv), T::lanes(0.5) * t.g * g.zd * g.zd + t.phi)
}
