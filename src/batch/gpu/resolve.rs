//! Stage 3 of the RMP-forest on the GPU (`shaders/resolve.wgsl`; CPU twin: `cpu/resolve.rs`):
//! one `d×d` solve per robot (SPEC §5), a singular metric flagged.

use super::spec::{Access, Buf, StageKernel, StageSpec, Threads};
use crate::batch::schedule::Pass;

/// The forest's resolve: a thread per robot.
pub(super) const RESOLVE: StageSpec = {
    use Access::*;
    use Buf::*;
    StageSpec {
        name: "resolve",
        files: &["resolve"],
        bindings: &[(Params, Uniform), (Rmps, Read), (Accelerations, Write), (Singular, Write)],
        kernels: &[StageKernel::once(Pass::Resolve, "main", Threads::Robots)],
    }
};
