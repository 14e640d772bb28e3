//! Scenarios: the TOML file format users write, its validation, and the paper's built-in
//! scenarios of SPEC §7 (shipped as files under `scenarios/`).

mod build;
mod builtin;
mod context;
mod kinds;
mod montecarlo;
mod names;
mod schema;
mod sized;

pub use builtin::BUILTINS;
pub use montecarlo::{MonteCarlo, Noise, Vary, TEMPLATE as MONTECARLO_TEMPLATE};
pub use sized::{Size, SIZED};

use std::path::Path;

use nalgebra::DVector;

use crate::batch::Precision;
use crate::error::{Error, Result};
use crate::frontend::{param, suggest};
use crate::goal::Goal;
use crate::sim::{simulate_keeping, Backend, Integrator, Limits, MetricSpec, Policy, Run, SimConfig, TeamPolicy};
use crate::team::{Framework, PotentialController, RobotKind, Subtask, Team};

/// Robot-states a run keeps by default ([`Scenario::trajectory_every`]).
pub const TRAJECTORY_STATES: usize = 200_000;

/// Every built-in's name: the paper's, then the sized ones.
fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTINS.iter().map(|b| b.0).chain(SIZED.iter().map(|s| s.0))
}

fn unknown_builtin(name: &str) -> Error {
    let message = match names::nearest(name, builtin_names()) {
        Some(n) => format!("no built-in scenario `{name}`; did you mean `{n}`?"),
        None => format!("no built-in scenario `{name}`; built-ins: {}", builtin_names().collect::<Vec<_>>().join(", ")),
    };
    Error::Invalid { what: "scenario name".into(), message }
}

/// A size, a seed or the paper's leaves are an error for `name`, which is not a sized built-in.
fn fixed_size(name: &str, size: &Size) -> Result<()> {
    let given = [(size.robots.is_some(), "robots"), (size.seed.is_some(), "seed"), (size.paper_leaves, "paper_leaves")];
    match given.into_iter().find(|f| f.0) {
        None => Ok(()),
        Some((_, flag)) => Err(Error::Invalid {
            what: param(flag),
            message: format!(
                "`{name}` is not a sized built-in; {} applies to: {}",
                param(flag),
                SIZED.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
            ),
        }),
    }
}

/// What drives the robots of a scenario.
#[derive(Debug, Clone)]
pub enum Controller {
    /// RMP leaves, resolved by centralized RMPflow or the forest.
    Rmp(Team),
    /// The potential-based baseline of SPEC §3.8.
    Potential(PotentialController),
}

/// A validated scenario: the team, its initial state and how to simulate it.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The built-in's name or the file's stem.
    pub name: String,
    /// The file's `description`.
    pub description: Option<String>,
    /// The framework the file asks for.
    pub framework: Framework,
    /// Dimension `d`.
    pub dim: usize,
    /// Time step, s.
    pub dt: f64,
    /// Duration, s.
    pub duration: f64,
    /// The integrator.
    pub integrator: Integrator,
    /// Speed and acceleration limits.
    pub limits: Limits,
    /// Initial positions, flat.
    pub positions: DVector<f64>,
    /// Initial velocities, flat.
    pub velocities: DVector<f64>,
    /// Each robot's radius, m, where every robot gives one (the plots and the viewer draw
    /// robots at their sizes then, and a pair is inside when closer than `r_i + r_j`).
    pub radii: Option<Vec<f64>>,
    /// The leaves or the baseline controller.
    pub controller: Controller,
    /// The file's `[montecarlo]` table: how rollouts of a Monte Carlo study differ.
    pub montecarlo: Option<MonteCarlo>,
}

/// Overrides of a scenario's settings for one run (the CLI's flags).
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Framework instead of the file's.
    pub framework: Option<Framework>,
    /// Integrator instead of the file's.
    pub integrator: Option<Integrator>,
    /// Time step instead of the file's.
    pub dt: Option<f64>,
    /// Duration instead of the file's.
    pub duration: Option<f64>,
    /// Keep every k-th state (default 1).
    pub every: Option<usize>,
    /// Keep every k-th state for the plot (default: [`Scenario::plot_every`]).
    pub plot_every: Option<usize>,
    /// Where to run (default the CPU).
    pub backend: Backend,
    /// The divergence bound in metres instead of the default ([`Scenario::divergence_bound`]).
    pub divergence_bound: Option<f64>,
    /// The batched backends' scalar instead of their default ([`crate::batch::open`]).
    pub precision: Option<Precision>,
}

/// The reference computes in float64 only: asking it for another precision is an error.
pub(crate) fn reference_precision(precision: Option<Precision>) -> Result<()> {
    match precision {
        None | Some(Precision::F64) => Ok(()),
        Some(p) => Err(Error::Invalid {
            what: param("precision"),
            message: format!(
                "the reference computes in f64 only, not {p}: use {} or {} for {p}",
                suggest("backend", "cpu"),
                suggest("backend", "gpu")
            ),
        }),
    }
}

impl Scenario {
    /// Parses and validates scenario text; `source_name` names it in errors.
    ///
    /// ```
    /// let err = swarm_rmp::Scenario::parse("dim = 4", "bad.toml", "bad").unwrap_err();
    /// assert!(err.to_string().contains("bad.toml"));
    /// ```
    pub fn parse(text: &str, source_name: &str, name: &str) -> Result<Self> {
        let file: schema::File = toml::from_str(text).map_err(|e| {
            let message = e.to_string().trim_end().to_string();
            let message = match names::suggestion(&message) {
                Some(hint) => format!("{message}; {hint}"),
                None => message,
            };
            Error::Scenario { source_name: source_name.to_string(), message }
        })?;
        build::build(&context::Context { text, source_name }, name, file)
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let name = path.file_stem().map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
        Self::parse(&text, &path.display().to_string(), &name)
    }

    /// A built-in scenario by name (see [`BUILTINS`]).
    pub fn builtin(name: &str) -> Result<Self> {
        if let Some(s) = sized::scenario(name, &Size::default())? {
            return Ok(s);
        }
        let text = builtin::text(name).ok_or_else(|| unknown_builtin(name))?;
        Self::parse(text, &format!("built-in {name}"), name)
    }

    /// A built-in by name, or else a file by path. A name that looks like a path (with a `/`
    /// or a `.toml` ending) and is not there is "file not found"; any other unknown name lists
    /// the built-ins, with the nearest first when one is close.
    pub fn find(name_or_path: &str) -> Result<Self> {
        let path = Path::new(name_or_path);
        let built_in = builtin_names().any(|n| n == name_or_path);
        if built_in {
            return Self::builtin(name_or_path);
        }
        if path.exists() {
            return Self::load(path);
        }
        if name_or_path.contains('/') || name_or_path.ends_with(".toml") {
            return Err(Error::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "scenario file not found"),
            });
        }
        match names::nearest(name_or_path, builtin_names()) {
            Some(n) => Err(Error::Invalid {
                what: "scenario name".into(),
                message: format!("no built-in scenario `{name_or_path}` and no such file; did you mean `{n}`?"),
            }),
            None => Self::builtin(name_or_path),
        }
    }

    /// [`Scenario::find`], or a sized built-in ([`SIZED`]) of `size` (its defaults where a
    /// field is `None`). A size, a seed or the paper's leaves for a fixed built-in or a file
    /// is an error naming it.
    pub fn find_sized(name_or_path: &str, size: &Size) -> Result<Self> {
        match sized::scenario(name_or_path, size)? {
            Some(s) => Ok(s),
            None => fixed_size(name_or_path, size).and_then(|_| Self::find(name_or_path)),
        }
    }

    /// The scenario file a built-in equals: a fixed built-in's text, or a sized one's
    /// generated for `size`.
    pub fn builtin_text(name: &str, size: &Size) -> Result<String> {
        if let Some(text) = sized::toml(name, size)? {
            return Ok(text);
        }
        let text = builtin::text(name).ok_or_else(|| unknown_builtin(name))?;
        fixed_size(name, size).map(|_| text.to_string())
    }

    /// The team of an RMP scenario.
    pub fn team(&self) -> Option<&Team> {
        match &self.controller {
            Controller::Rmp(team) => Some(team),
            Controller::Potential(_) => None,
        }
    }

    /// Each robot's kind (all points for the potential-based baseline).
    pub fn kinds(&self) -> Vec<RobotKind> {
        match &self.controller {
            Controller::Rmp(team) => team.kinds().to_vec(),
            Controller::Potential(_) => vec![RobotKind::Point; self.robots()],
        }
    }

    /// Number of robots.
    pub fn robots(&self) -> usize {
        self.positions.len() / self.dim
    }

    /// The framework's name as reports give it: the RMP framework, or `potential` for the
    /// baseline controller.
    pub fn framework_name(&self, framework: Framework) -> String {
        match self.controller {
            Controller::Rmp(_) => framework.to_string(),
            Controller::Potential(_) => "potential".into(),
        }
    }

    /// The policy to simulate.
    pub fn policy(&self, framework: Framework) -> Box<dyn Policy + Send> {
        match &self.controller {
            Controller::Rmp(team) => Box::new(TeamPolicy { team: team.clone(), framework }),
            Controller::Potential(p) => Box::new(p.clone()),
        }
    }

    /// The resolved accelerations at the initial state.
    pub fn initial_acceleration(&self, framework: Framework) -> Result<DVector<f64>> {
        self.policy(framework).acceleration(&self.positions, &self.velocities, 0.0)
    }

    /// The resolved accelerations at the initial state on `backend`, in its default precision
    /// ([`crate::batch::open`]).
    pub fn initial_acceleration_on(&self, framework: Framework, backend: Backend) -> Result<DVector<f64>> {
        self.initial_solve_on(framework, backend, None).map(|(a, _)| a)
    }

    /// [`Scenario::initial_acceleration_on`] in `precision` (batched backends only), with the
    /// quality of a batched backend's centralized solve (`None` for the reference's direct
    /// solve).
    pub fn initial_solve_on(
        &self,
        framework: Framework,
        backend: Backend,
        precision: Option<Precision>,
    ) -> Result<(DVector<f64>, Option<crate::batch::SolveQuality>)> {
        match backend {
            Backend::Reference => {
                reference_precision(precision)?;
                Ok((self.initial_acceleration(framework)?, None))
            }
            batched => crate::batch::solve_on(
                batched,
                precision,
                &self.batched_team()?,
                framework,
                &self.positions,
                &self.velocities,
                0.0,
            )
            .map(|(a, quality)| (a, Some(quality))),
        }
    }

    /// The team the batched backends run: the scenario's own, or for the potential-based
    /// baseline the RMPb team that reproduces it exactly (SPEC §3.8, §8.1: linear `E`, `c = α = 1`).
    pub(crate) fn batched_team(&self) -> Result<Team> {
        match &self.controller {
            Controller::Rmp(team) => Ok(team.clone()),
            Controller::Potential(p) => p.as_rmpb_team(),
        }
    }

    /// The goals `(robot, goal)` of the team, as first set.
    pub fn goals(&self) -> Vec<(usize, Goal)> {
        self.team().map_or_else(Vec::new, |t| {
            t.subtasks().iter().filter_map(|s| s.goal().map(|g| (s.robots()[0], g.clone()))).collect()
        })
    }

    /// Warnings about a finished run that a user would otherwise miss: robots that started
    /// near their safety distance ([`crate::sim::NEAR`]); and a team that barely moved although
    /// its goals are far (its robots' largest displacement under 1% of their largest initial
    /// distance to a goal, at least 1 cm), which usually means over-damping, or else one that
    /// jammed.
    pub fn warnings(&self, run: &Run) -> Vec<String> {
        let Some(first) = run.samples.first() else { return Vec::new() };
        let near = self.metric_spec().check_start(&first.q).ok().flatten();
        let start = near.map(|p| crate::sim::near_words(&p));
        start.into_iter().chain(self.motion_warning(run)).collect()
    }

    /// The warning about how the team moved, if any (see [`Scenario::warnings`]).
    fn motion_warning(&self, run: &Run) -> Option<String> {
        let (first, last) = (run.samples.first()?, run.samples.last()?);
        let d = self.dim;
        let duration = last.t - first.t;
        let moved =
            (0..self.robots()).map(|r| (last.q.rows(r * d, d) - first.q.rows(r * d, d)).norm()).fold(0.0, f64::max);
        let speed = |r: usize| last.qd.rows(r * d, d).norm();
        let fastest = (0..self.robots()).map(speed).fold(0.0, f64::max);
        let goals = self.goals();
        let far = self.goal_errors(first).into_iter().fold(0.0, f64::max);
        // A team that is still speeding up at the end (its speed more than twice its mean
        // speed over the run) was stopped early, not damped.
        let accelerating = duration > 0.0 && fastest > 2.0 * moved / duration;
        if far >= 0.01 && moved < 0.01 * far && !accelerating {
            return Some(format!(
                "the team barely moved: no robot went farther than {moved:.2e} m in {duration:.3} s, while a goal was {far:.3} m away; the leaves may over-damp the robots (in the RMP-forest, stiff and strongly damped edges damp each robot's own velocity)"
            ));
        }
        // A jam: robots with fixed goals not home at the end, slowing down, at a pace over the
        // run's last quarter that would take them more than three runs to get there.
        let fixed: Vec<usize> = (0..goals.len()).filter(|&k| matches!(goals[k].1, Goal::Fixed(_))).collect();
        let at_end = self.goal_errors(last);
        let away: Vec<usize> = fixed.iter().copied().filter(|&k| at_end[k] > crate::sim::GOAL_REACHED).collect();
        let quarter = run.track.iter().rev().find(|s| s.t <= first.t + 0.75 * duration).unwrap_or(first);
        let mean_error = |errors: &[f64]| away.iter().map(|&k| errors[k]).sum::<f64>() / away.len().max(1) as f64;
        let (then, now) = (mean_error(&self.goal_errors(quarter)), mean_error(&at_end));
        let pace = (then - now) / (last.t - quarter.t).max(f64::MIN_POSITIVE);
        let earlier = (mean_error(&self.goal_errors(first)) - then) / (quarter.t - first.t).max(f64::MIN_POSITIVE);
        let slowing = pace < earlier;
        let jammed = !away.is_empty() && last.t > quarter.t && slowing && now > 3.0 * duration * pace;
        jammed.then(|| {
            format!(
                "jammed: {} of {} robots with goals are not home at the end ({now:.2} m away on average), and over the run's last quarter they came {:.1e} m/s closer, too slowly to get there in three more such runs",
                away.len(),
                fixed.len(),
                pace.max(0.0)
            )
        })
    }

    /// Each goal leaf's distance from its robot to its goal at `state`, in the order of
    /// [`Scenario::goals`] (none without a team).
    pub(crate) fn goal_errors(&self, state: &crate::sim::Sample) -> Vec<f64> {
        self.team().map_or_else(Vec::new, |t| t.goal_errors(&state.q, state.t))
    }

    /// What the metrics of a run watch.
    pub fn metric_spec(&self) -> MetricSpec {
        let mut spec = MetricSpec { dim: self.dim, robots: self.robots(), ..Default::default() };
        match &self.controller {
            Controller::Potential(p) => spec.edges = p.edges().to_vec(),
            Controller::Rmp(team) => {
                spec.neighbours = team.neighbour_collision().cloned();
                for s in team.subtasks() {
                    match s {
                        Subtask::Collision { pair, safety_distance, .. } => {
                            spec.collision_pairs.push((pair[0], pair[1], *safety_distance))
                        }
                        Subtask::Obstacle { robot, center, radius, .. } => {
                            spec.obstacles.push((*robot, center.clone(), *radius))
                        }
                        _ => spec.edges.extend(s.edge()),
                    }
                }
            }
        }
        spec
    }

    /// The smallest safety distance of the collision leaves, if any.
    pub fn safety_distance(&self) -> Option<f64> {
        let spec = self.metric_spec();
        let pairs = spec.collision_pairs.iter().map(|p| p.2);
        pairs.chain(spec.neighbours.map(|nc| nc.smallest_safety_distance())).reduce(f64::min)
    }

    /// The default divergence bound (SPEC-free, this crate's rule): a robot more than 1,000
    /// times the scenario's extent from the origin — the farthest initial position or goal
    /// point, at least 1 m — has left any meaningful motion.
    pub fn divergence_bound(&self) -> f64 {
        let d = self.dim;
        let positions = (0..self.robots()).map(|r| self.positions.rows(r * d, d).norm());
        let goals = self.goals().into_iter().flat_map(|(_, g)| match g {
            Goal::Fixed(p) => vec![p.norm()],
            Goal::Circle { center, radius, .. } => vec![center.norm() + radius],
            Goal::Cycle { points, .. } => points.iter().map(|p| p.norm()).collect(),
        });
        1e3 * positions.chain(goals).fold(1.0, f64::max)
    }

    /// The framework a run uses: the file's, or the one asked for. The potential-based baseline
    /// has none, so asking for one there is an error rather than silently ignored.
    pub fn run_framework(&self, options: &RunOptions) -> Result<Framework> {
        match (&self.controller, options.framework) {
            (Controller::Potential(_), Some(f)) => Err(Error::Invalid {
                what: "framework".into(),
                message: format!(
                    "`{}` runs the degree-normalized potential-based baseline, not RMPflow: {} does not apply to it",
                    self.name,
                    suggest("framework", f)
                ),
            }),
            (_, f) => Ok(f.unwrap_or(self.framework)),
        }
    }

    /// The simulation settings with `options` applied.
    pub fn sim_config(&self, options: &RunOptions) -> Result<SimConfig> {
        let dt = options.dt.unwrap_or(self.dt);
        let duration = options.duration.unwrap_or(self.duration);
        for (key, v) in [("dt", dt), ("duration", duration)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Invalid {
                    what: key.into(),
                    message: format!("must be a positive number, got {v}"),
                });
            }
        }
        if options.every == Some(0) {
            return Err(Error::Invalid { what: "every".into(), message: "must be at least 1".into() });
        }
        if options.plot_every == Some(0) {
            return Err(Error::Invalid { what: "plot every".into(), message: "must be at least 1".into() });
        }
        let divergence_bound = options.divergence_bound.unwrap_or_else(|| self.divergence_bound());
        if !(divergence_bound.is_finite() && divergence_bound > 0.0) {
            return Err(Error::Invalid {
                what: "divergence bound".into(),
                message: format!("must be a positive number of metres, got {divergence_bound}"),
            });
        }
        let exact = duration / dt;
        let steps = exact.round() as usize;
        if steps == 0 {
            return Err(Error::Invalid {
                what: "duration".into(),
                message: format!("{duration} s is shorter than one step of dt = {dt} s: nothing would run"),
            });
        }
        if (exact - steps as f64).abs() > 1e-6 * exact.max(1.0) {
            return Err(Error::Invalid {
                what: "duration".into(),
                message: format!(
                    "{duration} s is not a whole number of steps of dt = {dt} s ({exact:.3} steps): use {} or a dt that divides it",
                    suggest("duration", crate::sim::time_to_step_digits(steps as f64 * dt, dt))
                ),
            });
        }
        Ok(SimConfig {
            dim: self.dim,
            dt,
            steps,
            integrator: options.integrator.unwrap_or(self.integrator),
            limits: self.limits,
            every: options.every.unwrap_or_else(|| self.trajectory_every(steps)),
            plot_every: options.plot_every.unwrap_or_else(|| self.plot_every(steps)),
            divergence_bound: Some(divergence_bound),
        })
    }

    /// The default trajectory rate for a run of `steps` steps: every state, or for a swarm
    /// every `k`-th, so that about [`TRAJECTORY_STATES`] robot-states are kept (about 20 MB of
    /// `trajectory.csv` in 2-D), and at least the first and the last state.
    pub fn trajectory_every(&self, steps: usize) -> usize {
        let states = (TRAJECTORY_STATES / self.robots().max(1)).max(2);
        steps.div_ceil(states).max(1)
    }

    /// The default plot rate for a run of `steps` steps: at most 4,000 states per robot and
    /// 2·10⁶ positions in all, which keeps a smooth path at a quarter-pixel tolerance.
    pub fn plot_every(&self, steps: usize) -> usize {
        let states = (2_000_000 / self.robots().max(1)).clamp(2, 4000);
        steps.div_ceil(states).max(1)
    }

    /// Simulates the scenario; `on_step` is told each completed step (and may stop the run:
    /// [`crate::sim::OnStep`]).
    pub fn run(&self, options: &RunOptions, on_step: impl crate::sim::OnStep) -> Result<Run> {
        self.run_keeping(options, on_step).map_err(|stopped| *stopped.error)
    }

    /// [`Scenario::run`], which on an error keeps the states kept before it
    /// ([`crate::sim::Stopped`]; [`Scenario::partial_run`] makes them a run to watch).
    pub fn run_keeping(
        &self,
        options: &RunOptions,
        on_step: impl crate::sim::OnStep,
    ) -> std::result::Result<Run, crate::sim::Stopped> {
        let config = self.sim_config(options)?;
        let framework = self.run_framework(options)?;
        self.metric_spec().check_start(&self.positions)?;
        let (q0, qd0) = (self.positions.clone(), self.velocities.clone());
        let mut run = match options.backend {
            Backend::Reference => {
                reference_precision(options.precision)?;
                simulate_keeping(self.policy(framework).as_mut(), &config, &self.metric_spec(), q0, qd0, on_step)
            }
            batched => {
                let team = self.batched_team()?;
                let layout = crate::batch::BatchLayout::new(&team, &[(q0, qd0)])?;
                let mut backend = crate::batch::open(batched, layout, framework, config.integrator, options.precision)?;
                crate::batch::simulate_keeping(
                    backend.as_mut(),
                    &team,
                    framework,
                    &config,
                    &self.metric_spec(),
                    on_step,
                )
            }
        }?;
        run.metrics.time_to_goals = self.time_to_goals(&run);
        Ok(run)
    }

    /// The run up to the error that stopped it ([`crate::sim::Stopped::partial`]): its kept
    /// states, the metrics over them, the goal errors and the time to goals at its last kept
    /// state; `None` where nothing was kept.
    pub fn partial_run(&self, stopped: &crate::sim::Stopped, dt: f64) -> Option<Run> {
        let mut run = stopped.partial(&self.metric_spec(), dt, |s| self.goal_errors(s))?;
        run.metrics.time_to_goals = self.time_to_goals(&run);
        Some(run)
    }

    /// The first time among the run's kept states (trajectory and plot track) at which every
    /// goal leaf's robot was within [`crate::sim::GOAL_REACHED`] of its goal; `None` if never,
    /// without goals, or where a goal cycles (it has no single place to reach).
    pub(crate) fn time_to_goals(&self, run: &Run) -> Option<f64> {
        let team = self.team()?;
        let goals = self.goals();
        if goals.is_empty() || goals.iter().any(|(_, g)| matches!(g, Goal::Cycle { .. })) {
            return None;
        }
        let mut kept: Vec<&crate::sim::Sample> = run.samples.iter().chain(&run.track).collect();
        kept.sort_by(|a, b| a.t.total_cmp(&b.t));
        kept.iter().find(|s| team.goal_errors(&s.q, s.t).iter().all(|&e| e <= crate::sim::GOAL_REACHED)).map(|s| s.t)
    }

    /// The collision cutoff of SPEC §3.2.1 (the smallest, where leaves differ), if any leaf
    /// has one.
    pub fn cutoff(&self) -> Option<f64> {
        let team = self.team()?;
        let neighbours = team.neighbour_collision().map(|nc| nc.cutoff());
        let listed = team.subtasks().iter().filter_map(|s| match s {
            Subtask::Collision { leaf, .. } | Subtask::Obstacle { leaf, .. } => leaf.taper.map(|t| t.cutoff),
            _ => None,
        });
        listed.chain(neighbours).reduce(f64::min)
    }
}
