//! # swarm-rmp
//!
//! Multi-robot control policies from Riemannian Motion Policies (RMPs), after Li, Mukadam,
//! Egerstedt and Boots, "Multi-Objective Policy Generation for Multi-Robot Systems Using
//! Riemannian Motion Policies". The formulas, with the details the paper leaves open, are
//! written down in the repository's `docs/math.md`; each module cites its sections as "SPEC §n".
//!
//! - [`Rmp`] and the RMP-algebra on a general [`RmpTree`] (SPEC §1);
//! - the paper's leaf RMPs in [`leaves`] (SPEC §2–§3);
//! - a [`Team`] of robots with its subtasks, resolved by centralized RMPflow (SPEC §4) or by
//!   the decentralized RMP-forest (SPEC §5), and the potential-based baseline (SPEC §3.8);
//! - a [`neighbours`] search for collision avoidance with a cutoff (SPEC §3.2.1);
//! - [`scenario`] files (TOML) and the paper's built-in scenarios (SPEC §7);
//! - [`sim`]ulation with metrics and the Lyapunov monitor (SPEC §6), and [`plot`]s;
//! - a counter-based [`random`] generator, the same bits in Rust and WGSL, and the
//!   [`stats`] of randomized runs (Wilson intervals, quantiles);
//! - the [`batch`]ed pipeline behind one interface ([`batch::BatchBackend`]): a fast
//!   multi-threaded `f64` CPU backend and a WGSL GPU backend, both tested against the exact
//!   reference above ([`sim::Backend`] names the three).
//!
//! ```
//! use swarm_rmp::prelude::*;
//! let scenario = Scenario::builtin("formation-rmpa").unwrap();
//! let accel = scenario.initial_acceleration(scenario.framework).unwrap();
//! assert_eq!(accel.len(), 2 * 5);
//! ```
#![warn(missing_docs)]

pub mod batch;
mod control_loop;
mod error;
pub mod frontend;
mod goal;
pub mod gpu;
pub mod leaves;
pub mod montecarlo;
pub mod neighbours;
pub mod outputs;
pub mod plot;
pub mod random;
mod real;
mod rmp;
mod run;
pub mod scenario;
pub mod sim;
pub mod stats;
pub mod taskmap;
mod team;
mod tree;
pub mod viewer;
pub mod workload;

pub use control_loop::LoopPolicy;
pub use error::{Error, Result};
pub use goal::Goal;
pub use real::Real;
pub use rmp::{CanonicalRmp, Rmp};
pub use scenario::Scenario;
pub use team::{
    Driven, Framework, LookAheadRobot, NeighbourCollision, PotentialController, RobotKind, Subtask, TaskPoint, Team,
    Unicycle,
};
pub use tree::{NodeId, RmpTree, TreeState};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

/// The manual's examples (`docs/`), compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
#[doc = include_str!("../docs/python.md")]
#[doc = include_str!("../docs/tutorial.md")]
#[doc = include_str!("../docs/command.md")]
#[doc = include_str!("../docs/scenarios.md")]
#[doc = include_str!("../docs/montecarlo.md")]
#[doc = include_str!("../docs/large-swarms.md")]
#[doc = include_str!("../docs/performance.md")]
struct ManualDoctests;

/// The names most programs need.
pub mod prelude {
    pub use crate::leaves::Leaf;
    pub use crate::scenario::Scenario;
    pub use crate::sim::{simulate, Integrator, Policy, SimConfig};
    pub use crate::taskmap::TaskMap;
    pub use crate::{Error, Framework, Goal, Result, Rmp, RmpTree, Subtask, Team};
}
