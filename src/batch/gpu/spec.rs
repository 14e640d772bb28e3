//! How a stage of the GPU pipeline is described (each stage's file holds its [`StageSpec`]):
//! the buffers it binds ([`Buf`], named as their WGSL variables) and how ([`Access`]), its
//! kernels, each with the pass it runs in, its threads ([`Threads`]) and how often it runs
//! there ([`Repeat`]).

use crate::batch::schedule::Pass;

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
    Held = "held",
    Kinds = "kinds",
    Headings = "headings",
    Turns = "turns",
    Radii = "radii",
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

/// How many threads a kernel runs.
#[derive(Clone, Copy)]
pub(super) enum Threads {
    Slots,
    Robots,
    Goals,
    /// One workgroup per batch copy.
    Copies,
    /// One thread per copy and preconditioner group.
    Groups,
    /// One workgroup per 64 robots of one copy (none spans two).
    RobotsByCopy,
    /// A segment of [`copy_lanes`] threads per copy, as many in a workgroup as fit.
    CopySegments,
    /// A segment of [`copy_lanes`] threads per copy, or per 64 robots of one.
    RobotSegments,
    /// The neighbour search's own grid.
    Grid([u32; 3]),
}

/// How often a kernel runs in its pass.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Repeat {
    Once,
    /// Once per slice of a centralized solve's rounds (`rounds` in cg.wgsl).
    Rounds,
    /// Once per correction of a refined solve.
    PerCorrection,
    /// Once per slice of rounds of each correction.
    RoundsPerCorrection,
}

/// What a stage is: its module's files and bindings, and its kernels.
pub(super) struct StageSpec {
    /// Its name (`STAGES`, labels).
    pub(super) name: &'static str,
    /// Its entry files in `shaders/` (without `.wgsl`), which import what they use.
    pub(super) files: &'static [&'static str],
    /// Its buffers in `@binding` order.
    pub(super) bindings: &'static [(Buf, Access)],
    /// Its kernels, in the order they are dispatched within their passes.
    pub(super) kernels: &'static [StageKernel],
}

/// An entry point of a stage: the pass it runs in, its threads and how often it runs there.
pub(super) struct StageKernel {
    pub(super) pass: Pass,
    pub(super) entry: &'static str,
    pub(super) threads: Threads,
    pub(super) repeat: Repeat,
}

impl StageKernel {
    /// `entry` run once in `pass` over `threads`.
    pub(super) const fn once(pass: Pass, entry: &'static str, threads: Threads) -> Self {
        Self { pass, entry, threads, repeat: Repeat::Once }
    }
}
