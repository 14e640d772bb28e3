//! Collision avoidance on every pair within a cutoff (SPEC §3.2.1), found by a neighbour search,
//! against the same leaf listed on every pair: the exact reference, the CPU pipeline (whose
//! Verlet lists must give what a fresh search gives) and the GPU, in both frameworks; runs of
//! 500 steps; bit-identical repeats whatever the thread count.

mod common;

use common::{swarm_at_rest, swarm_team, Rng};
use nalgebra::DVector;
use swarm_rmp::batch::{self, BatchBackend, BatchLayout, Pass, RunParams};
use swarm_rmp::leaves::{Collision, GoalB, Taper};
use swarm_rmp::sim::Integrator;
use swarm_rmp::Framework;

/// Worst per-robot `|a − a_ref| / (1 + |a_ref|)`.
fn worst(a: &[f64], reference: &DVector<f64>, d: usize) -> f64 {
    (0..reference.len() / d)
        .map(|r| {
            let x = DVector::from_column_slice(&a[r * d..(r + 1) * d]);
            let y = reference.rows(r * d, d);
            (x - y).norm() / (1.0 + y.norm())
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_search_gives_the_all_pairs_policy_on_the_reference_and_the_cpu() {
    // The reference within 1e-12: the same leaves summed in another order (f64 rounding over
    // a dozen pairs is ~1e-15 relative, which the direct solves keep well under 1e-12).
    let mut rng = Rng::new(71);
    for d in [2, 3] {
        let density = if d == 2 { 4.0 } else { 6.0 };
        for framework in [Framework::Decentralized, Framework::Centralized] {
            let seed = (rng.uniform() * 1e9) as u64;
            let (searched, q, qd) = swarm_team(&mut Rng::new(seed), d, 150, density, false);
            let (listed, _, _) = swarm_team(&mut Rng::new(seed), d, 150, density, true);
            let exact = listed.resolve(framework, &q, &qd, 0.0).unwrap();
            let reference = searched.resolve(framework, &q, &qd, 0.0).unwrap();
            let e = worst(reference.as_slice(), &exact, d);
            assert!(e < 1e-12, "d {d} {framework}: reference with search off by {e}");
            let layout = BatchLayout::new(&searched, &[(q.clone(), qd.clone())]).unwrap();
            let mut cpu = batch::cpu::open::<f64>(layout).unwrap();
            // The forest's per-robot solves are direct: 1e-12. The centralized pipeline's
            // conjugate gradients stop at a relative residual of 1e-13, so its answer is good to
            // its own a-posteriori bound κ̂·max(|r|/|f|, ε√m) (SPEC §4.2), ~1e-10 here.
            let (a, quality) = batch::solve(cpu.as_mut(), framework, 0.0).unwrap();
            let e = worst(&a, &exact, d);
            let tolerance = 1e-12f64.max(quality.error_bound);
            assert!(e < tolerance, "d {d} {framework}: CPU pipeline off by {e} (bound {tolerance})");
            // And the Lyapunov function: the pairs' energies summed once each.
            let v_exact = listed.lyapunov(framework, &q, &qd, 0.0);
            let v = searched.lyapunov(framework, &q, &qd, 0.0);
            assert!((v - v_exact).abs() <= 1e-12 * v_exact.abs(), "d {d} {framework}: V {v} vs {v_exact}");
        }
    }
}

fn gpu() -> swarm_rmp::gpu::Gpu {
    swarm_rmp::gpu::Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"))
}

#[test]
fn the_gpu_search_gives_the_all_pairs_policy() {
    // The scalars' tolerances against the reference (tests/batched.rs): 1e-3 in float32, 1e-11
    // in float64, or the centralized solve's own error bound where larger (as on the CPU).
    let gpu = gpu();
    let mut rng = Rng::new(72);
    for d in [2, 3] {
        let density = if d == 2 { 4.0 } else { 6.0 };
        for framework in [Framework::Decentralized, Framework::Centralized] {
            let seed = (rng.uniform() * 1e9) as u64;
            let (searched, q, qd) = swarm_team(&mut Rng::new(seed), d, 60, density, false);
            let (listed, _, _) = swarm_team(&mut Rng::new(seed), d, 60, density, true);
            let exact = listed.resolve(framework, &q, &qd, 0.0).unwrap();
            for (precision, tolerance) in [(batch::Precision::F32, 1e-3), (batch::Precision::F64, 1e-11f64)] {
                let layout = BatchLayout::new(&searched, &[(q.clone(), qd.clone())]).unwrap();
                let mut backend = batch::gpu::open(&gpu, layout, precision).unwrap();
                let (a, quality) = batch::solve(backend.as_mut(), framework, 0.0).unwrap();
                let e = worst(&a, &exact, d);
                let tolerance = tolerance.max(quality.error_bound);
                assert!(e < tolerance, "d {d} {framework} {precision}: GPU off by {e} (bound {tolerance})");
            }
        }
    }
}

/// `layout` after `steps` RK4 steps on `backend`: the states and the metrics of each copy.
fn run_on(
    mut backend: Box<dyn batch::BatchBackend>,
    framework: Framework,
    steps: usize,
) -> (Vec<f64>, Vec<f64>, Vec<batch::CopyReport>) {
    let layout = backend.layout().clone();
    let config = common::rk4_config(layout.dim, steps, steps);
    backend.configure(&RunParams::for_run(&layout, framework, &config)).unwrap();
    backend.run_passes(&[Pass::Observe]).unwrap();
    backend.step(steps).unwrap();
    batch::check(backend.as_mut(), framework).unwrap();
    let (x, v) = backend.states().unwrap();
    (x, v, backend.report().unwrap())
}

#[test]
fn gpu_runs_with_the_search_agree_with_the_cpu_and_repeat_bit_for_bit() {
    // Float64 on the GPU against the CPU pipeline: 1e-9 m after 300 steps (the batched
    // equivalence tests' float64 tolerance), and the same pairs within the cutoff (the most per
    // robot exactly, the mean within 1e-12: a pair at the cutoff to the last bit could flip).
    let gpu = gpu();
    let mut rng = Rng::new(74);
    for framework in [Framework::Decentralized, Framework::Centralized] {
        let (searched, q) = swarm_at_rest(&mut rng, 2, 80, 3.0, false);
        let states = [(q.clone(), q.map(|_| 0.0)), (&q * 1.01, q.map(|_| 0.01))];
        let layout = BatchLayout::new(&searched, &states).unwrap();
        let steps = 300;
        let (x, v, cpu) = run_on(batch::cpu::open::<f64>(layout.clone()).unwrap(), framework, steps);
        let gpu64 = batch::gpu::open(&gpu, layout.clone(), batch::Precision::F64).unwrap();
        let (gx, gv, reports) = run_on(gpu64, framework, steps);
        let gap = x.iter().zip(&gx).chain(v.iter().zip(&gv)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-9, "{framework}: the GPU ends {gap} from the CPU");
        for (c, g) in cpu.iter().zip(&reports) {
            let ((most, mean), (g_most, g_mean)) = (c.neighbours.unwrap(), g.neighbours.unwrap());
            assert_eq!(most, g_most, "{framework}");
            assert!((mean - g_mean).abs() < 1e-12 * mean, "{framework}: {mean} vs {g_mean} pairs per robot");
            let (low, g_low) = (c.min_distance.unwrap(), g.min_distance.unwrap());
            assert!((low - g_low).abs() < 1e-9, "{framework}: closest {low} vs {g_low}");
            assert!(low > 0.18 && c.neighbour_collisions.is_empty() && g.neighbour_collisions.is_empty());
            let (l, g_l) = (c.lyapunov_max_increase, g.lyapunov_max_increase);
            assert_eq!(l.is_some(), g_l.is_some(), "{framework}: monitored on one backend only");
        }
        // Float32: repeated runs are bit-identical, and a copy alone runs as it does in the batch.
        let f32_run = |layout: &BatchLayout| {
            run_on(batch::gpu::open(&gpu, layout.clone(), batch::Precision::F32).unwrap(), framework, 100)
        };
        let (one, two) = (f32_run(&layout), f32_run(&layout));
        assert!(one.0 == two.0 && one.1 == two.1, "{framework}: repeated GPU runs differ");
        let alone = f32_run(&BatchLayout::new(&searched, &states[1..]).unwrap());
        let n2 = q.len();
        assert!(alone.0[..] == one.0[n2..] && alone.1[..] == one.1[n2..], "{framework}: GPU batch copies interfere");
    }
}

#[test]
fn the_gpu_records_the_pairs_that_collide_as_the_cpu_does() {
    // Two rows of robots 0.1 m apart, inside the safety distance of the one across their
    // column (the others are 0.45 m away or more), pulled apart by their goals: every such
    // pair collides at the start (and, pushed sideways, some neighbours in a row later).
    let (d, columns) = (2, 12);
    let n = 2 * columns;
    let mut q = DVector::zeros(d * n);
    let mut team = swarm_rmp::Team::new(d, n).unwrap();
    let weak = Collision { taper: Some(Taper::new(1.0, 0.25, 0.18)), ..Collision::new(1e-12, 1e-8, 0.0) };
    team.set_neighbour_collision(swarm_rmp::NeighbourCollision::new(0.18, weak).unwrap()).unwrap();
    for r in 0..n {
        let (column, row) = (r % columns, r / columns);
        let x = 0.5 * column as f64 + 0.05 * row as f64;
        let y = if row == 0 { -0.05 } else { 0.05 };
        (q[d * r], q[d * r + 1]) = (x, y);
        let goal = DVector::from_vec(vec![x, 20.0 * y]);
        let leaf = GoalB { dim: d, c: 1.0, alpha: 4.0, eta: 4.0 };
        team.push(swarm_rmp::Subtask::GoalB { robot: r, goal: swarm_rmp::Goal::Fixed(goal), leaf }).unwrap();
    }
    let layout = BatchLayout::new(&team, &[(q.clone(), q.map(|_| 0.0))]).unwrap();
    let framework = Framework::Decentralized;
    let (.., cpu) = run_on(batch::cpu::open::<f64>(layout.clone()).unwrap(), framework, 300);
    let (.., gpu) = run_on(batch::gpu::open(&gpu(), layout, batch::Precision::F64).unwrap(), framework, 300);
    let mut at_start = (0..columns as u32).map(|c| (c, c + columns as u32));
    assert!(at_start.all(|p| cpu[0].neighbour_collisions.contains(&p)), "{:?}", cpu[0].neighbour_collisions);
    assert_eq!(gpu[0].neighbour_collisions, cpu[0].neighbour_collisions);
}

/// 80 robots on a circle of radius 3 m (640 list entries at the start, so room for
/// 1.25 · 640 + 2 · 80 = 960) pulled into its centre by goals of stiffness `alpha` through a weak
/// collision leaf: crowded within the cutoff, they have up to 80 · 79 = 6,320.
fn crowding(alpha: f64) -> (swarm_rmp::Team, BatchLayout) {
    let (d, n) = (2, 80);
    let mut team = swarm_rmp::Team::new(d, n).unwrap();
    let weak = Collision { taper: Some(Taper::new(1.0, 0.25, 0.01)), ..Collision::new(1e-12, 1e-8, 0.0) };
    team.set_neighbour_collision(swarm_rmp::NeighbourCollision::new(0.01, weak).unwrap()).unwrap();
    let mut q = DVector::zeros(d * n);
    for r in 0..n {
        let angle = std::f64::consts::TAU * r as f64 / n as f64;
        (q[d * r], q[d * r + 1]) = (3.0 * angle.cos(), 3.0 * angle.sin());
        let leaf = GoalB { dim: d, c: 1.0, alpha, eta: 2.0 * alpha.sqrt() };
        team.push(swarm_rmp::Subtask::GoalB { robot: r, goal: swarm_rmp::Goal::Fixed(DVector::zeros(d)), leaf })
            .unwrap();
    }
    let layout = BatchLayout::new(&team, &[(q.clone(), q.map(|_| 0.0))]).unwrap();
    assert_eq!(layout.neighbours.as_ref().unwrap().lists(&q, d).indices.len(), 640);
    (team, layout)
}

#[test]
fn lists_beyond_the_gpu_room_are_an_error_naming_the_robot() {
    // A crowd too fast for the room to grow in time: critically damped goals of frequency 10
    // rad/s pull the circle from 3 m towards its centre within a few of the pipeline's checks
    // of the room (every 20 steps, 0.2 s), each of which can at most double it.
    let (_, layout) = crowding(100.0);
    let mut backend = batch::gpu::open(&gpu(), layout.clone(), batch::Precision::F32).unwrap();
    let config = common::rk4_config(2, 300, 300);
    backend.configure(&RunParams::for_run(&layout, Framework::Decentralized, &config)).unwrap();
    let message = backend.step(300).unwrap_err().to_string();
    // "... batch copy 0 ran out of room at robot R: the copy has P pairs ... room for M ...".
    let words: Vec<&str> = message.split_whitespace().collect();
    let at = words.iter().position(|&w| w == "robot").expect(&message);
    let robot: usize = words[at + 1].trim_end_matches(':').parse().unwrap();
    let pairs: usize = words[at + 5].parse().unwrap();
    let room = words.iter().position(|&w| w == "for").map(|i| words[i + 1].parse::<usize>().unwrap()).expect(&message);
    assert!(message.contains("batch copy 0 ran out of room") && robot < 80, "{message}");
    assert!(room >= 960 && (room + 1..=6320).contains(&pairs), "{message}");
}

#[test]
fn the_gpu_lists_room_grows_as_a_crowd_gathers() {
    // A slower crowd, read back every 10 steps as runs are (and its room checked every 20 by
    // the pipeline itself). The forest for 6 s: the room grows
    // from 960 entries to more than five times the start's 640 pairs, and some robot ends with
    // all 79 others as neighbours, as on the CPU. The centralized solve for 3 s (lavapipe runs its workgroup per
    // copy on one core): the room grows at least once. In both, at the end the GPU's
    // accelerations, read through the grown lists, are the reference's at the GPU's own state
    // within float32's 1e-3 (or the centralized solve's own error bound). The states themselves
    // part once the crowd packs (float32 and float64 runs of the CPU part as much: the packed
    // crowd is chaotic).
    let (team, layout) = crowding(0.5);
    for (framework, chunks) in [(Framework::Decentralized, 60), (Framework::Centralized, 30)] {
        let config = common::rk4_config(2, 10 * chunks, 10 * chunks);
        let run = RunParams::for_run(&layout, framework, &config);
        let mut most = Vec::new();
        for mut backend in [
            batch::cpu::open::<f64>(layout.clone()).unwrap(),
            batch::gpu::open(&gpu(), layout.clone(), batch::Precision::F32).unwrap(),
        ] {
            backend.configure(&run).unwrap();
            let before = backend.memory_bytes();
            for _ in 0..chunks {
                backend.step(10).unwrap();
                batch::check(backend.as_mut(), framework).unwrap();
            }
            let grown = backend.memory_bytes() - before;
            most.push(backend.report().unwrap().swap_remove(0).neighbours.unwrap().0);
            if backend.backend() == swarm_rmp::sim::Backend::Gpu {
                let least = if chunks == 60 { 4 * (5 * 640 - 960) } else { 1 };
                assert!(grown >= least, "{framework}: the GPU's lists grew by only {grown} bytes");
                let (x, v) = backend.states().unwrap();
                let t = 0.1 * chunks as f64;
                let (a, quality) = batch::solve(backend.as_mut(), framework, t).unwrap();
                let (q, qd) = (DVector::from_vec(x), DVector::from_vec(v));
                let exact = team.resolve(framework, &q, &qd, t).unwrap();
                let e = worst(&a, &exact, 2);
                assert!(e < 1e-3f64.max(quality.error_bound), "{framework}: GPU off by {e} at the crowded end");
            }
        }
        if framework == Framework::Decentralized {
            assert_eq!(most, [79, 79], "the crowd did not gather (CPU, GPU)");
        }
    }
}

/// Copy `b`'s state after `steps` RK4 steps of `dt` 0.01 on a CPU pipeline of `layout`.
fn run(layout: &BatchLayout, framework: Framework, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let mut cpu = batch::cpu::open::<f64>(layout.clone()).unwrap();
    let config = common::rk4_config(layout.dim, steps, steps);
    cpu.configure(&RunParams::for_run(layout, framework, &config)).unwrap();
    cpu.run_passes(&[Pass::Observe]).unwrap();
    cpu.step(steps).unwrap();
    cpu.states().unwrap()
}

#[test]
fn runs_of_500_steps_agree_with_all_pairs_and_repeat_bit_for_bit() {
    // The Verlet lists are rebuilt several times over 5 s; the states stay within
    // 1e-9 m of the all-pairs run (rounding of the sums' order, grown over 500 steps), as the
    // batched equivalence tests allow.
    let mut rng = Rng::new(73);
    for framework in [Framework::Decentralized, Framework::Centralized] {
        let (searched, q) = swarm_at_rest(&mut rng, 2, 80, 3.0, false);
        let states = [(q.clone(), q.map(|_| 0.0)), (&q * 1.01, q.map(|_| 0.01))];
        let layout = BatchLayout::new(&searched, &states).unwrap();
        let all = layout.clone().with_all_pairs();
        let (x, v) = run(&layout, framework, 500);
        let (x_all, v_all) = run(&all, framework, 500);
        let gap = x.iter().zip(&x_all).chain(v.iter().zip(&v_all)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-9, "{framework}: {gap}");
        let moved = x.iter().zip(&layout.positions).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(moved > 0.2, "{framework}: the swarm barely moved ({moved} m)");
        let on = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| run(&layout, framework, 200))
        };
        let one = on(1);
        assert!(one == on(3), "{framework}: the thread count changed the bits");
        // One copy alone is the same run as that copy in the batch.
        let single = BatchLayout::new(&searched, &states[1..]).unwrap();
        let alone = run(&single, framework, 200);
        let n2 = q.len();
        assert!(alone.0[..] == one.0[n2..] && alone.1[..] == one.1[n2..], "{framework}: batch copies interfere");
    }
}

#[test]
fn the_gpu_holds_at_most_256_bytes_per_robot_for_the_forest_and_1_kib_centralized_at_16_neighbours() {
    // The memory budgets, checked as a count of the pipelines' buffers (deterministic,
    // not a timing): random-goals at 10,000 robots packed closer (positions scaled by 0.845
    // about the origin, from about 11.4 to 16 pairs within the cutoff per robot), in float32,
    // 2-D: the forest's pipeline within 256 bytes per robot with either integrator (RK4 adds
    // 32), the centralized solve's (with its refinement, and RK4) within 1 KiB. Every buffer is
    // counted once.
    let robots = 10_000;
    // The paper's leaves: their 1 m cutoff is the budget's 16 neighbours.
    let size = swarm_rmp::scenario::Size { robots: Some(robots), seed: None, paper_leaves: true };
    let s = swarm_rmp::Scenario::find_sized("random-goals", &size).unwrap();
    let packed = &s.positions * 0.845;
    let layout = BatchLayout::new(s.team().unwrap(), &[(packed.clone(), s.velocities.clone())]).unwrap();
    let mean = layout.neighbours.as_ref().unwrap().lists(&packed, 2).indices.len() as f64 / robots as f64;
    assert!((15.5..16.5).contains(&mean), "{mean} pairs per robot");
    let pipelines = [
        (Framework::Decentralized, Integrator::Euler, 256.0),
        (Framework::Decentralized, Integrator::Rk4, 256.0),
        (Framework::Centralized, Integrator::Rk4, 1024.0),
    ];
    for (framework, integrator, budget) in pipelines {
        let pipeline = batch::gpu::GpuBatch::<f32>::only(&gpu(), layout.clone(), framework, integrator);
        let bytes = pipeline.unwrap().memory_bytes() as f64 / robots as f64;
        eprintln!("{framework}, {integrator:?}: {bytes} bytes per robot at {mean} pairs per robot");
        assert!(bytes <= budget, "{framework}, {integrator:?}: {bytes} bytes per robot at {mean} pairs per robot");
    }
}
