//! The paper's claims (SPEC §8, claims 2–6) on the built-in scenarios. Each tolerance is
//! stated beside its assertion with the figure measured when it was set.

use nalgebra::DVector;
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::sim::Run;
use swarm_rmp::{Framework, Goal, Scenario};

fn run(name: &str, options: RunOptions) -> (Scenario, Run) {
    let s = Scenario::builtin(name).unwrap();
    let r = s.run(&options, |_| {}).unwrap();
    (s, r)
}

fn with_framework(framework: Framework) -> RunOptions {
    RunOptions { framework: Some(framework), ..Default::default() }
}

#[test]
fn claim_2_rmpa_keeps_the_pentagon_and_rmpb_does_not() {
    let (_, a) = run("formation-rmpa", RunOptions::default());
    let (_, b) = run("formation-rmpb", RunOptions::default());
    let (ea, eb) = (a.metrics.max_edge_error.unwrap(), b.metrics.max_edge_error.unwrap());
    // "well under 1%": measured 0.24%.
    assert!(ea < 0.01, "RMPa worst edge error {ea}");
    // The leader reaches its goal (1.8 m away): measured 0.2 mm after 25 s; 1 cm allowed.
    assert!(
        a.metrics.final_goal_error.unwrap() < 0.01,
        "RMPa leader {} m from goal",
        a.metrics.final_goal_error.unwrap()
    );
    // "many times RMPa's (about 4%)": measured 5.0%, 20 times RMPa's.
    assert!(eb > 5.0 * ea && (0.03..0.07).contains(&eb), "RMPb worst edge error {eb} vs RMPa {ea}");
    // "more than a metre short": measured 1.65 m.
    assert!(
        b.metrics.final_goal_error.unwrap() > 1.0,
        "RMPb leader {} m from goal",
        b.metrics.final_goal_error.unwrap()
    );
}

#[test]
fn claim_3_collision_rmps_keep_every_pair_apart_in_both_frameworks() {
    // cyclic-pursuit runs in its own framework only: centralized, its rigid triangle's rotation
    // is held by ε-sized collision metrics alone and the root metric is reported singular.
    let cases = [
        ("goal-swap-rmpa", true),
        ("goal-swap-rmpb", true),
        ("goal-swap-decentralized", true),
        ("two-teams", true),
        ("cyclic-pursuit", false),
    ];
    for (name, both) in cases {
        let native = Scenario::builtin(name).unwrap().framework;
        let frameworks = if both { vec![Framework::Centralized, Framework::Decentralized] } else { vec![native] };
        for framework in frameworks {
            let (s, r) = run(name, with_framework(framework));
            let ds = s.safety_distance().unwrap();
            let closest = r.metrics.min_pair_distance.unwrap();
            // Every pair of these scenarios is under collision avoidance, so the closest
            // approach of any two robots must stay above d_S at every step.
            assert!(
                closest > ds && r.metrics.collisions == Some(0),
                "{name} ({framework}): closest {closest} < d_S {ds}"
            );
        }
    }
}

#[test]
fn claim_4_rmpa_is_smoother_and_the_forest_oscillates_more() {
    let jerk = |name| run(name, RunOptions::default()).1.metrics.jerk_integral;
    let (a, b, dec) = (jerk("goal-swap-rmpa"), jerk("goal-swap-rmpb"), jerk("goal-swap-decentralized"));
    // Measured: RMPa 2.0e3, RMPb 1.5e6 (750×), forest 2.2e4 (11× the centralized run).
    assert!(a * 10.0 < b, "squared-jerk integral RMPa {a} vs RMPb {b}");
    assert!(dec > 2.0 * a, "squared-jerk integral forest {dec} vs centralized {a}");
}

#[test]
fn claim_5_lyapunov_function_does_not_increase() {
    // Smooth runs: RK4's error per step is O(dt⁵) ≈ 1e-10 relative; V never rose at all when
    // measured, and a rise above 1e-9 V₀ would be a real violation.
    let cases = [
        ("formation-rmpa", Framework::Centralized),
        ("formation-rmpa", Framework::Decentralized),
        ("formation-rmpb", Framework::Centralized),
        ("potential-equivalence", Framework::Centralized),
        ("goal-swap-rmpa", Framework::Centralized),
        ("goal-swap-decentralized", Framework::Decentralized),
    ];
    for (name, framework) in cases {
        let (_, r) = run(name, with_framework(framework));
        let (v0, rise) = (r.metrics.lyapunov_initial.unwrap(), r.metrics.lyapunov_max_increase.unwrap());
        assert!(rise <= 1e-9 * v0, "{name} ({framework}): V rose by {rise} (V₀ = {v0})");
    }
    // goal-swap-rmpb drives robots fast into the stiff collision barrier, where RK4 at
    // dt = 0.01 overshoots (measured rise 6.7e-3 with V₀ = 6). Integration error vanishes
    // with dt (measured 1.6e-5 at dt/4, 400× less); a true increase of V would not.
    let rise = |dt| {
        run("goal-swap-rmpb", RunOptions { dt: Some(dt), ..Default::default() })
            .1
            .metrics
            .lyapunov_max_increase
            .unwrap()
    };
    let (coarse, fine) = (rise(0.01), rise(0.0025));
    assert!(
        fine < coarse / 16.0 && fine < 1e-4,
        "goal-swap-rmpb: V rose by {coarse} at dt = 0.01 and {fine} at dt = 0.0025"
    );
}

fn goal_error(s: &Scenario, q: &DVector<f64>, robot: usize, goal: &Goal, t: f64) -> f64 {
    (q.rows(robot * s.dim, s.dim) - goal.position(t)).norm()
}

#[test]
fn claim_6_two_teams_leaders_reach_their_goals_and_formations_hold() {
    let (_, r) = run("two-teams", RunOptions::default());
    // An advance needs both leaders within 0.02 m of their points and moves both goals; 4 goal
    // advances mean each leader reached both of its points and the teams swapped twice
    // (measured: 4 in 80 s).
    assert!(r.metrics.goal_advances >= 4, "cycling goals advanced {} times", r.metrics.goal_advances);
    // Rigid graphs with c = 10, α = 10: measured worst edge error 0.14%.
    let e = r.metrics.max_edge_error.unwrap();
    assert!(e < 0.01, "worst edge error {e}");
}

#[test]
fn claim_6_cyclic_pursuit_tracks_the_circle_and_the_triangle_arrives() {
    let (s, r) = run("cyclic-pursuit", RunOptions::default());
    let goals = s.goals();
    let tracking: Vec<f64> = r
        .samples
        .iter()
        .map(|x| {
            goals
                .iter()
                .filter(|(_, g)| matches!(g, Goal::Circle { .. }))
                .map(|(robot, g)| goal_error(&s, &x.q, *robot, g, x.t))
                .fold(0.0, f64::max)
        })
        .collect();
    let mut sorted = tracking.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let near = tracking.iter().filter(|&&e| e < 0.1).count() as f64 / tracking.len() as f64;
    // The trackers give way while the triangle passes through the circle (measured worst
    // 0.72 m) and then catch their points again: measured median of the worst tracker's error
    // 8 mm, within 0.1 m 80% of the time, 4.5 cm at the end.
    assert!(
        median < 0.02 && near > 0.75 && *tracking.last().unwrap() < 0.1,
        "tracking: median {median}, fraction within 0.1 m {near}, final {}",
        tracking.last().unwrap()
    );
    let last = r.samples.last().unwrap();
    let (robot, goal) = goals.iter().find(|(_, g)| matches!(g, Goal::Fixed(_))).unwrap();
    // The leader crosses 3.4 m at the forest's crawl and arrives: measured 2 mm off at 240 s.
    let leader = goal_error(&s, &last.q, *robot, goal, last.t);
    assert!(leader < 0.05, "leader {leader} m from its goal");
    // The triangle stretches while it is dragged (the forest's copies damp each follower's own
    // motion): measured mean worst-edge error 5.0%, worst 17% while squeezed through the
    // circle, 0.4% once at rest near the goal (t = 216 s).
    let m = &r.metrics;
    assert!(
        m.mean_edge_error.unwrap() < 0.06 && m.max_edge_error.unwrap() < 0.2,
        "edges: mean {:?}, worst {:?}",
        m.mean_edge_error,
        m.max_edge_error
    );
    let spec = s.metric_spec();
    let at_rest = r.samples.iter().find(|x| x.t >= 216.0).unwrap();
    let e = swarm_rmp::sim::Metrics::edge_error(&spec, &at_rest.q).unwrap();
    assert!(e < 0.02, "edge error at rest {e}");
}
