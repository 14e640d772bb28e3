//! Stage 2 on the GPU (`shaders/reduce.wgsl`; CPU twin: `cpu/reduce.rs`): each robot gathers
//! its RMP over its CSR range in a fixed order (its pair slots, its unary leaves evaluated
//! there), then its pairs of a neighbour collision over its neighbour list (SPEC §3.2.1).

use super::spec::{Access, Buf, StageKernel, StageSpec, Threads};
use crate::batch::schedule::Pass;

/// The reduction: a thread per robot.
pub(super) const REDUCE: StageSpec = {
    use Access::*;
    use Buf::*;
    StageSpec {
        name: "reduce",
        files: &["reduce"],
        bindings: &[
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
            (Held, Read),
            (Radii, Read),
            (Kinds, Read),
            (Headings, Read),
        ],
        kernels: &[StageKernel::once(Pass::Reduce, "main", Threads::Robots)],
    }
};
