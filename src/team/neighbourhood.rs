//! Collision avoidance between every pair of robots within a cutoff (SPEC §3.2.1): the pairs
//! are not listed but found by a neighbour search at each state, which gives exactly the policy
//! of all pairs, since a tapered leaf is zero beyond its cutoff.

use std::borrow::Cow;
use std::sync::Arc;

use nalgebra::{DVector, SVector};

use super::{Subtask, Team};
use crate::error::{Error, Result};
use crate::leaves::{Collision, Taper};
use crate::neighbours::{NeighbourLists, NeighbourSearch};

/// Collision avoidance on every pair closer than the leaf's cutoff (a `[[collision]]` table
/// with `pairs = "all"` and a `cutoff`).
#[derive(Debug, Clone, PartialEq)]
pub struct NeighbourCollision {
    /// `d_S`; with [`Sizes`], the largest pair's, `2 max r_i`.
    pub safety_distance: f64,
    /// The GDS, with its taper (for `safety_distance`).
    pub leaf: Collision,
    /// Each pair's safety distance from its robots' radii, `r_i + r_j`, where given.
    pub sizes: Option<Sizes>,
}

/// Robots of different sizes under a neighbour collision: pair `(i, j)` has the map scale
/// `r_i + r_j` and its own taper, of the same cutoff and width in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Sizes {
    /// `r_i`, metres.
    pub radii: Arc<[f64]>,
    /// The taper's width `h`, metres.
    pub taper: f64,
}

impl NeighbourCollision {
    /// The pairs of `leaf`, which must have a cutoff.
    pub fn new(safety_distance: f64, leaf: Collision) -> Result<Self> {
        if leaf.taper.is_none() {
            return Err(Error::Invalid {
                what: "collision on all pairs within a cutoff".into(),
                message: "the leaf has no cutoff (give it a Taper)".into(),
            });
        }
        Ok(Self { safety_distance, leaf, sizes: None })
    }

    /// Collision avoidance on every pair within `leaf`'s cutoff, each pair kept `r_i + r_j`
    /// apart, its taper `taper` metres wide (`radii` all positive, the cutoff beyond
    /// `2 max r_i + taper`: the scenario's checks).
    pub fn with_radii(radii: Arc<[f64]>, taper: f64, leaf: Collision) -> Result<Self> {
        let largest = Self::largest_pair(&radii);
        let cutoff = leaf.taper.map(|t| t.cutoff);
        let leaf = Collision { taper: cutoff.map(|c| Taper::new(c, taper, largest)), ..leaf };
        Ok(Self { sizes: Some(Sizes { radii, taper }), ..Self::new(largest, leaf)? })
    }

    /// The safety distance of the largest pair robots of `radii` can make, `2 max r_i` (the
    /// one [`NeighbourCollision::with_radii`] keeps, which the scenario's cutoff checks).
    pub fn largest_pair(radii: &[f64]) -> f64 {
        2.0 * radii.iter().copied().fold(0.0, f64::max)
    }

    /// The smallest safety distance of a pair: `d_S`, or the two smallest radii summed (twice
    /// the radius of a lone robot).
    pub fn smallest_safety_distance(&self) -> f64 {
        let Some(sizes) = &self.sizes else { return self.safety_distance };
        let mut radii = sizes.radii.to_vec();
        radii.sort_by(f64::total_cmp);
        match radii[..] {
            [r] => 2.0 * r,
            [a, b, ..] => a + b,
            [] => 0.0,
        }
    }

    /// Pair `(i, j)`'s safety distance and leaf.
    pub fn pair(&self, i: usize, j: usize) -> (f64, Collision) {
        match &self.sizes {
            None => (self.safety_distance, self.leaf),
            Some(sizes) => {
                let d = sizes.radii[i] + sizes.radii[j];
                let taper = self.leaf.taper.map(|t| Taper::new(t.cutoff, sizes.taper, d));
                (d, Collision { taper, ..self.leaf })
            }
        }
    }

    /// The cutoff `r_c` in metres.
    pub fn cutoff(&self) -> f64 {
        self.leaf.taper.map_or(f64::INFINITY, |t| t.cutoff)
    }

    /// How far a pair is looked at, metres: the cutoff, or the gyroscopic force's
    /// anticipatory reach where that is farther (`docs/math.md` §3.2.4). Every backend's
    /// neighbour search takes this radius; the pairs it finds beyond the cutoff add the
    /// collision leaf's exact zeros.
    pub fn reach(&self) -> f64 {
        self.leaf.reach()
    }

    /// Every robot's neighbours within the reach at positions `q` (a flat team vector in
    /// `R^dim`).
    pub fn lists(&self, q: &DVector<f64>, dim: usize) -> NeighbourLists {
        fn on<const D: usize>(q: &DVector<f64>, cutoff: f64) -> NeighbourLists {
            let x: Vec<SVector<f64, D>> = q.as_slice().chunks_exact(D).map(SVector::from_column_slice).collect();
            let mut lists = NeighbourLists::default();
            NeighbourSearch::new(cutoff).search(&x, &mut lists);
            lists
        }
        if dim == 2 {
            on::<2>(q, self.reach())
        } else {
            on::<3>(q, self.reach())
        }
    }
}

impl NeighbourCollision {
    /// Each robot's pairs in `lists` closer than the cutoff at positions `q` (those a leaf
    /// acts on).
    pub fn counts_within(&self, lists: &NeighbourLists, q: &DVector<f64>, dim: usize) -> Vec<usize> {
        let x = |r: usize| q.rows(r * dim, dim);
        let within = |i: usize| lists.of(i).iter().filter(|&&j| (x(i) - x(j as usize)).norm() < self.cutoff()).count();
        (0..lists.robots()).map(within).collect()
    }
}

impl Team {
    /// Adds collision avoidance on every pair within a cutoff (at most one per team).
    pub fn set_neighbour_collision(&mut self, collision: NeighbourCollision) -> Result<()> {
        if self.neighbour_collision.is_some() {
            return Err(Error::Invalid {
                what: "team".into(),
                message: "it already has collision avoidance on all pairs within a cutoff".into(),
            });
        }
        self.neighbour_collision = Some(collision);
        Ok(())
    }

    /// The collision avoidance on all pairs within a cutoff, if any.
    pub fn neighbour_collision(&self) -> Option<&NeighbourCollision> {
        self.neighbour_collision.as_ref()
    }

    /// The subtasks acting at positions `q`: the listed ones, then a collision subtask for
    /// each pair `i < j` the neighbour search finds, in order.
    pub fn subtasks_at(&self, q: &DVector<f64>) -> Cow<'_, [Subtask]> {
        match &self.neighbour_collision {
            None => Cow::Borrowed(&self.subtasks),
            Some(nc) => {
                let mut all = self.subtasks.clone();
                let lists = nc.lists(q, self.dim);
                all.extend(lists.pairs().map(|pair| {
                    let (safety_distance, leaf) = nc.pair(pair[0], pair[1]);
                    Subtask::Collision { pair, safety_distance, leaf }
                }));
                Cow::Owned(all)
            }
        }
    }

    /// The subtasks with the neighbour collision expanded over every pair (for the general
    /// RMP-tree, which is built once, and tiny teams).
    pub fn subtasks_all_pairs(&self) -> Cow<'_, [Subtask]> {
        match &self.neighbour_collision {
            None => Cow::Borrowed(&self.subtasks),
            Some(nc) => {
                let mut all = self.subtasks.clone();
                let n = self.robots;
                all.extend((0..n).flat_map(|i| (i + 1..n).map(move |j| [i, j])).map(|pair| {
                    let (safety_distance, leaf) = nc.pair(pair[0], pair[1]);
                    Subtask::Collision { pair, safety_distance, leaf }
                }));
                Cow::Owned(all)
            }
        }
    }
}
