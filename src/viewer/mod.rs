//! The viewer: one self-contained HTML page (script, styles and data inline, no network) that
//! plays a run back: robots in the plot's colours (their teams', or a swarm's start-angle
//! ramp), trails, goals (moving with time),
//! obstacles, formation edges, safety discs, every pair inside its safety distance flagged
//! with a list of the moments to jump to, a robot's index, team, speed and distance to its goal
//! on hover, and the summary's key figures. 3-D runs show the x–y, x–z and y–z projections side
//! by side. The states are [`Frames`]: a bounded number of instants and robots, quantized.
//!
//! The page reads its URL fragment: `#t=2.5` opens paused at 2.5 s, `trails=0` hides the
//! trails, and `probe=1` writes the drawn robots' pixel positions into the page (for tests).

mod frames;
mod run_dir;

use base64::Engine;
use serde_json::{json, Value};

pub use frames::{Frames, DRAWN_MAX, POSITIONS_MAX};
pub use run_dir::{html_for_run_dir, read_trajectory};

use crate::goal::Goal;
use crate::neighbours::{NeighbourLists, NeighbourSearch};
use crate::plot::{parts, Parts};
use crate::sim::Sample;
use crate::Scenario;

const TEMPLATE: &str = include_str!("viewer.html");
/// The most collision events the page lists (the count is given beyond it).
const EVENTS_MAX: usize = 1000;
/// The summary's figures the side panel shows, in order.
const FIGURES: [&str; 14] = [
    "scenario",
    "framework",
    "backend",
    "robots",
    "duration",
    "goals_reached",
    "time_to_goals",
    "final_goal_error",
    "min_pair_distance",
    "safety_distance",
    "collisions",
    "max_edge_error",
    "jerk_integral",
    "lyapunov_max_increase",
];

/// The viewer of `scenario`'s run whose states are `samples` (in time order), with its
/// `summary` (the run's `summary.json`), titled `title`.
pub fn html(scenario: &Scenario, title: &str, samples: &[Sample], summary: &Value) -> String {
    let parts = parts(scenario);
    let (dim, robots) = (scenario.dim, scenario.robots());
    let mut extra: Vec<Vec<f64>> = Vec::new();
    for (_, goal) in &parts.goals {
        match goal {
            Goal::Fixed(p) => extra.push(p.as_slice().to_vec()),
            Goal::Cycle { points, .. } => extra.extend(points.iter().map(|p| p.as_slice().to_vec())),
            Goal::Circle { center, radius, .. } => {
                for sign in [-1.0, 1.0] {
                    let mut p = center.as_slice().to_vec();
                    p[0] += sign * radius;
                    p[1] += sign * radius;
                    extra.push(p);
                }
            }
        }
    }
    for (c, r) in &parts.obstacles {
        extra.push(c.iter().map(|x| x - r).collect());
        extra.push(c.iter().map(|x| x + r).collect());
    }
    let frames = Frames::new(samples, dim, robots, &extra);
    let data = data(&frames, &parts, title, samples, summary);
    let text = serde_json::to_string(&data).expect("a JSON value serializes").replace("</", "<\\/");
    TEMPLATE.replace("{{TITLE}}", &crate::plot::escape(title)).replace("{{DATA}}", &text)
}

/// The page's data: the frames, the scene's parts for the drawn robots, events and figures.
fn data(frames: &Frames, parts: &Parts, title: &str, samples: &[Sample], summary: &Value) -> Value {
    let stride = frames.stride;
    let drawn = |r: usize| r.is_multiple_of(stride);
    let goals: Vec<Value> = parts
        .goals
        .iter()
        .filter(|(r, _)| drawn(*r))
        .map(|(r, goal)| match goal {
            Goal::Fixed(p) => json!({"k": r / stride, "points": [p.as_slice()]}),
            Goal::Cycle { points, .. } => {
                json!({"k": r / stride, "points": points.iter().map(|p| p.as_slice()).collect::<Vec<_>>()})
            }
            Goal::Circle { center, radius, omega, phase } => {
                json!({"k": r / stride, "center": center.as_slice(), "radius": radius, "omega": omega, "phase": phase})
            }
        })
        .collect();
    let figures: Vec<Value> =
        FIGURES.iter().filter_map(|k| summary.get(*k).filter(|v| !v.is_null()).map(|v| json!([k, v]))).collect();
    let apart = Apart { safety: parts.safety_distance, radii: parts.radii.as_deref() };
    let (events, events_total, inside_frames) = events(frames, samples, apart);
    let (headed, headings) = headings(frames, samples, &parts.headed);
    // Each drawn robot's colour as an index into the palette of the colours used.
    let mut palette: Vec<String> = Vec::new();
    let colour_of: Vec<usize> = (0..frames.robots)
        .step_by(stride)
        .map(|r| {
            let colour = parts.colours[r].to_string();
            palette.iter().position(|c| *c == colour).unwrap_or_else(|| {
                palette.push(colour);
                palette.len() - 1
            })
        })
        .collect();
    json!({
        "title": title,
        "dim": frames.dim,
        "robots": frames.robots,
        "stride": stride,
        "times": frames.times,
        "min": frames.min,
        "span": frames.span,
        "levels": base64::engine::general_purpose::STANDARD.encode(frames.bytes()),
        "teams": parts.teams.iter().map(|t| json!({"label": t.label(), "colour": t.colour.to_string()})).collect::<Vec<_>>(),
        "team_of": (0..frames.robots).step_by(stride).map(|r| parts.team_of[r]).collect::<Vec<_>>(),
        "palette": palette,
        "colour_of": colour_of,
        "ramp": parts.ramp,
        "leaders": parts.leaders.iter().filter(|r| drawn(**r)).map(|r| r / stride).collect::<Vec<_>>(),
        "edges": parts.edges.iter().filter(|(i, j)| drawn(*i) && drawn(*j)).map(|(i, j)| [i / stride, j / stride]).collect::<Vec<_>>(),
        "goals": goals,
        "obstacles": parts.obstacles.iter().map(|(c, r)| json!({"center": c.as_slice(), "radius": r})).collect::<Vec<_>>(),
        "safety_distance": parts.safety_distance,
        "radii": parts.radii.as_ref().map(|radii| radii.iter().step_by(stride).copied().collect::<Vec<_>>()),
        "events": events,
        "events_total": events_total,
        "inside_frames": inside_frames,
        "headed": headed,
        "headings": headings,
        "figures": figures,
        "warnings": summary.get("warnings").cloned().unwrap_or(Value::Array(Vec::new())),
    })
}

/// The drawn robots with headings (`Parts::headed`) and each one's heading at each frame, rad
/// to 4 decimals (`None` without such robots).
fn headings(frames: &Frames, samples: &[Sample], headed: &[bool]) -> (Vec<usize>, Option<Vec<Vec<f64>>>) {
    let headed: Vec<usize> = (0..frames.drawn()).filter(|&k| headed[k * frames.stride]).collect();
    if headed.is_empty() || samples.first().is_none_or(|s| s.headings.is_empty()) {
        return (Vec::new(), None);
    }
    let at = |s: usize, k: usize| (samples[s].headings[k * frames.stride][0] * 1e4).round() / 1e4;
    let headings = frames.samples.iter().map(|&s| headed.iter().map(|&k| at(s, k)).collect()).collect();
    (headed, Some(headings))
}

/// The pairs of drawn robots inside the safety distance at the frames, each at the first frame
/// of each time it came inside (at most [`EVENTS_MAX`] of them), how many there were, and the
/// frames at which any pair was inside (the page looks for pairs at those frames only).
fn events(frames: &Frames, samples: &[Sample], apart: Apart) -> (Vec<Value>, usize, Vec<usize>) {
    let Some(safety) = apart.most() else { return (Vec::new(), 0, Vec::new()) };
    let (dim, stride) = (frames.dim, frames.stride);
    let mut search = NeighbourSearch::new(safety);
    let mut lists = NeighbourLists::default();
    let mut inside: std::collections::BTreeSet<(usize, usize)> = Default::default();
    let (mut list, mut total, mut busy) = (Vec::new(), 0, Vec::new());
    for (f, (&t, &k)) in frames.times.iter().zip(&frames.samples).enumerate() {
        let q = &samples[k].q;
        let now: std::collections::BTreeSet<(usize, usize)> = if dim == 2 {
            pairs_within::<2>(q, frames.robots, stride, &apart, &mut search, &mut lists)
        } else {
            pairs_within::<3>(q, frames.robots, stride, &apart, &mut search, &mut lists)
        };
        for &(i, j) in now.difference(&inside) {
            total += 1;
            if list.len() < EVENTS_MAX {
                let d = (q.rows(i * dim, dim) - q.rows(j * dim, dim)).norm();
                list.push(json!({"t": t, "i": i, "j": j, "distance": d}));
            }
        }
        if !now.is_empty() {
            busy.push(f);
        }
        inside = now;
    }
    (list, total, busy)
}

/// How far apart two robots must stay: the safety distance, or where every robot gives its
/// radius, `r_i + r_j`.
struct Apart<'a> {
    safety: Option<f64>,
    radii: Option<&'a [f64]>,
}

impl Apart<'_> {
    /// Robots `i` and `j`'s distance.
    fn of(&self, i: usize, j: usize) -> f64 {
        match (self.radii, self.safety) {
            (Some(radii), _) => radii[i] + radii[j],
            (None, safety) => safety.unwrap_or(0.0),
        }
    }

    /// The most of any pair (none without a safety distance: no collision avoidance).
    fn most(&self) -> Option<f64> {
        let safety = self.safety?;
        Some(self.radii.map_or(safety, |radii| 2.0 * radii.iter().fold(0.0, |m: f64, &r| m.max(r))))
    }
}

/// Pairs `(i, j)`, `i < j`, of drawn robots closer than `apart` says at positions `q`.
fn pairs_within<const D: usize>(
    q: &nalgebra::DVector<f64>,
    robots: usize,
    stride: usize,
    apart: &Apart,
    search: &mut NeighbourSearch,
    lists: &mut NeighbourLists,
) -> std::collections::BTreeSet<(usize, usize)> {
    let x: Vec<nalgebra::SVector<f64, D>> =
        (0..robots).step_by(stride).map(|r| nalgebra::SVector::from_fn(|a, _| q[r * D + a])).collect();
    search.search(&x, lists);
    let inside = |&[i, j]: &[usize; 2]| (x[i] - x[j]).norm() < apart.of(i * stride, j * stride);
    lists.pairs().filter(inside).map(|[i, j]| (i * stride, j * stride)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robots_of_given_radii_must_keep_the_sum_of_theirs_apart() {
        let radii = [0.1, 0.3, 0.05];
        let sized = Apart { safety: Some(0.15), radii: Some(&radii) };
        assert_eq!((sized.of(0, 1), sized.most()), (0.4, Some(0.6)));
        let uniform = Apart { safety: Some(0.15), radii: None };
        assert_eq!((uniform.of(0, 1), uniform.most()), (0.15, Some(0.15)));
        assert_eq!(Apart { safety: None, radii: Some(&radii) }.most(), None);
        // Robots 0 and 1 are 0.35 m apart: inside r_0 + r_1 = 0.4, not inside 0.15; robot 2 is
        // 0.2 m from robot 0, outside both r_0 + r_2 = 0.15 and 0.15.
        let q = nalgebra::DVector::from_vec(vec![0.0, 0.0, 0.35, 0.0, 0.0, 0.2]);
        let within = |apart: &Apart| {
            let mut search = NeighbourSearch::new(apart.most().unwrap());
            pairs_within::<2>(&q, 3, 1, apart, &mut search, &mut NeighbourLists::default())
        };
        assert_eq!(within(&sized).into_iter().collect::<Vec<_>>(), vec![(0, 1)]);
        assert!(within(&uniform).is_empty());
    }
}
