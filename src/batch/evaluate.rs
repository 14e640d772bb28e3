//! Stage 1, leaf evaluation and pullback (`shaders/evaluate.wgsl`): every pair and unary leaf
//! of every copy writes one slot. The CPU twin computes the same slots in `f32` with the
//! reference's own leaf formulas.

use nalgebra::DVector;

use super::layout::*;
use crate::leaves::{Collision, Damper, DistanceA, DistanceB, Energy, GoalA, GoalB, ScalarTerms};
use crate::taskmap::PairGeometry;

fn put(slots: &mut [f32], k: usize, fa: &DVector<f32>, fb: &DVector<f32>, mu: [f32; 2], lambda: f32, n: &DVector<f32>) {
    let o = k * SLOT;
    for c in 0..fa.len() {
        slots[o + c] = fa[c];
        slots[o + 3 + c] = fb[c];
        slots[o + 9 + c] = n[c];
    }
    (slots[o + 6], slots[o + 7], slots[o + 8]) = (mu[0], mu[1], lambda);
}

fn pair_terms(leaf: &PairLeaf, z: f32, zd: f32) -> ScalarTerms<f32> {
    let (alpha, eta) = (leaf.alpha as f64, leaf.eta as f64);
    match leaf.kind {
        PAIR_COLLISION => Collision { alpha, epsilon: leaf.epsilon as f64, eta }.terms_in(z, zd),
        _ => DistanceA { c: leaf.c as f64, alpha, eta }.terms_in(z),
    }
}

fn evaluate_pair(layout: &BatchLayout, framework: u32, b: usize, p: usize, slots: &mut [f32]) {
    let leaf = &layout.pairs[p];
    let (i, j) = (leaf.i as usize, leaf.j as usize);
    let (xi, xj, vi, vj) = (layout.position(b, i), layout.position(b, j), layout.velocity(b, i), layout.velocity(b, j));
    let k = b * layout.pairs.len() + p;
    if leaf.kind == PAIR_DISTANCE_B {
        let energy = if leaf.energy == 1 { Energy::Squared } else { Energy::Linear };
        let rmpb = DistanceB {
            dim: layout.dim,
            c: leaf.c as f64,
            alpha: leaf.alpha as f64,
            eta: leaf.eta as f64,
            length: leaf.length as f64,
            energy,
        };
        let g = PairGeometry::new(&xi - &xj, DVector::zeros(layout.dim), 1.0, 0.0);
        let grad = rmpb.gradient_on_first(&g);
        put(slots, k, &(-&grad - &vi * leaf.eta), &(&grad - &vj * leaf.eta), [0.0; 2], leaf.c, &g.n);
        return;
    }
    let s = leaf.scale;
    let g = PairGeometry::new(&xi - &xj, &vi - &vj, s, leaf.offset);
    if framework == 0 {
        let (f, m) = pair_terms(leaf, g.z, g.zd).force_and_metric(g.zd, g.zd);
        let a = (f - m * g.curvature) / s;
        let mu = m / (s * s);
        put(slots, k, &(&g.n * a), &(&g.n * -a), [mu, mu], 0.0, &g.n);
        return;
    }
    let copy = |g: &PairGeometry<f32>, v: &DVector<f32>| {
        let zd_own = g.own_rate(v);
        let (f, m) = pair_terms(leaf, g.z, zd_own).force_and_metric(zd_own, g.zd);
        (&g.n * ((f - m * g.own_curvature(v)) / s), m / (s * s))
    };
    let (fi, mu_i) = copy(&g, &vi);
    let (fj, mu_j) = copy(&g.mirrored(), &vj);
    put(slots, k, &fi, &fj, [mu_i, mu_j], 0.0, &g.n);
}

fn evaluate_unary(layout: &BatchLayout, time: f32, b: usize, u: usize, slots: &mut [f32]) {
    let leaf = &layout.unaries[u];
    let d = layout.dim;
    let (x, v) = (layout.position(b, leaf.robot as usize), layout.velocity(b, leaf.robot as usize));
    let k = layout.batch * layout.pairs.len() + b * layout.unaries.len() + u;
    let none = DVector::zeros(d);
    let center = DVector::from_fn(d, |c, _| leaf.center[c]);
    match leaf.kind {
        UNARY_DAMPER => {
            let f = Damper { dim: d, c: leaf.c as f64, eta: leaf.eta as f64 }.force_in(&v);
            put(slots, k, &f, &none, [0.0; 2], leaf.c, &none)
        }
        UNARY_OBSTACLE => {
            let g = PairGeometry::new(&x - &center, v.clone(), leaf.radius, 1.0);
            let collision = Collision { alpha: leaf.alpha as f64, epsilon: leaf.epsilon as f64, eta: leaf.eta as f64 };
            let (f, m) = collision.terms_in(g.z, g.zd).force_and_metric(g.zd, g.zd);
            let a = (f - m * g.curvature) / leaf.radius;
            put(slots, k, &(&g.n * a), &none, [m / (leaf.radius * leaf.radius), 0.0], 0.0, &g.n)
        }
        _ => {
            let (g, gd, gdd) = goal_motion(layout, leaf, b, u, time, center);
            let (z, zd) = (&x - g, &v - gd);
            // The curvature term of z = x − g(t) is −g̈, so f − M(−g̈) = f + λ g̈.
            let (f, lambda) = if leaf.kind == UNARY_GOAL_B {
                (
                    GoalB { dim: d, c: leaf.c as f64, alpha: leaf.alpha as f64, eta: leaf.eta as f64 }
                        .force_in(&z, &zd),
                    leaf.c,
                )
            } else {
                let goal = GoalA {
                    dim: d,
                    w_u: leaf.w_u as f64,
                    w_l: leaf.w_l as f64,
                    sigma: leaf.sigma as f64,
                    beta: leaf.beta as f64,
                    alpha: leaf.alpha as f64,
                    eta: leaf.eta as f64,
                };
                goal.force_in(&z, &zd)
            };
            put(slots, k, &(f + gdd * lambda), &none, [0.0; 2], lambda, &none)
        }
    }
}

/// `g(t)`, `ġ(t)`, `g̈(t)` of a unary leaf's goal, in `f32` as the shader computes them.
fn goal_motion(
    layout: &BatchLayout,
    leaf: &UnaryLeaf,
    b: usize,
    u: usize,
    t: f32,
    center: DVector<f32>,
) -> (DVector<f32>, DVector<f32>, DVector<f32>) {
    let d = layout.dim;
    let zero = DVector::zeros(d);
    match leaf.goal {
        GOAL_CIRCLE => {
            let angle = leaf.omega * t + leaf.phase;
            let dir = DVector::from_fn(d, |c, _| [angle.cos(), angle.sin(), 0.0][c]);
            let side = DVector::from_fn(d, |c, _| [-angle.sin(), angle.cos(), 0.0][c]);
            let (r, w) = (leaf.radius, leaf.omega);
            (center + &dir * r, side * (r * w), dir * -(r * w * w))
        }
        GOAL_CYCLE => {
            let point = (leaf.cycle_start + layout.cycle_current[b * layout.unaries.len() + u]) as usize;
            (DVector::from_fn(d, |c, _| layout.cycle_points[3 * point + c]), zero.clone(), zero)
        }
        _ => (center, zero.clone(), zero),
    }
}

/// The CPU twin of `shaders/evaluate.wgsl`: all `B (P + U)` slots, pair slots first, at the
/// time `clock` says.
pub fn evaluate_cpu(layout: &BatchLayout, params: &Params, clock: &Clock) -> Vec<f32> {
    let time = params.time + (clock.step as f32 + clock.fraction) * params.dt;
    let (b_count, p_count, u_count) = (layout.batch, layout.pairs.len(), layout.unaries.len());
    let mut slots = vec![0.0; (b_count * (p_count + u_count)) * SLOT];
    for b in 0..b_count {
        for p in 0..p_count {
            evaluate_pair(layout, params.framework, b, p, &mut slots);
        }
        for u in 0..u_count {
            evaluate_unary(layout, time, b, u, &mut slots);
        }
    }
    slots
}
