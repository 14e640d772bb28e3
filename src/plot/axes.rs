//! One square panel of a figure: the map from metres to pixels at equal scale on both axes,
//! tick positions at round numbers, their labels, and the frame drawn with them.

use super::canvas::{Anchor, Canvas, Colour, Paint};

/// A square panel showing `[x0, x0 + span] × [y0, y0 + span]` in metres at pixel
/// `(left, top)`, `size` pixels wide and high.
#[derive(Debug, Clone, Copy)]
pub struct Panel {
    pub left: f64,
    pub top: f64,
    pub size: f64,
    pub x0: f64,
    pub y0: f64,
    pub span: f64,
}

impl Panel {
    /// The panel that shows every point of `points` with a margin, centred.
    pub fn fitting(points: impl Iterator<Item = (f64, f64)>, left: f64, top: f64, size: f64) -> Panel {
        let (x0, x1, y0, y1) = points.fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |(a, b, c, d), p| {
            (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1))
        });
        let (x0, x1, y0, y1) = if x0 <= x1 { (x0, x1, y0, y1) } else { (-1.0, 1.0, -1.0, 1.0) };
        let span = (x1 - x0).max(y1 - y0).max(0.5) * 1.12;
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        Panel { left, top, size, x0: cx - span / 2.0, y0: cy - span / 2.0, span }
    }

    /// Pixels per metre.
    pub fn scale(&self) -> f64 {
        self.size / self.span
    }

    /// The pixel of the point `p` in metres (y grows upwards on the page).
    pub fn pixel(&self, p: (f64, f64)) -> (f64, f64) {
        (self.left + (p.0 - self.x0) * self.scale(), self.top + self.size - (p.1 - self.y0) * self.scale())
    }

    /// The frame, light grid lines and labelled ticks at round numbers, and the axis names.
    pub fn draw_frame(&self, canvas: &mut Canvas, x_name: &str, y_name: &str) {
        let grid = Paint::line(Colour(0xe4, 0xe4, 0xe4), 0.8);
        let ink = Colour(0x33, 0x33, 0x33);
        let step = tick_step(self.span);
        let (bottom, right) = (self.top + self.size, self.left + self.size);
        for v in ticks(self.x0, self.x0 + self.span, step) {
            let (x, _) = self.pixel((v, self.y0));
            canvas.polyline(&[(x, self.top), (x, bottom)], grid);
            canvas.polyline(&[(x, bottom), (x, bottom + 5.0)], Paint::line(ink, 1.0));
            canvas.text((x, bottom + 19.0), 12.0, Anchor::Middle, 0.0, &tick_label(v, step));
        }
        for v in ticks(self.y0, self.y0 + self.span, step) {
            let (_, y) = self.pixel((self.x0, v));
            canvas.polyline(&[(self.left, y), (right, y)], grid);
            canvas.polyline(&[(self.left - 5.0, y), (self.left, y)], Paint::line(ink, 1.0));
            canvas.text((self.left - 8.0, y + 4.0), 12.0, Anchor::End, 0.0, &tick_label(v, step));
        }
        canvas.polygon(
            &[(self.left, self.top), (right, self.top), (right, bottom), (self.left, bottom)],
            Paint::line(ink, 1.0),
        );
        canvas.text((self.left + self.size / 2.0, bottom + 38.0), 13.0, Anchor::Middle, 0.0, x_name);
        canvas.text((self.left - 46.0, self.top + self.size / 2.0), 13.0, Anchor::Middle, -90.0, y_name);
    }
}

/// A round step (1, 2 or 5 times a power of ten) giving four to ten ticks over `span`.
pub fn tick_step(span: f64) -> f64 {
    let raw = span / 6.0;
    let power = 10f64.powf(raw.log10().floor());
    let mantissa = raw / power;
    power
        * if mantissa < 1.5 {
            1.0
        } else if mantissa < 3.5 {
            2.0
        } else if mantissa < 7.5 {
            5.0
        } else {
            10.0
        }
}

/// The multiples of `step` in `[lo, hi]`.
pub fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick's label with as many decimals as the step needs, a typographic minus, and zero as "0".
pub fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{:.*}", decimals, v);
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        "0".to_string()
    } else {
        s.replacen('-', "\u{2212}", 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_labels_never_read_minus_zero() {
        assert_eq!(tick_step(3.0), 0.5);
        assert_eq!(tick_step(10.0), 2.0);
        assert!((tick_step(0.06) - 0.01).abs() < 1e-15);
        let step = tick_step(2.4);
        let labels: Vec<String> = ticks(-1.2, 1.2, step).iter().map(|&v| tick_label(v, step)).collect();
        assert_eq!(labels, ["\u{2212}1.0", "\u{2212}0.5", "0", "0.5", "1.0"]);
        // A tick that is zero up to rounding (−1e-17) reads "0".
        assert_eq!(tick_label(-1e-17, 0.5), "0");
        assert_eq!(tick_label(3.0, 1.0), "3");
    }
}
