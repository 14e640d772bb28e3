//! The text of a run's outputs: trajectory CSV, summary JSON, acceleration CSV.

use std::fmt::Write;

use crate::sim::{Backend, Run, Sample, SimConfig};
use crate::{RobotKind, Scenario};
use nalgebra::DVector;

const AXES: [&str; 3] = ["x", "y", "z"];

/// `t,robot,x,y,vx,vy` (3-D adds `z`, `vz`); a team with headings adds each robot's
/// `heading,v,omega` (zeros for a robot without).
pub fn trajectory_csv(samples: &[Sample], dim: usize) -> String {
    let mut out = String::from("t,robot");
    for prefix in ["", "v"] {
        for axis in &AXES[..dim] {
            write!(out, ",{prefix}{axis}").expect("writing to a String");
        }
    }
    let headed = samples.first().is_some_and(|s| !s.headings.is_empty());
    if headed {
        out.push_str(",heading,v,omega");
    }
    out.push('\n');
    for s in samples {
        for r in 0..s.q.len() / dim {
            write!(out, "{},{r}", s.t).expect("writing to a String");
            for v in s.q.rows(r * dim, dim).iter().chain(s.qd.rows(r * dim, dim).iter()) {
                write!(out, ",{v}").expect("writing to a String");
            }
            if headed {
                let [heading, v, omega] = s.headings[r];
                write!(out, ",{heading},{v},{omega}").expect("writing to a String");
            }
            out.push('\n');
        }
    }
    out
}

/// `robot,ax,ay` (3-D: `,az`) with 17 significant digits.
pub fn acceleration_csv(a: &DVector<f64>, dim: usize) -> String {
    let mut out = String::from("robot");
    for axis in &AXES[..dim] {
        write!(out, ",a{axis}").expect("writing to a String");
    }
    out.push('\n');
    for r in 0..a.len() / dim {
        write!(out, "{r}").expect("writing to a String");
        for v in a.rows(r * dim, dim).iter() {
            write!(out, ",{v:.16e}").expect("writing to a String");
        }
        out.push('\n');
    }
    out
}

/// What a run's summary is made of.
pub struct Summary<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The framework's name as reports give it.
    pub framework: &'a str,
    /// The backend.
    pub backend: Backend,
    /// The settings it ran with.
    pub config: &'a SimConfig,
    /// The run.
    pub run: &'a Run,
    /// The flags it was given.
    pub overrides: serde_json::Value,
    /// Warnings about it.
    pub warnings: &'a [String],
    /// Wall-clock seconds.
    pub wall_seconds: f64,
}

/// Each robot's kind by name, where some robot is not a point (else `None`).
fn robot_kinds(scenario: &Scenario) -> Option<Vec<&'static str>> {
    let kinds = scenario.kinds();
    kinds.iter().any(|k| *k != RobotKind::Point).then(|| kinds.iter().map(|k| k.name()).collect())
}

/// The run's summary as a JSON value (`summary.json` is it, pretty-printed).
pub fn summary_value(summary: &Summary) -> serde_json::Value {
    let Summary { scenario, framework, backend, config, run, overrides, warnings, wall_seconds } = summary;
    let (backend, wall_seconds) = (*backend, *wall_seconds);
    let m = &run.metrics;
    // The batched backends' iterative centralized solve (the reference solves directly).
    let solved = backend != Backend::Reference && *framework == "centralized";
    let summary = serde_json::json!({
        "scenario": scenario.name,
        "framework": framework,
        "backend": backend.to_string(),
        "device": run.device,
        "overrides": overrides,
        "divergence_bound": config.divergence_bound,
        "every": config.every,
        "robots": scenario.robots(),
        "dim": scenario.dim,
        "steps": m.steps,
        "dt": config.dt,
        "duration": config.dt * m.steps as f64,
        "integrator": config.integrator.to_string(),
        "min_pair_distance": m.min_pair_distance,
        "safety_distance": scenario.safety_distance(),
        "robot_kinds": robot_kinds(scenario),
        "collisions": m.collisions,
        "max_edge_error": m.max_edge_error,
        "mean_edge_error": m.mean_edge_error,
        "final_edge_error": m.final_edge_error,
        "final_goal_error": m.final_goal_error,
        "goals_reached": m.goals_reached,
        "time_to_goals": m.time_to_goals,
        "cutoff": scenario.cutoff(),
        "neighbours_max": m.neighbours_max,
        "neighbours_mean": m.neighbours_mean,
        "jerk_integral": m.jerk_integral,
        "lyapunov_initial": m.lyapunov_initial,
        "lyapunov_max_increase": m.lyapunov_max_increase,
        "limits_active": m.limits_active,
        "goal_advances": m.goal_advances,
        "cg_iterations_max": solved.then_some(m.cg_iterations_max),
        "cg_condition_max": solved.then_some(m.cg_condition_max),
        "cg_error_bound_max": solved.then_some(m.cg_error_bound_max),
        "cg_residual_max": solved.then_some(m.cg_residual_max),
        "warnings": warnings,
        "wall_seconds": wall_seconds,
    });
    summary
}

/// The run's outcome in one line, as a user reads it after the run: robots home (or goal
/// points reached, for cycling goals), collisions, the closest approach against `d_S`, and
/// the time simulated. For example `12 of 250 robots home (4.8 %), no collision, closest
/// approach 0.258 m (d_S 0.18 m), 60 s simulated`.
pub fn outcome(scenario: &Scenario, run: &Run, config: &SimConfig) -> String {
    let m = &run.metrics;
    let goals = scenario.goals();
    let cycling = goals.iter().filter(|(_, g)| matches!(g, crate::goal::Goal::Cycle { .. })).count();
    let mut parts = Vec::new();
    if cycling > 0 {
        parts.push(format!("{} goal points reached by {cycling} cycling robots", m.goal_advances));
    }
    let fixed = goals.len() - cycling;
    if fixed > 0 {
        let errors = scenario.goal_errors(run.samples.last().expect("a run keeps its last state"));
        let home = goals
            .iter()
            .zip(&errors)
            .filter(|((_, g), &e)| !matches!(g, crate::goal::Goal::Cycle { .. }) && e <= crate::sim::GOAL_REACHED)
            .count();
        let mut home_text = format!("{home} of {fixed} robots home ({:.1} %)", 100.0 * home as f64 / fixed as f64);
        if let Some(t) = m.time_to_goals {
            home_text.push_str(&format!(", all by {t:.2} s"));
        }
        parts.push(home_text);
    }
    match m.collisions {
        Some(0) => parts.push("no collision".into()),
        Some(1) => parts.push("1 pair came inside its safety distance".into()),
        Some(c) => parts.push(format!("{c} pairs came inside their safety distance")),
        None => {}
    }
    if let Some(d) = m.min_pair_distance {
        let against = scenario.safety_distance().map_or(String::new(), |s| format!(" (d_S {s} m)"));
        parts.push(format!("closest approach {d:.3} m{against}"));
    }
    parts.push(format!("{} s simulated", crate::sim::time_to_step_digits(config.dt * m.steps as f64, config.dt)));
    parts.join(", ")
}
