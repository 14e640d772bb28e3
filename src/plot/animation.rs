//! An animated GIF of a run for slides and READMEs, drawn like the figure: the same scene,
//! colours and panel, at [`FRAMES`] instants, each robot a dot with a short trail, the goals,
//! obstacles and formation edges, and the time in the title. Of 3-D runs, the x–y projection.
//! Frames are rendered by resvg and reduced to 256 colours each (NeuQuant), so the file stays
//! within a few megabytes whatever the run.

use super::canvas::{Anchor, Canvas, Colour, Paint};
use super::{extent, scene, star, Panel, INK};
use crate::scenario::Scenario;
use crate::sim::Sample;

/// Frames of the animation (fewer when the run kept fewer states).
pub const FRAMES: usize = 80;
/// Side of the panel, pixels.
const SIZE: f64 = 420.0;
/// Trail behind each robot, as a share of the run.
const TRAIL: f64 = 0.08;
/// Hundredths of a second each frame shows.
const DELAY: u16 = 8;

/// The GIF of the run of `scenario` whose plot track is `track`, titled with `framework`.
pub fn gif(scenario: &Scenario, framework: &str, track: &[Sample]) -> Result<Vec<u8>, String> {
    let scene = scene(scenario, track);
    let panel = Panel::fitting(extent(&scene, 0, 1), 56.0, 44.0, SIZE);
    let (width, height) = ((SIZE + 76.0) as u16, (SIZE + 96.0) as u16);
    let count = FRAMES.min(track.len()).max(1);
    let mut bytes = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut bytes, width, height, &[]).map_err(|e| e.to_string())?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| e.to_string())?;
        let mut options = resvg::usvg::Options::default();
        options.fontdb_mut().load_system_fonts();
        for k in 0..count {
            let s = if count > 1 { k * (track.len() - 1) / (count - 1) } else { 0 };
            let svg = frame(&scene, &panel, framework, &scenario.name, s, (width, height));
            let tree = resvg::usvg::Tree::from_str(&svg, &options).map_err(|e| e.to_string())?;
            let mut pixmap =
                resvg::tiny_skia::Pixmap::new(width as u32, height as u32).ok_or("the frame has no size")?;
            resvg::render(&tree, resvg::tiny_skia::Transform::identity(), &mut pixmap.as_mut());
            let mut rgba = pixmap.take();
            let mut frame = gif::Frame::from_rgba_speed(width, height, &mut rgba, 10);
            frame.delay = DELAY;
            encoder.write_frame(&frame).map_err(|e| e.to_string())?;
        }
    }
    Ok(bytes)
}

/// Frame `s` of the track as SVG.
fn frame(scene: &super::Scene, panel: &Panel, framework: &str, name: &str, s: usize, size: (u16, u16)) -> String {
    let mut canvas = Canvas::new(size.0 as f64, size.1 as f64);
    canvas.polygon(
        &[(0.0, 0.0), (size.0 as f64, 0.0), (size.0 as f64, size.1 as f64), (0.0, size.1 as f64)],
        Paint::filled(Colour(255, 255, 255)),
    );
    let t = scene.track[s].t;
    canvas.text((56.0, 26.0), 15.0, Anchor::Start, 0.0, &format!("{name} ({framework})   t = {t:.1} s"));
    panel.draw_frame(&mut canvas, "x (m)", "y (m)");
    canvas.begin_clip(panel.left, panel.top, panel.size, panel.size);
    let at = |sample: usize, robot: usize| panel.pixel(scene.point(sample, robot, (0, 1)));
    for (c, r) in &scene.obstacles {
        canvas.circle(
            panel.pixel((c[0], c[1])),
            r * panel.scale(),
            Paint::filled(Colour(0x88, 0x88, 0x88)).opacity(0.35),
        );
    }
    for (r, p) in &scene.goal_points {
        canvas.polygon(&star(panel.pixel((p[0], p[1])), 5.0), Paint::filled(scene.colours[*r]).outlined(INK, 0.5));
    }
    let first = scene.track.partition_point(|x| x.t < t - TRAIL * scene.track.last().map_or(0.0, |l| l.t));
    for r in scene.drawn() {
        if s > first {
            let path: Vec<(f64, f64)> = (first..=s).map(|k| at(k, r)).collect();
            canvas.polyline(&path, Paint::line(scene.colours[r], 1.2).opacity(0.5));
        }
    }
    for &(i, j) in &scene.edges {
        canvas.polyline(&[at(s, i), at(s, j)], Paint::line(INK, 1.0).opacity(0.6));
    }
    let dot = scene.safety_distance.map_or(3.0, |d| (d / 2.0 * panel.scale()).clamp(2.0, 8.0));
    for r in scene.drawn() {
        canvas.circle(at(s, r), dot, Paint::filled(scene.colours[r]));
    }
    canvas.end_group();
    canvas.finish()
}
