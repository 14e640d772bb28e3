//! Heterogeneous teams (paper appendix, SPEC §4): a robot whose configuration reaches the
//! shared space through a nonlinear map. RMPs are coordinate-free, so a robot described in
//! polar coordinates must move exactly as the same robot in Cartesian coordinates.

mod common;

use std::sync::Arc;

use common::rel_err;
use nalgebra::{DMatrix, DVector};
use swarm_rmp::sim::{simulate, MetricSpec};
use swarm_rmp::taskmap::{Identity, TaskMap};
use swarm_rmp::{Framework, Scenario};

/// `ψ(r, φ) = c + r (cos φ, sin φ)`: a robot on a telescopic boom turning about the pivot `c`.
struct Polar {
    pivot: (f64, f64),
}

impl TaskMap for Polar {
    fn parent_dim(&self) -> usize {
        2
    }
    fn child_dim(&self) -> usize {
        2
    }
    fn psi(&self, q: &DVector<f64>, _t: f64) -> DVector<f64> {
        DVector::from_vec(vec![self.pivot.0 + q[0] * q[1].cos(), self.pivot.1 + q[0] * q[1].sin()])
    }
    fn jacobian(&self, q: &DVector<f64>, _t: f64) -> DMatrix<f64> {
        let (r, (s, c)) = (q[0], q[1].sin_cos());
        DMatrix::from_row_slice(2, 2, &[c, -r * s, s, r * c])
    }
    fn curvature(&self, q: &DVector<f64>, qd: &DVector<f64>, _t: f64) -> DVector<f64> {
        let (r, (s, c), rd, wd) = (q[0], q[1].sin_cos(), qd[0], qd[1]);
        DVector::from_vec(vec![-2.0 * rd * wd * s - r * wd * wd * c, 2.0 * rd * wd * c - r * wd * wd * s])
    }
}

#[test]
fn a_robot_in_polar_coordinates_moves_as_it_does_in_cartesian_ones() {
    let scenario = Scenario::builtin("goal-swap-rmpa").unwrap();
    let team = scenario.team().unwrap();
    let pivot = (2.0, 0.0);
    let polar = Polar { pivot };
    let maps: Vec<Arc<dyn TaskMap>> = vec![Arc::new(Polar { pivot }), Arc::new(Identity(2)), Arc::new(Identity(2))];
    let mut tree = team.tree_with_robot_maps(&maps).unwrap();

    let p0 = scenario.positions.clone();
    let (dx, dy) = (p0[0] - pivot.0, p0[1] - pivot.1);
    let mut q0 = p0.clone();
    q0[0] = dx.hypot(dy);
    q0[1] = dy.atan2(dx);

    // At the start, J q̈ + J̇ q̇ of the polar robot is the Cartesian acceleration (exactly, up
    // to round-off), with a non-zero velocity so that the curvature term matters.
    let mut v = DVector::from_vec(vec![0.3, -0.2, 0.1, 0.0, 0.0, 0.2]);
    let qd_polar = {
        let j = polar.jacobian(&q0.rows(0, 2).into_owned(), 0.0);
        let w = j.lu().solve(&v.rows(0, 2).into_owned()).unwrap();
        let mut qd = v.clone();
        qd.rows_mut(0, 2).copy_from(&w);
        qd
    };
    let a_polar = tree.resolve(&q0, &qd_polar, 0.0).unwrap();
    let (qp, qdp) = (q0.rows(0, 2).into_owned(), qd_polar.rows(0, 2).into_owned());
    let p_acc = polar.jacobian(&qp, 0.0) * a_polar.rows(0, 2) + polar.curvature(&qp, &qdp, 0.0);
    let a_cart = team.resolve(Framework::Centralized, &p0, &v, 0.0).unwrap();
    assert!(rel_err(p_acc.as_slice(), a_cart.rows(0, 2).as_slice()) < 1e-12, "{p_acc} vs {}", a_cart.rows(0, 2));
    assert!(rel_err(a_polar.rows(2, 4).as_slice(), a_cart.rows(2, 4).as_slice()) < 1e-12);

    // Over 5 s of RK4 at dt = 0.01 the two coordinate systems discretize the same motion;
    // RK4's global error, O(dt⁴) ≈ 1e-8 here, bounds their difference.
    v.fill(0.0);
    let config = common::rk4_config(1, 500, 500);
    let end_polar =
        simulate(&mut tree, &config, &MetricSpec::default(), q0, v.clone(), |_| {}).unwrap().samples.pop().unwrap().q;
    let mut cartesian = scenario.policy(Framework::Centralized);
    let end_cart =
        simulate(cartesian.as_mut(), &config, &MetricSpec::default(), p0, v, |_| {}).unwrap().samples.pop().unwrap().q;
    let p_end = polar.psi(&end_polar.rows(0, 2).into_owned(), 0.0);
    let moved = (end_cart.rows(0, 2) - scenario.positions.rows(0, 2)).norm();
    assert!(moved > 0.3, "robot 0 barely moved ({moved} m)");
    assert!(
        (&p_end - end_cart.rows(0, 2)).norm() < 1e-6,
        "polar robot ended at {p_end}, Cartesian at {}",
        end_cart.rows(0, 2)
    );
    assert!((end_polar.rows(2, 4) - end_cart.rows(2, 4)).norm() < 1e-6);
}

/// Three robots of the paper's goal swap lifted into 3-D at height 0.5, of `kind`, resolved by
/// `framework`.
fn lifted_goal_swap(kind: &str, framework: &str) -> swarm_rmp::Scenario {
    let text =
        swarm_rmp::Scenario::builtin_text("goal-swap-decentralized", &swarm_rmp::scenario::Size::default()).unwrap();
    let text = text
        .replace("framework = \"decentralized\"", &format!("framework = \"{framework}\""))
        .replace("dim = 2", "dim = 3")
        .replace("[[robot]]\n", &format!("[[robot]]\nkind = \"{kind}\"\n"));
    let lifted: String = text
        .lines()
        .map(|l| match l.strip_prefix("position = [").or_else(|| l.strip_prefix("target = [")) {
            Some(rest) => format!("{}{}, 0.5]\n", &l[..l.len() - rest.len()], rest.trim_end_matches(']')),
            None => format!("{l}\n"),
        })
        .collect();
    let lifted = lifted.split("[montecarlo]").next().unwrap().to_string();
    swarm_rmp::Scenario::parse(&lifted, "lifted.toml", "lifted").unwrap()
}

#[test]
fn ground_robots_on_one_plane_move_exactly_as_point_robots_there() {
    // docs/math.md §4.3: where every leaf acts in the plane (all robots at one height, goals
    // there), a point robot's metric has no z coupling and its z-force is zero, so resolving
    // in the plane changes nothing: the same bits, in both frameworks.
    for framework in ["decentralized", "centralized"] {
        let run = |kind| lifted_goal_swap(kind, framework).run(&Default::default(), |_| {}).unwrap();
        let (ground, point) = (run("ground"), run("point"));
        assert_eq!(ground.samples.len(), point.samples.len());
        for (g, p) in ground.samples.iter().zip(&point.samples) {
            assert_eq!(g.q, p.q, "{framework} at t = {}", g.t);
        }
        let moved = (&ground.samples[0].q - &ground.samples.last().unwrap().q).amax();
        assert!(moved > 1.0, "{framework}: the robots barely moved ({moved} m)");
    }
}

#[test]
fn mixed_team_3d_keeps_its_ground_robots_in_their_plane_on_every_backend() {
    // The built-in: three ground robots at z = 0, three drones at 0.3 m, swapping through the
    // centre. Each backend holds the ground robots' z and ż at exactly zero, the drones rise
    // over them, and every robot gets home with no pair inside r_i + r_j.
    use swarm_rmp::scenario::RunOptions;
    use swarm_rmp::sim::Backend;
    let scenario = swarm_rmp::Scenario::builtin("mixed-team-3d").unwrap();
    let ground: Vec<usize> = scenario
        .team()
        .unwrap()
        .kinds()
        .iter()
        .enumerate()
        .filter(|(_, k)| **k == swarm_rmp::RobotKind::Ground)
        .map(|(r, _)| r)
        .collect();
    assert_eq!(ground, [0, 1, 2]);
    for backend in [Backend::Reference, Backend::Cpu, Backend::Gpu] {
        let options = RunOptions { backend, ..Default::default() };
        let run = scenario.run(&options, |_| {}).unwrap_or_else(|e| panic!("{backend}: {e}"));
        for s in &run.samples {
            for &r in &ground {
                assert_eq!((s.q[3 * r + 2], s.qd[3 * r + 2]), (0.0, 0.0), "{backend}: robot {r} at t = {}", s.t);
            }
        }
        let highest =
            run.samples.iter().map(|s| s.q[3 * 3 + 2].max(s.q[3 * 4 + 2]).max(s.q[3 * 5 + 2])).fold(0.0, f64::max);
        assert!(highest > 0.45, "{backend}: the drones stayed at {highest} m");
        assert_eq!(run.metrics.goals_reached, Some(1.0), "{backend}");
        assert_eq!(run.metrics.collisions, Some(0), "{backend}");
    }
}
