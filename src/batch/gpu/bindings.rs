//! Each stage's buffers by the name its WGSL gives them, in `@binding` order (the stages of
//! `batch::STAGES`, whose indices the host picks kernels by); a test checks them against the
//! shaders with naga.

/// The centralized solve's stage.
pub(super) const CG: usize = 4;
/// The stage that refines a float32 solve in float64.
pub(super) const CG_REFINE: usize = 6;
/// The stage that refines a float32 solve in double-single.
pub(super) const CG_REFINE_DS: usize = 7;
/// The neighbour collision's stage (`shaders/neighbour_pairs.wgsl`).
pub(super) const NEIGHBOUR_PAIRS: usize = 8;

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
