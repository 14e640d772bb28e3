//! A run's outputs, the same whoever asks for them (the `run` command, the Python package):
//! its summary, trajectory and plots as text and bytes ([`RunOutputs`]), written whole or not
//! at all ([`files`]).

pub mod files;
mod npz;
pub mod text;

use crate::scenario::RunOptions;
use crate::sim::Run;
use crate::{Error, Result, Scenario};

/// The files of a finished run and the warnings that go with it.
#[derive(Debug, Clone)]
pub struct RunOutputs {
    /// `summary.json`.
    pub summary: String,
    /// `trajectory.csv`, `trajectory.npz`, `summary.json`, `plot.svg`, `plot.png` and
    /// `viewer.html`, by name.
    pub files: Vec<(&'static str, Vec<u8>)>,
    /// What a user would otherwise miss about the run (also in the summary).
    pub warnings: Vec<String>,
    /// The outcome in one line ([`text::outcome`]).
    pub outcome: String,
}

/// The flags a run was given, as `summary.json` records them under `"overrides"`: `robots`,
/// `seed` and `paper_leaves` are a sized built-in's (`None` and `false` for others).
pub fn overrides(options: &RunOptions, size: &crate::scenario::Size) -> serde_json::Value {
    serde_json::json!({
        "duration": options.duration,
        "dt": options.dt,
        "integrator": options.integrator.map(|i| i.to_string()),
        "framework": options.framework.map(|f| f.to_string()),
        "every": options.every,
        "plot_every": options.plot_every,
        "divergence_bound": options.divergence_bound,
        "precision": options.precision.map(|p| p.to_string()),
        "robots": size.robots,
        "seed": size.seed,
        "paper_leaves": size.paper_leaves,
    })
}

impl RunOutputs {
    /// The outputs of `run`, a run of `scenario` with `options` that took `wall_seconds`;
    /// `overrides` as [`overrides`] gives them.
    pub fn new(
        scenario: &Scenario,
        options: &RunOptions,
        overrides: serde_json::Value,
        run: &Run,
        wall_seconds: f64,
    ) -> Result<Self> {
        Self::with_failure(scenario, options, overrides, run, wall_seconds, None)
    }

    /// The outputs of a run that an error stopped: `run` is what it kept before it
    /// ([`Scenario::partial_run`]), `failure` the error as words. Its summary records the
    /// failure under `"failure"`, its warnings and outcome say it, and its viewer and plot show
    /// the states that led to it.
    pub fn stopped(
        scenario: &Scenario,
        options: &RunOptions,
        overrides: serde_json::Value,
        run: &Run,
        wall_seconds: f64,
        failure: &str,
    ) -> Result<Self> {
        Self::with_failure(scenario, options, overrides, run, wall_seconds, Some(failure))
    }

    /// The outputs of a run that `ended`: completed ([`RunOutputs::new`]), or stopped by an
    /// error, then up to it ([`Scenario::partial_run`], [`RunOutputs::stopped`]) with the
    /// error beside them — where its plot track kept at least `kept_at_least` states, else the
    /// error alone. The run whose outputs they are comes back with them.
    pub fn ended(
        scenario: &Scenario,
        options: &RunOptions,
        overrides: serde_json::Value,
        ended: std::result::Result<Run, crate::sim::Stopped>,
        wall_seconds: f64,
        kept_at_least: usize,
    ) -> Result<(Run, Self, Option<Error>)> {
        match ended {
            Ok(run) => {
                let outputs = Self::new(scenario, options, overrides, &run, wall_seconds)?;
                Ok((run, outputs, None))
            }
            Err(stopped) => {
                let dt = scenario.sim_config(options)?.dt;
                let partial = scenario.partial_run(&stopped, dt).filter(|r| r.track.len() >= kept_at_least);
                let Some(run) = partial else { return Err(*stopped.error) };
                let failure = stopped.error.render(crate::frontend::Frontend::Plain);
                let outputs = Self::stopped(scenario, options, overrides, &run, wall_seconds, &failure)?;
                Ok((run, outputs, Some(*stopped.error)))
            }
        }
    }

    fn with_failure(
        scenario: &Scenario,
        options: &RunOptions,
        overrides: serde_json::Value,
        run: &Run,
        wall_seconds: f64,
        failure: Option<&str>,
    ) -> Result<Self> {
        let config = scenario.sim_config(options)?;
        let framework = scenario.framework_name(scenario.run_framework(options)?);
        let plot = crate::plot::svg(scenario, &framework, &run.track);
        let png = crate::plot::png(&plot).map_err(|message| Error::Invalid { what: "plot".into(), message })?;
        let mut warnings = scenario.warnings(run);
        if let Some(failure) = failure {
            let last = run.samples.iter().chain(&run.track).map(|s| s.t).fold(0.0, f64::max);
            let at = crate::sim::time_to_step_digits(last, config.dt);
            warnings.insert(0, format!("the run failed: {failure}; these files hold its states up to t = {at} s, the last kept before the failure, and its figures are over those states"));
        }
        if png.without_text {
            warnings.push("no system font was found: plot.png has no text (plot.svg has it)".into());
        }
        let mut summary_value = text::summary_value(&text::Summary {
            scenario,
            framework: &framework,
            backend: options.backend,
            config: &config,
            run,
            overrides,
            warnings: &warnings,
            wall_seconds,
        });
        if let (Some(failure), Some(map)) = (failure, summary_value.as_object_mut()) {
            map.insert("failure".into(), failure.into());
        }
        let summary = serde_json::to_string_pretty(&summary_value).expect("a JSON value serializes");
        let io = |source| Error::Io { path: "trajectory.npz".into(), source };
        let title = format!("{} ({framework})", scenario.name);
        let viewer = crate::viewer::html(scenario, &title, &run.track, &summary_value);
        let files = vec![
            ("trajectory.csv", text::trajectory_csv(&run.samples, scenario.dim).into_bytes()),
            ("trajectory.npz", npz::trajectory_npz(&run.samples, scenario.robots(), scenario.dim).map_err(io)?),
            ("summary.json", summary.clone().into_bytes()),
            ("plot.svg", plot.into_bytes()),
            ("plot.png", png.bytes),
            ("viewer.html", viewer.into_bytes()),
        ];
        let outcome = text::outcome(scenario, run, &config);
        let outcome = match failure {
            Some(_) => format!("failed, states kept up to its failure: {outcome}"),
            None => outcome,
        };
        Ok(Self { summary, files, warnings, outcome })
    }
}
