//! Stage 4 (`shaders/integrate.wgsl`): semi-implicit Euler and RK4 with the limits, and the
//! cycling goals' advance. The CPU twin keeps the same buffers as the device and runs the same
//! passes, so a run of steps can be compared pass for pass.

use super::cg::cg_cpu;
use super::evaluate::evaluate_cpu;
use super::layout::*;
use super::metrics::{observe_cpu, observe_jerk_cpu};
use super::pipeline::{Pass, RunMetrics};
use super::reduce::reduce_cpu;
use super::resolve::resolve_cpu;

/// The device buffers that the layout does not hold, in the twin.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinState {
    /// Accelerations `[d][B][N]`.
    pub accelerations: Vec<f32>,
    /// Singular-metric flags, sticky.
    pub singular: Vec<u32>,
    /// RK4's start `x0, v0`.
    pub start: Vec<f32>,
    /// RK4's weighted sums for `x`, then `v`.
    pub sums: Vec<f32>,
    /// Limit flags, sticky.
    pub limited: Vec<u32>,
    /// Arrived flags of the cycling goals.
    pub arrived: Vec<u32>,
    /// The clock.
    pub clock: Clock,
    /// Advances of each cycling goal.
    pub advances: Vec<u32>,
    /// Each copy's accumulated metrics.
    pub run: Vec<RunMetrics>,
    /// Collided flags `[B][P + U]`.
    pub collided: Vec<u32>,
    /// Accelerations at the last step's start.
    pub previous: Vec<f32>,
    /// Jerk sums per robot.
    pub jerk: Vec<f32>,
}

impl TwinState {
    /// Zeroed buffers for `layout`.
    pub fn new(layout: &BatchLayout) -> Self {
        let (state, robots) = (layout.positions.len(), layout.batch * layout.robots);
        Self {
            accelerations: vec![0.0; state],
            singular: vec![0; robots],
            start: vec![0.0; 2 * state],
            sums: vec![0.0; 2 * state],
            limited: vec![0; robots],
            arrived: vec![0; layout.batch * layout.unaries.len()],
            clock: Clock::default(),
            advances: vec![0; layout.batch * layout.unaries.len()],
            run: vec![RunMetrics::default(); layout.batch],
            collided: vec![0; layout.batch * (layout.pairs.len() + layout.unaries.len())],
            previous: vec![0.0; state],
            jerk: vec![0.0; robots],
        }
    }
}

/// Scales robot `k`'s vector down to `limit` (0: none), raising its flag when it clips.
fn clip(v: &mut [f32; 3], limit: f32, flag: &mut u32) {
    let norm = v.iter().map(|c| c * c).sum::<f32>().sqrt();
    if limit > 0.0 && norm > limit {
        *flag = 1;
        v.iter_mut().for_each(|c| *c *= limit / norm);
    }
}

/// The indices of robot `k`'s components in a `[d][B][N]` buffer.
fn components(layout: &BatchLayout, k: usize) -> impl Iterator<Item = usize> + '_ {
    let (b, r) = (k / layout.robots, k % layout.robots);
    (0..layout.dim).map(move |c| (c * layout.batch + b) * layout.robots + r)
}

fn gather(layout: &BatchLayout, buffer: &[f32], k: usize) -> [f32; 3] {
    let mut v = [0.0; 3];
    for (c, i) in components(layout, k).enumerate() {
        v[c] = buffer[i];
    }
    v
}

fn scatter(layout: &BatchLayout, buffer: &mut [f32], k: usize, v: [f32; 3]) {
    for (c, i) in components(layout, k).enumerate() {
        buffer[i] = v[c];
    }
}

/// Sets robot `k`'s position and velocity.
fn set_state(layout: &mut BatchLayout, k: usize, x: [f32; 3], v: [f32; 3]) {
    let indices: Vec<usize> = components(layout, k).collect();
    for (c, i) in indices.into_iter().enumerate() {
        (layout.positions[i], layout.velocities[i]) = (x[c], v[c]);
    }
}

fn axpy(x: [f32; 3], a: f32, y: [f32; 3]) -> [f32; 3] {
    [x[0] + y[0] * a, x[1] + y[1] * a, x[2] + y[2] * a]
}

/// Runs one pass of the twin, as the device runs it.
pub fn run_pass(layout: &mut BatchLayout, params: &Params, twin: &mut TwinState, pass: Pass) {
    let robots = layout.batch * layout.robots;
    let n = layout.positions.len();
    let dt = params.dt;
    let acceleration = |twin: &mut TwinState, layout: &BatchLayout, k: usize| {
        let mut a = gather(layout, &twin.accelerations, k);
        clip(&mut a, params.max_accel, &mut twin.limited[k]);
        a
    };
    match pass {
        Pass::Euler => {
            twin.clock.step += 1;
            for k in 0..robots {
                let mut v = axpy(gather(layout, &layout.velocities, k), dt, acceleration(twin, layout, k));
                clip(&mut v, params.max_speed, &mut twin.limited[k]);
                let x = axpy(gather(layout, &layout.positions, k), dt, v);
                set_state(layout, k, x, v);
            }
        }
        Pass::Rk4Begin => {
            for k in 0..robots {
                let (x, v) = (gather(layout, &layout.positions, k), gather(layout, &layout.velocities, k));
                let (start, rest) = twin.start.split_at_mut(n);
                scatter(layout, start, k, x);
                scatter(layout, rest, k, v);
                let (sx, sv) = twin.sums.split_at_mut(n);
                scatter(layout, sx, k, [0.0; 3]);
                scatter(layout, sv, k, [0.0; 3]);
            }
        }
        Pass::Rk4K1 | Pass::Rk4K2 | Pass::Rk4K3 => {
            let (weight, next, fraction) = match pass {
                Pass::Rk4K1 => (1.0, 0.5, 0.5),
                Pass::Rk4K2 => (2.0, 0.5, 0.5),
                _ => (2.0, 1.0, 1.0),
            };
            twin.clock.fraction = fraction;
            for k in 0..robots {
                let v = gather(layout, &layout.velocities, k);
                let a = acceleration(twin, layout, k);
                let (sx, sv) = twin.sums.split_at_mut(n);
                let (gx, gv) = (axpy(gather(layout, sx, k), weight, v), axpy(gather(layout, sv, k), weight, a));
                scatter(layout, sx, k, gx);
                scatter(layout, sv, k, gv);
                let (x0, v0) = (gather(layout, &twin.start[..n], k), gather(layout, &twin.start[n..], k));
                set_state(layout, k, axpy(x0, next * dt, v), axpy(v0, next * dt, a));
            }
        }
        Pass::Rk4Finish => {
            twin.clock.step += 1;
            twin.clock.fraction = 0.0;
            let sixth = dt / 6.0;
            for k in 0..robots {
                let v4 = gather(layout, &layout.velocities, k);
                let a4 = acceleration(twin, layout, k);
                let (x0, v0) = (gather(layout, &twin.start[..n], k), gather(layout, &twin.start[n..], k));
                let (sx, sv) = (gather(layout, &twin.sums[..n], k), gather(layout, &twin.sums[n..], k));
                let x = axpy(x0, sixth, [sx[0] + v4[0], sx[1] + v4[1], sx[2] + v4[2]]);
                let mut v = axpy(v0, sixth, [sv[0] + a4[0], sv[1] + a4[1], sv[2] + a4[2]]);
                clip(&mut v, params.max_speed, &mut twin.limited[k]);
                set_state(layout, k, x, v);
            }
        }
        Pass::GoalsArrived => {
            let u_count = layout.unaries.len();
            for k in 0..layout.batch * u_count {
                let (b, u) = (k / u_count, &layout.unaries[k % u_count]);
                let x = gather(layout, &layout.positions, b * layout.robots + u.robot as usize);
                twin.arrived[k] = (u.goal == GOAL_CYCLE && {
                    let p = (u.cycle_start + layout.cycle_current[k]) as usize;
                    let dist2: f32 = (0..layout.dim).map(|c| (x[c] - layout.cycle_points[3 * p + c]).powi(2)).sum();
                    dist2.sqrt() <= u.tolerance
                }) as u32;
            }
        }
        Pass::GoalsAdvance => {
            let u_count = layout.unaries.len();
            for k in 0..layout.batch * u_count {
                let (b, me) = (k / u_count, k % u_count);
                let u = layout.unaries[me];
                let group_arrived = u.group == NO_GROUP
                    || layout.unaries.iter().enumerate().all(|(o, leaf)| {
                        leaf.goal != GOAL_CYCLE || leaf.group != u.group || twin.arrived[b * u_count + o] == 1
                    });
                if u.goal == GOAL_CYCLE && twin.arrived[k] == 1 && group_arrived {
                    layout.cycle_current[k] = (layout.cycle_current[k] + 1) % u.cycle_len;
                    twin.advances[k] += 1;
                }
            }
        }
        Pass::Observe => observe_cpu(layout, twin),
        Pass::ObserveJerk => observe_jerk_cpu(layout, params, twin),
        _ => unreachable!("the evaluation passes run together in `evaluate`"),
    }
}

/// The twin of one evaluation: accelerations at the layout's state, by the forest's solves or
/// by conjugate gradients.
pub fn evaluate(layout: &BatchLayout, params: &Params, twin: &mut TwinState) {
    let slots = evaluate_cpu(layout, params, &twin.clock);
    let rmps = reduce_cpu(layout, &slots);
    let (a, singular) = if params.framework == 1 {
        resolve_cpu(layout, &rmps)
    } else {
        let (x, _, singular) = cg_cpu(layout, &slots, &rmps, params);
        (x, singular)
    };
    twin.accelerations = a;
    twin.singular.iter_mut().zip(singular).for_each(|(s, f)| *s |= f);
}

/// The twin of `steps` repetitions of `passes` (one step's passes, [`Pass::step`]).
pub fn step_cpu(layout: &mut BatchLayout, params: &Params, twin: &mut TwinState, passes: &[Pass], steps: usize) {
    for _ in 0..steps {
        for &pass in passes {
            match pass {
                Pass::Evaluate => evaluate(layout, params, twin),
                p if p.is_evaluation() => {} // run within `evaluate`
                other => run_pass(layout, params, twin, other),
            }
        }
    }
}
