//! The crate's error type: every failure names the input or the node that caused it.

use std::path::PathBuf;

/// Everything that can go wrong in swarm-rmp, each variant naming what was at fault.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A metric that must be inverted is not positive definite (SPEC §1: never a silent NaN).
    #[error("singular metric at {node}: the resolved metric is not positive definite{}", .cause.as_deref().map(|c| format!("; {c}")).unwrap_or_default())]
    SingularMetric {
        /// The node, robot or solve whose metric is singular.
        node: String,
        /// What most likely caused it, where the run could tell (robots that started near
        /// their safety distance).
        cause: Option<String>,
    },
    /// A centralized solve whose answer cannot be trusted: it stopped short of its tolerance,
    /// or its condition estimate and residual allow a relative error above
    /// [`crate::batch::ERROR_BOUND_MAX`] (SPEC §4.2).
    #[error("ill-conditioned centralized solve on the {backend} backend{when}: {detail}; the largest acceleration was robot {robot}'s; {hint}")]
    IllConditioned {
        /// The backend that solved.
        backend: String,
        /// When, as ", in step 12 (t = 0.11 s)" (empty outside a run).
        when: String,
        /// What the solve reached: rounds, residual, condition estimate and error bound.
        detail: String,
        /// The robot with the largest acceleration in the suspect answer.
        robot: usize,
        /// What to do instead.
        hint: String,
    },
    /// A state, parameter or computed value is NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// What held the value (for example `velocity of robot 3`).
        what: String,
    },
    /// The integration left its bounds: a non-finite state or a robot far beyond the scenario.
    #[error("the integration diverged at step {step} (t = {time} s): robot {robot}'s {what}; {}", .cause.as_deref().map_or_else(|| format!("try a smaller {} than {dt} s", crate::frontend::param("dt")), str::to_string))]
    Diverged {
        /// The step after which it was found.
        step: usize,
        /// Its time, s.
        time: f64,
        /// The first robot out of bounds.
        robot: usize,
        /// What left the bounds.
        what: String,
        /// The time step.
        dt: f64,
        /// What most likely caused it, where the run could tell (robots that started near
        /// their safety distance); `None`: the time step is too large.
        cause: Option<String>,
    },
    /// Two robots under collision avoidance start closer than their safety distance: a
    /// collision before the first step, where the barrier only acts as if they were just
    /// outside it ([`crate::leaves::COLLISION_Z_MIN`]).
    #[error("robots {} and {} start {distance:.3} m apart, inside their safety distance {safety} m: they would collide before the first step; move them apart", .robots[0], .robots[1])]
    StartsInside {
        /// The pair, lower index first.
        robots: [usize; 2],
        /// Their distance at the start, m.
        distance: f64,
        /// Their safety distance `d_S`, m.
        safety: f64,
    },
    /// Sizes that must agree do not.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    Dimension {
        /// Where the mismatch was found.
        what: String,
        /// The size that was required.
        expected: usize,
        /// The size that was given.
        got: usize,
    },
    /// A robot index is not in the team.
    #[error("robot index {index} out of range in {what} (the team has {robots} robots)")]
    RobotIndex {
        /// Where the index was used.
        what: String,
        /// The offending index.
        index: usize,
        /// The number of robots.
        robots: usize,
    },
    /// A scenario file is malformed; the message names the key and its line.
    #[error("{source_name}: {message}")]
    Scenario {
        /// The file or built-in the text came from.
        source_name: String,
        /// What is wrong, with key and line.
        message: String,
    },
    /// An invalid construction of an RMP-tree or of a team.
    #[error("invalid {what}: {message}")]
    Invalid {
        /// The object being built.
        what: String,
        /// Why it is invalid.
        message: String,
    },
    /// No GPU adapter could be found or opened.
    #[error("no GPU adapter: {message}. On Debian, `apt-get install mesa-vulkan-drivers libvulkan1` gives a software one (lavapipe); `swarm-rmp devices` lists what wgpu sees")]
    NoAdapter {
        /// What was looked for and what was found.
        message: String,
    },
    /// The GPU failed: a device request, a shader, a dispatch or a readback.
    #[error("GPU: {message}")]
    Gpu {
        /// What failed.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl Error {
    /// The error with the step where a run met it: `when` reads like "in step 12 (t = 0.12 s)"
    /// (or "in steps 11–20 (…)" where a backend checks its flags only when states come back).
    pub fn during(self, when: &str) -> Self {
        match self {
            Error::SingularMetric { node, cause } => Error::SingularMetric { node: format!("{node}, {when}"), cause },
            Error::NonFinite { what } => Error::NonFinite { what: format!("{what}, {when}") },
            Error::Invalid { what, message } => Error::Invalid { what, message: format!("{message} ({when})") },
            Error::IllConditioned { backend, detail, robot, hint, .. } => {
                Error::IllConditioned { backend, when: format!(", {when}"), detail, robot, hint }
            }
            other => other,
        }
    }
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Returns an error naming `what` when any entry of `values` is NaN or infinite.
pub fn ensure_finite(values: &[f64], what: impl FnOnce() -> String) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what: what() })
    }
}
