//! The pipeline's stages: each is a shader module, described once in its own file (a
//! [`StageSpec`]); which stages a pipeline builds; every stage's entry files and bindings in
//! one table each (a test checks the bindings against the shaders with naga).

use super::refinement::Refinement;
use super::spec::{Access, Buf, StageSpec};
use super::{cg, evaluate, integrate, metrics, neighbour_pairs, reduce, resolve, Scope};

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
            Stage::Cg => scope.centralized && refinement == Refinement::None,
            Stage::CgRefine => scope.centralized && refinement == Refinement::Float64,
            Stage::CgRefineDs => scope.centralized && refinement == Refinement::DoubleSingle,
            Stage::Rk4 => scope.rk4,
            Stage::NeighbourPairs => search,
            _ => true,
        }
    }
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
