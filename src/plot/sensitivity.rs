//! A Monte Carlo study's varied parameters against its outcome: one scatter panel per
//! parameter of `[montecarlo.vary]`, each rollout a dot at (its drawn value, its closest
//! approach), green where it succeeded and red where it did not, with the safety distance
//! dashed across — where a parameter's range turns into collisions is read at a glance.

use super::axes::{tick_label, tick_step, ticks};
use super::canvas::{Anchor, Canvas, Colour, Paint};
use super::histogram::{axis_range, MARK};
use super::INK;

/// One panel: the parameter's name and, per rollout that has a closest approach, its value,
/// its closest approach and whether it succeeded.
#[derive(Debug, Clone, PartialEq)]
pub struct Scatter {
    /// The parameter, as the x axis names it.
    pub name: String,
    /// `(value, closest approach, succeeded)` per rollout.
    pub points: Vec<(f64, f64, bool)>,
}

const PANEL: f64 = 300.0;
const LEFT: f64 = 76.0;
const TOP: f64 = 64.0;
const GAP: f64 = 80.0;
const GOOD: Colour = Colour(0x59, 0xa1, 0x4f);
const BAD: Colour = Colour(0xe1, 0x57, 0x59);

/// Round axis limits over `values` (and `also`), never an empty range.
fn limits(values: impl Iterator<Item = f64>, also: Option<f64>) -> (f64, f64, f64) {
    let (lo, hi) = values.chain(also).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo < hi { (lo, hi) } else { (lo - lo.abs().max(1.0) * 0.05, hi + hi.abs().max(1.0) * 0.05) };
    let step = tick_step(hi - lo);
    ((lo / step).floor() * step, (hi / step).ceil() * step, step)
}

/// The figure as SVG, `title` above its panels; `safety_distance` dashed across each.
pub fn sensitivity_svg(title: &str, panels: &[Scatter], safety_distance: Option<f64>) -> String {
    let width = (LEFT + panels.len() as f64 * (PANEL + GAP)).max(720.0);
    let mut canvas = Canvas::new(width, TOP + PANEL + 90.0);
    canvas.text((LEFT, 30.0), 17.0, Anchor::Start, 0.0, title);
    for (k, s) in panels.iter().enumerate() {
        let left = LEFT + k as f64 * (PANEL + GAP);
        let frame = [(left, TOP), (left + PANEL, TOP), (left + PANEL, TOP + PANEL), (left, TOP + PANEL)];
        canvas.text((left + PANEL / 2.0, TOP + PANEL + 44.0), 13.0, Anchor::Middle, 0.0, &s.name);
        canvas.text((left - 52.0, TOP + PANEL / 2.0), 13.0, Anchor::Middle, -90.0, "closest approach (m)");
        let failed = s.points.iter().filter(|p| !p.2).count();
        let note = format!("{} rollouts: green succeeded, red not ({failed})", s.points.len());
        canvas.text((left + PANEL, TOP - 10.0), 12.0, Anchor::End, 0.0, &note);
        if s.points.is_empty() {
            canvas.polygon(&frame, Paint::line(INK, 1.0));
            canvas.text((left + PANEL / 2.0, TOP + PANEL / 2.0), 13.0, Anchor::Middle, 0.0, "none");
            continue;
        }
        let (x0, x1, x_step) = limits(s.points.iter().map(|p| p.0), None);
        // The safety distance widens the axis only when it is near the data, as on the
        // histograms ([`axis_range`]); far from them it would squeeze them into a band, and is
        // named at the edge.
        let (lo, hi) = s.points.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let near = safety_distance.filter(|&d| axis_range(&[lo, hi], Some(d)).2);
        let (y0, y1, y_step) = limits(s.points.iter().map(|p| p.1), near);
        let px = |x: f64| left + (x - x0) / (x1 - x0) * PANEL;
        let py = |y: f64| TOP + PANEL - (y - y0) / (y1 - y0) * PANEL;
        let grid = Paint::line(Colour(0xe4, 0xe4, 0xe4), 0.8);
        for x in ticks(x0, x1, x_step) {
            canvas.polyline(&[(px(x), TOP), (px(x), TOP + PANEL)], grid);
            canvas.text((px(x), TOP + PANEL + 19.0), 12.0, Anchor::Middle, 0.0, &tick_label(x, x_step));
        }
        for y in ticks(y0, y1, y_step) {
            canvas.polyline(&[(left, py(y)), (left + PANEL, py(y))], grid);
            canvas.text((left - 8.0, py(y) + 4.0), 12.0, Anchor::End, 0.0, &tick_label(y, y_step));
        }
        for (good, colour) in [(true, GOOD), (false, BAD)] {
            let dots: Vec<(f64, f64)> = s.points.iter().filter(|p| p.2 == good).map(|p| (px(p.0), py(p.1))).collect();
            canvas.circles(&dots, 2.6, Paint::filled(colour).opacity(0.75));
        }
        match (safety_distance, near) {
            (Some(ds), Some(_)) => {
                canvas.polyline(&[(left, py(ds)), (left + PANEL, py(ds))], Paint::line(MARK, 1.6).dashed());
                canvas.text_on_white(
                    (left + 6.0, py(ds) - 6.0),
                    12.0,
                    Anchor::Start,
                    &format!("safety distance {ds} m"),
                );
            }
            (Some(ds), None) if ds < lo => {
                let note = format!("\u{2193} safety distance {ds} m, below");
                canvas.text_on_white((left + 6.0, TOP + PANEL - 8.0), 12.0, Anchor::Start, &note);
            }
            (Some(ds), None) => {
                let note = format!("\u{2191} safety distance {ds} m, above");
                canvas.text_on_white((left + 6.0, TOP + 16.0), 12.0, Anchor::Start, &note);
            }
            _ => {}
        }
        canvas.polygon(&frame, Paint::line(INK, 1.0));
    }
    canvas.finish()
}
