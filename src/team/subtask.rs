//! One subtask of a team: a leaf of SPEC §3 with the robots it concerns and its task map.

use std::sync::Arc;

use nalgebra::DVector;

use crate::goal::Goal;
use crate::leaves::{Collision, Damper, DistanceA, DistanceB, GoalA, GoalB, Leaf, ScalarGds};
use crate::taskmap::{GoalOffset, Identity, PairDistance, PairGeometry, PointDistance, TaskMap};

/// A leaf RMP attached to one robot or to a pair of robots.
#[derive(Debug, Clone)]
pub enum Subtask {
    /// Pairwise collision avoidance on `z = ρ/d_S − 1` (SPEC §3.2).
    Collision {
        /// The two robots.
        pair: [usize; 2],
        /// `d_S`.
        safety_distance: f64,
        /// The GDS.
        leaf: Collision,
    },
    /// A static obstacle of radius `R` at `center`, on `z = |x − c|/R − 1` (SPEC §3.2).
    Obstacle {
        /// The robot.
        robot: usize,
        /// The obstacle's centre.
        center: DVector<f64>,
        /// The obstacle's radius.
        radius: f64,
        /// The GDS.
        leaf: Collision,
    },
    /// Distance preservation RMPa on `z = ρ − d_ij` (SPEC §3.3).
    DistanceA {
        /// The two robots.
        pair: [usize; 2],
        /// `d_ij`.
        length: f64,
        /// The GDS.
        leaf: DistanceA,
    },
    /// Distance preservation RMPb on `(x_i, x_j)` (SPEC §3.4).
    DistanceB {
        /// The two robots.
        pair: [usize; 2],
        /// The GDS (holds `d_ij`).
        leaf: DistanceB,
    },
    /// Goal attractor RMPa on `z = x − g(t)` (SPEC §3.5).
    GoalA {
        /// The robot.
        robot: usize,
        /// The goal.
        goal: Goal,
        /// The GDS.
        leaf: GoalA,
    },
    /// Goal attractor RMPb on `z = x − g(t)` (SPEC §3.6).
    GoalB {
        /// The robot.
        robot: usize,
        /// The goal.
        goal: Goal,
        /// The GDS.
        leaf: GoalB,
    },
    /// A damper on one robot (SPEC §3.7).
    Damper {
        /// The robot.
        robot: usize,
        /// The GDS.
        leaf: Damper,
    },
}

/// A subtask whose leaf is a 1-D GDS on a distance map (SPEC §3.1), which the forest treats
/// by the formulas of SPEC §5.
pub(crate) struct ScalarDistance<'a> {
    /// The robots; one for an obstacle.
    pub robots: &'a [usize],
    /// The obstacle's centre, when the second end is static.
    pub anchor: Option<&'a DVector<f64>>,
    /// The scale `s` and offset `o` of the map.
    pub scale: f64,
    /// The offset `o`.
    pub offset: f64,
    /// The GDS.
    pub gds: &'a dyn ScalarGds,
}

impl Subtask {
    /// The robots this subtask concerns, in the order its map stacks them.
    pub fn robots(&self) -> &[usize] {
        match self {
            Subtask::Collision { pair, .. } | Subtask::DistanceA { pair, .. } | Subtask::DistanceB { pair, .. } => pair,
            Subtask::Obstacle { robot, .. }
            | Subtask::GoalA { robot, .. }
            | Subtask::GoalB { robot, .. }
            | Subtask::Damper { robot, .. } => std::slice::from_ref(robot),
        }
    }

    /// The leaf RMP.
    pub fn leaf(&self) -> &dyn Leaf {
        match self {
            Subtask::Collision { leaf, .. } | Subtask::Obstacle { leaf, .. } => leaf,
            Subtask::DistanceA { leaf, .. } => leaf,
            Subtask::DistanceB { leaf, .. } => leaf,
            Subtask::GoalA { leaf, .. } => leaf,
            Subtask::GoalB { leaf, .. } => leaf,
            Subtask::Damper { leaf, .. } => leaf,
        }
    }

    /// The leaf as a shared pointer, for building an RMP-tree.
    pub fn leaf_arc(&self) -> Arc<dyn Leaf> {
        match self {
            Subtask::Collision { leaf, .. } | Subtask::Obstacle { leaf, .. } => Arc::new(*leaf),
            Subtask::DistanceA { leaf, .. } => Arc::new(*leaf),
            Subtask::DistanceB { leaf, .. } => Arc::new(*leaf),
            Subtask::GoalA { leaf, .. } => Arc::new(*leaf),
            Subtask::GoalB { leaf, .. } => Arc::new(*leaf),
            Subtask::Damper { leaf, .. } => Arc::new(*leaf),
        }
    }

    /// The task map from the stacked positions of [`Subtask::robots`] (each in `R^dim`) to the
    /// leaf's space.
    pub fn task_map(&self, dim: usize) -> Arc<dyn TaskMap> {
        match self {
            Subtask::Collision { safety_distance, .. } => {
                Arc::new(PairDistance { dim, scale: *safety_distance, offset: 1.0 })
            }
            Subtask::DistanceA { length, .. } => Arc::new(PairDistance { dim, scale: 1.0, offset: *length }),
            Subtask::Obstacle { center, radius, .. } => {
                Arc::new(PointDistance { center: center.clone(), radius: *radius })
            }
            Subtask::DistanceB { leaf, .. } => Arc::new(Identity(2 * leaf.dim)),
            Subtask::GoalA { goal, .. } | Subtask::GoalB { goal, .. } => Arc::new(GoalOffset(goal.clone())),
            Subtask::Damper { leaf, .. } => Arc::new(Identity(leaf.dim)),
        }
    }

    /// The goal, for goal attractors.
    pub fn goal(&self) -> Option<&Goal> {
        match self {
            Subtask::GoalA { goal, .. } | Subtask::GoalB { goal, .. } => Some(goal),
            _ => None,
        }
    }

    pub(crate) fn goal_mut(&mut self) -> Option<&mut Goal> {
        match self {
            Subtask::GoalA { goal, .. } | Subtask::GoalB { goal, .. } => Some(goal),
            _ => None,
        }
    }

    /// The edge `(i, j, d_ij)` of a distance-preservation subtask.
    pub fn edge(&self) -> Option<(usize, usize, f64)> {
        match self {
            Subtask::DistanceA { pair, length, .. } => Some((pair[0], pair[1], *length)),
            Subtask::DistanceB { pair, leaf } => Some((pair[0], pair[1], leaf.length)),
            _ => None,
        }
    }

    pub(crate) fn scalar_distance(&self) -> Option<ScalarDistance<'_>> {
        let robots = self.robots();
        match self {
            Subtask::Collision { safety_distance, leaf, .. } => {
                Some(ScalarDistance { robots, anchor: None, scale: *safety_distance, offset: 1.0, gds: leaf })
            }
            Subtask::DistanceA { length, leaf, .. } => {
                Some(ScalarDistance { robots, anchor: None, scale: 1.0, offset: *length, gds: leaf })
            }
            Subtask::Obstacle { center, radius, leaf, .. } => {
                Some(ScalarDistance { robots, anchor: Some(center), scale: *radius, offset: 1.0, gds: leaf })
            }
            _ => None,
        }
    }

    /// The gyroscopic pair force of a collision subtask at positions `q` and velocities `qd`
    /// (flat team vectors in `R^dim`): its robots `[i, j]` and the force on `i`, `κ τ A ṙ`
    /// (`j` takes its negative; `docs/math.md` §3.2.3). `None` for other subtasks and where the
    /// leaf has none.
    pub(crate) fn gyroscopic(
        &self,
        dim: usize,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Option<([usize; 2], DVector<f64>)> {
        let Subtask::Collision { pair, safety_distance, leaf } = self else { return None };
        if !leaf.has_gyroscopic() {
            return None;
        }
        let [i, j] = *pair;
        let r = q.rows(i * dim, dim) - q.rows(j * dim, dim);
        let rd = qd.rows(i * dim, dim) - qd.rows(j * dim, dim);
        let geometry = PairGeometry::new(r, rd, *safety_distance, 1.0);
        Some((*pair, leaf.gyroscopic_force(&geometry)))
    }

    /// A short name naming the kind and the robots, used in error messages.
    pub fn name(&self) -> String {
        let kind = match self {
            Subtask::Collision { .. } => "collision",
            Subtask::Obstacle { .. } => "obstacle",
            Subtask::DistanceA { .. } => "distance RMPa",
            Subtask::DistanceB { .. } => "distance RMPb",
            Subtask::GoalA { .. } => "goal RMPa",
            Subtask::GoalB { .. } => "goal RMPb",
            Subtask::Damper { .. } => "damper",
        };
        match self.robots() {
            [i, j] => format!("{kind} on robots {i}-{j}"),
            r => format!("{kind} on robot {}", r[0]),
        }
    }
}
