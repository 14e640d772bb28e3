//! Start spacing: the pair under collision avoidance nearest its safety distance. Robots that
//! start inside it are refused (a collision before the first step); robots that start near it are
//! named in the warnings and, when the run diverges, as the divergence's likely cause: the
//! barrier `w = z⁻⁴` pushes so hard at a small `z` that no time step rescues it.

use nalgebra::DVector;

use super::MetricSpec;
use crate::error::{Error, Result};

/// Closer than this many safety distances at the start is "near" (`z` < 0.25, where the
/// barrier `z⁻⁴` exceeds 256, against 1 at twice `d_S`).
pub const NEAR: f64 = 1.25;

/// A pair under collision avoidance and how close it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TightPair {
    /// The robots, lower index first.
    pub robots: [usize; 2],
    /// Their distance, m.
    pub distance: f64,
    /// Their safety distance `d_S`, m.
    pub safety: f64,
}

impl TightPair {
    /// Distance in safety distances.
    pub fn ratio(&self) -> f64 {
        self.distance / self.safety
    }
}

impl MetricSpec {
    /// The pair under collision avoidance (listed, or found by the neighbour search) with the
    /// smallest distance over safety distance at positions `q`; `None` without such pairs.
    /// Ties go to the first pair found (listed pairs first, then by robot index).
    pub fn tightest_pair(&self, q: &DVector<f64>) -> Option<TightPair> {
        let d = self.dim;
        let pair = |i: usize, j: usize, safety: f64| TightPair {
            robots: [i.min(j), i.max(j)],
            distance: (q.rows(i * d, d) - q.rows(j * d, d)).norm(),
            safety,
        };
        let listed = self.collision_pairs.iter().map(|&(i, j, s)| pair(i, j, s));
        let found = self.neighbours.iter().flat_map(|nc| {
            let lists = nc.lists(q, d);
            lists.pairs().map(|[i, j]| pair(i, j, nc.pair(i, j).0)).collect::<Vec<_>>()
        });
        listed.chain(found).reduce(|a, b| if b.ratio() < a.ratio() { b } else { a })
    }

    /// Refuses a start `q` with a pair inside its safety distance ([`Error::StartsInside`]);
    /// otherwise the tightest pair when it is nearer than [`NEAR`] safety distances.
    pub fn check_start(&self, q: &DVector<f64>) -> Result<Option<TightPair>> {
        match self.tightest_pair(q) {
            Some(p) if p.distance < p.safety => {
                Err(Error::StartsInside { robots: p.robots, distance: p.distance, safety: p.safety })
            }
            Some(p) if p.ratio() < NEAR => Ok(Some(p)),
            _ => Ok(None),
        }
    }

    /// A divergence's likely cause, said in words, when the start `q0` had a pair nearer than
    /// [`NEAR`] safety distances; `None` when it had none (the time step is then the suspect).
    pub fn divergence_cause(&self, q0: &DVector<f64>) -> Option<String> {
        let p = self.check_start(q0).ok().flatten()?;
        Some(format!("{}; a smaller time step will not help: start them farther apart", near_words(&p)))
    }
}

/// "robots 0 and 1 start 0.200 m apart, 1.11 times their safety distance 0.18 m, where the
/// collision barrier pushes them apart hard".
pub fn near_words(p: &TightPair) -> String {
    format!(
        "robots {} and {} start {:.3} m apart, {:.2} times their safety distance {} m, where the collision barrier pushes them apart hard",
        p.robots[0],
        p.robots[1],
        p.distance,
        p.ratio(),
        p.safety
    )
}

impl Error {
    /// A divergence ([`Error::Diverged`]) or a singular metric with the cause that `cause`
    /// finds; other errors unchanged.
    pub(crate) fn with_divergence_cause(self, cause: impl FnOnce() -> Option<String>) -> Self {
        match self {
            Error::Diverged { step, time, robot, what, dt, cause: None } => {
                Error::Diverged { step, time, robot, what, dt, cause: cause() }
            }
            Error::SingularMetric { node, cause: None } => Error::SingularMetric { node, cause: cause() },
            other => other,
        }
    }
}
