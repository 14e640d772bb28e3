//! An animated GIF of a run for slides and READMEs, drawn like the figure: the same scene,
//! colours and panel, at [`FRAMES`] instants, each robot a dot with a short trail, the goals,
//! obstacles and formation edges, and the time in the title. Of 3-D runs, the x–y projection.
//! Frames are rendered by resvg and reduced to 256 colours each (NeuQuant); after the first,
//! each frame holds only the rectangle that changed, its unchanged pixels transparent over the
//! frame before, so the file stays small whatever the run.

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
        let mut previous: Option<Vec<u8>> = None;
        for k in 0..count {
            let s = if count > 1 { k * (track.len() - 1) / (count - 1) } else { 0 };
            let svg = frame(&scene, &panel, framework, &scenario.name, s, (width, height));
            let tree = resvg::usvg::Tree::from_str(&svg, &options).map_err(|e| e.to_string())?;
            let mut pixmap =
                resvg::tiny_skia::Pixmap::new(width as u32, height as u32).ok_or("the frame has no size")?;
            resvg::render(&tree, resvg::tiny_skia::Transform::identity(), &mut pixmap.as_mut());
            let rgba = pixmap.take();
            let mut frame = match &previous {
                None => gif::Frame::from_rgba_speed(width, height, &mut rgba.clone(), 10),
                Some(before) => changes(before, &rgba, width),
            };
            frame.delay = DELAY;
            frame.dispose = gif::DisposalMethod::Keep;
            encoder.write_frame(&frame).map_err(|e| e.to_string())?;
            previous = Some(rgba);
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
    let dot = |r: usize| scene.body(r).map_or(3.0, |b| (b * panel.scale()).clamp(2.0, 8.0));
    for r in scene.drawn() {
        canvas.circle(at(s, r), dot(r), Paint::filled(scene.colours[r]));
    }
    canvas.end_group();
    canvas.finish()
}

/// The GIF frame that turns the image `before` into `after` (RGBA, `width` pixels wide): the
/// smallest rectangle holding every changed pixel, its unchanged pixels transparent (kept
/// from the frame before), or one transparent pixel where nothing changed.
fn changes(before: &[u8], after: &[u8], width: u16) -> gif::Frame<'static> {
    let w = width as usize;
    let changed = |k: usize| before[4 * k..4 * k + 4] != after[4 * k..4 * k + 4];
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for k in (0..after.len() / 4).filter(|&k| changed(k)) {
        let (x, y) = (k % w, k / w);
        (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
    }
    if x0 == usize::MAX {
        let mut frame = gif::Frame::from_rgba_speed(1, 1, &mut [0, 0, 0, 0], 10);
        frame.transparent = Some(0);
        return frame;
    }
    let (cw, ch) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut part = Vec::with_capacity(4 * cw * ch);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let k = y * w + x;
            part.extend_from_slice(if changed(k) { &after[4 * k..4 * k + 4] } else { &[0, 0, 0, 0] });
        }
    }
    let mut frame = gif::Frame::from_rgba_speed(cw as u16, ch as u16, &mut part, 10);
    (frame.left, frame.top) = (x0 as u16, y0 as u16);
    frame
}
