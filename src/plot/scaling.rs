//! The scaling study's figure: step time against swarm size on log-log axes, one line per
//! backend and framework, each with its fitted slope in the legend.

use super::canvas::{Anchor, Canvas, Colour, Paint};
use super::teams::PALETTE;

/// One measured series: its name and `(robots, seconds per step)` points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's name, as "cpu, decentralized".
    pub name: String,
    /// `(N, seconds)`, in any order.
    pub points: Vec<(f64, f64)>,
}

/// The least-squares slope of `log10 seconds` against `log10 N` over the points with `N` in
/// `[lo, hi]` (`None` with fewer than two distinct sizes there).
pub fn slope(points: &[(f64, f64)], lo: f64, hi: f64) -> Option<f64> {
    let logs: Vec<(f64, f64)> =
        points.iter().filter(|p| p.0 >= lo && p.0 <= hi && p.1 > 0.0).map(|p| (p.0.log10(), p.1.log10())).collect();
    let n = logs.len() as f64;
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / n, logs.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (logs.len() >= 2 && sxx > 0.0).then(|| sxy / sxx)
}

/// `10^k` with a superscript exponent.
fn decade(k: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let exponent: String = k.abs().to_string().chars().map(|c| DIGITS[c as usize - '0' as usize]).collect();
    format!("10{}{exponent}", if k < 0 { "⁻" } else { "" })
}

/// The figure as SVG: `title` above, slopes fitted over `N` in `[fit_lo, fit_hi]`.
pub fn scaling_svg(title: &str, series: &[Series], fit: (f64, f64)) -> String {
    let (left, top, width, height) = (90.0, 50.0, 560.0, 420.0);
    let mut canvas = Canvas::new(left + width + 300.0, top + height + 70.0);
    canvas.text((left, 30.0), 17.0, Anchor::Start, 0.0, title);
    let all: Vec<(f64, f64)> =
        series.iter().flat_map(|s| s.points.iter().copied()).filter(|p| p.0 > 0.0 && p.1 > 0.0).collect();
    let range = |f: fn(&(f64, f64)) -> f64| {
        let (lo, hi) = all.iter().map(f).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v.log10()), b.max(v.log10())));
        if lo <= hi {
            (lo.floor(), hi.ceil().max(lo.floor() + 1.0))
        } else {
            (0.0, 1.0)
        }
    };
    let ((x0, x1), (y0, y1)) = (range(|p| p.0), range(|p| p.1));
    let pixel = |p: (f64, f64)| {
        (left + (p.0.log10() - x0) / (x1 - x0) * width, top + height - (p.1.log10() - y0) / (y1 - y0) * height)
    };
    let (grid, ink) = (Paint::line(Colour(0xe4, 0xe4, 0xe4), 0.8), Colour(0x33, 0x33, 0x33));
    for k in x0 as i32..=x1 as i32 {
        let (x, _) = pixel((10f64.powi(k), 10f64.powf(y0)));
        canvas.polyline(&[(x, top), (x, top + height)], grid);
        canvas.text((x, top + height + 19.0), 12.0, Anchor::Middle, 0.0, &decade(k));
    }
    for k in y0 as i32..=y1 as i32 {
        let (_, y) = pixel((10f64.powf(x0), 10f64.powi(k)));
        canvas.polyline(&[(left, y), (left + width, y)], grid);
        canvas.text((left - 8.0, y + 4.0), 12.0, Anchor::End, 0.0, &decade(k));
    }
    let frame = [(left, top), (left + width, top), (left + width, top + height), (left, top + height)];
    canvas.polygon(&frame, Paint::line(ink, 1.0));
    canvas.text((left + width / 2.0, top + height + 42.0), 13.0, Anchor::Middle, 0.0, "robots N");
    canvas.text((left - 60.0, top + height / 2.0), 13.0, Anchor::Middle, -90.0, "seconds per step");
    for (k, s) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let mut points: Vec<(f64, f64)> = s.points.iter().copied().filter(|p| p.0 > 0.0 && p.1 > 0.0).collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pixels: Vec<(f64, f64)> = points.iter().map(|&p| pixel(p)).collect();
        canvas.polyline(&pixels, Paint::line(colour, 2.0));
        for &p in &pixels {
            canvas.circle(p, 3.5, Paint::filled(colour));
        }
        let y = top + 12.0 + 22.0 * k as f64;
        canvas.polyline(&[(left + width + 20.0, y - 4.0), (left + width + 48.0, y - 4.0)], Paint::line(colour, 2.0));
        let fitted = match slope(&points, fit.0, fit.1) {
            Some(m) => format!("{}: slope {m:.2}", s.name),
            None => s.name.clone(),
        };
        canvas.text((left + width + 56.0, y), 13.0, Anchor::Start, 0.0, &fitted);
    }
    let note = format!(
        "slopes fitted over N from {} to {}",
        decade(fit.0.log10().round() as i32),
        decade(fit.1.log10().round() as i32)
    );
    canvas.text((left + width + 20.0, top + 22.0 * series.len() as f64 + 20.0), 12.0, Anchor::Start, 0.0, &note);
    canvas.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slope_of_a_power_law_is_its_exponent() {
        let points: Vec<(f64, f64)> = [1e3, 1e4, 1e5, 1e6].iter().map(|&n: &f64| (n, 3e-7 * n.powf(1.07))).collect();
        assert!((slope(&points, 1e3, 1e5).unwrap() - 1.07).abs() < 1e-12);
        assert_eq!(slope(&points[..1], 1e3, 1e5), None);
        let svg = scaling_svg("t", &[Series { name: "cpu".into(), points }], (1e3, 1e5));
        assert!(svg.contains("cpu: slope 1.07") && svg.contains("10³") && svg.contains("10⁶"), "{svg}");
    }
}
