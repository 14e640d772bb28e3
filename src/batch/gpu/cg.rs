//! Stage 3 of the centralized framework on the GPU (`shaders/cg_solve.wgsl`,
//! `shaders/cg_refine.wgsl`; CPU twins: `cpu/cg.rs`, `cpu/precondition.rs`): conjugate
//! gradients on the root system with the block preconditioner and the Lanczos condition
//! estimate (SPEC §4), a workgroup per copy; in float32, refined in float64 or double-single
//! (SPEC §4.1). A pipeline builds one of the three stages (`Stage::built`).

use super::spec::{Access, Buf, Repeat, StageKernel, StageSpec, Threads};
use crate::batch::schedule::Pass;

/// The centralized solve's bindings (`shaders/cg.wgsl`), then `extra` ones of a refinement.
macro_rules! cg_bindings {
    ($($extra:expr),*) => {{
        use Access::*;
        use Buf::*;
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
            (Held, Read),
            (Radii, Read),
            $($extra),*
        ]
    }};
}

/// `entry` of the solve, a workgroup per copy, repeated as `repeat` says.
const fn per_copy(entry: &'static str, repeat: Repeat) -> StageKernel {
    StageKernel { pass: Pass::CgSolve, entry, threads: Threads::Copies, repeat }
}

/// The preconditioner's factorization, a thread per copy and group.
const FACTOR: StageKernel = StageKernel::once(Pass::CgSolve, "factor", Threads::Groups);

/// The solve in the pipeline's scalar: `begin`, repeated `rounds`, `end`.
pub(super) const CG: StageSpec = StageSpec {
    name: "cg",
    files: &["cg_solve"],
    bindings: cg_bindings!(),
    kernels: &[
        FACTOR,
        per_copy("begin", Repeat::Once),
        per_copy("rounds", Repeat::Rounds),
        per_copy("end", Repeat::Once),
    ],
};

/// A refined solve's kernels: `refine_begin`, then per correction `correction_begin`,
/// repeated `rounds` and `correction_end`, then `refine_end`.
const REFINED: &[StageKernel] = &[
    FACTOR,
    per_copy("refine_begin", Repeat::Once),
    per_copy("correction_begin", Repeat::PerCorrection),
    per_copy("rounds", Repeat::RoundsPerCorrection),
    per_copy("correction_end", Repeat::PerCorrection),
    per_copy("refine_end", Repeat::Once),
];

/// The float32 solve refined in float64.
pub(super) const CG_REFINE: StageSpec = StageSpec {
    name: "cg_refine",
    files: &["wide_f64", "cg_refine"],
    bindings: cg_bindings!((Refined, Write), (Refinement, Write)),
    kernels: REFINED,
};

/// The float32 solve refined in double-single.
pub(super) const CG_REFINE_DS: StageSpec = StageSpec {
    name: "cg_refine_ds",
    files: &["wide_ds", "cg_refine"],
    bindings: cg_bindings!((Refined, Write), (Refinement, Write)),
    kernels: REFINED,
};
