//! The collision avoidance on every pair within a cutoff on the CPU (SPEC §3.2.1): each copy's
//! neighbour lists, kept as Verlet lists, and each robot's own sum over its list.
//!
//! The lists hold every pair closer than `r_c + skin` at the last build and are rebuilt as
//! soon as some robot of the copy has moved more than half the skin since: a pair within `r_c`
//! now was then within `r_c + skin`, so the lists never miss one, and the pairs they hold
//! beyond `r_c` add exact zeros. The result is the same as a fresh search at every evaluation.
//!
//! Every robot evaluates its pairs itself, in its list's (ascending) order, with the pair's
//! geometry taken from its lower-numbered robot, so the two sides of a pair see the same bits.
//! Centralized runs keep each entry's coupling `μ n nᵀ` for the conjugate gradients.

use std::collections::BTreeSet;

use nalgebra::{SVector, SimdBool, SimdValue};
use rayon::prelude::*;

use super::evaluate::{along_n, forest_copy, gather, lane, lane_vector, LANES};
use super::{CpuBatch, RobotRmp, CHUNK};
use crate::batch::layout::{neighbour_pair, Pair, PairKind};
use crate::leaves::Anticipation;
use crate::neighbours::{NeighbourLists, NeighbourSearch};
use crate::real::{Lanes, Real, Wide};
use crate::taskmap::PairGeometry;
use crate::team::NeighbourCollision;

type V<T, const D: usize> = SVector<T, D>;

/// The skin of the Verlet lists, as a fraction of the cutoff: lists about 1.4 times longer,
/// rebuilt after a robot moves 0.1 `r_c`.
const SKIN: f64 = 0.2;

/// List entries whose acting mask is one `u64` ([`Sweep::robot`]).
const BLOCK: usize = 64;

/// One list entry's coupling in the root metric: `−μ n nᵀ` between the robot and that neighbour.
#[derive(Debug, Clone, Copy)]
pub(super) struct Contact<T: Lanes, const D: usize> {
    pub mu: T,
    pub n: V<T, D>,
}

impl<T: Real, const D: usize> Default for Contact<T, D> {
    fn default() -> Self {
        Self { mu: T::zero(), n: V::zeros() }
    }
}

/// What a copy's observations of its neighbour pairs found.
#[derive(Debug, Clone, Default)]
pub(super) struct Watch {
    /// Pairs `(i, j)`, `i < j`, that came inside the safety distance.
    pub collided: BTreeSet<(u32, u32)>,
    /// The most pairs within the cutoff one robot had.
    pub most: u32,
    /// Pairs within the cutoff, summed over robots and observations.
    pub total: u64,
}

/// The neighbour collision's state on the CPU.
pub(super) struct Neighbourhood<T: Real, const D: usize> {
    /// The leaf, as a pair leaf between robots to be filled in.
    pair: Pair,
    cutoff: T,
    search: NeighbourSearch,
    /// Half the skin, squared: the displacement that forces a rebuild.
    trigger: T,
    /// Each copy's lists, the positions they were built at (`[B][N]`), and whether built.
    pub lists: Vec<NeighbourLists>,
    /// Where the lists reach beyond the cutoff (for the anticipation): each copy's entries that
    /// were within `near2` (`ρ²`: the cutoff plus the skin, and a little) when the lists were
    /// built, the only ones that can be within the cutoff before the next build; the
    /// observation sweeps these alone. `None`: the lists themselves.
    near: Option<(Vec<NeighbourLists>, T)>,
    built_at: Vec<V<T, D>>,
    built: Vec<bool>,
    /// Centralized: each copy's couplings, one per list entry.
    pub contacts: Vec<Vec<Contact<T, D>>>,
    /// Each robot's share of the pairs' energy at the last monitored evaluation, `[B][N]`.
    pub energy: Vec<T>,
    pub watch: Vec<Watch>,
}

impl<T: Real, const D: usize> Neighbourhood<T, D> {
    /// The state for `pair` (the leaf with its safety distance) with cutoff `cutoff`, its
    /// lists holding the pairs within `reach` (at least the cutoff), for `batch` copies of
    /// `robots` robots.
    pub fn new(pair: Pair, cutoff: f64, reach: f64, batch: usize, robots: usize) -> Self {
        let skin = SKIN * reach;
        // A robot moves at most half the skin between builds, so a pair's distance changes by
        // at most the skin. A thousandth of it more covers the rounding of the trigger's test
        // and of the near lists' own at positions up to 10¹⁰ m in f64; a tenth, to 10⁵ m in f32.
        let slack = match T::PRECISION {
            crate::real::Precision::F64 => 1e-3,
            crate::real::Precision::F32 => 0.1,
        };
        let near = cutoff + skin * (1.0 + slack);
        Self {
            pair,
            cutoff: T::of(cutoff),
            near: (near < reach + skin).then(|| (vec![NeighbourLists::default(); batch], T::of(near * near))),
            search: NeighbourSearch::new(reach + skin),
            trigger: T::of(0.25 * skin * skin),
            lists: vec![NeighbourLists::default(); batch],
            built_at: vec![V::zeros(); batch * robots],
            built: vec![false; batch],
            contacts: vec![Vec::new(); batch],
            energy: vec![T::zero(); batch * robots],
            watch: vec![Watch::default(); batch],
        }
    }

    /// Rebuilds copy `b`'s lists if some robot of `x` (the copy's positions) has moved more than
    /// half the skin since they were built.
    pub fn refresh(&mut self, b: usize, x: &[V<T, D>]) {
        let n = x.len();
        let at = &mut self.built_at[b * n..(b + 1) * n];
        let trigger = self.trigger;
        let moved = self.built[b]
            && x.par_iter().zip(at.par_iter()).with_min_len(CHUNK).any(|(x, a)| (x - a).norm_squared() > trigger);
        if self.built[b] && !moved {
            return;
        }
        let near = self.near.as_mut().map(|(near, near2)| (*near2, &mut near[b]));
        self.search.search_with_near(x, &mut self.lists[b], near);
        at.copy_from_slice(x);
        self.built[b] = true;
    }

    /// Copy `b`'s entries that can be within the cutoff until the next build (in list order):
    /// the near lists, or the lists themselves.
    pub fn near_of(&self, b: usize) -> &NeighbourLists {
        self.near.as_ref().map_or(&self.lists[b], |(near, _)| &near[b])
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        let near = self.near.iter().flat_map(|(near, _)| near);
        let lists: usize =
            self.lists.iter().chain(near).map(|l| (l.offsets.capacity() + l.indices.capacity()) * 4).sum();
        let contacts: usize = self.contacts.iter().map(|c| c.capacity() * std::mem::size_of::<Contact<T, D>>()).sum();
        lists + contacts + std::mem::size_of_val(&self.built_at[..]) + std::mem::size_of_val(&self.energy[..])
    }
}

/// Robot `i`'s part of the pair `(i, j)`: its force, its coupling's weight and direction, and
/// its share of the pair's energy, from the geometry of the lower-numbered robot `a` (`r =
/// x_a − x_b`, `ṙ = v_a − v_b`), in any lanes: `lower` says where `i` is `a` (else it is `b`
/// and sees the pair mirrored), `vi` is its velocity.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn contribution<L: Lanes, const D: usize>(
    pair: &Pair,
    xa: V<L, D>,
    xb: V<L, D>,
    va: V<L, D>,
    vb: V<L, D>,
    vi: &V<L, D>,
    lower: L::SimdBool,
    forest: bool,
) -> (V<L, D>, Contact<L, D>, L) {
    let PairKind::Collision(leaf) = &pair.kind else { unreachable!("the neighbour pair is a collision leaf") };
    let terms = |z, zd| leaf.terms_in(z, zd);
    let g = PairGeometry::new(xa - xb, va - vb, L::lanes(pair.scale), L::lanes(pair.offset));
    let side = |on_a: &V<L, D>, on_b: &V<L, D>| on_a.zip_map(on_b, |a, b| a.select(lower, b));
    let view = PairGeometry { n: side(&g.n, &-&g.n), rd: side(&g.rd, &-&g.rd), ..g.clone() };
    // From the cutoff on the leaf is zero (docs/math.md §3.2.1): those lanes take exact zeros,
    // and a run of them all (entries that act through the anticipation alone) skips the work.
    let end = leaf.taper.map_or(f64::INFINITY, |t| t.end);
    let beyond_cutoff = g.z.simd_ge(L::lanes(end));
    let (mut f, contact, energy) = if beyond_cutoff.all() {
        (V::zeros(), Contact { mu: L::zero(), n: view.n }, L::zero())
    } else {
        let (f, mu, energy) = if forest {
            let (f, mu, kinetic, phi) = forest_copy(&terms, &view, g.zd, vi);
            (f, mu, kinetic + phi.select(lower, L::zero()))
        } else {
            let (along, mu, e) = along_n(terms(g.z, g.zd), &g);
            (view.n * along, mu, e.select(lower, L::zero()))
        };
        let zero_beyond = |x: L| L::zero().select(beyond_cutoff, x);
        (f.map(zero_beyond), Contact { mu: zero_beyond(mu), n: view.n }, zero_beyond(energy))
    };
    if leaf.has_gyroscopic() {
        // The workless gyroscopic pair force (docs/math.md §3.2.3), from the lower robot's side.
        let gyroscopic = leaf.gyroscopic_force(&g);
        f = side(&(f + gyroscopic), &(f - gyroscopic));
    }
    (f, contact, energy)
}

/// One copy's neighbour pairs as one robot's sum sees them.
struct Sweep<'a, T: Real, const D: usize> {
    pair: &'a Pair,
    /// The copy's collision where its pairs take their robots' radii: each pair's own leaf
    /// (`NeighbourCollision::pair`) instead of `pair`.
    sized: Option<&'a NeighbourCollision>,
    lists: &'a NeighbourLists,
    x: &'a [V<T, D>],
    v: &'a [V<T, D>],
    forest: bool,
    /// Whether runs of `LANES` neighbours take the vector path (`f64`, one leaf for all pairs).
    vector: bool,
    /// `ρ²` below which an entry may be within the cutoff (a relative 1e-6 wider), and below
    /// which it may be within the anticipation's reach ([`Sweep::acts_in`]).
    within2: T,
    reach2: T,
    /// The gyroscopic force's anticipation and the largest pair scale, where the leaf has
    /// them: the only part of the leaf that acts beyond the cutoff.
    anticipation: Option<(Anticipation, f64)>,
}

impl<T: Real, const D: usize> Sweep<'_, T, D> {
    /// Whether a list entry can act on its robot, from the robot's state and the neighbour's
    /// (in any lanes): within the cutoff, or within the gyroscopic force's anticipatory reach
    /// where its weight can be non-zero ([`Anticipation::may_act`]: closing, soon, and near
    /// enough to miss narrowly; docs/math.md §3.2.4). The others would add exact zeros; they
    /// are not evaluated at all, on either path, so both add the same terms in the same order.
    #[inline(always)]
    fn acts_in<L: Lanes>(&self, xi: V<L, D>, xj: V<L, D>, vi: V<L, D>, vj: V<L, D>) -> L::SimdBool {
        let r = xi - xj;
        let rho2 = r.norm_squared();
        let within = rho2.simd_lt(L::lanes(self.within2.to_f64()));
        let Some((anticipation, scale)) = &self.anticipation else { return within };
        let rd = vi - vj;
        let reached = rho2.simd_lt(L::lanes(self.reach2.to_f64()));
        within | (reached & anticipation.may_act(rho2, -r.dot(&rd), rd.norm_squared(), *scale))
    }

    /// Which of list entries `ks` (at most [`LANES`], in order) of robot `i` can act on it
    /// ([`Sweep::acts_in`]), bit `l` for `ks[l]`: a full run in lanes on the vector path, one
    /// at a time otherwise; the same answers either way.
    #[inline(always)]
    fn acting(&self, i: usize, ks: &[u32]) -> u32 {
        let (x, v) = (self.x, self.v);
        if self.vector && ks.len() == LANES {
            let js: [usize; LANES] = std::array::from_fn(|l| ks[l] as usize);
            let (xi, vi) = (gather(x, [i; LANES]), gather(v, [i; LANES]));
            // A lane's `true` is all ones, its sign bit set: the mask is the four sign bits.
            return self.acts_in(xi, gather(x, js), vi, gather(v, js)).0.move_mask() as u32;
        }
        let one = |j: usize| self.acts_in(x[i], x[j], v[i], v[j]) as u32;
        ks.iter().enumerate().fold(0, |mask, (l, &j)| mask | (one(j as usize) << l))
    }

    /// Robot `i`'s neighbour pairs added to its RMP in its list's order, the coupling of each
    /// entry that can act handed to `keep` (the others' is zero); returns the robot's share of
    /// their energy. Runs of `LANES` entries that can act are evaluated at once in lanes
    /// ([`Wide`]), with the very bits of the scalar path, and added one at a time.
    fn robot(&self, i: usize, rmp: &mut RobotRmp<T, D>, mut keep: impl FnMut(usize, Contact<T, D>)) -> T {
        let list = self.lists.of(i);
        let mut energy = T::zero();
        let mut add = |(f, contact, share): (V<T, D>, Contact<T, D>, T)| {
            rmp.f += f;
            rmp.m += contact.n * contact.n.transpose() * contact.mu;
            energy += share;
            contact
        };
        let (x, v) = (self.x, self.v);
        let one = |k: usize| {
            let j = list[k] as usize;
            let own = self.sized.and_then(|nc| neighbour_pair(Some(nc), i as u32, j as u32));
            let (a, b) = (i.min(j), i.max(j));
            let pair = own.as_ref().unwrap_or(self.pair);
            contribution(pair, x[a], x[b], v[a], v[b], &v[i], i == a, self.forest)
        };
        let mut run = [0usize; LANES];
        let mut filled = 0;
        for block in (0..list.len()).step_by(BLOCK) {
            // The block's mask first, run by run (a loop of a fixed count), then only the
            // entries that can act, in order: the lowest bit of the mask first. One loop over
            // the set bits of up to 64 entries leaves the branch predictor one exit to miss
            // where a loop per run left it one per run.
            let end = (block + BLOCK).min(list.len());
            let mut acting = (block..end).step_by(LANES).fold(0u64, |mask, start| {
                let run = self.acting(i, &list[start..(start + LANES).min(end)]) as u64;
                mask | run << (start - block)
            });
            while acting != 0 {
                let k = block + acting.trailing_zeros() as usize;
                acting &= acting - 1;
                if !self.vector {
                    keep(k, add(one(k)));
                    continue;
                }
                run[filled] = k;
                filled += 1;
                if filled == LANES {
                    self.run_in_lanes(i, list, &run, LANES, &mut |k, term| keep(k, add(term)));
                    filled = 0;
                }
            }
        }
        if filled > 0 {
            // The last few entries in one run too, its empty lanes repeating the first entry
            // (their terms are dropped): each lane holds the scalar path's bits either way.
            let mut last = [run[0]; LANES];
            last[..filled].copy_from_slice(&run[..filled]);
            self.run_in_lanes(i, list, &last, filled, &mut |k, term| keep(k, add(term)));
        }
        energy
    }

    /// Robot `i`'s terms of list entries `run` ([`LANES`] of them, in order), evaluated at once
    /// in lanes ([`Wide`]); the first `count` are handed to `take` one at a time, in order.
    #[inline(always)]
    fn run_in_lanes(
        &self,
        i: usize,
        list: &[u32],
        run: &[usize; LANES],
        count: usize,
        take: &mut impl FnMut(usize, (V<T, D>, Contact<T, D>, T)),
    ) {
        let (x, v) = (self.x, self.v);
        let js: [usize; LANES] = std::array::from_fn(|l| list[run[l]] as usize);
        let (a, b) = (js.map(|j| i.min(j)), js.map(|j| i.max(j)));
        let vi = gather(v, [i; LANES]);
        let lower = <Wide as SimdValue>::SimdBool::from(a.map(|a| a == i));
        let (xa, xb, va, vb) = (gather(x, a), gather(x, b), gather(v, a), gather(v, b));
        let (f, contact, share) = contribution(self.pair, xa, xb, va, vb, &vi, lower, self.forest);
        for (l, &k) in run.iter().enumerate().take(count) {
            let contact_l = Contact { mu: lane(contact.mu, l), n: lane_vector(&contact.n, l) };
            take(k, (lane_vector(&f, l), contact_l, lane(share, l)));
        }
    }
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// Adds every robot's neighbour pairs to its RMP (after the reduction of its listed
    /// leaves), keeping the couplings for a centralized solve and, at a monitored step's
    /// start, the pairs' energies.
    pub(super) fn reduce_neighbours(&mut self) {
        let (monitored, vector) = (self.recording(), self.vector_path());
        let Some(nb) = self.neighbourhood.as_mut() else { return };
        let n = self.layout.robots;
        let forest = self.run.framework == crate::Framework::Decentralized;
        for b in 0..self.layout.batch {
            let (x, v) = (&self.x[b * n..(b + 1) * n], &self.v[b * n..(b + 1) * n]);
            nb.refresh(b, x);
            let lists = &nb.lists[b];
            let pair = self.layout.neighbour_pair_of(b, 0, 0).expect("the layout has a neighbour collision");
            let nc = self.layout.neighbours_of(b).expect("the layout has a neighbour collision");
            let sized = Some(nc).filter(|nc| nc.sizes.is_some());
            let vector = vector && sized.is_none();
            let within = nc.cutoff() * (1.0 + 1e-6);
            let (within2, reach2) = (T::of(within * within), T::of(nc.reach() * nc.reach()));
            let anticipation = nc.leaf.anticipating().map(|a| (a, nc.safety_distance));
            let sweep = Sweep { pair: &pair, sized, lists, x, v, forest, vector, within2, reach2, anticipation };
            let rmps = &mut self.rmps[b * n..(b + 1) * n];
            let energy = &mut nb.energy[b * n..(b + 1) * n];
            if forest {
                let len = lists.indices.len();
                lists.par_rows_mut(&mut vec![(); len], rmps, energy, |i, _, rmp, e| {
                    let total = sweep.robot(i, rmp, |_, _| ());
                    if monitored {
                        *e = total;
                    }
                });
            } else {
                let contacts = &mut nb.contacts[b];
                contacts.resize(lists.indices.len(), Contact::default());
                lists.par_rows_mut(contacts, rmps, energy, |i, row, rmp, e| {
                    row.fill(Contact::default());
                    let total = sweep.robot(i, rmp, |k, c| row[k] = c);
                    if monitored {
                        *e = total;
                    }
                });
            }
        }
    }

    /// One observation of every copy's neighbour pairs within the cutoff (those a leaf acts
    /// on): the closest approach, the pairs inside their safety distance, and their number per
    /// robot. Returns each copy's closest approach (infinite where no pair is within it) and
    /// whether a pair is inside its safety distance.
    pub(super) fn observe_neighbours(&mut self) -> Vec<(T, bool)> {
        let Some(nb) = self.neighbourhood.as_mut() else { return Vec::new() };
        let n = self.layout.robots;
        let (safety, cutoff) = (T::of(nb.pair.scale), nb.cutoff);
        // Each pair's own r_i + r_j where the pairs take their robots' radii.
        let sizes = self.layout.neighbours.as_ref().and_then(|nc| nc.sizes.as_ref());
        let safety_of = |i: usize, j: usize| sizes.map_or(safety, |s| T::of(s.radii[i]) + T::of(s.radii[j]));
        (0..self.layout.batch)
            .map(|b| {
                let x = &self.x[b * n..(b + 1) * n];
                nb.refresh(b, x);
                let lists = nb.near_of(b);
                // Chunk by chunk of robots: the closest approach, the pairs inside their safety
                // distance, the most and the total pairs within the cutoff per robot (a minimum,
                // a set, a maximum and a sum of integers: the same whatever the chunks).
                let (low, collided, most, total) = (0..n.div_ceil(CHUNK))
                    .into_par_iter()
                    .map(|c| {
                        let (mut low, mut hits, mut most, mut total) = (T::of(f64::INFINITY), Vec::new(), 0u32, 0u64);
                        for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                            let mut within = 0u32;
                            for &j in lists.of(i) {
                                // No branch on an entry's distance, which no predictor
                                // guesses: every entry takes its square root, `ρ` as `norm`
                                // rounds it.
                                let rho = (x[i] - x[j as usize]).norm_squared().sqrt();
                                let inside = rho < cutoff;
                                within += inside as u32;
                                let counted = inside & ((j as usize) > i);
                                low = if counted { low.min(rho) } else { low };
                                if counted && rho < safety_of(i, j as usize) {
                                    hits.push((i as u32, j));
                                }
                            }
                            most = most.max(within);
                            total += within as u64;
                        }
                        (low, hits, most, total)
                    })
                    .reduce(
                        || (T::of(f64::INFINITY), Vec::new(), 0, 0),
                        |mut a, c| {
                            a.1.extend(c.1);
                            (a.0.min(c.0), a.1, a.2.max(c.2), a.3 + c.3)
                        },
                    );
                let watch = &mut nb.watch[b];
                let inside = !collided.is_empty();
                watch.collided.extend(collided);
                watch.most = watch.most.max(most);
                watch.total += total;
                (low, inside)
            })
            .collect()
    }
}
