//! Look-ahead robots (`docs/math.md` §4.5): a robot with configuration `(x, y, θ)` that the team
//! sees through its look-ahead point, with its own axle and heading dampers. Every backend
//! resolves it in the chart `(p, θ)` with `θ̈` eliminated; here against the RMP-tree in its own
//! chart `(x, y, θ)`, as `examples/heterogeneous.rs` builds it, and against the Lyapunov identity.

mod common;

use std::sync::Arc;

use nalgebra::DVector;
use swarm_rmp::leaves::Damper;
use swarm_rmp::sim::{simulate, MetricSpec};
use swarm_rmp::taskmap::{Identity, LookAhead, Stack, TaskMap};
use swarm_rmp::{Framework, LookAheadRobot, RobotKind, Scenario, Team};

/// The paper's three-robot goal swap with robot 0 a look-ahead robot facing `heading`.
fn swap_with_look_ahead(heading: f64) -> Scenario {
    let text = Scenario::builtin_text("goal-swap-rmpa", &swarm_rmp::scenario::Size::default()).unwrap();
    let text = text.split("[montecarlo]").next().unwrap();
    let text = text.replacen("[[robot]]\n", &format!("[[robot]]\nkind = \"look-ahead\"\nheading = {heading}\n"), 1);
    Scenario::parse(&text, "swap.toml", "swap").unwrap()
}

/// The RMP-tree of `team` in robot 0's own chart `(x, y, θ)`: the look-ahead map to the team,
/// and its axle and heading dampers on its configuration (root `(x0, y0, θ0, x1, y1, …)`).
fn tree_in_own_chart(team: &Team, robot: LookAheadRobot) -> swarm_rmp::RmpTree {
    let mut maps: Vec<Arc<dyn TaskMap>> = vec![Arc::new(LookAhead { distance: robot.look_ahead })];
    maps.extend((1..team.robots()).map(|_| Arc::new(Identity(2)) as Arc<dyn TaskMap>));
    let mut tree = team.tree_with_robot_maps(&maps).unwrap();
    let root = 2 * team.robots() + 1;
    let axle = Stack::new(root, vec![(0, Arc::new(Identity(2)) as Arc<dyn TaskMap>)]).unwrap();
    let damper = Damper { dim: 2, c: robot.axle_metric, eta: robot.axle_damping };
    tree.add_leaf(tree.root(), "axle", Arc::new(axle), Arc::new(damper)).unwrap();
    let heading = Stack::new(root, vec![(2, Arc::new(Identity(1)) as Arc<dyn TaskMap>)]).unwrap();
    let damper = Damper { dim: 1, c: robot.turn_metric, eta: robot.turn_damping };
    tree.add_leaf(tree.root(), "heading", Arc::new(heading), Arc::new(damper)).unwrap();
    tree
}

/// The chart change at robot 0: from `(x, y, θ, ẋ, ẏ, θ̇)` and the other robots' states to
/// the team's `(p, ṗ)` and robot 0's `(θ, ω)`.
fn to_points(robot: LookAheadRobot, c: &DVector<f64>, cd: &DVector<f64>) -> (DVector<f64>, DVector<f64>, [f64; 3]) {
    let map = LookAhead { distance: robot.look_ahead };
    let (c0, cd0) = (c.rows(0, 3).into_owned(), cd.rows(0, 3).into_owned());
    let (p0, pd0) = (map.psi(&c0, 0.0), map.jacobian(&c0, 0.0) * &cd0);
    let stack = |head: &DVector<f64>, rest: nalgebra::DVectorView<f64>| {
        DVector::from_iterator(2 + rest.len(), head.iter().chain(rest.iter()).copied())
    };
    (stack(&p0, c.rows(3, c.len() - 3)), stack(&pd0, cd.rows(3, cd.len() - 3)), [c[2], 0.0, cd[2]])
}

#[test]
fn the_points_chart_resolves_as_the_tree_in_the_robots_own_chart() {
    // At random states, the centralized resolve in the chart (p, θ) (θ̈ eliminated) gives the
    // point the acceleration J c̈ + J̇ ċ of the tree's c̈ in (x, y, θ), and the same θ̈: the same
    // RMPs in two charts, so the same motion (to rounding: 1e-10 relative).
    let scenario = swap_with_look_ahead(0.3);
    let team = scenario.team().unwrap();
    let RobotKind::LookAhead(robot) = team.kinds()[0] else { panic!("robot 0 is a look-ahead robot") };
    let tree = tree_in_own_chart(team, robot);
    let mut rng = common::Rng::new(51);
    let map = LookAhead { distance: robot.look_ahead };
    for _ in 0..20 {
        // Near the swap's start (clear of the collision leaves' singularity), any heading.
        let mut c = DVector::from_iterator(7, (0..7).map(|_| 0.4 * rng.uniform() - 0.2));
        c[2] = 6.0 * rng.uniform() - 3.0;
        for k in [0, 1, 3, 4, 5, 6] {
            c[k] += scenario.positions[if k < 2 { k } else { k - 1 }];
        }
        let cd = rng.vector(7, -1.0, 1.0);
        let cdd = tree.resolve(&c, &cd, 0.0).unwrap();
        let (c0, cd0) = (c.rows(0, 3).into_owned(), cd.rows(0, 3).into_owned());
        let pdd0 = map.jacobian(&c0, 0.0) * cdd.rows(0, 3) + map.curvature(&c0, &cd0, 0.0);
        let (p, pd, headings) = to_points(robot, &c, &cd);
        let headings = [headings, [0.0; 3], [0.0; 3]];
        let a = team.resolve_with(Framework::Centralized, &p, &pd, &headings, 0.0).unwrap();
        let theta_dd = robot.heading_acceleration(c[2], cd[2], [pd[0], pd[1]], [a[0], a[1]]);
        let scale = 1.0 + cdd.amax();
        assert!((a[0] - pdd0[0]).abs().max((a[1] - pdd0[1]).abs()) < 1e-10 * scale, "{a} vs {pdd0}");
        assert!((a.rows(2, 4) - cdd.rows(3, 4)).amax() < 1e-10 * scale, "{a} vs {cdd}");
        assert!((theta_dd - cdd[2]).abs() < 1e-10 * scale, "θ̈ {theta_dd} vs {}", cdd[2]);
    }
}

#[test]
fn a_run_in_the_points_chart_follows_the_tree_in_the_robots_own_chart() {
    // The reference steps (p, θ) with RK4; the tree steps (x, y, θ). The charts differ by a
    // nonlinear map, so the two discretize one motion: RK4's global error, O(dt⁴) ≈ 1e-8 over
    // 5 s here, bounds their difference.
    let scenario = swap_with_look_ahead(0.0);
    let team = scenario.team().unwrap();
    let RobotKind::LookAhead(robot) = team.kinds()[0] else { panic!("robot 0 is a look-ahead robot") };
    let mut tree = tree_in_own_chart(team, robot);
    let p0 = scenario.positions.clone();
    let mut c0 = DVector::zeros(7);
    c0[0] = p0[0] - robot.look_ahead; // facing +x: the axle is l behind the point
    c0[1] = p0[1];
    c0[2] = robot.heading;
    c0.rows_mut(3, 4).copy_from(&p0.rows(2, 4));
    let config = common::rk4_config(1, 500, 500);
    let run = simulate(&mut tree, &config, &MetricSpec::default(), c0, DVector::zeros(7), |_| {}).unwrap();
    let end = run.samples.last().unwrap();
    let (p_tree, _, _) = to_points(robot, &end.q, &end.qd);
    let options = swarm_rmp::scenario::RunOptions {
        backend: swarm_rmp::sim::Backend::Reference,
        framework: Some(Framework::Centralized),
        duration: Some(5.0),
        ..Default::default()
    };
    let points = scenario.run(&options, |_| {}).unwrap();
    let last = points.samples.last().unwrap();
    assert!((&last.q - &p_tree).amax() < 1e-6, "{} vs {p_tree}", last.q);
    assert!((last.headings[0][0] - end.q[2]).abs() < 1e-6, "θ {} vs {}", last.headings[0][0], end.q[2]);
    // The heading moved (by 0.06 rad), so its dynamics were exercised, not only the point's.
    let turned = (last.headings[0][0] - robot.heading).abs();
    assert!(turned > 0.03, "robot 0 turned by only {turned} rad");
}

#[test]
fn the_lyapunov_rate_is_minus_the_damping_power_with_look_ahead_robots() {
    // SPEC §6 in the chart (p, θ): V with the robots' own dampers' kinetic energy
    // ½ c_a |ȧ|² + ½ c_h θ̇² changes at −(Σ_k ż_kᵀ B_k ż_k + η_a |ȧ|² + η_h θ̇²) along the motion,
    // in both frameworks (central differences, h = 1e-6).
    let scenario = swap_with_look_ahead(0.7);
    let team = scenario.team().unwrap();
    let RobotKind::LookAhead(robot) = team.kinds()[0] else { panic!("robot 0 is a look-ahead robot") };
    let mut rng = common::Rng::new(52);
    for framework in [Framework::Centralized, Framework::Decentralized] {
        for _ in 0..10 {
            let q = scenario.positions.clone() + rng.vector(6, -0.2, 0.2);
            let qd = rng.vector(6, -1.0, 1.0);
            let (theta, omega) = (6.0 * rng.uniform() - 3.0, 2.0 * rng.uniform() - 1.0);
            let headings = [[theta, 0.0, omega], [0.0; 3], [0.0; 3]];
            let a = team.resolve_with(framework, &q, &qd, &headings, 0.0).unwrap();
            let theta_dd = robot.heading_acceleration(theta, omega, [qd[0], qd[1]], [a[0], a[1]]);
            let h = 1e-6;
            let v = |s: f64| {
                let at = [[theta + omega * s + 0.5 * theta_dd * s * s, 0.0, omega + theta_dd * s], [0.0; 3], [0.0; 3]];
                team.lyapunov_with(framework, &(&q + &qd * s + &a * (0.5 * s * s)), &(&qd + &a * s), &at, 0.0)
            };
            let rate = (v(h) - v(-h)) / (2.0 * h);
            let axle = [qd[0] + robot.look_ahead * omega * theta.sin(), qd[1] - robot.look_ahead * omega * theta.cos()];
            let own = robot.axle_damping * (axle[0] * axle[0] + axle[1] * axle[1]) + robot.turn_damping * omega * omega;
            let power = own + common::damping_power(team, framework, &q, &qd);
            assert!((rate + power).abs() < 1e-6 * (1.0 + power), "{framework}: dV/dt = {rate}, −power = {}", -power);
        }
    }
}
