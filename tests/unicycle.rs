//! The Robotarium's unicycles (`docs/math.md` §4.4) in a team with point robots: every backend
//! drives them as the reference does, and the reference moves them as the Robotarium's
//! simulator does (checked here from the kept headings and commands alone).

use swarm_rmp::batch::Precision;
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::sim::{Backend, Run};
use swarm_rmp::Scenario;

const DT: f64 = 0.01;
/// Robot 1's lines: a point, or a look-ahead robot (`docs/math.md` §4.5) facing down.
const POINT: &str = "[[robot]]\n";
const LOOK_AHEAD: &str = "[[robot]]\nkind = \"look-ahead\"\nheading = -1.5\n";

/// The paper's three-robot goal swap with robots 0 and 2 unicycles (robot 2 with its own
/// look-ahead and a faster top speed) and robot 1 `middle` (its `[[robot]]` lines), in
/// `framework` with `integrator`.
fn mixed_swap(framework: &str, integrator: &str, middle: &str) -> Scenario {
    let text = Scenario::builtin_text("goal-swap-decentralized", &swarm_rmp::scenario::Size::default()).unwrap();
    let text = text.split("[montecarlo]").next().unwrap();
    let mut robots = 0;
    let text: String = text
        .replace("framework = \"decentralized\"", &format!("framework = \"{framework}\""))
        .replace("integrator = \"rk4\"", &format!("integrator = \"{integrator}\""))
        .split_inclusive('\n')
        .map(|line| {
            if line != "[[robot]]\n" {
                return line.to_string();
            }
            robots += 1;
            match robots {
                1 => "[[robot]]\nkind = \"unicycle\"\nheading = 1.0\n".to_string(),
                3 => "[[robot]]\nkind = \"unicycle\"\nheading = -2.0\nlook_ahead = 0.1\nmax_speed = 0.3\n".to_string(),
                _ => middle.to_string(),
            }
        })
        .collect();
    Scenario::parse(&text, "mixed.toml", "mixed").unwrap()
}

fn run(s: &Scenario, backend: Backend, precision: Option<Precision>, steps: usize, every: usize) -> Run {
    let options =
        RunOptions { backend, precision, duration: Some(steps as f64 * DT), every: Some(every), ..Default::default() };
    s.run(&options, |_| {}).unwrap_or_else(|e| panic!("{backend}: {e}"))
}

#[test]
fn every_backend_drives_unicycles_as_the_reference_does() {
    // Over 5 s, in both frameworks and with both integrators. Tolerances as for every other
    // leaf: the CPU and the f64 GPU differ from the reference by rounding (1e-9 m and rad);
    // the f32 GPU by its rounding of some 1e-7 grown over 500 steps (1e-3).
    let cases = [
        (Backend::Cpu, None, 1e-9),
        (Backend::Gpu, Some(Precision::F64), 1e-9),
        (Backend::Gpu, Some(Precision::F32), 1e-3),
    ];
    for framework in ["decentralized", "centralized"] {
        for integrator in ["euler", "rk4"] {
            let s = mixed_swap(framework, integrator, POINT);
            let reference = run(&s, Backend::Reference, None, 500, 500);
            let (a, ua) = (&reference.samples.last().unwrap().q, &reference.samples.last().unwrap().headings);
            assert_eq!(ua.len(), 3);
            assert_eq!(ua[1], [0.0; 3], "a point robot has no heading or commands");
            for &(backend, precision, tolerance) in &cases {
                let batched = run(&s, backend, precision, 500, 500);
                let last = batched.samples.last().unwrap();
                let what = format!("{framework}, {integrator}, {backend} {precision:?}");
                assert!((a - &last.q).amax() <= tolerance, "{what}: {} vs {}", last.q, a);
                for (r, (x, y)) in ua.iter().zip(&last.headings).enumerate() {
                    let worst = (0..3).map(|k| (x[k] - y[k]).abs()).fold(0.0, f64::max);
                    assert!(worst <= tolerance, "{what}: robot {r}'s (θ, v, ω) {y:?} vs {x:?}");
                }
                assert_eq!(batched.metrics.limits_active, reference.metrics.limits_active, "{what}");
            }
        }
    }
}

#[test]
fn a_unicycle_moves_as_the_robotarium_moves_it() {
    // From every kept step's look-ahead point p, point velocity ṗ, heading θ and commands
    // (v, ω), with l the robot's look-ahead: the commands stay within the limits; the heading
    // turns by dt ω; the axle p − l (cos θ, sin θ) moves by dt v along the step's start
    // heading (the Robotarium's Euler step); and ṗ = R(θ_start) (v, l ω), the velocity the
    // commands give. Asked to turn at 1.0 rad from its goal, a unicycle is clipped at first.
    let s = mixed_swap("decentralized", "euler", POINT);
    let run = run(&s, Backend::Reference, None, 2000, 1);
    assert!(run.metrics.limits_active, "no command was clipped");
    for (r, look_ahead, max_speed) in [(0, 0.05, 0.2), (2, 0.1, 0.3)] {
        let (mut clipped, mut free) = (0, 0);
        for pair in run.samples.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let ([theta, ..], [heading, v, w]) = (a.headings[r], b.headings[r]);
            assert!(v.abs() <= max_speed && w.abs() <= 3.6, "robot {r} at t = {}: v {v}, ω {w}", b.t);
            if v.abs() == max_speed || w.abs() == 3.6 {
                clipped += 1;
            } else {
                free += 1;
            }
            assert!((heading - (theta + DT * w)).abs() < 1e-12, "robot {r} at t = {}", b.t);
            let axle = |p: &nalgebra::DVector<f64>, th: f64| {
                [p[2 * r] - look_ahead * th.cos(), p[2 * r + 1] - look_ahead * th.sin()]
            };
            let (from, to) = (axle(&a.q, theta), axle(&b.q, heading));
            assert!((to[0] - from[0] - DT * v * theta.cos()).abs() < 1e-12, "robot {r} at t = {}", b.t);
            assert!((to[1] - from[1] - DT * v * theta.sin()).abs() < 1e-12, "robot {r} at t = {}", b.t);
            let (s, c) = theta.sin_cos();
            let pd = [v * c - look_ahead * w * s, v * s + look_ahead * w * c];
            assert!((b.qd[2 * r] - pd[0]).abs() < 1e-12 && (b.qd[2 * r + 1] - pd[1]).abs() < 1e-12);
        }
        assert!(clipped > 0 && free > 0, "robot {r}: {clipped} clipped steps, {free} free");
    }
    // They head home: in the 20 s each robot covers three quarters of the way (2 m) at least.
    let team = s.team().unwrap();
    let (start, end) =
        (team.goal_errors(&run.samples[0].q, 0.0), team.goal_errors(&run.samples.last().unwrap().q, 20.0));
    for (r, (a, b)) in start.iter().zip(&end).enumerate() {
        assert!(*b < 0.25 * a, "robot {r} went from {a} m to {b} m of its goal");
    }
}

#[test]
fn every_backend_steps_look_ahead_robots_as_the_reference_does() {
    // Robot 1 a look-ahead robot between the two unicycles: its own RMP joins its point's in
    // both frameworks and its heading and turn rate step with both integrators (tolerances as
    // above).
    let cases = [
        (Backend::Cpu, None, 1e-9, 1e-9),
        (Backend::Gpu, Some(Precision::F64), 1e-9, 1e-9),
        (Backend::Gpu, Some(Precision::F32), 1e-3, 1e-3),
    ];
    for framework in ["decentralized", "centralized"] {
        for integrator in ["euler", "rk4"] {
            let s = mixed_swap(framework, integrator, LOOK_AHEAD);
            let reference = run(&s, Backend::Reference, None, 500, 500);
            let last = reference.samples.last().unwrap();
            let turned = (last.headings[1][0] + 1.5).abs();
            assert!(turned > 0.02, "{framework}, {integrator}: robot 1 turned by only {turned} rad");
            for &(backend, precision, tolerance, monitor) in &cases {
                let batched = run(&s, backend, precision, 500, 500);
                let end = batched.samples.last().unwrap();
                let what = format!("{framework}, {integrator}, {backend} {precision:?}");
                assert!((&last.q - &end.q).amax() <= tolerance, "{what}: {} vs {}", end.q, last.q);
                for (r, (x, y)) in last.headings.iter().zip(&end.headings).enumerate() {
                    let worst = (0..3).map(|k| (x[k] - y[k]).abs()).fold(0.0, f64::max);
                    assert!(worst <= tolerance, "{what}: robot {r}'s (θ, v, ω) {y:?} vs {x:?}");
                }
                let (m, r) = (&batched.metrics, &reference.metrics);
                if let (Some(v), Some(v_ref)) = (m.lyapunov_initial, r.lyapunov_initial) {
                    assert!((v - v_ref).abs() <= monitor * v_ref, "{what}: V {v} vs {v_ref}");
                    let rise = (m.lyapunov_max_increase.unwrap() - r.lyapunov_max_increase.unwrap()).abs();
                    assert!(rise <= monitor * v_ref, "{what}: V's rises differ by {rise}");
                }
            }
        }
    }
}

#[test]
fn unicycles_under_a_neighbour_search_match_the_reference() {
    // random-goals' 12 robots as unicycles (look-ahead 0.05 m, 0.2 m/s), facing +x, collision
    // avoidance on the pairs within its cutoff, found by each backend's search: over 6 s (600
    // steps) the CPU and the GPU drive them as the reference does (tolerances as above).
    let text = Scenario::builtin_text("random-goals", &swarm_rmp::scenario::Size::of(Some(12), None)).unwrap();
    let text = text.replace("[[robot]]\n", "[[robot]]\nkind = \"unicycle\"\n");
    let s = Scenario::parse(&text, "random.toml", "random").unwrap();
    assert!(s.team().unwrap().neighbour_collision().is_some());
    let reference = run(&s, Backend::Reference, None, 600, 600);
    let last = reference.samples.last().unwrap();
    let moved = (&last.q - &reference.samples[0].q).amax();
    assert!(moved > 0.2, "the unicycles moved by only {moved} m");
    let cases = [
        (Backend::Cpu, None, 1e-9),
        (Backend::Gpu, Some(Precision::F64), 1e-9),
        (Backend::Gpu, Some(Precision::F32), 1e-3),
    ];
    for (backend, precision, tolerance) in cases {
        let batched = run(&s, backend, precision, 600, 600);
        let end = batched.samples.last().unwrap();
        let worst = (&last.q - &end.q).amax();
        assert!(worst <= tolerance, "{backend} {precision:?}: {worst} m from the reference");
        let turns = last.headings.iter().zip(&end.headings).map(|(a, b)| (a[0] - b[0]).abs()).fold(0.0, f64::max);
        assert!(turns <= tolerance, "{backend} {precision:?}: headings {turns} rad from the reference's");
        assert_eq!(batched.metrics.collisions, reference.metrics.collisions, "{backend}");
    }
}

#[test]
fn a_team_refuses_kinds_with_bad_parameters() {
    // Through the API (a scenario's schema refuses them first): a limit of 0, a negative
    // damping, a heading that is not a number, and a kind with a heading in a 3-D team; a
    // damping of 0 is accepted.
    use swarm_rmp::{LookAheadRobot, RobotKind, Team, Unicycle};
    let set = |dim: usize, kind: RobotKind| Team::new(dim, 1).unwrap().set_kinds(vec![kind]).map_err(|e| e.to_string());
    let stalled = RobotKind::Unicycle(Unicycle { max_turn: 0.0, ..Default::default() });
    assert!(set(2, stalled).unwrap_err().contains("max_turn must be a finite number above 0, got 0"));
    let pushing = RobotKind::LookAhead(LookAheadRobot { axle_damping: -1.0, ..Default::default() });
    assert!(set(2, pushing).unwrap_err().contains("axle_damping must be a finite number at least 0, got -1"));
    let lost = RobotKind::Unicycle(Unicycle { heading: f64::NAN, ..Default::default() });
    assert!(set(2, lost).unwrap_err().contains("heading"));
    assert!(set(3, RobotKind::LookAhead(LookAheadRobot::default())).unwrap_err().contains("2-D team"));
    assert!(set(2, RobotKind::LookAhead(LookAheadRobot { turn_damping: 0.0, ..Default::default() })).is_ok());
}
