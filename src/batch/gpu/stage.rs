//! The pipeline's stages: each is a shader module, described once in its own file (its entry
//! files, which import what they use, its buffers in `@binding` order, and its kernels in the
//! passes they run in); which stages a pipeline builds; the buffers they bind ([`Buf`], named as
//! in their WGSL; a test checks every stage's against its shader with naga).

use super::kernels::{Repeat, Threads};
use super::refinement::Refinement;
use super::{cg, evaluate, integrate, metrics, neighbour_pairs, reduce, resolve, Scope};
use crate::batch::schedule::Pass;

/// A stage of the pipeline: a shader module with its bindings and kernels ([`StageSpec`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Stage {
    Evaluate,
    Reduce,
    Resolve,
    /// Semi-implicit Euler and the cycling goals.
    Integrate,
    /// RK4's kernels.
    Rk4,
    /// The centralized solve in the pipeline's scalar.
    Cg,
    /// The float32 solve refined in float64.
    CgRefine,
    /// The float32 solve refined in double-single.
    CgRefineDs,
    /// The neighbour collision's observation (before the metrics', which read it).
    NeighbourPairs,
    Metrics,
}

/// What a stage is: its module's files and bindings, and its kernels.
pub(super) struct StageSpec {
    /// Its name (`STAGES`, labels).
    pub(super) name: &'static str,
    /// Its entry files in `shaders/` (without `.wgsl`), which import what they use.
    pub(super) files: &'static [&'static str],
    /// Its buffers in `@binding` order.
    pub(super) bindings: &'static [(Buf, Access)],
    /// Its kernels, in the order they are dispatched within their passes.
    pub(super) kernels: &'static [StageKernel],
}

/// An entry point of a stage: the pass it runs in, its threads and how often it runs there.
pub(super) struct StageKernel {
    pub(super) pass: Pass,
    pub(super) entry: &'static str,
    pub(super) threads: Threads,
    pub(super) repeat: Repeat,
}

impl StageKernel {
    /// `entry` run once in `pass` over `threads`.
    pub(super) const fn once(pass: Pass, entry: &'static str, threads: Threads) -> Self {
        Self { pass, entry, threads, repeat: Repeat::Once }
    }
}

impl Stage {
    /// Every stage, in order (a pass's kernels are dispatched in this order of their stages).
    pub(super) const ALL: [Stage; 10] = [
        Stage::Evaluate,
        Stage::Reduce,
        Stage::Resolve,
        Stage::Integrate,
        Stage::Rk4,
        Stage::Cg,
        Stage::CgRefine,
        Stage::CgRefineDs,
        Stage::NeighbourPairs,
        Stage::Metrics,
    ];

    /// Its place in [`Stage::ALL`] (and its row of `STAGES` and [`STAGE_BINDINGS`]).
    pub(super) fn index(self) -> usize {
        self as usize
    }

    /// What it is.
    pub(super) fn spec(self) -> &'static StageSpec {
        SPECS[self.index()]
    }

    /// Its name.
    pub(super) fn name(self) -> &'static str {
        self.spec().name
    }

    /// Its bindings, in `@binding` order.
    pub(super) fn bindings(self) -> &'static [(Buf, Access)] {
        self.spec().bindings
    }

    /// Whether a pipeline of `scope`, refined as `refinement`, with a neighbour search or not,
    /// builds it: the centralized solve's in the one form it runs (the float64 refinement
    /// would not compile elsewhere), RK4's where it runs RK4, the neighbour collision's with
    /// one.
    pub(super) fn built(self, scope: Scope, refinement: Refinement, search: bool) -> bool {
        match self {
            Stage::Cg => scope.centralized && refinement.stage().is_none(),
            Stage::CgRefine | Stage::CgRefineDs => scope.centralized && refinement.stage() == Some(self),
            Stage::Rk4 => scope.rk4,
            Stage::NeighbourPairs => search,
            _ => true,
        }
    }
}

/// The buffers the stages bind, each by the name its WGSL variable has (`name`).
macro_rules! buffer_names {
    ($($buffer:ident = $name:literal,)*) => {
        /// A buffer a stage binds (`Buffers::named` finds it in its group).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Buf {
            $(#[doc = concat!("`", $name, "`")] $buffer,)*
        }

        impl Buf {
            /// The WGSL variable's name.
            pub fn name(self) -> &'static str {
                match self {
                    $(Buf::$buffer => $name,)*
                }
            }
        }
    };
}

buffer_names! {
    Params = "params",
    Clock = "clock",
    Pairs = "pairs",
    Unaries = "unaries",
    UnaryParams = "unary_params",
    UnaryCenters = "unary_centers",
    CyclePoints = "cycle_points",
    CycleCurrent = "cycle_current",
    Offsets = "offsets",
    Entries = "entries",
    Positions = "positions",
    Velocities = "velocities",
    Slots = "slots",
    Rmps = "rmps",
    Accelerations = "accelerations",
    Singular = "singular",
    Start = "start",
    Sums = "sums",
    Limited = "limited",
    Arrived = "arrived",
    Advances = "advances",
    Run = "run",
    Collided = "collided",
    Previous = "previous",
    Jerk = "jerk",
    Vectors = "vectors",
    Refined = "refined",
    Refinement = "refinement",
    Scalars = "scalars",
    Coefficients = "coefficients",
    Grouping = "grouping",
    Factors = "factors",
    Knots = "knots",
    Energies = "energies",
    Monitors = "monitors",
    Lists = "lists",
    ListStarts = "list_starts",
    Closest = "closest",
    Counted = "counted",
    Partners = "partners",
}

/// How a shader binds a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// `var<uniform>`.
    Uniform,
    /// `var<storage, read>`.
    Read,
    /// `var<storage, read_write>`.
    Write,
}

/// Every stage's spec, in [`Stage::ALL`]'s order.
const SPECS: [&StageSpec; 10] = [
    &evaluate::EVALUATE,
    &reduce::REDUCE,
    &resolve::RESOLVE,
    &integrate::INTEGRATE,
    &integrate::RK4,
    &cg::CG,
    &cg::CG_REFINE,
    &cg::CG_REFINE_DS,
    &neighbour_pairs::NEIGHBOUR_PAIRS,
    &metrics::METRICS,
];

/// Each stage's name and its entry files (`shaders/`), which import what they use
/// ([`crate::batch::shaders::assemble`]), in [`Stage::ALL`]'s order.
pub const STAGES: [(&str, &[&str]); 10] = {
    let mut stages: [(&str, &[&str]); 10] = [("", &[]); 10];
    let mut k = 0;
    while k < SPECS.len() {
        stages[k] = (SPECS[k].name, SPECS[k].files);
        k += 1;
    }
    stages
};

/// Each stage's bindings in `@binding` order, in [`Stage::ALL`]'s order; a test checks them
/// against the shaders with naga.
pub const STAGE_BINDINGS: [&[(Buf, Access)]; 10] = {
    let mut bindings: [&[(Buf, Access)]; 10] = [&[]; 10];
    let mut k = 0;
    while k < SPECS.len() {
        bindings[k] = SPECS[k].bindings;
        k += 1;
    }
    bindings
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_stage_is_its_row_of_the_tables() {
        assert_eq!(Stage::ALL.len(), STAGES.len());
        assert!(Stage::ALL.iter().enumerate().all(|(k, s)| s.index() == k));
        let names = [
            (Stage::Evaluate, "evaluate"),
            (Stage::Cg, "cg"),
            (Stage::CgRefine, "cg_refine"),
            (Stage::CgRefineDs, "cg_refine_ds"),
            (Stage::NeighbourPairs, "neighbour_pairs"),
        ];
        assert!(names.iter().all(|(s, name)| s.name() == *name));
    }

    #[test]
    fn every_pass_has_a_kernel_in_some_stage() {
        for pass in super::super::kernels::KERNEL_PASSES {
            let has = |s: &Stage| s.spec().kernels.iter().any(|k| k.pass == pass);
            assert!(Stage::ALL.iter().any(has), "{pass:?}");
        }
    }
}
