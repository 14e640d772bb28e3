//! The run's metrics on the GPU (`shaders/metrics.wgsl`; CPU twin: `cpu/metrics.rs`): each
//! observation's closest approach, collisions, edge errors and goals, the jerk, and the
//! Lyapunov monitor (SPEC §6), a segment of threads per copy.

use super::spec::{Access, Buf, StageKernel, StageSpec, Threads};
use crate::batch::schedule::Pass;

/// The metrics: observe, observe_jerk, monitor.
pub(super) const METRICS: StageSpec = {
    use Access::*;
    use Buf::*;
    StageSpec {
        name: "metrics",
        files: &["metrics"],
        bindings: &[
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
        kernels: &[
            StageKernel::once(Pass::Observe, "observe", Threads::CopySegments),
            StageKernel::once(Pass::ObserveJerk, "observe_jerk", Threads::RobotSegments),
            StageKernel::once(Pass::Monitor, "monitor", Threads::CopySegments),
        ],
    }
};
