//! Stage 1 on the GPU (`shaders/evaluate.wgsl`; CPU twin: `cpu/evaluate.rs`): every pair
//! leaf, pulled back into its slot, with its energy.

use super::spec::{Access, Buf, StageKernel, StageSpec, Threads};
use crate::batch::schedule::Pass;

/// The evaluation: a thread per pair slot.
pub(super) const EVALUATE: StageSpec = {
    use Access::*;
    use Buf::*;
    StageSpec {
        name: "evaluate",
        files: &["evaluate"],
        bindings: &[
            (Params, Uniform),
            (Pairs, Read),
            (Positions, Read),
            (Velocities, Read),
            (Slots, Write),
            (Clock, Read),
            (Energies, Write),
        ],
        kernels: &[StageKernel::once(Pass::Evaluate, "main", Threads::Slots)],
    }
};
