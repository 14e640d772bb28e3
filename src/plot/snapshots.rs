//! The paper's figure style: one panel per instant of the run, side by side on one scale
//! (four to a row), each with the paths so far, the robots where they are then (with their
//! safety discs), the formation at that instant, goals and obstacles, titled with its time.
//! Of 3-D runs, the x–y projection.

use super::canvas::{number, Anchor, Canvas, Colour, Paint};
use super::{decimate, extent, instants, scene, star, Panel, Scene, INK, PATH_TOLERANCE};
use crate::scenario::Scenario;
use crate::sim::Sample;

/// The fewest and most panels.
pub const PANELS: std::ops::RangeInclusive<usize> = 2..=12;
/// Side of a panel, pixels.
const SIZE: f64 = 250.0;
/// Panels in a row.
const ROW: usize = 4;
const LEFT: f64 = 64.0;
const TOP: f64 = 56.0;
const GAP_X: f64 = 40.0;
const GAP_Y: f64 = 72.0;

/// The snapshots figure of the run of `scenario` whose plot track is `track`: `panels`
/// instants evenly spread from start to end (the plot track's states nearest them), as SVG.
pub fn snapshots_svg(scenario: &Scenario, framework: &str, track: &[Sample], panels: usize) -> String {
    let scene = scene(scenario, track);
    let panels = panels.clamp(*PANELS.start(), *PANELS.end());
    let instants = instants(track, panels);
    let (columns, rows) = (panels.min(ROW), panels.div_ceil(ROW));
    let width = LEFT + columns as f64 * (SIZE + GAP_X);
    let legend_top = TOP + rows as f64 * (SIZE + GAP_Y) - 16.0;
    let mut canvas = Canvas::new(width, legend_top + 24.0);
    canvas.text((LEFT, 26.0), 17.0, Anchor::Start, 0.0, &format!("{} ({framework})", scenario.name));
    let bounds: Vec<(f64, f64)> = extent(&scene, 0, 1).collect();
    for (k, &s) in instants.iter().enumerate() {
        let (left, top) = (LEFT + (k % ROW) as f64 * (SIZE + GAP_X), TOP + (k / ROW) as f64 * (SIZE + GAP_Y));
        let panel = Panel::fitting(bounds.iter().copied(), left, top, SIZE);
        draw_instant(&mut canvas, &scene, &panel, s);
        let t = format!("t = {} s", number(track[s].t));
        canvas.text((left + SIZE / 2.0, top - 8.0), 13.0, Anchor::Middle, 0.0, &t);
    }
    // The teams, in one line beneath.
    let mut x = LEFT;
    let named = if scene.ramp { Vec::new() } else { scene.teams.iter().take(super::parts::NAMED_TEAMS).collect() };
    for team in named {
        canvas.polyline(&[(x, legend_top - 4.0), (x + 22.0, legend_top - 4.0)], Paint::line(team.colour, 3.0));
        let label = team.label();
        canvas.text((x + 28.0, legend_top), 12.0, Anchor::Start, 0.0, &label);
        x += 40.0 + 6.5 * label.chars().count() as f64;
    }
    if scene.ramp {
        canvas.text(
            (LEFT, legend_top),
            12.0,
            Anchor::Start,
            0.0,
            "robots coloured by the angle of their start about the swarm's centre",
        );
    }
    canvas.finish()
}

/// One panel: the scene at the track's sample `s`, the paths up to it.
fn draw_instant(canvas: &mut Canvas, scene: &Scene, panel: &Panel, s: usize) {
    let at = |sample: usize, robot: usize| panel.pixel(scene.point(sample, robot, (0, 1)));
    panel.draw_frame(canvas, "x (m)", "y (m)");
    canvas.begin_clip(panel.left, panel.top, panel.size, panel.size);
    super::draw_obstacles(canvas, scene, panel, (0, 1));
    for r in scene.drawn() {
        let path: Vec<(f64, f64)> = (0..=s).map(|k| at(k, r)).collect();
        let kept: Vec<(f64, f64)> = decimate(&path, PATH_TOLERANCE).into_iter().map(|k| path[k]).collect();
        canvas.polyline(&kept, Paint::line(scene.colours[r], 1.2).opacity(0.6));
    }
    for (r, p) in &scene.goal_points {
        canvas.polygon(&star(panel.pixel((p[0], p[1])), 6.0), Paint::filled(scene.colours[*r]).outlined(INK, 0.6));
    }
    for &(i, j) in &scene.edges {
        canvas.polyline(&[at(s, i), at(s, j)], Paint::line(scene.colours[i].darker(0.35), 1.3));
    }
    for r in scene.drawn() {
        if let Some(body) = scene.body(r) {
            canvas.circle(at(s, r), body * panel.scale(), Paint::filled(scene.colours[r]).opacity(0.18));
        }
    }
    for &r in &scene.leaders {
        canvas.circle(at(s, r), super::LEADER_RING, Paint::line(scene.colours[r], 1.4));
    }
    for r in scene.drawn() {
        canvas.circle(at(s, r), 3.4, Paint::filled(scene.colours[r]).outlined(Colour(255, 255, 255), 0.8));
    }
    canvas.end_group();
}
