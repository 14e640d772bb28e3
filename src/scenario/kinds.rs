//! The `[[robot]]` tables' `kind`s, checked against the team and the goals: a `ground` robot
//! (`docs/math.md` §4.3) needs a 3-D team, a start velocity with no `z`, and goals at its height;
//! a `unicycle` (§4.4) and a `look-ahead` robot (§4.5) a 2-D team, and each takes its own keys
//! only (`heading` and `look_ahead` both; `max_speed`, `max_turn` a unicycle; `axle_metric`,
//! `axle_damping`, `turn_metric`, `turn_damping` a look-ahead robot).

use nalgebra::DVector;
use toml::Spanned;

use super::context::Context;
use super::schema::{File, Real, Robot, RobotKindName};
use crate::error::Result;
use crate::team::{LookAheadRobot, RobotKind, Unicycle, HELD};

/// Each robot's kind, checked; the goals of ground robots are checked too.
pub(super) fn kinds(ctx: &Context, file: &File, q: &DVector<f64>, qd: &DVector<f64>) -> Result<Vec<RobotKind>> {
    let dim = *file.dim.get_ref();
    let mut kinds = Vec::with_capacity(file.robot.len());
    for (r, robot) in file.robot.iter().enumerate() {
        let robot = robot.get_ref();
        let kind = match robot.kind.as_ref().map(|k| (*k.get_ref(), k.span())) {
            None | Some((RobotKindName::Point, _)) => RobotKind::Point,
            Some((RobotKindName::Ground, span)) => {
                if dim != 3 {
                    let message = format!("a ground robot moves in the plane of a 3-D team at a fixed height, and this team has dim = {dim}");
                    return Err(ctx.error(&span, "kind", message));
                }
                if let Some(v) = &robot.velocity {
                    if qd[r * dim + HELD] != 0.0 {
                        let message = format!(
                            "robot {r} is a ground robot, which moves in its plane: its velocity's z must be 0, got {}",
                            qd[r * dim + HELD]
                        );
                        return Err(ctx.error(&v.span(), "velocity", message));
                    }
                }
                RobotKind::Ground
            }
            Some((name @ (RobotKindName::Unicycle | RobotKindName::LookAhead), span)) => {
                let kind = if name == RobotKindName::Unicycle { unicycle(robot) } else { look_ahead(robot) };
                if dim != 2 {
                    let message = format!(
                        "a {} robot moves in the plane of a 2-D team, and this team has dim = {dim}",
                        kind.name()
                    );
                    return Err(ctx.error(&span, "kind", message));
                }
                kind
            }
        };
        // Each kind's own keys, and the kinds that take them.
        const BOTH: &[&str] = &["unicycle", "look-ahead"];
        let keys = [
            ("heading", robot.heading.as_ref().map(Spanned::span), BOTH),
            ("look_ahead", robot.look_ahead.as_ref().map(Spanned::span), BOTH),
            ("max_speed", robot.max_speed.as_ref().map(Spanned::span), &["unicycle"][..]),
            ("max_turn", robot.max_turn.as_ref().map(Spanned::span), &["unicycle"]),
            ("axle_metric", robot.axle_metric.as_ref().map(Spanned::span), &["look-ahead"]),
            ("axle_damping", robot.axle_damping.as_ref().map(Spanned::span), &["look-ahead"]),
            ("turn_metric", robot.turn_metric.as_ref().map(Spanned::span), &["look-ahead"]),
            ("turn_damping", robot.turn_damping.as_ref().map(Spanned::span), &["look-ahead"]),
        ];
        let extra = keys.into_iter().find(|(_, given, owners)| given.is_some() && !owners.contains(&kind.name()));
        if let Some((key, Some(span), owners)) = extra {
            let owners = owners.iter().map(|o| format!("a {o} robot")).collect::<Vec<_>>().join(" or ");
            let message = format!("only {owners} has a {key}, and robot {r} is a {} robot", kind.name());
            return Err(ctx.error(&span, key, message));
        }
        kinds.push(kind);
    }
    for goal in &file.goal {
        let g = goal.get_ref();
        let r = *g.robot.get_ref();
        if kinds.get(r) != Some(&RobotKind::Ground) {
            continue;
        }
        let height = q[r * dim + HELD];
        let at_height = |v: &Spanned<Vec<Real>>, key: &str| {
            match v.get_ref().get(HELD).map(|z| z.0) {
            Some(z) if z != height => Err(ctx.error(
                &v.span(),
                key,
                format!("robot {r} is a ground robot at height {height} (its position's z), so its goal must lie at that height, got z = {z}"),
            )),
            _ => Ok(()),
        }
        };
        if let Some(t) = &g.target {
            at_height(t, "target")?;
        }
        if let Some(c) = &g.circle {
            at_height(&c.center, "circle.center")?;
        }
        if let Some(c) = &g.cycle {
            for p in c.points.get_ref() {
                at_height(p, "cycle.points")?;
            }
        }
    }
    Ok(kinds)
}

/// A look-ahead robot's keys, `examples/heterogeneous.rs`'s robot where one is absent.
fn look_ahead(robot: &Robot) -> RobotKind {
    let default = LookAheadRobot::default();
    let or = |key: &Option<Spanned<super::schema::Positive>>, d: f64| key.as_ref().map_or(d, |k| k.get_ref().0);
    let or_zero = |key: &Option<Spanned<super::schema::NonNegative>>, d: f64| key.as_ref().map_or(d, |k| k.get_ref().0);
    RobotKind::LookAhead(LookAheadRobot {
        heading: robot.heading.as_ref().map_or(default.heading, |h| h.get_ref().0),
        look_ahead: or(&robot.look_ahead, default.look_ahead),
        axle_metric: or(&robot.axle_metric, default.axle_metric),
        axle_damping: or_zero(&robot.axle_damping, default.axle_damping),
        turn_metric: or(&robot.turn_metric, default.turn_metric),
        turn_damping: or_zero(&robot.turn_damping, default.turn_damping),
    })
}

/// A unicycle's keys, the Robotarium's GRITSBot where one is absent.
fn unicycle(robot: &Robot) -> RobotKind {
    let default = Unicycle::default();
    let or = |key: &Option<Spanned<super::schema::Positive>>, d: f64| key.as_ref().map_or(d, |k| k.get_ref().0);
    RobotKind::Unicycle(Unicycle {
        heading: robot.heading.as_ref().map_or(default.heading, |h| h.get_ref().0),
        look_ahead: or(&robot.look_ahead, default.look_ahead),
        max_speed: or(&robot.max_speed, default.max_speed),
        max_turn: or(&robot.max_turn, default.max_turn),
    })
}
