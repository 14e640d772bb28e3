//! Stage 4 on the GPU (CPU twins: `cpu/integrate.rs`, `cpu/goals.rs`): semi-implicit Euler
//! with the limits and the cycling goals' advance (`shaders/integrate.wgsl`), and RK4, its
//! own stage so that an Euler pipeline holds none of its buffers (`shaders/rk4.wgsl`), each
//! stepping the robots with headings (`shaders/drive.wgsl`); a thread per robot, or per
//! unary leaf for the goals.

use super::spec::{Access, Buf, StageKernel, StageSpec, Threads};
use crate::batch::schedule::Pass;

/// Semi-implicit Euler and the cycling goals.
pub(super) const INTEGRATE: StageSpec = {
    use Access::*;
    use Buf::*;
    StageSpec {
        name: "integrate",
        files: &["integrate"],
        bindings: &[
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
            (Kinds, Read),
            (Headings, Write),
        ],
        kernels: &[
            StageKernel::once(Pass::Euler, "euler", Threads::Robots),
            StageKernel::once(Pass::GoalsArrived, "goals_arrived", Threads::Goals),
            StageKernel::once(Pass::GoalsAdvance, "goals_advance", Threads::Goals),
        ],
    }
};

/// RK4: the step's start, then each stage's weighted sum, then the step's end.
pub(super) const RK4: StageSpec = {
    use Access::*;
    use Buf::*;
    StageSpec {
        name: "rk4",
        files: &["rk4"],
        bindings: &[
            (Params, Uniform),
            (Clock, Write),
            (Positions, Write),
            (Velocities, Write),
            (Accelerations, Read),
            (Start, Write),
            (Sums, Write),
            (Limited, Write),
            (Kinds, Read),
            (Headings, Write),
            (Turns, Write),
        ],
        kernels: &[
            StageKernel::once(Pass::Rk4Begin, "rk4_begin", Threads::Robots),
            StageKernel::once(Pass::Rk4K1, "rk4_k1", Threads::Robots),
            StageKernel::once(Pass::Rk4K2, "rk4_k2", Threads::Robots),
            StageKernel::once(Pass::Rk4K3, "rk4_k3", Threads::Robots),
            StageKernel::once(Pass::Rk4Finish, "rk4_finish", Threads::Robots),
        ],
    }
};
