//! A swarm's outcome against time, under its figure: the share of robots home, the closest
//! approach of any two robots (with the safety distance marked) and the mean speed, one small
//! panel each, from the states the plot keeps.

use nalgebra::SVector;

use super::axes::{tick_label, tick_step, ticks};
use super::canvas::{Anchor, Canvas, Colour, Paint};
use super::INK;
use crate::neighbours::{NeighbourLists, NeighbourSearch};
use crate::scenario::Scenario;
use crate::sim::{Sample, GOAL_REACHED};

/// Robots beyond which a run's figure adds the panels.
pub const SWARM: usize = 50;
/// Height of the row of panels, labels included.
pub const ROW: f64 = 250.0;
const HEIGHT: f64 = 150.0;
/// How far the closest approach is looked for, m: beyond it the panel shows a gap.
const REACH: f64 = 2.0;
const LINE: Colour = Colour(0x4e, 0x79, 0xa7);
const MARK: Colour = Colour(0xd6, 0x27, 0x28);

/// One panel's trace.
pub struct Trace {
    /// What it shows, with its unit.
    pub name: String,
    /// `(t, value)`; NaN where there is none.
    pub points: Vec<(f64, f64)>,
    /// A level marked across the panel, and its label.
    pub mark: Option<(f64, String)>,
    /// The top of the value axis, where it is fixed (a percentage's 100).
    pub top: Option<f64>,
}

/// The panels of `scenario`'s run whose plot track is `track`.
pub fn swarm_traces(scenario: &Scenario, track: &[Sample]) -> Vec<Trace> {
    let (dim, robots) = (scenario.dim, scenario.robots());
    let mut out = Vec::new();
    if let Some(team) = scenario.team().filter(|_| !scenario.goals().is_empty()) {
        let home = track.iter().map(|s| {
            let errors = team.goal_errors(&s.q, s.t);
            (s.t, 100.0 * errors.iter().filter(|&&e| e <= GOAL_REACHED).count() as f64 / errors.len().max(1) as f64)
        });
        out.push(Trace { name: "robots home (%)".into(), points: home.collect(), mark: None, top: Some(100.0) });
    }
    let mut search = NeighbourSearch::new(REACH);
    let mut lists = NeighbourLists::default();
    let closest = track.iter().map(|s| {
        let d = if dim == 2 {
            closest::<2>(&s.q, &mut search, &mut lists)
        } else {
            closest::<3>(&s.q, &mut search, &mut lists)
        };
        (s.t, d)
    });
    let mark = scenario.safety_distance().map(|d| (d, format!("d_S = {d} m")));
    out.push(Trace { name: "closest approach (m)".into(), points: closest.collect(), mark, top: None });
    let speed = track.iter().map(|s| {
        let total: f64 = (0..robots).map(|r| s.qd.rows(r * dim, dim).norm()).sum();
        (s.t, total / robots.max(1) as f64)
    });
    out.push(Trace { name: "mean speed (m/s)".into(), points: speed.collect(), mark: None, top: None });
    out
}

/// The smallest distance between two robots at `q`, NaN where none are within [`REACH`].
fn closest<const D: usize>(
    q: &nalgebra::DVector<f64>,
    search: &mut NeighbourSearch,
    lists: &mut NeighbourLists,
) -> f64 {
    let x: Vec<SVector<f64, D>> = q.as_slice().chunks_exact(D).map(SVector::from_column_slice).collect();
    search.search(&x, lists);
    lists.pairs().map(|[i, j]| (x[i] - x[j]).norm()).filter(|d| *d < REACH).fold(f64::NAN, f64::min)
}

/// Draws `series` side by side in a row `width` pixels wide from `(left, top)`.
pub fn draw_row(canvas: &mut Canvas, series: &[Trace], left: f64, top: f64, width: f64) {
    let gap = 80.0;
    let panel = (width - gap * (series.len() as f64 - 1.0)) / series.len() as f64;
    for (k, s) in series.iter().enumerate() {
        draw(canvas, s, left + k as f64 * (panel + gap), top + 20.0, panel);
    }
}

fn draw(canvas: &mut Canvas, s: &Trace, left: f64, top: f64, width: f64) {
    let finite = || s.points.iter().filter(|p| p.1.is_finite());
    let (t0, t1) = s.points.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (t0, t1) = if t1 > t0 { (t0, t1) } else { (0.0, 1.0) };
    let hi = finite().map(|p| p.1).chain(s.mark.as_ref().map(|m| m.0)).fold(0.0, f64::max);
    let hi = s.top.unwrap_or(hi);
    let y_step = tick_step(if hi > 0.0 { hi } else { 1.0 });
    let y1 = ((hi / y_step).ceil() * y_step).max(y_step);
    let px = |t: f64| left + (t - t0) / (t1 - t0) * width;
    let py = |v: f64| top + HEIGHT - v / y1 * HEIGHT;
    let grid = Paint::line(Colour(0xe4, 0xe4, 0xe4), 0.8);
    for v in ticks(0.0, y1, y_step) {
        canvas.polyline(&[(left, py(v)), (left + width, py(v))], grid);
        canvas.text((left - 8.0, py(v) + 4.0), 12.0, Anchor::End, 0.0, &tick_label(v, y_step));
    }
    let t_step = tick_step(t1 - t0);
    for t in ticks(t0, t1, t_step) {
        canvas.polyline(&[(px(t), top + HEIGHT), (px(t), top + HEIGHT + 5.0)], Paint::line(INK, 1.0));
        canvas.text((px(t), top + HEIGHT + 19.0), 12.0, Anchor::Middle, 0.0, &tick_label(t, t_step));
    }
    if let Some((level, label)) = &s.mark {
        canvas.polyline(&[(left, py(*level)), (left + width, py(*level))], Paint::line(MARK, 1.4).dashed());
        canvas.text((left + width - 4.0, py(*level) - 5.0), 11.5, Anchor::End, 0.0, label);
    }
    // The line, broken where there is no value.
    let mut run: Vec<(f64, f64)> = Vec::new();
    for &(t, v) in s.points.iter().chain(std::iter::once(&(f64::NAN, f64::NAN))) {
        if v.is_finite() {
            run.push((px(t), py(v)));
        } else if !run.is_empty() {
            canvas.polyline(&std::mem::take(&mut run), Paint::line(LINE, 1.5));
        }
    }
    let frame = [(left, top), (left + width, top), (left + width, top + HEIGHT), (left, top + HEIGHT)];
    canvas.polygon(&frame, Paint::line(INK, 1.0));
    canvas.text(
        (left + width / 2.0, top + HEIGHT + 40.0),
        13.0,
        Anchor::Middle,
        0.0,
        &format!("{} against t (s)", s.name),
    );
}
