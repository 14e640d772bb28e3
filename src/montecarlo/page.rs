//! `study.html`: a study's page, one self-contained file beside its results: the key figures,
//! the histograms, and the table of the rollouts kept to be watched (`--keep K`), each linked to
//! its run directory's `viewer.html`.

use std::fmt::Write;

use super::{Results, Row};
use crate::plot::escape;

/// A rollout kept to be watched: its row and its run directory relative to the page, or why
/// it has none (its replay could not begin).
#[derive(Debug, Clone)]
pub struct Kept {
    /// Its row in the study.
    pub row: Row,
    /// Its run directory beside the page, or why it has none.
    pub dir: std::result::Result<String, String>,
}

/// The page of `results` with its `kept` rollouts.
pub fn study_html(results: &Results, kept: &[Kept]) -> String {
    let (s, st) = (&results.summary, &results.summary.statistics);
    let id = &s.identity;
    let percent = |p: f64| format!("{:.1} %", 100.0 * p);
    let interval = |ci: [f64; 2]| format!("{:.1}–{:.1} %", 100.0 * ci[0], 100.0 * ci[1]);
    let quantiles =
        |q: Option<[f64; 3]>| q.map_or("–".into(), |q| format!("{:.4} / {:.4} / {:.4}", q[0], q[1], q[2]));
    let mut figures = vec![
        (
            "rollouts".to_string(),
            format!("{} of {}{}", st.rollouts, id.study_rollouts, if s.complete { "" } else { " (incomplete)" }),
        ),
        ("failed".into(), st.failures.to_string()),
        (
            "collided".into(),
            format!("{} (95 % Wilson {})", percent(st.collision_probability), interval(st.collision_ci95)),
        ),
        (
            "succeeded".into(),
            format!("{} (95 % Wilson {})", percent(st.success_probability), interval(st.success_ci95)),
        ),
        ("closest approach, m (5 / 50 / 95 %)".into(), quantiles(st.min_pair_distance_quantiles)),
        ("final goal error, m (5 / 50 / 95 %)".into(), quantiles(st.final_goal_error_quantiles)),
    ];
    if let Some(mean) = st.time_to_goals_mean {
        figures.push(("time to goals, s (mean)".into(), format!("{mean:.2} over {} rollouts", st.time_to_goals_count)));
    }
    let mut html = String::new();
    let title = format!("{}: {} rollouts on {} (seed {})", id.scenario, st.rollouts, id.backend, id.seed);
    write!(html, "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>", escape(&title))
        .unwrap();
    html.push_str(STYLE);
    write!(
        html,
        "</head><body><h1>{}</h1><p>{} robots, {} steps of {} s, {} framework</p><table class=\"figures\">",
        escape(&title),
        id.robots,
        id.steps,
        id.dt,
        escape(&id.framework)
    )
    .unwrap();
    for (name, value) in &figures {
        write!(html, "<tr><th>{}</th><td>{}</td></tr>", escape(name), escape(value)).unwrap();
    }
    html.push_str("</table>");
    html.push_str(&results.histograms());
    if let Some(svg) = results.sensitivity() {
        html.push_str(&svg);
    }
    html.push_str(&kept_table(&id.parameters, kept));
    html.push_str("</body></html>\n");
    html
}

/// The table of kept rollouts, worst first.
fn kept_table(parameters: &[String], kept: &[Kept]) -> String {
    if kept.is_empty() {
        return "<p>No rollout was kept: a study that keeps its K worst (<code>--keep K</code> on the command line, <code>keep=K</code> in Python) links their viewers here.</p>".into();
    }
    let number = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v:.4}"));
    let mut html = String::from("<h2>Rollouts kept, worst first</h2><table class=\"kept\"><tr><th>rollout</th>");
    for p in parameters {
        write!(html, "<th>{}</th>", escape(p)).unwrap();
    }
    html.push_str("<th>closest approach (m)</th><th>collisions</th><th>final goal error (m)</th><th>goals reached</th><th>time to goals (s)</th><th></th></tr>");
    for k in kept {
        let r = &k.row;
        write!(html, "<tr><td>{}</td>", r.index).unwrap();
        for p in &r.parameters {
            write!(html, "<td>{p:.4}</td>").unwrap();
        }
        let links = |dir: &str| {
            format!("<a href=\"{0}/viewer.html\">watch</a> · <a href=\"{0}/plot.svg\">plot</a>", escape(dir))
        };
        let watch = match (&r.failure, &k.dir) {
            (Some(why), Ok(dir)) => format!("failed: {} — {} (up to the failure)", escape(why), links(dir)),
            (Some(why), Err(_)) => format!("failed: {}", escape(why)),
            (None, Ok(dir)) => links(dir),
            (None, Err(why)) => format!("not replayed: {}", escape(why)),
        };
        write!(
            html,
            "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{watch}</td></tr>",
            number(r.min_pair_distance),
            r.collisions.map_or("–".into(), |c| c.to_string()),
            number(r.final_goal_error),
            r.goals_reached.map_or("–".into(), |g| format!("{:.1} %", 100.0 * g)),
            number(r.time_to_goals),
        )
        .unwrap();
    }
    html.push_str("</table>");
    html
}

const STYLE: &str = "<style>body{font:14px system-ui,sans-serif;margin:2em;color:#222;max-width:1100px}\
table{border-collapse:collapse;margin:1em 0}th,td{padding:3px 10px;text-align:left;border-bottom:1px solid #ddd}\
table.kept td{font-variant-numeric:tabular-nums}svg{max-width:100%;height:auto}</style>";
