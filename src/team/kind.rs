//! A robot's kind: how its own configuration space reaches the team's shared space (paper
//! appendix, heterogeneous teams; `docs/math.md` §4.3). A `point` is the team's double
//! integrator; a `ground` robot, in a 3-D team, moves in its plane `(x, y)` and the team sees
//! it at a fixed height `h`, through `ψ(x, y) = (x, y, h)`; a `unicycle` (`super::unicycle`)
//! is driven through its look-ahead point, which the team sees, and a `look-ahead` robot
//! (`super::look_ahead`) resolves the team's RMP at that point in its own `(x, y, θ)`.
//!
//! `ψ` is linear with `J = [I₂; 0]` and `J̇ = 0`, so the pullback of a robot's RMP `[f, M]` to
//! its configuration is the restriction `[f_xy, M_xy]`, and its resolved acceleration, pushed
//! forward, is that of the restricted system with `z̈ = 0`. Every backend computes it the same
//! way: the held coordinate's row and column of the metric are cleared, its force set to zero
//! and its diagonal entry set to the largest of the other diagonal entries (`hold`),
//! so the embedded solve gives the restricted answer (a triangular factor's held row is
//! `(0, …, 0, √m)`) and `z̈ = 0`, while the zero-metric rule and the pivot test see the same
//! scale as the restricted block.

use nalgebra::{Dim, Matrix, StorageMut};

use super::look_ahead::LookAheadRobot;
use super::unicycle::Unicycle;
use crate::real::Real;

/// What a robot is.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RobotKind {
    /// A double integrator in the team's space (the default).
    #[default]
    Point,
    /// A planar robot in a 3-D team, at a fixed height: its `z` and `ż` stay at their start.
    Ground,
    /// The Robotarium's unicycle in a 2-D team, seen through its look-ahead point.
    Unicycle(Unicycle),
    /// A robot with a heading in a 2-D team, seen through its look-ahead point, with its own
    /// axle and heading dampers.
    LookAhead(LookAheadRobot),
}

/// The coordinate a ground robot holds: its height, `z`.
pub const HELD: usize = 2;

impl RobotKind {
    /// The team coordinate this kind holds fixed, if any.
    pub fn held(self) -> Option<usize> {
        match self {
            RobotKind::Point | RobotKind::Unicycle(_) | RobotKind::LookAhead(_) => None,
            RobotKind::Ground => Some(HELD),
        }
    }

    /// Its name in a scenario file.
    pub fn name(self) -> &'static str {
        match self {
            RobotKind::Point => "point",
            RobotKind::Ground => "ground",
            RobotKind::Unicycle(_) => "unicycle",
            RobotKind::LookAhead(_) => "look-ahead",
        }
    }

    /// Its look-ahead robot, if it is one.
    pub fn look_ahead(self) -> Option<LookAheadRobot> {
        match self {
            RobotKind::LookAhead(r) => Some(r),
            _ => None,
        }
    }

    /// Its parameters by key, each with whether it may be 0 (a damping) or must be above it; all
    /// must be finite.
    pub(crate) fn parameters(self) -> Vec<(&'static str, f64, bool)> {
        match self {
            RobotKind::Point | RobotKind::Ground => Vec::new(),
            RobotKind::Unicycle(u) => {
                vec![
                    ("look_ahead", u.look_ahead, false),
                    ("max_speed", u.max_speed, false),
                    ("max_turn", u.max_turn, false),
                ]
            }
            RobotKind::LookAhead(a) => vec![
                ("look_ahead", a.look_ahead, false),
                ("axle_metric", a.axle_metric, false),
                ("axle_damping", a.axle_damping, true),
                ("turn_metric", a.turn_metric, false),
                ("turn_damping", a.turn_damping, true),
            ],
        }
    }

    /// Its heading at the start, for a kind that has one.
    pub fn start_heading(self) -> Option<f64> {
        match self {
            RobotKind::Unicycle(u) => Some(u.heading),
            RobotKind::LookAhead(r) => Some(r.heading),
            _ => None,
        }
    }

    /// Its unicycle, if it is one.
    pub fn unicycle(self) -> Option<Unicycle> {
        match self {
            RobotKind::Unicycle(u) => Some(u),
            _ => None,
        }
    }
}

/// A robot's own `d×d` block and force with coordinate `c` held: its row and column cleared,
/// its force zero and its diagonal the largest of the block's other diagonal entries (zero
/// when they are all zero, so a robot on which nothing acts keeps a zero block). The
/// reference's and the CPU pipeline's (any scalar, dynamic or fixed size); the GPU's twin is
/// `hold` in `shaders/reduce.wgsl`.
pub(crate) fn hold<T: Real, R: Dim, S: StorageMut<T, R, R>>(m: &mut Matrix<T, R, R, S>, f: &mut [T], c: usize) {
    let others = (0..m.nrows()).filter(|&u| u != c).map(|u| m[(u, u)].abs());
    let diagonal = others.fold(T::zero(), |s, x| if x > s { x } else { s });
    m.row_mut(c).fill(T::zero());
    m.column_mut(c).fill(T::zero());
    m[(c, c)] = diagonal;
    f[c] = T::zero();
}
