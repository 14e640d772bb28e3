//! What a picture shows of a scenario apart from its states: its teams (with their colours),
//! formation edges, goals, obstacles and safety distance. The figures and the viewer draw the
//! same parts.

use nalgebra::DVector;

use super::teams::{teams, Team};
use crate::goal::Goal;
use crate::scenario::Scenario;

/// The parts of a scenario's pictures.
pub(crate) struct Parts {
    /// The teams: the connected components of the formation edges, each with its colour.
    pub teams: Vec<Team>,
    /// Each robot's team, an index into `teams`.
    pub team_of: Vec<usize>,
    /// Formation edges `(i, j)`.
    pub edges: Vec<(usize, usize)>,
    /// The goals `(robot, goal)`, as first set.
    pub goals: Vec<(usize, Goal)>,
    /// Static obstacles `(centre, radius)`.
    pub obstacles: Vec<(DVector<f64>, f64)>,
    /// `d_S`, where the scenario avoids collisions.
    pub safety_distance: Option<f64>,
}

/// The parts of `scenario`'s pictures.
pub(crate) fn parts(scenario: &Scenario) -> Parts {
    let spec = scenario.metric_spec();
    let edges: Vec<(usize, usize)> = spec.edges.iter().map(|&(i, j, _)| (i, j)).collect();
    let teams = teams(scenario.robots(), edges.iter().copied());
    let mut team_of = vec![0; scenario.robots()];
    for (k, t) in teams.iter().enumerate() {
        for &r in &t.robots {
            team_of[r] = k;
        }
    }
    Parts {
        teams,
        team_of,
        edges,
        goals: scenario.goals(),
        obstacles: spec.obstacles.iter().map(|(_, c, r)| (c.clone(), *r)).collect(),
        safety_distance: scenario.safety_distance(),
    }
}
