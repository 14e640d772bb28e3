//! A neighbour collision's observation on the GPU (`shaders/neighbour_pairs.wgsl`; CPU twin:
//! `cpu/neighbours.rs`): before each observation, each robot's closest neighbour, its pairs
//! within the cutoff and its partners inside the safety distance, over its neighbour list, a
//! workgroup per 64 robots of one copy; the metrics' observation reads them.

use super::spec::{Access, Buf, StageKernel, StageSpec, Threads};
use crate::batch::schedule::Pass;

/// The neighbour pairs' observation.
pub(super) const NEIGHBOUR_PAIRS: StageSpec = {
    use Access::*;
    use Buf::*;
    StageSpec {
        name: "neighbour_pairs",
        files: &["neighbour_pairs"],
        bindings: &[
            (Params, Uniform),
            (Pairs, Read),
            (Positions, Read),
            (Velocities, Read),
            (Lists, Read),
            (ListStarts, Read),
            (Closest, Write),
            (Counted, Write),
            (Partners, Write),
            (Radii, Read),
        ],
        kernels: &[StageKernel::once(Pass::Observe, "observe_robots", Threads::RobotsByCopy)],
    }
};
