//! The sized built-ins (`circle-swap`, `random-goals`, `sphere-swap`, `crossing-flows`,
//! `facing-lines`, `mixed-densities`): the file `show` writes is the scenario `run` runs, their layouts keep
//! their promises, and a size for a fixed built-in is an error.

use swarm_rmp::batch::Precision;
use swarm_rmp::leaves::GoalA;
use swarm_rmp::scenario::{RunOptions, Size};
use swarm_rmp::sim::Backend;
use swarm_rmp::{Scenario, Subtask};

fn starts(s: &Scenario) -> Vec<[f64; 2]> {
    s.positions.as_slice().chunks_exact(2).map(|c| [c[0], c[1]]).collect()
}

fn goals(s: &Scenario) -> Vec<[f64; 2]> {
    s.goals().iter().map(|(_, g)| [g.position(0.0)[0], g.position(0.0)[1]]).collect()
}

fn closest(points: &[[f64; 2]]) -> f64 {
    let mut low = f64::INFINITY;
    for (k, p) in points.iter().enumerate() {
        for q in &points[k + 1..] {
            low = low.min((p[0] - q[0]).hypot(p[1] - q[1]));
        }
    }
    low
}

#[test]
fn the_written_file_is_the_generated_scenario() {
    for paper_leaves in [false, true] {
        for (name, seed) in [("circle-swap", None), ("random-goals", Some(7))] {
            let size = Size { robots: Some(60), seed, paper_leaves };
            let generated = Scenario::find_sized(name, &size).unwrap();
            let text = Scenario::builtin_text(name, &size).unwrap();
            let parsed = Scenario::parse(&text, "shown.toml", name).unwrap();
            assert_eq!(starts(&parsed), starts(&generated), "{name}: starts");
            assert_eq!(goals(&parsed), goals(&generated), "{name}: goals");
            assert_eq!(
                (parsed.duration, parsed.dt, parsed.framework),
                (generated.duration, generated.dt, generated.framework)
            );
            let (a, b) = (parsed.team().unwrap(), generated.team().unwrap());
            assert_eq!(a.neighbour_collision(), b.neighbour_collision(), "{name}: collision");
            assert_eq!(format!("{:?}", a.subtasks()), format!("{:?}", b.subtasks()), "{name}: leaves");
            assert_eq!(parsed.cutoff(), Some(if paper_leaves { 1.0 } else { 0.5 }));
            let damped = a.subtasks().iter().filter(|s| matches!(s, Subtask::Damper { .. })).count();
            assert_eq!(damped, 60);
        }
    }
}

#[test]
fn the_paper_leaves_are_the_goal_swap_experiments_and_the_crowd_leaves_differ_in_eight_numbers() {
    // The switch gives back the leaves every sized built-in had before the crowd leaves
    // (γ 1, no gyroscopic force, ε 1e-5, w_l 0.01, β = η = 1, a 1 m cutoff), and the crowd
    // leaves change only γ, κ and its anticipation (§3.2.4), ε and its frequency bound
    // (§3.2.5), w_l, the goal's gains β = η and the cutoff, and step at 0.005 s (Ω dt = 1).
    let goal = |s: &Scenario| {
        s.team().unwrap().subtasks().iter().find_map(|t| match t {
            Subtask::GoalA { leaf, .. } => Some(*leaf),
            _ => None,
        })
    };
    let paper = Scenario::find_sized("circle-swap", &Size { robots: Some(20), paper_leaves: true, ..Size::default() });
    let crowd = Scenario::find_sized("circle-swap", &Size::of(Some(20), None));
    let (paper, crowd) = (paper.unwrap(), crowd.unwrap());
    let (p, c) =
        (paper.team().unwrap().neighbour_collision().unwrap(), crowd.team().unwrap().neighbour_collision().unwrap());
    let numbers = |c: &swarm_rmp::leaves::Collision| (c.closing, c.gyroscopic, c.alpha, c.epsilon, c.eta);
    assert_eq!(numbers(&p.leaf), (1.0, 0.0, 1e-5, 1e-5, 0.2));
    assert_eq!(numbers(&c.leaf), (1e-3, 30.0, 1e-5, 1e-3, 0.2));
    assert_eq!(p.leaf.anticipation, None);
    assert_eq!((p.leaf.frequency_bound, c.leaf.frequency_bound), (None, Some(200.0)));
    assert_eq!((paper.dt, crowd.dt), (0.01, 0.005));
    assert_eq!(c.leaf.anticipation, Some(swarm_rmp::leaves::Anticipation { horizon: 2.0, reach: 1.5 }));
    assert_eq!((p.reach(), c.reach()), (1.0, 1.5), "the neighbour search looks as far as the anticipation");
    assert_eq!((paper.cutoff(), crowd.cutoff()), (Some(1.0), Some(0.5)));
    let (gp, gc) = (goal(&paper).unwrap(), goal(&crowd).unwrap());
    assert_eq!((gp.w_l, gc.w_l), (0.01, 10.0));
    assert_eq!((gp.beta, gp.eta, gc.beta, gc.eta), (1.0, 1.0, 4.0, 4.0));
    assert_eq!(GoalA { w_l: gp.w_l, beta: gp.beta, eta: gp.eta, ..gc }, gp);
    let e = Scenario::find_sized("two-teams", &Size { paper_leaves: true, ..Size::default() }).unwrap_err();
    assert!(e.to_string().contains("paper_leaves"), "{e}");
}

#[test]
fn circle_swap_puts_neighbours_0_3_m_apart_and_goals_at_the_antipodes() {
    for n in [10, 250, 1000] {
        let s = Scenario::find_sized("circle-swap", &Size::of(Some(n), None)).unwrap();
        let (p, g) = (starts(&s), goals(&s));
        assert_eq!(p.len(), n);
        let radius = (p[0][0].powi(2) + p[0][1].powi(2)).sqrt();
        let arc = radius * std::f64::consts::TAU / n as f64;
        assert!((arc - 0.3).abs() < 1e-12, "n {n}: arc {arc}");
        for (a, b) in p.iter().zip(&g) {
            assert!((a[0] + b[0]).abs() < 1e-9 && (a[1] + b[1]).abs() < 1e-9, "n {n}: {a:?} → {b:?}");
        }
        if n == 250 {
            assert!((radius - 11.94).abs() < 0.01, "RVO2's Circle has radius ~12 m at 250 robots, got {radius}");
        }
    }
}

#[test]
fn random_goals_keeps_its_density_and_spacing_and_follows_its_seed() {
    let n = 2000;
    let s = Scenario::find_sized("random-goals", &Size::of(Some(n), Some(3))).unwrap();
    let (p, g) = (starts(&s), goals(&s));
    let side = (0.25 * n as f64).sqrt();
    for points in [&p, &g] {
        assert_eq!(points.len(), n);
        assert!(points.iter().flatten().all(|&c| (0.0..=side).contains(&c)));
        assert!(closest(points) >= 0.36, "two points closer than 2 d_S: {}", closest(points));
    }
    assert_eq!(starts(&Scenario::find_sized("random-goals", &Size::of(Some(n), Some(3))).unwrap()), p);
    assert_ne!(starts(&Scenario::find_sized("random-goals", &Size::of(Some(n), Some(4))).unwrap()), p);
    // The default is 1000 robots, seed 1.
    assert_eq!(
        starts(&Scenario::builtin("random-goals").unwrap()),
        starts(&Scenario::find_sized("random-goals", &Size::of(None, Some(1))).unwrap())
    );
}

#[test]
fn a_size_or_seed_where_none_applies_is_an_error_naming_it() {
    // Named as parameters, which the command renders as flags (tests/cli.rs), Python as
    // keyword arguments.
    let e = Scenario::find_sized("two-teams", &Size::of(Some(10), None)).unwrap_err().to_string();
    assert!(e.contains("⟨robots⟩") && e.contains("two-teams") && e.contains("circle-swap"), "{e}");
    let e = Scenario::find_sized("circle-swap", &Size::of(None, Some(2))).unwrap_err().to_string();
    assert!(e.contains("⟨seed⟩") && e.contains("circle-swap"), "{e}");
    let e = Scenario::find_sized("random-goals", &Size::of(Some(1), None)).unwrap_err().to_string();
    assert!(e.contains("⟨robots⟩") && e.contains("at least 2"), "{e}");
    let e = Scenario::builtin_text("formation-rmpa", &Size::of(None, Some(1))).unwrap_err().to_string();
    assert!(e.contains("⟨seed⟩") && e.contains("formation-rmpa"), "{e}");
}

/// `swarm-rmp run NAME --robots N --duration T --backend BACKEND`, keeping the first and last
/// states only: its summary.
fn run_large(name: &str, robots: usize, duration: f64, backend: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let steps = (duration / 0.005).round().to_string();
    let (robots, duration) = (robots.to_string(), duration.to_string());
    let args = ["run", name, "--robots", &robots, "--duration", &duration, "--backend", backend];
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarm-rmp"))
        .args(args)
        .args(["--every", &steps, "--out", dir.path().to_str().unwrap()])
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(out.status.success(), "{name} on {backend}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap()
}

#[test]
fn large_swarms_run_on_the_gpu_as_on_the_cpu() {
    // The two runs on the software adapter. Float32 positions on the GPU against float64
    // on the CPU: the closest approach within 1e-3 m (circle-swap's robots sit 477 m out, where
    // float32's spacing is 3e-5 m while a step moves them about 1e-4 m, so each step's rounding
    // is a sizeable share of it, over 200 steps), the pairs within the cutoff per robot the same
    // at most and within 1e-4 relative on average (a pair at the cutoff to float32's rounding may
    // count on one backend only).
    // (200 and 10 steps of the crowd leaves' 0.005 s.)
    for (name, robots, duration) in [("circle-swap", 10_000, 1.0), ("random-goals", 100_000, 0.05)] {
        let (gpu, cpu) = (run_large(name, robots, duration, "gpu"), run_large(name, robots, duration, "cpu"));
        let number = |s: &serde_json::Value, key: &str| s[key].as_f64().unwrap_or_else(|| panic!("{name}: {key}"));
        assert_eq!(number(&gpu, "steps"), (duration / 0.005).round(), "{name}");
        assert_eq!(gpu["collisions"], 0, "{name}");
        assert_eq!(gpu["neighbours_max"], cpu["neighbours_max"], "{name}");
        let (mean, cpu_mean) = (number(&gpu, "neighbours_mean"), number(&cpu, "neighbours_mean"));
        assert!((mean - cpu_mean).abs() < 1e-4 * cpu_mean, "{name}: {mean} vs {cpu_mean} pairs per robot");
        let (low, cpu_low) = (number(&gpu, "min_pair_distance"), number(&cpu, "min_pair_distance"));
        assert!((low - cpu_low).abs() < 1e-3 && low > 0.18, "{name}: closest {low} vs {cpu_low}");
    }
}

#[test]
fn the_crowd_leaves_never_raise_v_on_the_crowd_built_ins_on_every_backend() {
    // docs/math.md §3.2.2–4: the crowd leaves are GDS leaves and a workless gyroscopic force,
    // so the forest's V (§5) does not increase in continuous time. Checked on each sized built-in at 60 robots, through its
    // crossing, on the CPU and the GPU in float64 (the reference is the CPU's oracle in
    // tests/batched.rs): the largest rise of V between steps is within float64 rounding of
    // the sum of V's ~10³ terms, 1e-12 of V's start (measured: 0 on the CPU at 60 to 1,000
    // robots, 4e-14 absolute on sphere-swap 500 whose V starts at 1.4e4).
    let crossings = [("crossing-flows", 20.0), ("facing-lines", 15.0), ("mixed-densities", 20.0)];
    for (name, duration) in
        [("circle-swap", 30.0), ("random-goals", 20.0), ("sphere-swap", 10.0)].into_iter().chain(crossings)
    {
        let s = Scenario::find_sized(name, &Size::of(Some(60), None)).unwrap();
        for (backend, precision) in [(Backend::Cpu, None), (Backend::Gpu, Some(Precision::F64))] {
            let options =
                RunOptions { duration: Some(duration), every: Some(1000), backend, precision, ..Default::default() };
            let run = s.run(&options, |_| ()).unwrap();
            let (start, rise) = (run.metrics.lyapunov_initial.unwrap(), run.metrics.lyapunov_max_increase.unwrap());
            assert!(rise <= 1e-12 * start, "{name} on {backend}: V rose by {rise} from {start}");
            assert_eq!(run.metrics.collisions, Some(0), "{name} on {backend}");
        }
    }
}

#[test]
fn sphere_swap_puts_robots_on_a_sphere_and_goals_at_the_antipodes_in_3d() {
    for n in [3, 100, 500] {
        let s = Scenario::find_sized("sphere-swap", &Size::of(Some(n), None)).unwrap();
        assert_eq!((s.dim, s.robots()), (3, n));
        let p: Vec<&[f64]> = s.positions.as_slice().chunks_exact(3).collect();
        let radius = |q: &[f64]| (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
        let r0 = radius(p[0]);
        // The lattice's area per robot is a hexagonal lattice's of 0.3 m: 4π r² = 0.0779 n.
        let expected = (n as f64 * 0.75f64.sqrt() * 0.09 / (4.0 * std::f64::consts::PI)).sqrt().max(0.3);
        assert!((r0 - expected).abs() < 1e-12, "n {n}: radius {r0}, expected {expected}");
        let mut closest = f64::INFINITY;
        for (k, a) in p.iter().enumerate() {
            assert!((radius(a) - r0).abs() < 1e-12, "n {n}: robot {k} is off the sphere");
            for b in &p[k + 1..] {
                closest = closest.min(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt());
            }
        }
        // Every pair starts well outside d_S = 0.18 (the lattice's closest pair is 0.24 m).
        assert!(closest > 0.24, "n {n}: closest start pair {closest}");
        for (k, (_, g)) in s.goals().iter().enumerate() {
            let g = g.position(0.0);
            assert!((0..3).all(|a| (g[a] + p[k][a]).abs() < 1e-12), "n {n}: robot {k}'s goal is not its antipode");
        }
        // The file `show` writes is this scenario.
        let text = Scenario::builtin_text("sphere-swap", &Size::of(Some(n), None)).unwrap();
        let parsed = Scenario::parse(&text, "shown.toml", "sphere-swap").unwrap();
        assert_eq!(parsed.positions, s.positions);
        assert_eq!(parsed.dim, 3);
        assert_eq!(parsed.team().unwrap().neighbour_collision(), s.team().unwrap().neighbour_collision());
    }
    let e = Scenario::find_sized("sphere-swap", &Size::of(None, Some(2))).unwrap_err().to_string();
    assert!(e.contains("⟨seed⟩") && e.contains("sphere-swap"), "{e}");
}

#[test]
fn the_crossing_blocks_keep_their_grid_their_places_and_meet_in_the_middle() {
    // crossing-flows: two blocks on a 0.5 m grid, one heading east and one north, every robot
    // going the same distance in its block's direction; facing-lines: two blocks facing each
    // other 2 m apart, going east and west. Odd counts give the first block the extra robot.
    for n in [9, 60, 250] {
        for name in ["crossing-flows", "facing-lines"] {
            let s = Scenario::find_sized(name, &Size::of(Some(n), None)).unwrap();
            let (x, g) = (starts(&s), goals(&s));
            assert_eq!(x.len(), n, "{name} {n}");
            let first = n - n / 2;
            let d: Vec<[f64; 2]> = x.iter().zip(&g).map(|(a, b)| [b[0] - a[0], b[1] - a[1]]).collect();
            let travel = d[0][0];
            assert!(travel > 2.0, "{name} {n}: travel {travel}");
            for (k, dk) in d.iter().enumerate() {
                let expected = match (name, k < first) {
                    (_, true) => [travel, 0.0],
                    ("crossing-flows", false) => [0.0, travel],
                    _ => [-travel, 0.0],
                };
                assert!(
                    (dk[0] - expected[0]).abs() < 1e-12 && (dk[1] - expected[1]).abs() < 1e-12,
                    "{name} {n}: robot {k} goes {dk:?}"
                );
            }
            // The grid: no two starts (or goals) closer than 0.5 m, and goals not on starts.
            assert!((closest(&x) - 0.5).abs() < 1e-12 && (closest(&g) - 0.5).abs() < 1e-12, "{name} {n}");
            // The blocks meet: the first block's front rank and the second's are as far from the
            // crossing point (the origin) at the start.
            let front = |r: std::ops::Range<usize>, axis: usize| {
                x[r].iter().map(|p| p[axis].abs()).fold(f64::INFINITY, f64::min)
            };
            let axis = if name == "crossing-flows" { 1 } else { 0 };
            assert!((front(0..first, 0) - front(first..n, axis)).abs() < 1e-12, "{name} {n}");
            // The file `show` writes is this scenario.
            let text = Scenario::builtin_text(name, &Size::of(Some(n), None)).unwrap();
            let parsed = Scenario::parse(&text, "shown.toml", name).unwrap();
            assert_eq!((parsed.positions.clone(), goals(&parsed)), (s.positions.clone(), g));
            assert_eq!(parsed.team().unwrap().neighbour_collision(), s.team().unwrap().neighbour_collision());
        }
    }
}

#[test]
fn facing_lines_jam_without_the_gyroscopic_force_and_get_through_with_it() {
    // docs/math.md §3.2.3: every robot of facing-lines meets the robots of the other block's
    // same file head-on, where the collision leaf acts along the line alone: without the
    // gyroscopic force the blocks stop face to face (0 of 40 home, measured); with the crowd
    // leaves' anticipating κ = 30 (§3.2.4) they pass, each to the side that widens its miss
    // (all 40 by 4.91 s of 32 on both, measured; 4.80 s with κ = 10; 8.33 s with κ = 10 and the
    // paper's goal gains β = η = 1 at dt 0.01, 16.9 s with §3.2.3's κ 1 as well), on the CPU and
    // the GPU, with no collision.
    let size = Size::of(Some(40), None);
    let text = Scenario::builtin_text("facing-lines", &size).unwrap();
    assert!(text.contains("\ngyroscopic = 30.0\nanticipation = 2.0\n"), "the crowd leaves' file names κ");
    let bare: Vec<&str> =
        text.lines().filter(|l| !l.starts_with("gyroscopic") && !l.starts_with("anticipation")).collect();
    let without = Scenario::parse(&bare.join("\n"), "k0.toml", "facing-lines").unwrap();
    let with = Scenario::find_sized("facing-lines", &size).unwrap();
    let run = |s: &Scenario, backend| {
        s.run(&RunOptions { every: Some(1000), backend, ..Default::default() }, |_| ()).unwrap()
    };
    let jam = run(&without, Backend::Cpu);
    assert_eq!(jam.metrics.goals_reached, Some(0.0));
    for backend in [Backend::Cpu, Backend::Gpu] {
        let through = run(&with, backend);
        assert_eq!(through.metrics.goals_reached, Some(1.0), "{backend}");
        assert_eq!(through.metrics.collisions, Some(0), "{backend}");
    }
}

#[test]
fn mixed_densities_trades_a_dense_block_for_a_sparse_field() {
    // The first N − N/2 robots start on a 0.4 m grid and go to a 1 m grid's even points; the
    // other N/2 start on its odd points and go to the first N/2 robots' starts.
    for n in [9, 60, 250] {
        let s = Scenario::find_sized("mixed-densities", &Size::of(Some(n), None)).unwrap();
        let (x, g) = (starts(&s), goals(&s));
        let spreading = n - n / 2;
        assert!((closest(&x[..spreading]) - 0.4).abs() < 1e-12, "n {n}: the block's spacing");
        assert!((closest(&g[..spreading]) - 2f64.sqrt()).abs() < 1e-12, "n {n}: the even points' spacing");
        assert!((closest(&x[spreading..]) - 2f64.sqrt()).abs() < 1e-9 || n / 2 < 3, "n {n}: the odd points' spacing");
        assert_eq!(&g[spreading..], &x[..n / 2], "n {n}: the packing robots go to the block's places");
        // The field's points are 1 m apart and none is a start of the block or a goal twice.
        assert!((closest(&[&g[..spreading], &x[spreading..]].concat()) - 1.0).abs() < 1e-12, "n {n}");
        assert!(x[..spreading].iter().all(|p| p[0] < 0.0) && g[..spreading].iter().all(|p| p[0] > 0.0), "n {n}");
        let text = Scenario::builtin_text("mixed-densities", &Size::of(Some(n), None)).unwrap();
        let parsed = Scenario::parse(&text, "shown.toml", "mixed-densities").unwrap();
        assert_eq!((parsed.positions.clone(), goals(&parsed)), (s.positions.clone(), g));
    }
}

#[test]
fn the_crowd_goal_is_critically_damped_and_the_papers_goal_overshoots() {
    // docs/math.md §3.2.2: near its goal a robot alone follows a = −αβ z − η ż (M = w I,
    // tanh(α|z|) ≈ α|z|), damping ratio η/(2√(αβ)): 1/2 with the paper's β = η = 1, 1 with
    // the crowd leaves' β = η = 4. A critically damped robot passes its goal only if it enters
    // the linear region faster than ω|z| (ω = √(αβ) = 2), and the tanh law's speed,
    // (β/η) tanh(α|z|) < α|z|, is slower: from rest 3 m away it never passes (measured: its
    // largest x − 3 is −2.8e-10, still approaching at 15 s; 1e-9 leaves room for rounding).
    // The paper's gains pass the goal by 0.234 m (measured), beyond GOAL_REACHED (0.05 m), so
    // the robot leaves home after first reaching it.
    let file = |gain: f64| {
        format!(
            "framework = \"decentralized\"\ndim = 2\ndt = 0.01\nduration = 15.0\nintegrator = \"rk4\"\n\n\
             [[robot]]\nposition = [0.0, 0.0]\n\n\
             [[goal]]\nkind = \"a\"\nrobot = 0\ntarget = [3.0, 0.0]\nw_u = 10.0\nw_l = 10.0\nsigma = 0.1\n\
             beta = {gain:?}\nalpha = 1.0\neta = {gain:?}\n"
        )
    };
    // The crowd built-ins' goal tables are these.
    let shown = Scenario::builtin_text("facing-lines", &Size::of(Some(4), None)).unwrap();
    assert!(shown.contains(&file(4.0)[file(4.0).find("w_u").unwrap()..]), "the crowd goal is β = η = 4");
    let overshoot = |gain: f64| {
        let s = Scenario::parse(&file(gain), "alone.toml", "alone").unwrap();
        let run = s.run(&RunOptions { every: Some(1), ..Default::default() }, |_| ()).unwrap();
        assert!(run.metrics.goals_reached == Some(1.0), "β = η = {gain}: home at the end");
        run.samples.iter().map(|k| k.q[0] - 3.0).fold(f64::NEG_INFINITY, f64::max)
    };
    let (crowd, paper) = (overshoot(4.0), overshoot(1.0));
    assert!(crowd < 1e-9, "the critically damped goal overshoots by {crowd} m");
    assert!(paper > 0.05, "the paper's gains overshoot by {paper} m");
}

#[test]
fn the_frequency_bound_resolves_circle_swaps_crush_where_the_bare_floor_does_not() {
    // docs/math.md §3.2.5: at 250 robots the crowd meets in the middle of the circle at about
    // 12 s, where its critically damped goals press pairs to ρ ≈ 0.2 m. There the bare floor's
    // barrier frequency, up to ω² = 72 (α/ε) z⁻⁶ with z = ρ/d_S − 1 ≈ 0.11, is about 640 rad/s,
    // past RK4's 2.83/dt at dt 0.01 (measured: V rose by 3.35 from 2.3e5, and Monte Carlo
    // rollouts diverged). A bound Ω with Ω dt = 1 keeps V from rising, with the same potential:
    // the crowd leaves' own (200 rad/s at their 0.005 s; measured: 4e-17) and 100 rad/s at
    // 0.01 s (measured: 3.5e-17).
    let s = Scenario::find_sized("circle-swap", &Size::of(Some(250), None)).unwrap();
    assert_eq!(s.dt, 0.005);
    let text = Scenario::builtin_text("circle-swap", &Size::of(Some(250), None)).unwrap();
    assert!(text.contains("\nfrequency_bound = 200.0\n"), "the crowd leaves' file names Ω");
    let with = |bound: Option<&str>| {
        let lines = text.lines().filter(|l| !l.starts_with("frequency_bound")).collect::<Vec<_>>().join("\n");
        let lines = match bound {
            Some(b) => lines.replace("\ncutoff = ", &format!("\nfrequency_bound = {b}\ncutoff = ")),
            None => lines,
        };
        Scenario::parse(&lines, "edited.toml", "circle-swap").unwrap()
    };
    let rise = |s: &Scenario, dt: f64| {
        let options = RunOptions { duration: Some(15.0), dt: Some(dt), every: Some(1000), ..Default::default() };
        let run = s.run(&options, |_| ()).unwrap();
        assert_eq!(run.metrics.collisions, Some(0), "dt {dt}");
        (run.metrics.lyapunov_max_increase.unwrap(), run.metrics.lyapunov_initial.unwrap())
    };
    let (own, start) = rise(&s, 0.005);
    assert!(own <= 1e-12 * start, "V rose by {own} from {start} under the crowd leaves' bound");
    let (coarse, _) = rise(&with(Some("100.0")), 0.01);
    assert!(coarse <= 1e-12 * start, "V rose by {coarse} from {start} under Ω 100 at dt 0.01");
    let (floor, _) = rise(&with(None), 0.01);
    assert!(floor > 1.0, "V rose by only {floor} without the bound at dt 0.01: its reason is gone");
}
