//! Pictures of a run drawn like the paper's figures: trajectories, start and goal markers,
//! formation polygons fading from light to dark over time, and the safety discs.

use nalgebra::DVector;
use plotters::prelude::*;

use crate::goal::Goal;
use crate::scenario::Scenario;
use crate::sim::Sample;

/// How many formation snapshots are drawn between the first and the last state.
const SNAPSHOTS: usize = 8;

fn xy(q: &DVector<f64>, dim: usize, r: usize) -> (f64, f64) {
    (q[r * dim], q[r * dim + 1])
}

fn disc(center: (f64, f64), radius: f64) -> Vec<(f64, f64)> {
    (0..48)
        .map(|k| std::f64::consts::TAU * k as f64 / 48.0)
        .map(|a| (center.0 + radius * a.cos(), center.1 + radius * a.sin()))
        .collect()
}

fn star(center: (f64, f64), size: f64) -> Vec<(f64, f64)> {
    (0..10)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 5.0;
            let r = if k % 2 == 0 { size } else { 0.4 * size };
            (center.0 + r * a.cos(), center.1 + r * a.sin())
        })
        .collect()
}

/// Draws the run as SVG text (3-D runs are drawn from above, in `x` and `y`).
pub fn svg(scenario: &Scenario, framework: &str, samples: &[Sample]) -> Result<String, String> {
    let dim = scenario.dim;
    let n = scenario.robots();
    let spec = scenario.metric_spec();
    let goals: Vec<(usize, Goal)> = scenario.goals();
    let goal_points: Vec<(f64, f64)> = goals
        .iter()
        .flat_map(|(_, g)| match g {
            Goal::Cycle { points, .. } => points.iter().map(|p| (p[0], p[1])).collect(),
            Goal::Fixed(p) => vec![(p[0], p[1])],
            Goal::Circle { .. } => vec![],
        })
        .collect();
    let mut points: Vec<(f64, f64)> = samples.iter().flat_map(|s| (0..n).map(move |r| xy(&s.q, dim, r))).collect();
    points.extend(&goal_points);
    for (_, c, radius) in &spec.obstacles {
        points.extend(disc((c[0], c[1]), *radius));
    }
    let (mut x0, mut x1, mut y0, mut y1) =
        points.iter().fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |(a, b, c, d), p| {
            (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1))
        });
    let span = (x1 - x0).max(y1 - y0).max(0.5) * 1.15;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (x0, x1, y0, y1) = (cx - span / 2.0, cx + span / 2.0, cy - span / 2.0, cy + span / 2.0);
    let marker = span / 60.0;

    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (720, 760)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<std::io::Error>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{} ({framework})", scenario.name), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(44)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart.configure_mesh().x_desc("x (m)").y_desc("y (m)").light_line_style(WHITE.mix(0.0)).draw().map_err(e)?;

        for (_, c, radius) in &spec.obstacles {
            chart
                .draw_series(std::iter::once(Polygon::new(disc((c[0], c[1]), *radius), BLACK.mix(0.25).filled())))
                .map_err(e)?;
        }
        for (_, g) in &goals {
            if let Goal::Circle { center, radius, .. } = g {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        disc((center[0], center[1]), *radius).into_iter().cycle().take(49).collect::<Vec<_>>(),
                        GREEN.mix(0.5),
                    )))
                    .map_err(e)?;
            }
        }
        let last = samples.len().saturating_sub(1);
        if !spec.edges.is_empty() && last > 0 {
            for k in 0..=SNAPSHOTS {
                let s = &samples[k * last / SNAPSHOTS];
                let shade = 0.15 + 0.85 * k as f64 / SNAPSHOTS as f64;
                let style = RGBColor(40, 60, 140).mix(shade);
                chart
                    .draw_series(spec.edges.iter().map(|&(i, j, _)| {
                        PathElement::new(vec![xy(&s.q, dim, i), xy(&s.q, dim, j)], style.stroke_width(1))
                    }))
                    .map_err(e)?;
            }
        }
        for r in 0..n {
            let path: Vec<(f64, f64)> = samples.iter().map(|s| xy(&s.q, dim, r)).collect();
            chart.draw_series(LineSeries::new(path, RGBColor(255, 140, 0).stroke_width(2))).map_err(e)?;
        }
        if let (Some(ds), Some(end)) = (scenario.safety_distance(), samples.last()) {
            for r in 0..n {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        disc(xy(&end.q, dim, r), ds / 2.0),
                        RED.mix(0.12).filled(),
                    )))
                    .map_err(e)?;
            }
        }
        let start = &samples[0];
        chart.draw_series((0..n).map(|r| Circle::new(xy(&start.q, dim, r), 5, BLUE.filled()))).map_err(e)?;
        chart.draw_series(goal_points.iter().map(|&p| Polygon::new(star(p, marker), GREEN.filled()))).map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(text)
}
