//! Each stage's buffers by the name its WGSL gives them, in `@binding` order (the stages of
//! `batch::STAGES`, whose indices the host picks kernels by); a test checks them against the
//! shaders with naga.

use crate::batch::STAGES;

/// A stage of the pipeline: a shader module with its bindings (a row of `STAGES` and of
/// [`STAGE_BINDINGS`], in this order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Stage {
    Evaluate,
    Reduce,
    Resolve,
    Integrate,
    /// The centralized solve in the pipeline's scalar.
    Cg,
    Metrics,
    /// The float32 solve refined in float64.
    CgRefine,
    /// The float32 solve refined in double-single.
    CgRefineDs,
    /// The neighbour collision's observation (`shaders/neighbour_pairs.wgsl`).
    NeighbourPairs,
}

impl Stage {
    /// Every stage, in order.
    pub(super) const ALL: [Stage; 9] = [
        Stage::Evaluate,
        Stage::Reduce,
        Stage::Resolve,
        Stage::Integrate,
        Stage::Cg,
        Stage::Metrics,
        Stage::CgRefine,
        Stage::CgRefineDs,
        Stage::NeighbourPairs,
    ];

    /// Its row of `STAGES` and [`STAGE_BINDINGS`].
    pub(super) fn index(self) -> usize {
        self as usize
    }

    /// Its name (`STAGES`).
    pub(super) fn name(self) -> &'static str {
        STAGES[self.index()].0
    }

    /// Its bindings by WGSL name, in `@binding` order.
    pub(super) fn bindings(self) -> &'static [(&'static str, Access)] {
        STAGE_BINDINGS[self.index()]
    }

    /// Whether it belongs to the centralized solve.
    pub(super) fn solves(self) -> bool {
        matches!(self, Stage::Cg | Stage::CgRefine | Stage::CgRefineDs)
    }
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

/// The centralized solve's bindings (cg.wgsl), then `extra` ones of its entry point.
macro_rules! cg_bindings {
    ($($extra:expr),*) => {
        &[
            ("params", Uniform),
            ("pairs", Read),
            ("offsets", Read),
            ("entries", Read),
            ("slots", Read),
            ("rmps", Read),
            ("accelerations", Write),
            ("vectors", Write),
            ("scalars", Write),
            ("singular", Write),
            ("coefficients", Write),
            ("grouping", Read),
            ("factors", Write),
            ("positions", Read),
            ("velocities", Read),
            ("lists", Read),
            ("list_starts", Read),
            $($extra),*
        ]
    };
}

/// Each stage's bindings (in `STAGES` order) by the WGSL variable's name, in `@binding`
/// order; a test checks them against the shaders with naga.
pub const STAGE_BINDINGS: [&[(&str, Access)]; 9] = {
    use Access::*;
    [
        &[
            ("params", Uniform),
            ("pairs", Read),
            ("positions", Read),
            ("velocities", Read),
            ("slots", Write),
            ("clock", Read),
            ("energies", Write),
        ],
        &[
            ("params", Uniform),
            ("offsets", Read),
            ("entries", Read),
            ("slots", Read),
            ("rmps", Write),
            ("clock", Read),
            ("pairs", Read),
            ("unaries", Read),
            ("unary_params", Read),
            ("cycle_points", Read),
            ("cycle_current", Read),
            ("knots", Read),
            ("positions", Read),
            ("velocities", Read),
            ("lists", Read),
            ("list_starts", Read),
            ("energies", Write),
            ("unary_centers", Read),
        ],
        &[("params", Uniform), ("rmps", Read), ("accelerations", Write), ("singular", Write)],
        &[
            ("params", Uniform),
            ("clock", Write),
            ("positions", Write),
            ("velocities", Write),
            ("accelerations", Read),
            ("start", Write),
            ("sums", Write),
            ("limited", Write),
            ("unaries", Read),
            ("cycle_points", Read),
            ("cycle_current", Write),
            ("arrived", Write),
            ("advances", Write),
            ("unary_params", Read),
            ("unary_centers", Read),
        ],
        cg_bindings!(),
        &[
            ("params", Uniform),
            ("clock", Read),
            ("pairs", Read),
            ("unaries", Read),
            ("positions", Read),
            ("accelerations", Read),
            ("run", Write),
            ("collided", Write),
            ("previous", Write),
            ("jerk", Write),
            ("energies", Read),
            ("monitors", Write),
            ("closest", Read),
            ("counted", Read),
            ("unary_params", Read),
            ("unary_centers", Read),
        ],
        cg_bindings!(("refined", Write), ("refinement", Write)),
        cg_bindings!(("refined", Write), ("refinement", Write)),
        &[
            ("params", Uniform),
            ("pairs", Read),
            ("positions", Read),
            ("velocities", Read),
            ("lists", Read),
            ("list_starts", Read),
            ("closest", Write),
            ("counted", Write),
            ("partners", Write),
        ],
    ]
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
}
