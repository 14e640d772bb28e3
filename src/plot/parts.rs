//! What a picture shows of a scenario apart from its states: its teams, each robot's colour,
//! formation edges, leaders, goals, obstacles and safety distance. The figures and the viewer draw the
//! same parts.
//!
//! A robot has its team's colour, except in a swarm of more than [`NAMED_TEAMS`] robots in no
//! formation, where a legend line per robot would say nothing and ten colours would repeat:
//! there each robot is coloured along a ramp of [`RAMP_HUES`] hues by the angle of its start
//! about the starts' centroid, so that where each robot came from stays readable.

use nalgebra::DVector;

use super::canvas::Colour;
use super::teams::{teams, Team};
use crate::goal::Goal;
use crate::scenario::Scenario;

/// Teams a legend names one by one.
pub(crate) const NAMED_TEAMS: usize = 12;
/// Hues of the start-angle ramp.
pub(crate) const RAMP_HUES: usize = 24;

/// The parts of a scenario's pictures.
pub(crate) struct Parts {
    /// Each robot's colour.
    pub colours: Vec<Colour>,
    /// Whether the colours follow the start-angle ramp (not the teams).
    pub ramp: bool,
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
    /// Each robot's radius, where every robot gives one (drawn at its size then).
    pub radii: Option<Vec<f64>>,
    /// The formations' leaders: robots with a goal in a team of several robots where some
    /// have none (the paper's leader 0 that the pentagon follows), ascending.
    pub leaders: Vec<usize>,
    /// Whether each robot has a heading (a unicycle, a look-ahead robot), drawn as a tick.
    pub headed: Vec<bool>,
}

/// The parts of `scenario`'s pictures.
pub(crate) fn parts(scenario: &Scenario) -> Parts {
    let spec = scenario.metric_spec();
    let edges: Vec<(usize, usize)> = spec.edges.iter().map(|&(i, j, _)| (i, j)).collect();
    let mut teams = teams(scenario.robots(), edges.iter().copied());
    let kinds = scenario.kinds();
    // Kinds by name: two unicycles facing two ways are one kind.
    if kinds.iter().any(|k| k.name() != kinds[0].name()) {
        for t in teams.iter_mut().filter(|t| t.robots.len() == 1) {
            t.kind = Some(kinds[t.robots[0]].name());
        }
    }
    let mut team_of = vec![0; scenario.robots()];
    for (k, t) in teams.iter().enumerate() {
        for &r in &t.robots {
            team_of[r] = k;
        }
    }
    let ramp = teams.len() > NAMED_TEAMS && teams.iter().all(|t| t.robots.len() == 1);
    let colours = if ramp {
        start_angle_colours(&scenario.positions, scenario.dim)
    } else {
        team_of.iter().map(|&t| teams[t].colour).collect()
    };
    let goals = scenario.goals();
    let has_goal = |r: usize| goals.iter().any(|(g, _)| *g == r);
    let leaders = (0..scenario.robots())
        .filter(|&r| has_goal(r))
        .filter(|&r| teams[team_of[r]].robots.iter().any(|&m| !has_goal(m)))
        .collect();
    Parts {
        colours,
        ramp,
        teams,
        team_of,
        edges,
        goals,
        obstacles: spec.obstacles.iter().map(|(_, c, r)| (c.clone(), *r)).collect(),
        safety_distance: scenario.safety_distance(),
        radii: scenario.radii.clone(),
        leaders,
        headed: kinds.iter().map(|k| k.start_heading().is_some()).collect(),
    }
}

/// The hues of the ramp, from red round the wheel (HSL at 70 % saturation, 45 % lightness).
pub(crate) fn ramp_colours() -> Vec<Colour> {
    (0..RAMP_HUES)
        .map(|k| {
            let hue = 360.0 * k as f64 / RAMP_HUES as f64;
            let (saturation, lightness) = (0.7, 0.45);
            let a = saturation * f64::min(lightness, 1.0 - lightness);
            let channel = |n: f64| {
                let j = (n + hue / 30.0) % 12.0;
                let c = lightness - a * (j - 3.0).min(9.0 - j).clamp(-1.0, 1.0);
                (255.0 * c).round() as u8
            };
            Colour(channel(0.0), channel(8.0), channel(4.0))
        })
        .collect()
}

/// Each robot's ramp colour from the angle of its start (flat `positions` in `R^dim`) about
/// the starts' centroid, in the first two coordinates.
fn start_angle_colours(positions: &DVector<f64>, dim: usize) -> Vec<Colour> {
    let robots = positions.len() / dim;
    let centre = |a: usize| (0..robots).map(|r| positions[r * dim + a]).sum::<f64>() / robots.max(1) as f64;
    let (cx, cy) = (centre(0), centre(1));
    let hues = ramp_colours();
    (0..robots)
        .map(|r| {
            let angle = (positions[r * dim + 1] - cy).atan2(positions[r * dim] - cx);
            let turn = (angle + std::f64::consts::PI) / std::f64::consts::TAU;
            hues[((turn * RAMP_HUES as f64) as usize).min(RAMP_HUES - 1)]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_goes_round_the_colour_wheel() {
        let hues = ramp_colours();
        // HSL(0°, 70 %, 45 %) and HSL(120°, 70 %, 45 %), worked by hand: a = 0.315, so the
        // channels are 0.45 ± 0.315 → 195 and 34.
        assert_eq!(hues[0], Colour(195, 34, 34));
        assert_eq!(hues[8], Colour(34, 195, 34));
        assert_eq!(hues[16], Colour(34, 34, 195));
        // Robots at the four compass points of their centroid get four different hues.
        let positions = DVector::from_vec(vec![1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0]);
        let colours = start_angle_colours(&positions, 2);
        // Angles 0, π/2, π, −π/2 are turns 1/2, 3/4, 1 (the last hue), 1/4.
        assert_eq!(colours, [hues[12], hues[18], hues[23], hues[6]]);
    }
}
