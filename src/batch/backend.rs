//! One interface for every batched backend (the fast CPU pipeline and the GPU), and what is
//! written once against it: a lone evaluation and the checks that turn a backend's flags into
//! errors (a run is `simulate`'s, driven by the run loop).

use super::layout::BatchLayout;
use super::params::{Clock, RunParams};
use super::report::{CopyReport, Tallies};
use super::schedule::Pass;
use crate::error::{Error, Result};
use crate::real::Precision;
use crate::run::Backend;
use crate::team::Framework;

/// Floats per slot in the flat form every backend exports: `f_a (3), f_b (3), μ_a, μ_b, λ,
/// n (3)`. A slot's pullback into end `e` is `f_e` and the metric block `μ_e n nᵀ + λ I`; a
/// centralized pair also couples its two robots by `−μ_a n nᵀ`.
pub const SLOT: usize = 12;

/// Floats per robot RMP after the reduction, in flat form: `f (3)`, `M` as
/// `xx, xy, xz, yy, yz, zz`.
pub const ROBOT_RMP: usize = 9;

/// Where one copy's last centralized solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgReport {
    /// The most rounds a solve took.
    pub iterations: u32,
    /// Whether every solve reached `|r| ≤ tolerance |f|`.
    pub converged: bool,
    /// `|r| / |f|` at the end of the worst solve (the one with the largest error bound): the
    /// larger of the recursively updated residual and the true one, `f − M a`, recomputed.
    pub residual: f64,
    /// The worst solve's Lanczos condition estimate `κ̂` (SPEC §4.2).
    pub condition: f64,
    /// The worst solve's bound on the relative error of its accelerations,
    /// `κ̂ · max(|r|/|f|, ε)` with `ε` the rounding of the evaluated root system
    /// ([`BatchLayout::evaluation_epsilon`]); infinite where it did not converge.
    pub error_bound: f64,
    /// The robot with the largest acceleration in the worst solve.
    pub robot: usize,
}

/// The largest error bound a centralized solve may have: beyond it the answer is not
/// trusted and the run stops (SPEC §4.2).
pub const ERROR_BOUND_MAX: f64 = 0.1;

impl CgReport {
    /// `κ̂ · max(ρ, ε)` for a solve that converged, infinite for one that did not (or whose
    /// residual or estimate is not a number).
    pub fn bound(converged: bool, residual: f64, condition: f64, epsilon: f64) -> f64 {
        let bound = condition * residual.max(epsilon);
        if converged && residual.is_finite() && bound.is_finite() {
            bound
        } else {
            f64::INFINITY
        }
    }

    /// The report of a run whose worst solve is described by the arguments.
    pub fn new(iterations: u32, converged: bool, residual: f64, condition: f64, robot: u32, epsilon: f64) -> Self {
        let error_bound = Self::bound(converged, residual, condition, epsilon);
        Self { iterations, converged, residual, condition, error_bound, robot: robot as usize }
    }
}

/// A batched backend: the stages of `src/batch` on `B` copies of a laid-out team. Every
/// backend runs the same [`Pass`] schedule and reports flags that [`check`] turns into errors;
/// its stage buffers are [`StageBuffers`]' (test support).
pub trait BatchBackend: Send {
    /// Which backend, as reports name it.
    fn backend(&self) -> Backend;
    /// A line naming the backend and its device or scalar.
    fn describe(&self) -> String;
    /// The layout it runs.
    fn layout(&self) -> &BatchLayout;
    /// Sets what the next passes compute.
    fn configure(&mut self, run: &RunParams) -> Result<()>;
    /// Runs `passes` in order.
    fn run_passes(&mut self, passes: &[Pass]) -> Result<()>;
    /// Runs `steps` steps of the configured integrator.
    fn step(&mut self, steps: usize) -> Result<()>;
    /// Positions and velocities, `[B][N d]`.
    fn states(&mut self) -> Result<(Vec<f64>, Vec<f64>)>;
    /// Replaces the positions and velocities, `[B][N d]` each (to evaluate at a given state).
    fn set_states(&mut self, x: &[f64], v: &[f64]) -> Result<()>;
    /// Each robot's `(θ, v, ω)`, copy-major, where the layout has robots with headings; else
    /// empty.
    fn headings(&mut self) -> Result<Vec<[f64; 3]>>;
    /// The last evaluation's accelerations, `[B][N d]`.
    fn accelerations(&mut self) -> Result<Vec<f64>>;
    /// Robots `[B][N]` whose metric was singular in some evaluation (sticky).
    fn singular(&mut self) -> Result<Vec<bool>>;
    /// An error naming a robot that had more neighbours than the backend's neighbour lists
    /// hold in some evaluation so far (the GPU's have a fixed capacity; the CPU's grow).
    fn lists_fit(&mut self) -> Result<()>;
    /// Each copy's centralized solves since the last `configure`: the worst of them.
    fn cg(&mut self) -> Result<Vec<CgReport>>;
    /// What it accumulated over the run, for every copy, as it reads it back.
    fn tallies(&mut self) -> Result<Tallies>;
    /// The run's metrics per copy (its [`Tallies`], each copy's assembled once for every
    /// backend).
    fn report(&mut self) -> Result<Vec<CopyReport>> {
        let tallies = self.tallies()?;
        Ok(tallies.reports(self.layout()))
    }
    /// The clock.
    fn clock(&mut self) -> Result<Clock>;
    /// Bytes of the backend's own buffers (tables and states), for memory figures.
    fn memory_bytes(&self) -> usize;
    /// The scalar the pipeline computes in.
    fn precision(&self) -> Precision;
}

/// Test support: a backend's stage buffers in one flat form, read and replaced, so that a test
/// body runs two backends stage by stage, each stage on the other's output of the stage
/// before.
pub trait StageBuffers {
    /// The pair leaves' slots `[B P][SLOT]` (unary leaves are evaluated in the reduction).
    fn slots(&mut self) -> Result<Vec<f64>>;
    /// Replaces the leaf slots (to run later stages on given input).
    fn set_slots(&mut self, slots: &[f64]) -> Result<()>;
    /// The robot RMPs `[B N][ROBOT_RMP]`.
    fn rmps(&mut self) -> Result<Vec<f64>>;
    /// Replaces the robot RMPs.
    fn set_rmps(&mut self, rmps: &[f64]) -> Result<()>;
}

/// A batched backend whose stage buffers a test can read and replace.
pub trait InspectableBackend: BatchBackend + StageBuffers {}

impl<B: BatchBackend + StageBuffers> InspectableBackend for B {}

/// The worst of a backend's centralized solves over its copies: the most rounds, the largest
/// condition estimate and the largest error bound (SPEC §4.2).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolveQuality {
    /// The most conjugate-gradient rounds a solve took.
    pub rounds: u32,
    /// The largest Lanczos condition estimate of a worst solve.
    pub condition: f64,
    /// The largest error bound.
    pub error_bound: f64,
    /// The largest final relative residual `|f − M a| / |f|` (float64 where refined).
    pub residual: f64,
}

impl SolveQuality {
    /// The worse of `self` and `other`, entry by entry.
    pub fn max(self, other: SolveQuality) -> SolveQuality {
        SolveQuality {
            rounds: self.rounds.max(other.rounds),
            condition: self.condition.max(other.condition),
            error_bound: self.error_bound.max(other.error_bound),
            residual: self.residual.max(other.residual),
        }
    }
}

/// Turns a backend's flags into errors: a centralized solve that stopped short, or whose
/// error bound exceeds [`ERROR_BOUND_MAX`], is [`Error::IllConditioned`] with its rounds,
/// residual and condition estimate (first: the states it leaves behind can make metrics
/// singular later in the same readback interval); a singular metric names the robot. Returns
/// the worst solve's quality (zero for the forest).
pub fn check(backend: &mut dyn BatchBackend, framework: Framework) -> Result<SolveQuality> {
    let batch = backend.layout().batch;
    let (failures, worst) = failures(backend, framework)?;
    match failures.into_iter().enumerate().find_map(|(b, e)| e.map(|e| (b, e))) {
        Some((b, e)) if batch > 1 => Err(e.during(&format!("batch copy {b}"))),
        Some((_, e)) => Err(e),
        None => Ok(worst),
    }
}

/// Each copy's failure so far as [`check`] words it (`None` where it has none), and the worst
/// solve's quality; an error where the backend's neighbour lists ran out of room.
pub fn failures(backend: &mut dyn BatchBackend, framework: Framework) -> Result<(Vec<Option<Error>>, SolveQuality)> {
    backend.lists_fit()?;
    let (batch, robots) = (backend.layout().batch, backend.layout().robots);
    let mut failures: Vec<Option<Error>> = (0..batch).map(|_| None).collect();
    let mut worst = SolveQuality::default();
    if framework == Framework::Centralized {
        for (b, s) in backend.cg()?.iter().enumerate() {
            let quality = SolveQuality {
                rounds: s.iterations,
                condition: s.condition,
                error_bound: s.error_bound,
                residual: s.residual,
            };
            worst = worst.max(quality);
            if s.error_bound > ERROR_BOUND_MAX {
                failures[b] = Some(ill_conditioned(backend.backend(), backend.precision(), s));
            }
        }
    }
    let singular = backend.singular()?;
    for (b, failure) in failures.iter_mut().enumerate() {
        if let (None, Some(r)) = (&failure, singular[b * robots..(b + 1) * robots].iter().position(|&s| s)) {
            *failure = Some(Error::SingularMetric {
                node: format!("robot {r} (on the {} backend)", backend.backend()),
                cause: None,
            });
        }
    }
    Ok((failures, worst))
}

/// The error of a centralized solve whose answer is not trusted.
fn ill_conditioned(backend: Backend, precision: Precision, s: &CgReport) -> Error {
    let detail = if s.converged {
        format!(
            "the condition estimate {:.2e} and relative residual {:.2e} allow a relative error up to {:.2e} in the accelerations (at most {ERROR_BOUND_MAX} is accepted)",
            s.condition, s.residual, s.error_bound
        )
    } else {
        format!(
            "conjugate gradients stopped at relative residual {:.2e} after {} rounds (condition estimate {:.2e})",
            s.residual, s.iterations, s.condition
        )
    };
    let hint = match (backend, precision) {
        (Backend::Gpu, Precision::F32) => format!(
            "the GPU's f32 solve cannot resolve this team's coupled metric: use {} where the adapter has it, {} (float64) or {}",
            crate::frontend::suggest("precision", "f64"),
            crate::frontend::suggest("backend", "cpu"),
            crate::frontend::suggest("framework", "decentralized")
        ),
        _ => format!(
            "use {} (a direct float64 solve) or {}",
            crate::frontend::suggest("backend", "reference"),
            crate::frontend::suggest("framework", "decentralized")
        ),
    };
    Error::IllConditioned { backend: backend.to_string(), when: String::new(), detail, robot: s.robot, hint }
}

/// The accelerations of every copy of `layout` at its states and time `t`, resolved on
/// `backend`, `[B][N d]`.
pub fn accelerations(backend: &mut dyn BatchBackend, framework: Framework, t: f64) -> Result<Vec<f64>> {
    solve(backend, framework, t).map(|(a, _)| a)
}

/// [`accelerations`], with the quality of the centralized solves that gave them.
pub fn solve(backend: &mut dyn BatchBackend, framework: Framework, t: f64) -> Result<(Vec<f64>, SolveQuality)> {
    let run = RunParams::at(backend.layout(), framework, t);
    backend.configure(&run)?;
    backend.run_passes(&Pass::evaluation(framework))?;
    let quality = check(backend, framework)?;
    Ok((backend.accelerations()?, quality))
}
