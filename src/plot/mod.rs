//! Pictures of a run drawn like the paper's figures, fit for a paper: each team (a connected
//! component of the formation edges) in its own colour with a legend, trajectories thinned by
//! their geometry to a quarter of a pixel, formations and positions at five instants fading
//! from light to dark, start, end and goal markers, safety discs at the end, obstacles; 3-D
//! runs as three labelled projections; for a swarm, its outcome against time beneath (robots
//! home, closest approach, mean speed). As SVG, and as PNG rendered from it.

mod animation;
mod axes;
mod canvas;
mod decimate;
mod histogram;
mod parts;
mod scaling;
mod sensitivity;
mod series;
mod snapshots;
mod teams;

use nalgebra::DVector;

use crate::goal::Goal;
use crate::scenario::Scenario;
use crate::sim::Sample;
use axes::Panel;
use canvas::{Anchor, Canvas, Colour, Paint};

pub use animation::gif;
pub(crate) use canvas::escape;
pub use decimate::decimate;
pub use histogram::{histograms_svg, Histogram};
pub(crate) use parts::{parts, Parts};
pub use scaling::{scaling_svg, slope, Series};
pub use sensitivity::{sensitivity_svg, Scatter};
pub use series::{swarm_traces, Trace, SWARM};
pub use snapshots::{snapshots_svg, PANELS};

/// Instants at which formations and positions are drawn: start, three between, end.
const SNAPSHOTS: usize = 5;
/// How far a thinned path may stray from the full one, in pixels.
const PATH_TOLERANCE: f64 = 0.25;
/// The most robots a figure draws: of a larger swarm, one robot in every `k`, where `k` keeps
/// them within this (a figure of every robot of a swarm of 10⁵ would be a blot, and too large
/// for an SVG renderer).
const DRAWN_MAX: usize = 2000;
/// Layout, in pixels.
const LEFT: f64 = 72.0;
const TOP: f64 = 50.0;
const BOTTOM: f64 = 58.0;
const GAP: f64 = 86.0;
const LEGEND_WIDTH: f64 = 300.0;
const LINE: f64 = 20.0;
/// The length of a heading's tick, in pixels.
const HEADING_TICK: f64 = 9.0;

/// The radius of the ring round a leader's start and end, in pixels.
const LEADER_RING: f64 = 8.0;
pub(super) const INK: Colour = Colour(0x33, 0x33, 0x33);
const GREY: Colour = Colour(0x88, 0x88, 0x88);

/// What a figure shows of a scenario, in its own coordinates (the first `dim` of each point).
pub(super) struct Scene<'a> {
    dim: usize,
    track: &'a [Sample],
    teams: Vec<teams::Team>,
    /// Each robot's colour.
    colours: Vec<Colour>,
    ramp: bool,
    edges: Vec<(usize, usize)>,
    goal_points: Vec<(usize, DVector<f64>)>,
    circles: Vec<Vec<DVector<f64>>>,
    obstacles: Vec<(DVector<f64>, f64)>,
    safety_distance: Option<f64>,
    /// Each robot's radius where every robot gives one; else robots are drawn at half the
    /// safety distance.
    radii: Option<Vec<f64>>,
    snapshots: Vec<usize>,
    /// The formations' leaders drawn ([`Parts::leaders`]).
    leaders: Vec<usize>,
    /// The robots drawn: all, or one in every `stride`.
    stride: usize,
    /// Whether each robot has a heading (a unicycle, a look-ahead robot: it is drawn).
    headed: Vec<bool>,
}

impl Scene<'_> {
    /// Robot `r`'s drawn radius, m: its own, or half the safety distance (none without
    /// either).
    pub(super) fn body(&self, r: usize) -> Option<f64> {
        self.radii.as_ref().map(|radii| radii[r]).or(self.safety_distance.map(|d| d / 2.0))
    }

    /// Robot `robot`'s coordinates `(a, b)` in the track's sample `sample`.
    fn point(&self, sample: usize, robot: usize, (a, b): (usize, usize)) -> (f64, f64) {
        let q = &self.track[sample].q;
        (q[robot * self.dim + a], q[robot * self.dim + b])
    }

    fn robots(&self) -> usize {
        self.colours.len()
    }

    /// The robots drawn, in order.
    fn drawn(&self) -> impl Iterator<Item = usize> {
        (0..self.robots()).step_by(self.stride)
    }
}

/// Draws the run whose plot track is `track` (the states the run kept for its plot, first and
/// last included) as SVG text. `framework` names the framework in the title.
pub fn svg(scenario: &Scenario, framework: &str, track: &[Sample]) -> String {
    let scene = scene(scenario, track);
    let projections: Vec<(usize, usize)> = if scene.dim >= 3 { vec![(0, 1), (0, 2), (1, 2)] } else { vec![(0, 1)] };
    let size = if projections.len() > 1 { 400.0 } else { 560.0 };
    let legend_left = LEFT + projections.len() as f64 * (size + GAP) - GAP + 34.0;
    let legend = legend_lines(&scene);
    let height = (TOP + size + BOTTOM).max(TOP + legend.len() as f64 * LINE + 30.0);
    let swarm = scenario.robots() > series::SWARM;
    let mut canvas = Canvas::new(legend_left + LEGEND_WIDTH, height + if swarm { series::ROW } else { 0.0 });
    if swarm {
        let row = series::swarm_traces(scenario, track);
        series::draw_row(&mut canvas, &row, LEFT, height, legend_left + LEGEND_WIDTH - LEFT - 40.0);
    }
    let title = format!("{} ({framework})", scenario.name);
    canvas.text((LEFT, 28.0), 17.0, Anchor::Start, 0.0, &title);
    for (k, &(a, b)) in projections.iter().enumerate() {
        let left = LEFT + k as f64 * (size + GAP);
        let panel = Panel::fitting(extent(&scene, a, b), left, TOP, size);
        draw_panel(&mut canvas, &scene, &panel, (a, b));
        if projections.len() > 1 {
            let name = format!("{}\u{2013}{} projection", AXES[a], AXES[b]);
            canvas.text((left + size / 2.0, TOP - 8.0), 13.0, Anchor::Middle, 0.0, &name);
        }
    }
    draw_legend(&mut canvas, &legend, legend_left, TOP + 6.0);
    canvas.finish()
}

const AXES: [&str; 3] = ["x", "y", "z"];

pub(super) fn scene<'a>(scenario: &Scenario, track: &'a [Sample]) -> Scene<'a> {
    let dim = scenario.dim;
    let Parts { colours, ramp, teams, edges, goals, obstacles, safety_distance, radii, leaders, headed, .. } =
        parts(scenario);
    let stride = scenario.robots().div_ceil(DRAWN_MAX).max(1);
    let drawn = |r: &usize| r.is_multiple_of(stride);
    let edges: Vec<(usize, usize)> = edges.into_iter().filter(|(i, j)| drawn(i) && drawn(j)).collect();
    let leaders = leaders.into_iter().filter(drawn).collect();
    let mut goal_points = Vec::new();
    let mut circles: Vec<Vec<DVector<f64>>> = Vec::new();
    let mut seen_circles: Vec<(DVector<f64>, f64)> = Vec::new();
    for (robot, goal) in goals.into_iter().filter(|(r, _)| drawn(r)) {
        match goal {
            Goal::Fixed(p) => goal_points.push((robot, p)),
            Goal::Cycle { points, .. } => goal_points.extend(points.into_iter().map(|p| (robot, p))),
            Goal::Circle { center, radius, .. } => {
                // Robots sharing one circle (cyclic pursuit) draw it once.
                if !seen_circles.iter().any(|(c, r)| *r == radius && *c == center) {
                    circles.push(
                        (0..=96)
                            .map(|k| std::f64::consts::TAU * k as f64 / 96.0)
                            .map(|a| {
                                let mut p = center.clone();
                                p[0] += radius * a.cos();
                                p[1] += radius * a.sin();
                                p
                            })
                            .collect(),
                    );
                    seen_circles.push((center, radius));
                }
            }
        }
    }
    // A swarm's positions at instants between start and end would bury its paths: its figure
    // has its starts and ends, and the time series below it tell the rest.
    let snapshots = instants(track, if scenario.robots() > series::SWARM { 0 } else { SNAPSHOTS });
    Scene {
        dim,
        track,
        teams,
        colours,
        ramp,
        edges,
        goal_points,
        circles,
        obstacles,
        safety_distance,
        radii,
        snapshots,
        leaders,
        stride,
        headed,
    }
}

/// The samples of `track` nearest `count` instants evenly spread from 0 to its last time.
pub(super) fn instants(track: &[Sample], count: usize) -> Vec<usize> {
    let last = track.last().map_or(0.0, |s| s.t);
    (0..count)
        .map(|k| last * k as f64 / (count.max(2) - 1) as f64)
        .map(|t| {
            (0..track.len()).min_by(|&a, &b| (track[a].t - t).abs().total_cmp(&(track[b].t - t).abs())).unwrap_or(0)
        })
        .collect()
}

/// Every point a panel of axes `(a, b)` must show.
pub(super) fn extent<'a>(scene: &'a Scene, a: usize, b: usize) -> impl Iterator<Item = (f64, f64)> + 'a {
    let along = move |p: &DVector<f64>| (p[a], p[b]);
    let reach = (0..scene.robots()).filter_map(|r| scene.body(r)).fold(0.0, f64::max);
    let samples = 0..scene.track.len();
    let track = samples.flat_map(move |s| (0..scene.robots()).map(move |r| scene.point(s, r, (a, b))));
    let ends = scene.track.len().checked_sub(1).into_iter().flat_map(move |end| {
        (0..scene.robots()).flat_map(move |r| {
            let (x, y) = scene.point(end, r, (a, b));
            [(x - reach, y - reach), (x + reach, y + reach)]
        })
    });
    let goals = scene.goal_points.iter().map(move |(_, p)| along(p));
    let circles = scene.circles.iter().flatten().map(along);
    let obstacles = scene.obstacles.iter().flat_map(move |(c, r)| [(c[a] - r, c[b] - r), (c[a] + r, c[b] + r)]);
    track.chain(ends).chain(goals).chain(circles).chain(obstacles)
}

fn draw_panel(canvas: &mut Canvas, scene: &Scene, panel: &Panel, (a, b): (usize, usize)) {
    let on_page = |p: &DVector<f64>| panel.pixel((p[a], p[b]));
    let at = |sample: usize, robot: usize| panel.pixel(scene.point(sample, robot, (a, b)));
    panel.draw_frame(canvas, &format!("{} (m)", AXES[a]), &format!("{} (m)", AXES[b]));
    canvas.begin_clip(panel.left, panel.top, panel.size, panel.size);
    draw_obstacles(canvas, scene, panel, (a, b));
    for circle in &scene.circles {
        let points: Vec<(f64, f64)> = circle.iter().map(on_page).collect();
        canvas.polyline(&points, Paint::line(GREY, 1.2).dashed());
    }
    let colour = |r: usize| scene.colours[r];
    // Markers are drawn a colour at a time, each colour's markers in one group.
    let by_colour = |points: &mut dyn Iterator<Item = (usize, (f64, f64))>| {
        let mut groups: Vec<(Colour, Vec<(f64, f64)>)> = Vec::new();
        for (r, p) in points {
            match groups.iter_mut().find(|(c, _)| *c == colour(r)) {
                Some((_, g)) => g.push(p),
                None => groups.push((colour(r), vec![p])),
            }
        }
        groups
    };
    let last = scene.snapshots.len().saturating_sub(1).max(1);
    for (k, &s) in scene.snapshots.iter().enumerate() {
        let shade = 0.25 + 0.75 * k as f64 / last as f64;
        for &(i, j) in &scene.edges {
            let ends = [at(s, i), at(s, j)];
            canvas.polyline(&ends, Paint::line(colour(i).darker(0.35), 1.4).opacity(shade));
        }
        for (c, points) in by_colour(&mut scene.drawn().map(|r| (r, at(s, r)))) {
            canvas.circles(&points, 2.3, Paint::filled(c.darker(0.35)).opacity(shade));
        }
    }
    for r in scene.drawn() {
        let path: Vec<(f64, f64)> = (0..scene.track.len()).map(|s| at(s, r)).collect();
        let kept: Vec<(f64, f64)> = decimate(&path, PATH_TOLERANCE).into_iter().map(|k| path[k]).collect();
        canvas.polyline(&kept, Paint::line(colour(r), 1.6).opacity(0.85));
    }
    let end = scene.track.len().saturating_sub(1);
    match (&scene.radii, scene.safety_distance) {
        (Some(radii), _) => {
            for r in scene.drawn() {
                canvas.circle(at(end, r), radii[r] * panel.scale(), Paint::filled(colour(r)).opacity(0.18));
            }
        }
        (None, Some(ds)) => {
            for (c, points) in by_colour(&mut scene.drawn().map(|r| (r, at(end, r)))) {
                canvas.circles(&points, ds / 2.0 * panel.scale(), Paint::filled(c).opacity(0.18));
            }
        }
        (None, None) => {}
    }
    // Goals under the starts and ends, which a goal often coincides with (a swap's antipode).
    // Goals of several robots at one place (two leaders cycling through the same points) are
    // nested, each later one smaller and on top, so that every robot's colour shows.
    let page: Vec<(f64, f64)> = scene.goal_points.iter().map(|(_, p)| on_page(p)).collect();
    let mut levels: Vec<Vec<(usize, (f64, f64))>> = Vec::new();
    for (k, ((r, _), &q)) in scene.goal_points.iter().zip(&page).enumerate() {
        let under = page[..k].iter().filter(|&&o| distance(o, q) < 3.0).count();
        levels.resize(levels.len().max(under + 1), Vec::new());
        levels[under].push((*r, q));
    }
    for (level, goals) in levels.into_iter().enumerate() {
        let shape = star((0.0, 0.0), 7.5 * 0.6f64.powi(level as i32));
        for (c, points) in by_colour(&mut goals.into_iter()) {
            canvas.shapes(&format!("goal{level}"), &shape, &points, Paint::filled(c).outlined(INK, 0.8));
        }
    }
    // A leader's start and end carry a ring in its colour, so that the robot the formation
    // follows (and whose goal the star is) stands out from its team.
    for (c, points) in by_colour(&mut scene.leaders.iter().flat_map(|&r| [(r, at(0, r)), (r, at(end, r))])) {
        canvas.circles(&points, LEADER_RING, Paint::line(c, 1.6));
    }
    for (c, points) in by_colour(&mut scene.drawn().map(|r| (r, at(0, r)))) {
        canvas.circles(&points, 4.5, Paint::filled(Colour(255, 255, 255)).outlined(c, 1.7));
    }
    for (c, points) in by_colour(&mut scene.drawn().map(|r| (r, at(end, r)))) {
        canvas.circles(&points, 3.6, Paint::filled(c).outlined(Colour(255, 255, 255), 0.8));
    }
    draw_headings(canvas, scene, panel, (a, b));
    canvas.end_group();
}

/// Each heading (a unicycle's, a look-ahead robot's) at the drawn instants and at the end: a
/// tick of [`HEADING_TICK`] pixels from its look-ahead point along it.
fn draw_headings(canvas: &mut Canvas, scene: &Scene, panel: &Panel, (a, b): (usize, usize)) {
    let end = scene.track.len().saturating_sub(1);
    let Some(first) = scene.track.first().filter(|s| !s.headings.is_empty()) else { return };
    let headed = scene.drawn().filter(|&r| first.headings.len() > r && scene.headed[r]);
    for r in headed {
        for s in scene.snapshots.iter().copied().chain([end]) {
            let (x, y) = scene.point(s, r, (a, b));
            let theta = scene.track[s].headings[r][0];
            let (from, ahead) = (panel.pixel((x, y)), panel.pixel((x + theta.cos(), y + theta.sin())));
            let (dx, dy) = (ahead.0 - from.0, ahead.1 - from.1);
            let length = dx.hypot(dy).max(f64::MIN_POSITIVE);
            let tip = (from.0 + HEADING_TICK * dx / length, from.1 + HEADING_TICK * dy / length);
            canvas.polyline(&[from, tip], Paint::line(scene.colours[r].darker(0.35), 1.4));
        }
    }
}

/// The scene's obstacles on `panel`'s axes `(a, b)`, grey discs outlined.
pub(super) fn draw_obstacles(canvas: &mut Canvas, scene: &Scene, panel: &Panel, (a, b): (usize, usize)) {
    for (c, r) in &scene.obstacles {
        canvas.circle(
            panel.pixel((c[a], c[b])),
            r * panel.scale(),
            Paint::filled(GREY).opacity(0.35).outlined(INK, 0.8),
        );
    }
}

fn distance(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

/// The five-pointed star marking a goal, `size` pixels from centre to tip.
pub(super) fn star(centre: (f64, f64), size: f64) -> Vec<(f64, f64)> {
    (0..10)
        .map(|k| {
            let angle = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 5.0;
            let r = if k % 2 == 0 { size } else { 0.42 * size };
            (centre.0 + r * angle.cos(), centre.1 + r * angle.sin())
        })
        .collect()
}

/// One legend line: its swatch and its text.
enum Swatch {
    Team(Colour),
    Ramp,
    Start,
    End,
    Goal,
    Leader,
    Circle,
    Snapshot,
    Safety,
    Obstacle,
    None,
}

fn legend_lines(scene: &Scene) -> Vec<(Swatch, String)> {
    let mut lines: Vec<(Swatch, String)> = Vec::new();
    if scene.ramp {
        lines.push((Swatch::Ramp, format!("{} robots in no formation, coloured", scene.robots())));
        lines.push((Swatch::None, "by the angle of their start about".into()));
        lines.push((Swatch::None, "the swarm's centre".into()));
    } else {
        lines.extend(scene.teams.iter().take(parts::NAMED_TEAMS).map(|t| (Swatch::Team(t.colour), t.label())));
        if scene.teams.len() > parts::NAMED_TEAMS {
            lines.push((Swatch::None, format!("\u{2026} and {} more", scene.teams.len() - parts::NAMED_TEAMS)));
        }
    }
    if scene.stride > 1 {
        let shown = scene.robots().div_ceil(scene.stride);
        lines.push((Swatch::None, format!("one robot in {} drawn ({shown} of {})", scene.stride, scene.robots())));
    }
    lines.push((Swatch::None, String::new()));
    lines.push((Swatch::Start, "start".into()));
    lines.push((Swatch::End, "end".into()));
    if scene.headed.contains(&true) {
        lines.push((Swatch::None, "ticks: headings".into()));
    }
    if !scene.goal_points.is_empty() {
        lines.push((Swatch::Goal, "goal".into()));
    }
    if !scene.leaders.is_empty() {
        let robots: Vec<String> = scene.leaders.iter().map(usize::to_string).collect();
        let noun = if robots.len() == 1 { "leader (robot" } else { "leaders (robots" };
        lines.push((Swatch::Leader, format!("{noun} {}), ringed", robots.join(", "))));
    }
    if !scene.circles.is_empty() {
        lines.push((Swatch::Circle, "goals' circle".into()));
    }
    let times: Vec<String> = scene.snapshots.iter().map(|&s| canvas::number(scene.track[s].t)).collect();
    let what = if scene.edges.is_empty() { "positions" } else { "formations" };
    if !times.is_empty() {
        lines.push((Swatch::Snapshot, format!("{what}, light to dark, at")));
        lines.push((Swatch::None, format!("t = {} s", times.join(", "))));
    }
    match (&scene.radii, scene.safety_distance) {
        (Some(radii), _) => {
            let (lo, hi) = radii.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
            let across = |r: f64| canvas::number(2.0 * r);
            let sizes = if lo == hi { across(lo) } else { format!("{}\u{2013}{}", across(lo), across(hi)) };
            lines.push((Swatch::Safety, format!("robot sizes at the end, {sizes} m")));
        }
        (None, Some(ds)) => {
            lines.push((Swatch::Safety, format!("safety disc at the end, {} m across", canvas::number(ds))))
        }
        (None, None) => {}
    }
    if !scene.obstacles.is_empty() {
        lines.push((Swatch::Obstacle, "obstacle".into()));
    }
    lines
}

fn draw_legend(canvas: &mut Canvas, lines: &[(Swatch, String)], left: f64, top: f64) {
    let blue = Colour(0x4e, 0x79, 0xa7);
    for (k, (swatch, text)) in lines.iter().enumerate() {
        let y = top + k as f64 * LINE;
        let centre = (left + 12.0, y - 4.0);
        match swatch {
            Swatch::Team(c) => canvas.polyline(&[(left, y - 4.0), (left + 24.0, y - 4.0)], Paint::line(*c, 3.0)),
            Swatch::Ramp => {
                for (k, c) in parts::ramp_colours().iter().step_by(parts::RAMP_HUES / 6).enumerate() {
                    let x = left + 4.0 * k as f64;
                    canvas.polyline(&[(x, y - 4.0), (x + 4.0, y - 4.0)], Paint::line(*c, 3.0));
                }
            }
            Swatch::Start => canvas.circle(centre, 4.5, Paint::filled(Colour(255, 255, 255)).outlined(INK, 1.7)),
            Swatch::End => canvas.circle(centre, 3.6, Paint::filled(INK)),
            Swatch::Goal => canvas.polygon(&star(centre, 7.5), Paint::filled(GREY).outlined(INK, 0.8)),
            Swatch::Leader => {
                canvas.circle(centre, LEADER_RING, Paint::line(INK, 1.6));
                canvas.circle(centre, 3.6, Paint::filled(INK));
            }
            Swatch::Circle => {
                canvas.polyline(&[(left, y - 4.0), (left + 24.0, y - 4.0)], Paint::line(GREY, 1.2).dashed())
            }
            Swatch::Snapshot => {
                canvas.polyline(&[(left, y - 4.0), (left + 24.0, y - 4.0)], Paint::line(blue.darker(0.35), 1.4));
                canvas.circle((left + 4.0, y - 4.0), 2.3, Paint::filled(blue.darker(0.35)).opacity(0.25));
                canvas.circle((left + 20.0, y - 4.0), 2.3, Paint::filled(blue.darker(0.35)));
            }
            Swatch::Safety => canvas.circle(centre, 7.0, Paint::filled(blue).opacity(0.18)),
            Swatch::Obstacle => canvas.circle(centre, 7.0, Paint::filled(GREY).opacity(0.35).outlined(INK, 0.8)),
            Swatch::None => {}
        }
        canvas.text((left + 34.0, y), 12.5, Anchor::Start, 0.0, text);
    }
}

/// A PNG of an SVG figure, at twice its size, with the text set in the system's fonts.
pub struct Png {
    /// The encoded image.
    pub bytes: Vec<u8>,
    /// Whether no system font was found, so that the image has no text.
    pub without_text: bool,
}

/// Renders `svg` (as [`svg`] draws it) to PNG with resvg, at two pixels per unit.
pub fn png(svg: &str) -> Result<Png, String> {
    png_at(svg, 2.0)
}

/// Renders `svg` to PNG at `scale` pixels per unit (a thumbnail below 1).
pub fn png_at(svg: &str, scale: f32) -> Result<Png, String> {
    let mut options = resvg::usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    let without_text = options.fontdb.is_empty();
    let tree = resvg::usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size().scale_by(scale).ok_or("the figure has no size")?;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("the figure has no size")?;
    resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(scale, scale), &mut pixmap.as_mut());
    let bytes = pixmap.encode_png().map_err(|e| e.to_string())?;
    Ok(Png { bytes, without_text })
}
