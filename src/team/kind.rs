//! A robot's kind: how its own configuration space reaches the team's shared space (paper
//! appendix, heterogeneous teams; `docs/math.md` §4.3). A `point` is the team's double
//! integrator; a `ground` robot, in a 3-D team, moves in its plane `(x, y)` and the team sees
//! it at a fixed height `h`, through `ψ(x, y) = (x, y, h)`.
//!
//! `ψ` is linear with `J = [I₂; 0]` and `J̇ = 0`, so the pullback of a robot's RMP `[f, M]` to
//! its configuration is the restriction `[f_xy, M_xy]`, and its resolved acceleration, pushed
//! forward, is that of the restricted system with `z̈ = 0`. Every backend computes it the same
//! way: the held coordinate's row and column of the metric are cleared, its force set to zero
//! and its diagonal entry set to the largest of the other diagonal entries (`held_diagonal`),
//! so the embedded solve gives the restricted answer (a triangular factor's held row is
//! `(0, …, 0, √m)`) and `z̈ = 0`, while the zero-metric rule and the pivot test see the same
//! scale as the restricted block.

use nalgebra::DMatrix;

/// What a robot is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RobotKind {
    /// A double integrator in the team's space (the default).
    #[default]
    Point,
    /// A planar robot in a 3-D team, at a fixed height: its `z` and `ż` stay at their start.
    Ground,
}

/// The coordinate a ground robot holds: its height, `z`.
pub const HELD: usize = 2;

impl RobotKind {
    /// The team coordinate this kind holds fixed, if any.
    pub fn held(self) -> Option<usize> {
        match self {
            RobotKind::Point => None,
            RobotKind::Ground => Some(HELD),
        }
    }

    /// Its name in a scenario file.
    pub fn name(self) -> &'static str {
        match self {
            RobotKind::Point => "point",
            RobotKind::Ground => "ground",
        }
    }
}

/// The diagonal entry a held coordinate takes: the largest of the block's other diagonal
/// entries (zero when they are all zero, so a robot on which nothing acts keeps a zero block).
pub fn held_diagonal<T: PartialOrd + Copy>(others: impl Iterator<Item = T>, zero: T) -> T {
    others.fold(zero, |s, x| if x > s { x } else { s })
}

/// A robot's own `d×d` block and force with coordinate `c` held: its row and column cleared,
/// its force zero and its diagonal [`held_diagonal`] (the reference's form; the batched
/// backends' twin is `hold` in `batch/cpu/reduce.rs` and `shaders/reduce.wgsl`).
pub(crate) fn hold(m: &mut DMatrix<f64>, f: &mut [f64], c: usize) {
    let diagonal = held_diagonal((0..m.nrows()).filter(|&u| u != c).map(|u| m[(u, u)].abs()), 0.0);
    m.row_mut(c).fill(0.0);
    m.column_mut(c).fill(0.0);
    m[(c, c)] = diagonal;
    f[c] = 0.0;
}
