//! Collision avoidance between every pair of robots within a cutoff (SPEC §3.2.1): the pairs
//! are not listed but found by a neighbour search at each state, which gives exactly the policy
//! of all pairs, since a tapered leaf is zero beyond its cutoff.

use std::borrow::Cow;

use nalgebra::{DVector, SVector};

use super::{Subtask, Team};
use crate::error::{Error, Result};
use crate::leaves::Collision;
use crate::neighbours::{NeighbourLists, NeighbourSearch};

/// Collision avoidance on every pair closer than the leaf's cutoff (a `[[collision]]` table
/// with `pairs = "all"` and a `cutoff`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeighbourCollision {
    /// `d_S`.
    pub safety_distance: f64,
    /// The GDS, with its taper.
    pub leaf: Collision,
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
        Ok(Self { safety_distance, leaf })
    }

    /// The cutoff `r_c` in metres.
    pub fn cutoff(&self) -> f64 {
        self.leaf.taper.map_or(f64::INFINITY, |t| t.cutoff)
    }

    /// Every robot's neighbours within the cutoff at positions `q` (a flat team vector in
    /// `R^dim`).
    pub fn lists(&self, q: &DVector<f64>, dim: usize) -> NeighbourLists {
        fn on<const D: usize>(q: &DVector<f64>, cutoff: f64) -> NeighbourLists {
            let x: Vec<SVector<f64, D>> = q.as_slice().chunks_exact(D).map(SVector::from_column_slice).collect();
            let mut lists = NeighbourLists::default();
            NeighbourSearch::new(cutoff).search(&x, &mut lists);
            lists
        }
        if dim == 2 {
            on::<2>(q, self.cutoff())
        } else {
            on::<3>(q, self.cutoff())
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
                all.extend(lists.pairs().map(|pair| Subtask::Collision {
                    pair,
                    safety_distance: nc.safety_distance,
                    leaf: nc.leaf,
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
                all.extend((0..n).flat_map(|i| (i + 1..n).map(move |j| [i, j])).map(|pair| Subtask::Collision {
                    pair,
                    safety_distance: nc.safety_distance,
                    leaf: nc.leaf,
                }));
                Cow::Owned(all)
            }
        }
    }
}
