//! Each stage's buffers ([`Buf`], each named as its WGSL variable), in `@binding` order (the stages of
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
    /// Semi-implicit Euler and the cycling goals.
    Integrate,
    /// RK4's kernels.
    Rk4,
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
    pub(super) const ALL: [Stage; 10] = [
        Stage::Evaluate,
        Stage::Reduce,
        Stage::Resolve,
        Stage::Integrate,
        Stage::Rk4,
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
    pub(super) fn bindings(self) -> &'static [(Buf, Access)] {
        STAGE_BINDINGS[self.index()]
    }

    /// Whether it belongs to the centralized solve.
    pub(super) fn solves(self) -> bool {
        matches!(self, Stage::Cg | Stage::CgRefine | Stage::CgRefineDs)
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

/// The centralized solve's bindings (cg.wgsl), then `extra` ones of its entry point (in
/// scope: `Access::*` and `Buf::*`).
macro_rules! cg_bindings {
    ($($extra:expr),*) => {
        &[
            (Params, Uniform),
            (Pairs, Read),
            (Offsets, Read),
            (Entries, Read),
            (Slots, Read),
            (Rmps, Read),
            (Accelerations, Write),
            (Vectors, Write),
            (Scalars, Write),
            (Singular, Write),
            (Coefficients, Write),
            (Grouping, Read),
            (Factors, Write),
            (Positions, Read),
            (Velocities, Read),
            (Lists, Read),
            (ListStarts, Read),
            $($extra),*
        ]
    };
}

/// Each stage's bindings (in `STAGES` order) by the WGSL variable's name, in `@binding`
/// order; a test checks them against the shaders with naga.
pub const STAGE_BINDINGS: [&[(Buf, Access)]; 10] = {
    use Access::*;
    use Buf::*;
    [
        &[
            (Params, Uniform),
            (Pairs, Read),
            (Positions, Read),
            (Velocities, Read),
            (Slots, Write),
            (Clock, Read),
            (Energies, Write),
        ],
        &[
            (Params, Uniform),
            (Offsets, Read),
            (Entries, Read),
            (Slots, Read),
            (Rmps, Write),
            (Clock, Read),
            (Pairs, Read),
            (Unaries, Read),
            (UnaryParams, Read),
            (CyclePoints, Read),
            (CycleCurrent, Read),
            (Knots, Read),
            (Positions, Read),
            (Velocities, Read),
            (Lists, Read),
            (ListStarts, Read),
            (Energies, Write),
            (UnaryCenters, Read),
        ],
        &[(Params, Uniform), (Rmps, Read), (Accelerations, Write), (Singular, Write)],
        &[
            (Params, Uniform),
            (Clock, Write),
            (Positions, Write),
            (Velocities, Write),
            (Accelerations, Read),
            (Limited, Write),
            (Unaries, Read),
            (CyclePoints, Read),
            (CycleCurrent, Write),
            (Arrived, Write),
            (Advances, Write),
            (UnaryParams, Read),
            (UnaryCenters, Read),
        ],
        &[
            (Params, Uniform),
            (Clock, Write),
            (Positions, Write),
            (Velocities, Write),
            (Accelerations, Read),
            (Start, Write),
            (Sums, Write),
            (Limited, Write),
        ],
        cg_bindings!(),
        &[
            (Params, Uniform),
            (Clock, Read),
            (Pairs, Read),
            (Unaries, Read),
            (Positions, Read),
            (Accelerations, Read),
            (Run, Write),
            (Collided, Write),
            (Previous, Write),
            (Jerk, Write),
            (Energies, Read),
            (Monitors, Write),
            (Closest, Read),
            (Counted, Read),
            (UnaryParams, Read),
            (UnaryCenters, Read),
        ],
        cg_bindings!((Refined, Write), (Refinement, Write)),
        cg_bindings!((Refined, Write), (Refinement, Write)),
        &[
            (Params, Uniform),
            (Pairs, Read),
            (Positions, Read),
            (Velocities, Read),
            (Lists, Read),
            (ListStarts, Read),
            (Closest, Write),
            (Counted, Write),
            (Partners, Write),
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
