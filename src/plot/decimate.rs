//! Paths thinned by their geometry: the Ramer–Douglas–Peucker rule keeps the fewest points
//! whose polyline stays within a tolerance of every dropped point, so a straight stretch costs
//! two points and a tight turn keeps what it needs, whatever the sampling rate.

/// The indices of `points` to keep: the first, the last, and enough between them that every
/// dropped point lies within `tolerance` of the segment that replaces it.
pub fn decimate(points: &[(f64, f64)], tolerance: f64) -> Vec<usize> {
    let n = points.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    // An explicit stack of spans: the recursion depth would follow the path's length.
    let mut spans = vec![(0, n - 1)];
    while let Some((a, b)) = spans.pop() {
        let (far, distance) = (a + 1..b)
            .map(|k| (k, distance_to_segment(points[k], points[a], points[b])))
            .fold((a, 0.0), |best, c| if c.1 > best.1 { c } else { best });
        if distance > tolerance {
            keep[far] = true;
            spans.push((a, far));
            spans.push((far, b));
        }
    }
    (0..n).filter(|&k| keep[k]).collect()
}

/// The distance from `p` to the segment from `a` to `b`.
pub fn distance_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let length2 = dx * dx + dy * dy;
    let s = if length2 > 0.0 { (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / length2).clamp(0.0, 1.0) } else { 0.0 };
    (p.0 - a.0 - s * dx).hypot(p.1 - a.1 - s * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every dropped point lies within the tolerance of the kept polyline (checked against
    /// every kept segment, independently of how the points were chosen), and a straight line
    /// keeps only its ends.
    #[test]
    fn dropped_points_stay_within_the_tolerance() {
        let spiral: Vec<(f64, f64)> =
            (0..5000).map(|k| k as f64 * 0.01).map(|t| (t * t.cos() * 40.0, t * t.sin() * 40.0)).collect();
        for tolerance in [0.05, 0.25, 2.0] {
            let kept = decimate(&spiral, tolerance);
            assert!(kept.len() < spiral.len() && kept[0] == 0 && *kept.last().unwrap() == spiral.len() - 1);
            for (k, &p) in spiral.iter().enumerate() {
                let nearest = kept
                    .windows(2)
                    .map(|w| distance_to_segment(p, spiral[w[0]], spiral[w[1]]))
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest <= tolerance * (1.0 + 1e-12), "point {k} is {nearest} from the polyline");
            }
        }
        let line: Vec<(f64, f64)> = (0..100).map(|k| (k as f64, 2.0 * k as f64)).collect();
        assert_eq!(decimate(&line, 0.01), vec![0, 99]);
    }
}
