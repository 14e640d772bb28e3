//! A heterogeneous team (paper appendix "On Heterogeneous Robotic Teams", SPEC §4): robot 0 has
//! a heading, configuration `(x, y, θ)`, and meets the team through its look-ahead point
//! `(x + l cos θ, y + l sin θ)`; robots 1 and 2 are double integrators in the plane. The same
//! leaves as for a homogeneous team (goals, collision avoidance) attach in the shared plane;
//! the RMP-tree pulls them back through the look-ahead map. Two leaves on robot 0's own
//! coordinates make it unicycle-like: its axle resists translating (a damper of metric 1 on
//! `(x, y)`) while turning is cheap (metric 0.01 on `θ`), so the tree steers it by turning.
//!
//! Run with `cargo run --release --example heterogeneous`.

use std::sync::Arc;

use nalgebra::DVector;
use swarm_rmp::leaves::{Collision, Damper, GoalA};
use swarm_rmp::prelude::*;
use swarm_rmp::sim::{simulate, Integrator, MetricSpec, SimConfig};
use swarm_rmp::taskmap::{Identity, LookAhead, Stack};

fn main() -> swarm_rmp::Result<()> {
    let look_ahead = LookAhead { distance: 0.1 };
    let mut team = Team::new(2, 3)?;
    let starts = [(-1.0, 0.0), (1.0, 0.05), (0.0, 1.0)];
    for (i, &(x, y)) in starts.iter().enumerate() {
        let goal = Goal::Fixed(DVector::from_vec(vec![-x, -y]));
        team.push(Subtask::GoalA {
            robot: i,
            goal,
            leaf: GoalA { dim: 2, w_u: 10.0, w_l: 0.01, sigma: 0.1, beta: 1.0, alpha: 1.0, eta: 1.0 },
        })?;
        for j in i + 1..3 {
            team.push(Subtask::Collision {
                pair: [i, j],
                safety_distance: 0.18,
                leaf: Collision::new(1e-5, 1e-8, 0.2),
            })?;
        }
    }
    let maps: Vec<Arc<dyn TaskMap>> = vec![Arc::new(look_ahead), Arc::new(Identity(2)), Arc::new(Identity(2))];
    let mut tree = team.tree_with_robot_maps(&maps)?;
    // Root coordinates: (x0, y0, θ0, x1, y1, x2, y2).
    let axle = Stack::new(7, vec![(0, Arc::new(Identity(2)) as Arc<dyn TaskMap>)]).expect("(x0, y0) lie in the root");
    tree.add_leaf(tree.root(), "axle damper", Arc::new(axle), Arc::new(Damper { dim: 2, c: 1.0, eta: 0.01 }))?;
    let heading = Stack::new(7, vec![(2, Arc::new(Identity(1)) as Arc<dyn TaskMap>)]).expect("θ0 lies in the root");
    tree.add_leaf(tree.root(), "heading damper", Arc::new(heading), Arc::new(Damper { dim: 1, c: 0.01, eta: 0.05 }))?;

    // Robot 0 starts at (−1, −0.1) facing +y, so its look-ahead point starts at (−1, 0).
    let q0 = DVector::from_vec(vec![-1.0, -look_ahead.distance, std::f64::consts::FRAC_PI_2, 1.0, 0.05, 0.0, 1.0]);
    let config = SimConfig {
        dim: 1,
        dt: 0.01,
        steps: 4000,
        integrator: Integrator::Rk4,
        limits: Default::default(),
        every: 200,
        plot_every: 200,
        divergence_bound: None,
    };
    let run = simulate(&mut tree, &config, &MetricSpec::default(), q0, DVector::zeros(7), |_| {})?;

    println!("t,robot,x,y (robot 0: its look-ahead point)");
    for s in &run.samples {
        let p0 = look_ahead.psi(&s.q.rows(0, 3).into_owned(), s.t);
        println!("{:.1},0,{:.4},{:.4}", s.t, p0[0], p0[1]);
        println!("{:.1},1,{:.4},{:.4}", s.t, s.q[3], s.q[4]);
        println!("{:.1},2,{:.4},{:.4}", s.t, s.q[5], s.q[6]);
    }
    let end = &run.samples.last().expect("a run keeps its last state").q;
    let turned = run.samples.iter().map(|s| (s.q[2] - std::f64::consts::FRAC_PI_2).abs()).fold(0.0, f64::max);
    println!("robot 0 turned by up to {turned:.3} rad; final heading {:.3} rad", end[2]);
    Ok(())
}
