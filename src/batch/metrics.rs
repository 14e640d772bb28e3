//! The run's metrics on the device (`shaders/metrics.wgsl`): closest approach over pair
//! leaves, sticky collision flags, worst relative edge error, and the jerk of the
//! accelerations at each step's start. The CPU twin updates the same accumulators.

use super::integrate::TwinState;
use super::layout::*;

/// "No distance yet", as the shader writes it.
const NO_DISTANCE: f32 = 3.0e38;

fn position(layout: &BatchLayout, b: usize, r: usize) -> [f32; 3] {
    let mut v = [0.0; 3];
    for (c, x) in v.iter_mut().enumerate().take(layout.dim) {
        *x = layout.positions[(c * layout.batch + b) * layout.robots + r];
    }
    v
}

fn distance(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The twin of the `observe` kernel: one observation of every copy's state.
pub fn observe_cpu(layout: &BatchLayout, twin: &mut TwinState) {
    let (p_count, u_count) = (layout.pairs.len(), layout.unaries.len());
    for b in 0..layout.batch {
        let (mut low, mut high) = (NO_DISTANCE, -1.0f32);
        for (p, leaf) in layout.pairs.iter().enumerate() {
            let rho = distance(position(layout, b, leaf.i as usize), position(layout, b, leaf.j as usize));
            low = low.min(rho);
            match leaf.kind {
                PAIR_COLLISION if rho < leaf.scale => twin.collided[b * (p_count + u_count) + p] = 1,
                PAIR_DISTANCE_A => high = high.max((rho - leaf.offset).abs() / leaf.offset),
                PAIR_DISTANCE_B => high = high.max((rho - leaf.length).abs() / leaf.length),
                _ => {}
            }
        }
        for (u, leaf) in layout.unaries.iter().enumerate() {
            if leaf.kind == UNARY_OBSTACLE
                && distance(position(layout, b, leaf.robot as usize), leaf.center) < leaf.radius
            {
                twin.collided[b * (p_count + u_count) + p_count + u] = 1;
            }
        }
        let m = &mut twin.run[b];
        if m.observations == 0 {
            (m.min_distance, m.edge_max, m.edge_sum) = (NO_DISTANCE, -1.0, 0.0);
        }
        m.min_distance = m.min_distance.min(low);
        m.edge_max = m.edge_max.max(high);
        m.edge_sum += high.max(0.0);
        m.edge_final = high;
        m.observations += 1;
    }
}

/// The twin of the `observe_jerk` kernel: `|a − a_prev|² / dt` per robot after a step's first
/// evaluation (from the second step on).
pub fn observe_jerk_cpu(layout: &BatchLayout, params: &Params, twin: &mut TwinState) {
    let (b_count, n) = (layout.batch, layout.robots);
    for k in 0..b_count * n {
        let mut change = 0.0;
        for c in 0..layout.dim {
            let i = (c * b_count + k / n) * n + k % n;
            let a = twin.accelerations[i];
            change += (a - twin.previous[i]) * (a - twin.previous[i]);
            twin.previous[i] = a;
        }
        if twin.clock.step > 0 {
            twin.jerk[k] += change / params.dt;
        }
    }
}
