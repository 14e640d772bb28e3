//! Centralized RMPflow, its paper tree, the RMP-forest and the baseline controller against
//! each other and against the stability identities of SPEC §5–§6.

mod common;

use common::{configuration_tree, damping_power, in_plane, random_team, rel_err, Rng};
use nalgebra::DVector;
use swarm_rmp::leaves::{Damper, DistanceA, DistanceB, Energy, GoalB};
use swarm_rmp::sim::{Integrator, SimConfig};
use swarm_rmp::{Error, Framework, Goal, Scenario, Subtask, Team};

const RMP_SCENARIOS: [&str; 8] = [
    "formation-rmpa",
    "formation-rmpb",
    "potential-equivalence",
    "goal-swap-rmpa",
    "goal-swap-rmpb",
    "goal-swap-decentralized",
    "two-teams",
    "cyclic-pursuit",
];

fn team_of(name: &str) -> (Team, DVector<f64>) {
    let s = Scenario::builtin(name).unwrap();
    (s.team().unwrap().clone(), s.positions.clone())
}

/// Backward error of `a` as a solution of the tree's root system `M a = f`:
/// `‖M a − f‖ / (‖M‖ ‖a‖ + ‖f‖)`. A backward-stable solve gives a few ε whatever the
/// conditioning, so this compares solvers even where the metric is nearly singular (the
/// triangle of cyclic-pursuit has a rotation mode held only by ε-sized collision metrics).
fn backward_error(tree: &swarm_rmp::RmpTree, q: &DVector<f64>, qd: &DVector<f64>, t: f64, a: &DVector<f64>) -> f64 {
    let root = tree.pullback(&tree.pushforward(q, qd, t).unwrap(), t).unwrap();
    (&root.m * a - &root.f).norm() / (root.m.norm() * a.norm() + root.f.norm())
}

#[test]
fn paper_tree_equals_flat_centralized_sum() {
    // The tree (dense pullback, dense Cholesky) and the flat block-sparse sum (sparse Cholesky)
    // share only the leaves and maps. Each solution must solve the other's system to 1e-13
    // backward error (round-off of two stable solvers); where the metric is well conditioned
    // (the random teams) the solutions must also agree to 1e-9 relative.
    let mut rng = Rng::new(10);
    for name in RMP_SCENARIOS {
        let (team, q) = team_of(name);
        let tree = team.paper_tree().unwrap();
        for _ in 0..5 {
            let qd = rng.vector(q.len(), -0.5, 0.5);
            let t = rng.range(0.0, 10.0);
            let flat = team.resolve(Framework::Centralized, &q, &qd, t).unwrap();
            let e = backward_error(&tree, &q, &qd, t, &flat);
            assert!(e < 1e-13, "{name}: flat solution has backward error {e} in the tree's system");
        }
    }
    for d in [2, 3] {
        for moving in [false, true] {
            // In 3-D a quarter of the robots are ground robots: the tree pulls their leaves back
            // through their own map, ψ(x, y) = (x, y, h), to a root of their configurations,
            // where the flat sum resolves them in the team's space with z held (docs/math.md
            // §4.3); the two meet on the kept coordinates, and the flat sum holds z still.
            let (team, q, qd) = random_team(&mut rng, d, 40, moving);
            let flat = team.resolve(Framework::Centralized, &q, &qd, 1.3).unwrap();
            let (tree, kept) = configuration_tree(&team, &q);
            let keep = |v: &DVector<f64>| DVector::from_iterator(kept.len(), kept.iter().map(|&k| v[k]));
            let treed = tree.resolve(&keep(&q), &keep(&qd), 1.3).unwrap();
            let e = rel_err(keep(&flat).as_slice(), treed.as_slice());
            assert!(e < 1e-9, "random team (d = {d}): tree and flat differ by {e}");
            assert!(backward_error(&tree, &keep(&q), &keep(&qd), 1.3, &keep(&flat)) < 1e-13);
            let held: Vec<usize> = (0..q.len()).filter(|k| !kept.contains(k)).collect();
            assert_eq!(held.len(), if d == 3 { 10 } else { 0 });
            assert!(held.iter().all(|&k| flat[k] == 0.0), "a ground robot's z̈ is not zero");
        }
    }
}

#[test]
fn forest_equals_centralized_with_constant_metrics_and_identity_jacobians() {
    // Paper §5: RMPb, PD goals and dampers have constant diagonal metrics and selection maps.
    let mut rng = Rng::new(11);
    for d in [2, 3] {
        let n = 7;
        let mut team = Team::new(d, n).unwrap();
        for i in 0..n {
            for j in i + 1..n {
                let leaf =
                    DistanceB { dim: d, c: 1.0 + i as f64, alpha: 1.0, eta: 2.0, length: 0.5, energy: Energy::Linear };
                team.push(Subtask::DistanceB { pair: [i, j], leaf }).unwrap();
            }
            team.push(Subtask::GoalB {
                robot: i,
                goal: Goal::Fixed(rng.vector(d, -1.0, 1.0)),
                leaf: GoalB { dim: d, c: 2.0, alpha: 1.0, eta: 2.0 },
            })
            .unwrap();
            team.push(Subtask::Damper { robot: i, leaf: Damper { dim: d, c: 0.01, eta: 0.01 } }).unwrap();
        }
        for _ in 0..10 {
            let q = rng.vector(d * n, -1.0, 1.0);
            let qd = rng.vector(d * n, -1.0, 1.0);
            let c = team.resolve(Framework::Centralized, &q, &qd, 0.0).unwrap();
            let f = team.resolve(Framework::Decentralized, &q, &qd, 0.0).unwrap();
            assert!(rel_err(f.as_slice(), c.as_slice()) < 1e-12, "d = {d}: forest {f} vs centralized {c}");
        }
    }
}

#[test]
fn rmpb_reproduces_the_potential_based_controller() {
    // SPEC §8.1: "identical" trajectories; both are exact f64 computations of the same
    // accelerations, so the only difference is round-off: 1e-9 m over 1320 RK4 steps.
    let options = Default::default();
    let rmp = Scenario::builtin("potential-equivalence").unwrap().run(&options, |_| {}).unwrap();
    let baseline = Scenario::builtin("potential-equivalence-baseline").unwrap().run(&options, |_| {}).unwrap();
    assert_eq!(rmp.samples.len(), baseline.samples.len());
    let worst = rmp.samples.iter().zip(&baseline.samples).map(|(a, b)| (&a.q - &b.q).amax()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "RMPb and the potential-based controller differ by {worst} m");
    // And the formation really moved: from circumradius 1 to 0.4.
    let moved = (&rmp.samples[0].q - &rmp.samples.last().unwrap().q).amax();
    assert!(moved > 0.4, "the pentagon barely moved ({moved} m)");
}

/// `dV/dt` along the resolved motion, by central differences of `V` over one tiny step.
fn lyapunov_rate(team: &Team, framework: Framework, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
    let a = team.resolve(framework, q, qd, 0.0).unwrap();
    let h = 1e-6;
    let v = |s: f64| team.lyapunov(framework, &(q + qd * s + &a * (0.5 * s * s)), &(qd + &a * s), 0.0);
    (v(h) - v(-h)) / (2.0 * h)
}

#[test]
fn centralized_lyapunov_rate_is_minus_the_damping_power() {
    // SPEC §6: dV/dt = −q̇ᵀ B_root q̇ = −Σ_k ż_kᵀ B_k ż_k exactly (static goals), for a mixed
    // team too (in 3-D a ground robot resolves in its plane; its velocity is in it).
    let mut rng = Rng::new(12);
    for d in [2, 3] {
        let (team, q, _) = random_team(&mut rng, d, 12, false);
        for _ in 0..10 {
            let qd = in_plane(&team, rng.vector(q.len(), -1.0, 1.0));
            let power = damping_power(&team, Framework::Centralized, &q, &qd);
            let rate = lyapunov_rate(&team, Framework::Centralized, &q, &qd);
            // Central differences with h = 1e-6 on V ~ 10: error ~1e-8 relative to the power.
            assert!((rate + power).abs() < 1e-6 * (1.0 + power), "d = {d}: dV/dt = {rate}, −power = {}", -power);
        }
    }
}

#[test]
fn forest_lyapunov_function_never_increases() {
    // SPEC §5 / paper Theorem 2: with the forest's ż^i, J̇^i and M^i, V is non-increasing in
    // continuous time; its rate is −Σ over copies of ż^iᵀ B ż^i, checked here as an identity.
    let mut rng = Rng::new(13);
    for d in [2, 3] {
        let (team, q, _) = random_team(&mut rng, d, 12, false);
        for _ in 0..10 {
            let qd = in_plane(&team, rng.vector(q.len(), -1.0, 1.0));
            let rate = lyapunov_rate(&team, Framework::Decentralized, &q, &qd);
            let power = damping_power(&team, Framework::Decentralized, &q, &qd);
            assert!(power >= 0.0);
            assert!((rate + power).abs() < 1e-6 * (1.0 + power), "d = {d}: dV/dt = {rate}, −power = {}", -power);
        }
    }
}

#[test]
fn a_robot_without_leaves_does_not_accelerate_in_either_framework() {
    // SPEC §3.2.1, the zero-metric rule: robot 2 has no leaf, so M_2 = 0 and a_2 = 0, and the
    // others move exactly as in the team without it.
    let leaves = |robots| {
        let mut team = Team::new(2, robots).unwrap();
        let leaf = DistanceA { c: 1.0, alpha: 1.0, eta: 1.0 };
        team.push(Subtask::DistanceA { pair: [0, 1], length: 0.5, leaf }).unwrap();
        team.push(Subtask::Damper { robot: 0, leaf: Damper { dim: 2, c: 1.0, eta: 1.0 } }).unwrap();
        team.push(Subtask::Damper { robot: 1, leaf: Damper { dim: 2, c: 1.0, eta: 1.0 } }).unwrap();
        team
    };
    let q = DVector::from_vec(vec![0.0, 0.0, 1.0, 0.3, 2.0, 0.0]);
    let qd = DVector::from_vec(vec![0.1, -0.2, 0.0, 0.4, 1.0, 1.0]);
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let a = leaves(3).resolve(framework, &q, &qd, 0.0).unwrap();
        let two = leaves(2).resolve(framework, &q.rows(0, 4).into_owned(), &qd.rows(0, 4).into_owned(), 0.0).unwrap();
        assert_eq!(a.rows(0, 4), two.rows(0, 4), "{framework}");
        assert_eq!(a.rows(4, 2), DVector::zeros(2).rows(0, 2), "{framework}");
    }
    // The general tree resolves its root as one RMP: a root metric with zero rows among
    // non-zero ones is singular there (the rule is per robot, for teams).
    match leaves(3).paper_tree().unwrap().resolve(&q, &qd, 0.0) {
        Err(Error::SingularMetric { node, .. }) => assert_eq!(node, "root"),
        other => panic!("tree: expected a singular metric, got {other:?}"),
    }
}

#[test]
fn a_nan_in_the_state_is_an_error_naming_the_robot() {
    let (team, mut q) = team_of("goal-swap-rmpa");
    q[3] = f64::NAN;
    let qd = DVector::zeros(q.len());
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let err = team.resolve(framework, &q, &qd, 0.0).unwrap_err().to_string();
        assert!(err.contains("position of robot 1"), "{err}");
    }
}

#[test]
fn out_of_range_robot_indices_are_rejected_when_added() {
    let mut team = Team::new(2, 3).unwrap();
    let err = team.push(Subtask::Damper { robot: 3, leaf: Damper { dim: 2, c: 1.0, eta: 1.0 } }).unwrap_err();
    assert!(matches!(err, Error::RobotIndex { index: 3, robots: 3, .. }), "{err}");
    let err = team.push(Subtask::Damper { robot: 0, leaf: Damper { dim: 3, c: 1.0, eta: 1.0 } }).unwrap_err();
    assert!(matches!(err, Error::Dimension { .. }), "{err}");
}

#[test]
fn coincident_robots_give_finite_accelerations_on_both_frameworks() {
    // SPEC §3.2: the documented rule (n = first axis, z floored) keeps everything finite.
    let (team, mut q) = team_of("goal-swap-rmpa");
    let (x, y) = (q[0], q[1]);
    q[2] = x;
    q[3] = y;
    let qd = DVector::zeros(q.len());
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let a = team.resolve(framework, &q, &qd, 0.0).unwrap();
        assert!(a.iter().all(|v| v.is_finite()), "{framework}: {a}");
    }
}

#[test]
fn euler_and_rk4_agree_as_dt_shrinks() {
    // The integrators' own orders: semi-implicit Euler is first order, RK4 fourth. Halving dt
    // must shrink Euler's distance from a fine RK4 reference by about 2 (we require > 1.6).
    let s = Scenario::builtin("formation-rmpa").unwrap();
    let end = |integrator, dt: f64| {
        let mut policy = s.policy(Framework::Centralized);
        let config = SimConfig {
            dim: 2,
            dt,
            steps: (2.0 / dt).round() as usize,
            integrator,
            limits: Default::default(),
            every: 1000000,
            plot_every: 1000000,
            divergence_bound: None,
        };
        swarm_rmp::sim::simulate(
            policy.as_mut(),
            &config,
            &s.metric_spec(),
            s.positions.clone(),
            s.velocities.clone(),
            |_| {},
        )
        .unwrap()
        .samples
        .last()
        .unwrap()
        .q
        .clone()
    };
    let reference = end(Integrator::Rk4, 0.0025);
    let e1 = (end(Integrator::Euler, 0.02) - &reference).amax();
    let e2 = (end(Integrator::Euler, 0.01) - &reference).amax();
    assert!(e1 / e2 > 1.6, "Euler errors {e1} at dt = 0.02 and {e2} at 0.01");
    let r = (end(Integrator::Rk4, 0.02) - &reference).amax();
    assert!(r < e2 / 10.0, "RK4 at dt = 0.02 ({r}) should beat Euler at 0.01 ({e2})");
}
