//! Checks a parsed scenario file and builds its team: every semantic error names the key and
//! the line it is on.

use std::ops::Range;

use nalgebra::DVector;
use toml::Spanned;

use super::context::Context;
use super::schema::{CollisionSpec, File, GoalSpec, Kind, PotentialKind, SafetyDistance, Selection};
use super::{Controller, Scenario};
use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::leaves::{Anticipation, Collision, Damper, DistanceA, DistanceB, Energy, GoalA, GoalB};
use crate::sim::{Integrator, Limits};
use crate::team::{NeighbourCollision, PotentialController, RobotKind, Subtask, Team};

fn required<T: Copy>(
    ctx: &Context,
    table: &Range<usize>,
    field: &Option<Spanned<T>>,
    key: &str,
    kind: &str,
) -> Result<T> {
    field
        .as_ref()
        .map(|s| *s.get_ref())
        .ok_or_else(|| ctx.error(table, key, format!("missing key `{key}` (required by goal kind \"{kind}\")")))
}

fn forbidden<T>(ctx: &Context, field: &Option<Spanned<T>>, key: &str, kind: &str) -> Result<()> {
    match field {
        Some(s) => Err(ctx.error(&s.span(), key, format!("does not apply to goal kind \"{kind}\""))),
        None => Ok(()),
    }
}

fn goal_path(ctx: &Context, spec: &GoalSpec, table: &Range<usize>, dim: usize) -> Result<Goal> {
    match (&spec.target, &spec.circle, &spec.cycle) {
        (Some(t), None, None) => Ok(Goal::Fixed(ctx.vector(t, "target", dim)?)),
        (None, Some(c), None) => Ok(Goal::Circle {
            center: ctx.vector(&c.center, "circle.center", dim)?,
            radius: c.radius.0,
            omega: c.omega.0,
            phase: c.phase.map_or(0.0, |p| p.0),
        }),
        (None, None, Some(c)) => {
            if c.points.get_ref().is_empty() {
                return Err(ctx.error(&c.points.span(), "cycle.points", "needs at least one point"));
            }
            let points =
                c.points.get_ref().iter().map(|p| ctx.vector(p, "cycle.points", dim)).collect::<Result<_>>()?;
            Ok(Goal::Cycle { points, tolerance: c.tolerance.0, group: c.group.clone(), current: 0 })
        }
        _ => Err(ctx.error(table, "goal", "exactly one of `target`, `circle`, `cycle` is required")),
    }
}

fn goal(ctx: &Context, spec: &Spanned<GoalSpec>, robots: usize, dim: usize) -> Result<Subtask> {
    let (table, g) = (spec.span(), spec.get_ref());
    let robot = ctx.robot(*g.robot.get_ref(), &g.robot.span(), "robot", robots)?;
    let goal = goal_path(ctx, g, &table, dim)?;
    match g.kind {
        Kind::A => {
            forbidden(ctx, &g.metric, "metric", "a")?;
            let leaf = GoalA {
                dim,
                w_u: required(ctx, &table, &g.w_u, "w_u", "a")?.0,
                w_l: required(ctx, &table, &g.w_l, "w_l", "a")?.0,
                sigma: required(ctx, &table, &g.sigma, "sigma", "a")?.0,
                beta: required(ctx, &table, &g.beta, "beta", "a")?.0,
                alpha: required(ctx, &table, &g.alpha, "alpha", "a")?.0,
                eta: required(ctx, &table, &g.eta, "eta", "a")?.0,
            };
            Ok(Subtask::GoalA { robot, goal, leaf })
        }
        Kind::B => {
            for (field, key) in [(&g.w_u, "w_u"), (&g.w_l, "w_l"), (&g.sigma, "sigma")] {
                forbidden(ctx, field, key, "b")?;
            }
            forbidden(ctx, &g.beta, "beta", "b")?;
            let leaf = GoalB {
                dim,
                c: required(ctx, &table, &g.metric, "metric", "b")?.0,
                alpha: required(ctx, &table, &g.alpha, "alpha", "b")?.0,
                eta: required(ctx, &table, &g.eta, "eta", "b")?.0,
            };
            Ok(Subtask::GoalB { robot, goal, leaf })
        }
    }
}

pub(super) fn build(ctx: &Context, name: &str, file: File) -> Result<Scenario> {
    let Some(framework) = file.framework else {
        return Err(Error::Scenario {
            source_name: ctx.source_name.into(),
            message: "missing top-level key `framework`: add `framework = \"centralized\"` or `framework = \"decentralized\"` before the first table".into(),
        });
    };
    let dim = *file.dim.get_ref();
    if !(2..=3).contains(&dim) {
        return Err(ctx.error(&file.dim.span(), "dim", format!("must be 2 or 3, got {dim}")));
    }
    if file.robot.is_empty() {
        return Err(Error::Scenario {
            source_name: ctx.source_name.into(),
            message: "no [[robot]] tables: a scenario needs at least one robot".into(),
        });
    }
    let n = file.robot.len();
    let (q, qd) = states(ctx, &file, dim)?;
    let mut team = Team::new(dim, n)?;
    push_collisions(ctx, &file, &mut team)?;
    push_obstacles(ctx, &file, &mut team)?;
    push_distances(ctx, &file, &mut team, &q)?;
    for g in &file.goal {
        team.push(goal(ctx, g, n, dim)?)?;
    }
    for d in &file.damper {
        let d = d.get_ref();
        for robot in ctx.robots(&d.robots, "robots", n)? {
            team.push(Subtask::Damper { robot, leaf: Damper { dim, c: d.metric.0, eta: d.eta.0 } })?;
        }
    }
    team.set_kinds(super::kinds::kinds(ctx, &file, &q, &qd)?)?;
    let controller = controller(ctx, &file, team, &q)?;
    let mut scenario = Scenario {
        name: name.to_string(),
        description: file.description.clone(),
        framework,
        dim,
        dt: file.dt.0,
        duration: file.duration.0,
        integrator: file.integrator.unwrap_or(Integrator::Rk4),
        limits: Limits { max_speed: file.max_speed.map(|v| v.0), max_accel: file.max_accel.map(|v| v.0) },
        positions: q,
        velocities: qd,
        radii: file.robot.iter().map(|r| r.get_ref().radius.map(|p| p.0)).collect(),
        controller,
        montecarlo: None,
    };
    scenario.montecarlo = super::montecarlo::check(ctx, &file, &scenario)?;
    Ok(scenario)
}

/// The robots' start positions and velocities (zero where a robot gives none), stacked.
fn states(ctx: &Context, file: &File, dim: usize) -> Result<(DVector<f64>, DVector<f64>)> {
    let n = file.robot.len();
    let mut q = DVector::zeros(dim * n);
    let mut qd = DVector::zeros(dim * n);
    for (r, robot) in file.robot.iter().enumerate() {
        q.rows_mut(r * dim, dim).copy_from(&ctx.vector(&robot.get_ref().position, "position", dim)?);
        if let Some(v) = &robot.get_ref().velocity {
            qd.rows_mut(r * dim, dim).copy_from(&ctx.vector(v, "velocity", dim)?);
        }
    }
    Ok((q, qd))
}

/// A collision table's anticipatory weight of its gyroscopic force (`docs/math.md` §3.2.4):
/// `anticipation` (the horizon, seconds) with an optional `anticipation_reach` (metres).
fn anticipation(ctx: &Context, c: &CollisionSpec) -> Result<Option<Anticipation>> {
    match (&c.anticipation, &c.anticipation_reach) {
        (None, None) => Ok(None),
        (None, Some(reach)) => Err(ctx.error(
            &reach.span(),
            "anticipation_reach",
            "the reach belongs to the gyroscopic force's anticipation, and this table has none: give it an `anticipation` (a horizon in seconds)",
        )),
        (Some(horizon), _) if c.gyroscopic.is_none() => Err(ctx.error(
            &horizon.span(),
            "anticipation",
            "the anticipation weighs the gyroscopic pair force, and this table has none: give it a `gyroscopic` weight",
        )),
        (Some(horizon), reach) => Ok(Some(Anticipation {
            horizon: horizon.get_ref().0,
            reach: reach.as_ref().map_or(crate::leaves::anticipation::DEFAULT_REACH, |r| r.get_ref().0),
        })),
    }
}

/// The `[[collision]]` tables' leaves: listed pairs, all pairs, or all pairs within a cutoff
/// (at most one such table, found by a neighbour search at every state).
fn push_collisions(ctx: &Context, file: &File, team: &mut Team) -> Result<()> {
    let n = team.robots();
    for c in &file.collision {
        let c = c.get_ref();
        let gyroscopic = match &c.gyroscopic {
            Some(k) if c.cutoff.is_none() => {
                return Err(ctx.error(
                    &k.span(),
                    "gyroscopic",
                    "the gyroscopic pair force reaches as far as the collision's cutoff, and this table has none: give it a `cutoff`",
                ))
            }
            Some(k) => k.get_ref().0,
            None => 0.0,
        };
        let anticipation = anticipation(ctx, c)?;
        let leaf = |d: f64, what: &str| {
            let taper = ctx.taper(&c.cutoff, &c.taper, d, what)?;
            let closing = c.closing_weight.map_or(1.0, |w| w.0);
            let leaf = Collision::new(c.alpha.0, c.epsilon.0, c.eta.0);
            let frequency_bound = c.frequency_bound.map(|f| f.0);
            Ok::<_, Error>(Collision { taper, closing, gyroscopic, anticipation, frequency_bound, ..leaf })
        };
        let within_cutoff = matches!(c.pairs.get_ref(), Selection::All) && c.cutoff.is_some();
        let pairs = match c.pairs.get_ref() {
            // All pairs within a cutoff: found by a neighbour search at every state.
            Selection::All if within_cutoff => {
                let collision = match *c.safety_distance.get_ref() {
                    SafetyDistance::Given(d) => NeighbourCollision::new(d, leaf(d, "safety_distance")?)?,
                    SafetyDistance::Radii => {
                        let radii: Vec<f64> = (0..n).map(|r| robot_radius(ctx, file, c, r)).collect::<Result<_>>()?;
                        let largest = NeighbourCollision::largest_pair(&radii);
                        let leaf = leaf(largest, "the largest pair's radii, summed,")?;
                        let cutoff = c.cutoff.as_ref().expect("a neighbour collision has a cutoff").get_ref().0;
                        let taper = c.taper.as_ref().map_or(cutoff / 4.0, |t| t.get_ref().0);
                        NeighbourCollision::with_radii(radii.into(), taper, leaf)?
                    }
                };
                team.set_neighbour_collision(collision).map_err(|_| {
                    ctx.error(
                        &c.pairs.span(),
                        "pairs",
                        "a second table of all pairs within a cutoff: merge them into one",
                    )
                })?;
                continue;
            }
            Selection::All => (0..n).flat_map(|i| (i + 1..n).map(move |j| [i, j])).collect(),
            Selection::List(list) => ctx.pairs(list, &c.pairs.span(), "pairs", n)?,
        };
        let given = match *c.safety_distance.get_ref() {
            SafetyDistance::Given(d) => Some((d, leaf(d, "safety_distance")?)),
            SafetyDistance::Radii => None,
        };
        for pair in pairs {
            let (safety_distance, leaf) = match given {
                Some(given) => given,
                None => {
                    let d = pair_radii(ctx, file, c, pair)?;
                    (d, leaf(d, &format!("the radii of robots {} and {}, summed,", pair[0], pair[1]))?)
                }
            };
            team.push(Subtask::Collision { pair, safety_distance, leaf })?;
        }
    }
    Ok(())
}

/// A pair's safety distance from its robots' radii, `r_i + r_j`; an error naming a robot
/// without a `radius`.
fn pair_radii(ctx: &Context, file: &File, c: &CollisionSpec, pair: [usize; 2]) -> Result<f64> {
    Ok(robot_radius(ctx, file, c, pair[0])? + robot_radius(ctx, file, c, pair[1])?)
}

/// Robot `r`'s radius for collision table `c`'s `"radii"`; an error naming it if it has none.
fn robot_radius(ctx: &Context, file: &File, c: &CollisionSpec, r: usize) -> Result<f64> {
    file.robot[r].get_ref().radius.map(|p| p.0).ok_or_else(|| {
        ctx.error(
            &c.safety_distance.span(),
            "safety_distance",
            format!("\"radii\" takes each pair's from its robots' radii, and robot {r} has no `radius`"),
        )
    })
}

/// The `[[obstacle]]` tables' leaves, one per robot named.
fn push_obstacles(ctx: &Context, file: &File, team: &mut Team) -> Result<()> {
    let (n, dim) = (team.robots(), team.dim());
    for o in &file.obstacle {
        let o = o.get_ref();
        let center = ctx.vector(&o.center, "center", dim)?;
        let taper = ctx.taper(&o.cutoff, &o.taper, o.radius.0, "radius")?;
        let closing = o.closing_weight.map_or(1.0, |w| w.0);
        let leaf = Collision { taper, closing, ..Collision::new(o.alpha.0, o.epsilon.0, o.eta.0) };
        for robot in ctx.robots(&o.robots, "robots", n)? {
            team.push(Subtask::Obstacle { robot, center: center.clone(), radius: o.radius.0, leaf })?;
        }
    }
    Ok(())
}

/// The `[[distance]]` tables' leaves (kind "a" or "b"), one per edge, their lengths given or
/// taken from the start positions `q`.
fn push_distances(ctx: &Context, file: &File, team: &mut Team, q: &DVector<f64>) -> Result<()> {
    let (n, dim) = (team.robots(), team.dim());
    for spec in &file.distance {
        let s = spec.get_ref();
        let edges = ctx.pairs(s.edges.get_ref(), &s.edges.span(), "edges", n)?;
        let lengths = ctx.lengths(s.lengths.as_ref(), &s.edges, q, dim)?;
        let alpha = s.alpha.map_or(1.0, |a| a.0);
        for (pair, length) in edges.into_iter().zip(lengths) {
            let subtask = match s.kind {
                Kind::A => {
                    if let Some(p) = &s.potential {
                        return Err(ctx.error(&p.span(), "potential", "applies to distance kind \"b\" only"));
                    }
                    Subtask::DistanceA { pair, length, leaf: DistanceA { c: s.metric.0, alpha, eta: s.eta.0 } }
                }
                Kind::B => {
                    let energy = match s.potential.as_ref().map(|p| *p.get_ref()) {
                        None | Some(PotentialKind::Linear) => Energy::Linear,
                        Some(PotentialKind::Squared) => Energy::Squared,
                    };
                    Subtask::DistanceB {
                        pair,
                        leaf: DistanceB { dim, c: s.metric.0, alpha, eta: s.eta.0, length, energy },
                    }
                }
            };
            team.push(subtask)?;
        }
    }
    Ok(())
}

/// What the scenario runs: its RMP leaves (`team`), or its one `[[potential_controller]]`
/// where it has no leaves; an error where it has neither, or both.
fn controller(ctx: &Context, file: &File, team: Team, q: &DVector<f64>) -> Result<Controller> {
    let (n, dim) = (team.robots(), team.dim());
    Ok(match file.potential_controller.as_slice() {
        [] if team.subtasks().is_empty() && team.neighbour_collision().is_none() => {
            return Err(Error::Scenario {
                source_name: ctx.source_name.into(),
                message: "no leaves and no [[potential_controller]]: nothing to run".into(),
            })
        }
        [] => Controller::Rmp(team),
        [p] if team.subtasks().is_empty() && team.neighbour_collision().is_none() => {
            if let Some(r) = team.kinds().iter().position(|k| *k != RobotKind::Point) {
                let message = format!(
                    "robot {r} is a {} robot, and the potential controller drives point robots only (SPEC §3.8)",
                    team.kinds()[r].name()
                );
                return Err(ctx.error(&p.span(), "potential_controller", message));
            }
            let p = p.get_ref();
            let edges = ctx.pairs(p.edges.get_ref(), &p.edges.span(), "edges", n)?;
            let lengths = ctx.lengths(p.lengths.as_ref(), &p.edges, q, dim)?;
            let edges = edges.into_iter().zip(lengths).map(|([i, j], l)| (i, j, l)).collect();
            Controller::Potential(PotentialController::new(dim, n, edges, p.eta.0)?)
        }
        [p, ..] => {
            return Err(ctx.error(
                &p.span(),
                "potential_controller",
                "a file holds either one [[potential_controller]] or RMP leaves, not both",
            ));
        }
    })
}
