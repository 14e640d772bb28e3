//! A Monte Carlo study's histograms, side by side: one panel per metric over the rollouts,
//! with round bin edges, counts on the left axis and an optional marked value (the safety
//! distance on the closest approach). A long tail (the values beyond a panel's 95th percentile,
//! where they would squeeze the rest into a bar or two) is left off the axis and counted in
//! the panel's corner.

use super::axes::{tick_label, tick_step, ticks};
use super::canvas::{Anchor, Canvas, Colour, Paint};
use super::teams::PALETTE;

/// One panel: its axis name, its values, and a value to mark with its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// The quantity and its unit, as the x axis names it.
    pub name: String,
    /// One value per rollout that has it.
    pub values: Vec<f64>,
    /// A value drawn as a dashed line across the panel, and its label.
    pub mark: Option<(f64, String)>,
}

const PANEL: f64 = 330.0;
const HEIGHT: f64 = 240.0;
const LEFT: f64 = 70.0;
const TOP: f64 = 64.0;
const GAP: f64 = 90.0;
const INK: Colour = Colour(0x33, 0x33, 0x33);
pub(super) const MARK: Colour = Colour(0xc0, 0x39, 0x2b);

/// Round bin edges over `[lo, hi]` (and the mark), about `√n` bins, between 5 and 40.
fn edges(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let bins = ((n as f64).sqrt().ceil() as usize).clamp(5, 40) as f64;
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) * 0.1 };
    let width = tick_step(span * 6.0 / bins);
    let first = (lo / width).floor();
    let count = (((hi / width).floor() - first) as usize + 1).max(1);
    (0..=count).map(|k| (first + k as f64) * width).collect()
}

/// The values a panel's axis spans, and how many it leaves off and the largest of them: with
/// at least 100 values whose largest is more than three times as far from the smallest as the
/// 95th percentile, those beyond the 95th percentile.
fn tail(values: &[f64]) -> (Vec<f64>, Option<(usize, f64)>) {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (Some(&first), Some(&last)) = (sorted.first(), sorted.last()) else { return (sorted, None) };
    let p95 = sorted[(sorted.len() - 1) * 95 / 100];
    if sorted.len() < 100 || last - first <= 3.0 * (p95 - first) {
        return (sorted, None);
    }
    let keep = sorted.partition_point(|&v| v <= p95);
    let beyond = sorted.len() - keep;
    sorted.truncate(keep);
    (sorted, Some((beyond, last)))
}

/// The span of a panel's axis over its `shown` values (sorted), and whether `mark` is on it: a
/// mark within half the values' span of them widens the axis to it; one farther off (a safety
/// distance far below every closest approach) would squeeze the data into a corner, so the
/// axis keeps to the data and the mark is named at its edge.
pub(super) fn axis_range(shown: &[f64], mark: Option<f64>) -> (f64, f64, bool) {
    let (lo, hi) = (shown[0], shown[shown.len() - 1]);
    let span = (hi - lo).max(lo.abs() * 0.1).max(f64::MIN_POSITIVE);
    match mark {
        Some(m) if m >= lo - 0.5 * span && m <= hi + 0.5 * span => (lo.min(m), hi.max(m), true),
        _ => (lo, hi, false),
    }
}

/// The figure as SVG, `title` above its panels.
pub fn histograms_svg(title: &str, panels: &[Histogram]) -> String {
    let width = LEFT + panels.len() as f64 * (PANEL + GAP);
    let mut canvas = Canvas::new(width, TOP + HEIGHT + 70.0);
    canvas.text((LEFT, 30.0), 17.0, Anchor::Start, 0.0, title);
    for (k, h) in panels.iter().enumerate() {
        let left = LEFT + k as f64 * (PANEL + GAP);
        let colour = PALETTE[k % PALETTE.len()];
        let frame = [(left, TOP), (left + PANEL, TOP), (left + PANEL, TOP + HEIGHT), (left, TOP + HEIGHT)];
        canvas.text((left + PANEL / 2.0, TOP + HEIGHT + 44.0), 13.0, Anchor::Middle, 0.0, &h.name);
        canvas.text((left - 46.0, TOP + HEIGHT / 2.0), 13.0, Anchor::Middle, -90.0, "rollouts");
        let summary = format!("{} rollouts", h.values.len());
        canvas.text((left + PANEL, TOP - 10.0), 12.0, Anchor::End, 0.0, &summary);
        if h.values.is_empty() {
            canvas.polygon(&frame, Paint::line(INK, 1.0));
            canvas.text((left + PANEL / 2.0, TOP + HEIGHT / 2.0), 13.0, Anchor::Middle, 0.0, "none");
            continue;
        }
        let mark = h.mark.as_ref().map(|m| m.0);
        let (shown, beyond) = tail(&h.values);
        if let Some((count, largest)) = beyond {
            let note = format!("{count} beyond, up to {largest:.3}");
            canvas.text((left + PANEL - 6.0, TOP + 16.0), 12.0, Anchor::End, 0.0, &note);
        }
        let (lo, hi, mark_on_axis) = axis_range(&shown, mark);
        let edges = edges(lo, hi, shown.len());
        let (x0, x1, width) = (edges[0], *edges.last().expect("two edges"), edges[1] - edges[0]);
        let mut counts = vec![0usize; edges.len() - 1];
        for &v in &shown {
            let bin = (((v - x0) / width).floor().max(0.0) as usize).min(counts.len() - 1);
            counts[bin] += 1;
        }
        let top = *counts.iter().max().expect("a bin") as f64;
        let count_step = tick_step(top).max(1.0);
        let y1 = (top / count_step).ceil() * count_step;
        let px = |x: f64| left + (x - x0) / (x1 - x0) * PANEL;
        let py = |y: f64| TOP + HEIGHT - y / y1 * HEIGHT;
        let grid = Paint::line(Colour(0xe4, 0xe4, 0xe4), 0.8);
        for y in ticks(0.0, y1, count_step) {
            canvas.polyline(&[(left, py(y)), (left + PANEL, py(y))], grid);
            canvas.text((left - 8.0, py(y) + 4.0), 12.0, Anchor::End, 0.0, &tick_label(y, count_step));
        }
        for (b, &c) in counts.iter().enumerate() {
            let (a, z) = (px(edges[b]), px(edges[b + 1]));
            let bar = [(a, py(0.0)), (a, py(c as f64)), (z, py(c as f64)), (z, py(0.0))];
            canvas.polygon(&bar, Paint::filled(colour).opacity(0.85).outlined(Colour(0xff, 0xff, 0xff), 0.8));
        }
        let x_step = tick_step(x1 - x0);
        for x in ticks(x0, x1, x_step) {
            canvas.polyline(&[(px(x), TOP + HEIGHT), (px(x), TOP + HEIGHT + 5.0)], Paint::line(INK, 1.0));
            canvas.text((px(x), TOP + HEIGHT + 19.0), 12.0, Anchor::Middle, 0.0, &tick_label(x, x_step));
        }
        canvas.polygon(&frame, Paint::line(INK, 1.0));
        // The mark above the bars and the frame, its label on a white ground; off the axis,
        // named at the edge it lies beyond.
        match &h.mark {
            Some((at, label)) if mark_on_axis => {
                canvas.polyline(&[(px(*at), TOP), (px(*at), TOP + HEIGHT)], Paint::line(MARK, 2.0).dashed());
                let (anchor, dx) =
                    if px(*at) > left + PANEL * 0.6 { (Anchor::End, -5.0) } else { (Anchor::Start, 5.0) };
                // Below the tail's note in the corner.
                canvas.text_on_white((px(*at) + dx, TOP + 34.0), 12.0, anchor, label);
            }
            Some((at, label)) if *at < x0 => {
                canvas.text_on_white((left + 6.0, TOP + 16.0), 12.0, Anchor::Start, &format!("\u{2190} {label}"));
            }
            Some((_, label)) => {
                let note = format!("{label} \u{2192}");
                canvas.text_on_white((left + PANEL - 6.0, TOP + 34.0), 12.0, Anchor::End, &note);
            }
            None => {}
        }
    }
    canvas.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_round_and_cover_the_values_and_the_mark() {
        let e = edges(0.173, 0.912, 100);
        let width = e[1] - e[0];
        assert!(e[0] <= 0.173 && *e.last().unwrap() >= 0.912, "{e:?}");
        // Edges on multiples of a round width (1, 2 or 5 times a power of ten).
        assert!(e.iter().all(|x| (x / width - (x / width).round()).abs() < 1e-6), "{e:?}");
        let mantissa = width / 10f64.powf(width.log10().floor());
        assert!([1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9), "width {width}");
        assert!((5..=41).contains(&(e.len() - 1)), "{} bins", e.len() - 1);
        // One value: a panel of its own width, never an empty range.
        assert!(edges(2.0, 2.0, 1).len() >= 2);
        let svg = histograms_svg(
            "t",
            &[
                Histogram {
                    name: "closest approach (m)".into(),
                    values: vec![0.2, 0.3],
                    mark: Some((0.18, "d_S".into())),
                },
                Histogram { name: "time to goals (s)".into(), values: vec![], mark: None },
            ],
        );
        assert!(svg.contains("closest approach (m)") && svg.contains("d_S") && svg.contains("none"), "{svg}");
        // A long tail: the values beyond the 95th percentile (0.95) are counted, not drawn.
        let mut values: Vec<f64> = (0..200).map(|k| k as f64 / 200.0).collect();
        values.extend([50.0, 60.0]);
        let (shown, beyond) = tail(&values);
        assert_eq!((shown.len(), beyond), (191, Some((11, 60.0))));
        assert_eq!(tail(&values[..200]).1, None);
    }

    #[test]
    fn a_far_mark_leaves_the_axis_to_the_data_and_is_named_at_its_edge() {
        // Closest approaches 0.26–0.28 m against a safety distance of 0.18 m: the axis keeps to
        // the data (the data would otherwise fill its right fifth).
        assert_eq!(axis_range(&[0.26, 0.27, 0.28], Some(0.18)), (0.26, 0.28, false));
        // A mark within half the data's span of them is on the axis.
        assert_eq!(axis_range(&[0.20, 0.30], Some(0.16)), (0.16, 0.30, true));
        assert_eq!(axis_range(&[0.01, 0.09], Some(0.05)), (0.01, 0.09, true));
        let panel = |mark| Histogram { name: "closest approach (m)".into(), values: vec![0.26, 0.28], mark };
        let svg = histograms_svg("t", &[panel(Some((0.18, "safety distance 0.18 m".into())))]);
        assert!(svg.contains("\u{2190} safety distance 0.18 m") && !svg.contains(">0.18<"), "{svg}");
        let near = histograms_svg("t", &[panel(Some((0.25, "d_S".into())))]);
        assert!(near.contains("stroke-dasharray") && near.contains("paint-order=\"stroke\""), "{near}");
    }
}
