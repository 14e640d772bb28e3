//! The batched evaluator on the GPU against its CPU twins, stage by stage, and end to end
//! against the exact f64 reference. These tests need an adapter (CI installs lavapipe) and
//! fail, not skip, without one.

mod common;

use common::{random_team, Rng};
use nalgebra::DVector;
use swarm_rmp::batch::cg::cg_cpu;
use swarm_rmp::batch::evaluate::evaluate_cpu;
use swarm_rmp::batch::integrate::{step_cpu, TwinState};
use swarm_rmp::batch::reduce::reduce_cpu;
use swarm_rmp::batch::resolve::resolve_cpu;
use swarm_rmp::batch::{shader_source, BatchLayout, GpuBatch, PairLeaf, Params, Pass, UnaryLeaf, STAGES};
use swarm_rmp::gpu::Gpu;
use swarm_rmp::sim::Integrator;
use swarm_rmp::{Framework, Team};

fn gpu() -> Gpu {
    Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"))
}

fn parse(index: usize) -> naga::Module {
    naga::front::wgsl::parse_str(&shader_source(index))
        .unwrap_or_else(|e| panic!("{}: {}", STAGES[index].0, e.emit_to_string(&shader_source(index))))
}

#[test]
fn every_shader_is_valid_wgsl() {
    for (index, (name, _)) in STAGES.iter().enumerate() {
        let module = parse(index);
        let mut validator =
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty());
        validator.validate(&module).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    }
}

#[test]
fn plain_data_structs_match_their_wgsl_twins_in_size() {
    let module = parse(0);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let size = |name: &str| {
        let (handle, _) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL struct {name}"));
        layouter[handle].size as usize
    };
    assert_eq!(size("PairLeaf"), std::mem::size_of::<PairLeaf>());
    assert_eq!(size("UnaryLeaf"), std::mem::size_of::<UnaryLeaf>());
    assert_eq!(size("Params"), std::mem::size_of::<Params>());
    assert_eq!(size("Clock"), std::mem::size_of::<swarm_rmp::batch::Clock>());
    assert_eq!(size("CgScalars"), std::mem::size_of::<swarm_rmp::batch::CgScalars>());
    let metrics = parse(5);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(metrics.to_ctx()).unwrap();
    let (handle, _) = metrics.types.iter().find(|(_, t)| t.name.as_deref() == Some("RunMetrics")).unwrap();
    assert_eq!(layouter[handle].size as usize, std::mem::size_of::<swarm_rmp::batch::RunMetrics>());
}

/// `B` random states of a random team, robots apart (every pair beyond 1.25 d_S), speeds
/// at most 1 m/s.
type States = Vec<(DVector<f64>, DVector<f64>)>;

fn batch_of(rng: &mut Rng, d: usize, n: usize, copies: usize) -> (Team, States) {
    let (team, q, _) = random_team(rng, d, n, true);
    let states = (0..copies).map(|_| (&q + rng.vector(q.len(), -0.05, 0.05), rng.vector(q.len(), -0.5, 0.5))).collect();
    (team, states)
}

/// `max |gpu − cpu| / (1 + |cpu|)` over all values.
fn worst(gpu: &[f32], cpu: &[f32]) -> f32 {
    assert_eq!(gpu.len(), cpu.len());
    gpu.iter().zip(cpu).map(|(g, c)| (g - c).abs() / (1.0 + c.abs())).fold(0.0, f32::max)
}

#[test]
fn every_stage_matches_its_cpu_twin_on_ragged_random_batches() {
    // Tolerances: f32 carries ~6e-8 relative; the shader's exp, tanh and sqrt may differ from
    // Rust's by a few ulp and the collision metric z⁻⁴ multiplies relative errors by 4, so a
    // stage's values agree to well under 1e-5 relative; the Cholesky solve of a metric with
    // condition number up to ~1e3 loses three more digits.
    let gpu = gpu();
    let mut rng = Rng::new(21);
    for d in [2, 3] {
        // 37 robots and 3 copies: no count is a multiple of the workgroup size (64).
        let (team, states) = batch_of(&mut rng, d, 37, 3);
        let layout = BatchLayout::new(&team, &states).unwrap();
        let batch = GpuBatch::new(&gpu, &layout).unwrap();
        for framework in [Framework::Centralized, Framework::Decentralized] {
            let params = Params::new(&layout, framework, 1.7);
            batch.set_params(&gpu, &params);
            batch.run(&gpu, &[Pass::Evaluate]);
            let slots = evaluate_cpu(&layout, &params, &Default::default());
            let e = worst(&batch.read_slots(&gpu).unwrap(), &slots);
            assert!(e < 1e-5, "evaluate (d = {d}, {framework}): {e}");

            batch.write_slots(&gpu, &slots);
            batch.run(&gpu, &[Pass::Reduce]);
            let rmps = reduce_cpu(&layout, &slots);
            let e = worst(&batch.read_rmps(&gpu).unwrap(), &rmps);
            assert!(e < 1e-5, "reduce (d = {d}, {framework}): {e}");

            batch.write_rmps(&gpu, &rmps);
            let (a_cpu, flags_cpu) = match framework {
                Framework::Decentralized => {
                    batch.run(&gpu, &[Pass::Resolve]);
                    resolve_cpu(&layout, &rmps)
                }
                Framework::Centralized => {
                    // The CG passes after evaluate and reduce, on the twin's slots and RMPs.
                    batch.run(&gpu, &[Pass::CgSolve]);
                    let (x, scalars, flags) = cg_cpu(&layout, &slots, &rmps, &params);
                    for (g, c) in batch.read_cg(&gpu).unwrap().iter().zip(&scalars) {
                        assert!(g.converged == 1 && c.converged == 1, "d = {d}: CG did not converge: {g:?} {c:?}");
                        // Rounding may move the stopping round by one or two.
                        assert!(
                            g.iterations.abs_diff(c.iterations) <= 2,
                            "d = {d}: CG rounds {} on the GPU, {} in the twin",
                            g.iterations,
                            c.iterations
                        );
                    }
                    (x, flags)
                }
            };
            let (a_gpu, flags_gpu) = batch.read_accelerations(&gpu).unwrap();
            assert_eq!(flags_gpu, flags_cpu);
            let e = worst(&a_gpu, &a_cpu);
            assert!(e < 1e-3, "resolve (d = {d}, {framework}): {e}");
        }
    }
}

#[test]
fn both_frameworks_on_the_gpu_match_the_f64_reference() {
    // The bound: worst per-robot |a_gpu − a_ref| / (1 + |a_ref|) at most 1e-3 on
    // random valid states (every pair beyond 1.25 d_S, speeds at most 1 m/s).
    let gpu = gpu();
    let mut rng = Rng::new(22);
    for (d, framework) in [
        (2, Framework::Decentralized),
        (3, Framework::Decentralized),
        (2, Framework::Centralized),
        (3, Framework::Centralized),
    ] {
        let (team, states) = batch_of(&mut rng, d, 50, 4);
        let layout = BatchLayout::new(&team, &states).unwrap();
        let batch = GpuBatch::new(&gpu, &layout).unwrap();
        let t = 0.9;
        batch.set_params(&gpu, &Params::new(&layout, framework, t));
        batch.evaluate(&gpu);
        let (a, flags) = batch.read_accelerations(&gpu).unwrap();
        assert!(flags.iter().all(|&f| f == 0));
        for (b, (q, qd)) in states.iter().enumerate() {
            let reference = team.resolve(framework, q, qd, t).unwrap();
            for r in 0..team.robots() {
                let a_ref = reference.rows(r * d, d);
                let a_gpu = DVector::from_fn(d, |k, _| a[(k * layout.batch + b) * layout.robots + r] as f64);
                let e = (&a_gpu - a_ref).norm() / (1.0 + a_ref.norm());
                assert!(e <= 1e-3, "d = {d}, {framework}, copy {b}, robot {r}: {a_gpu} vs {a_ref} ({e})");
            }
        }
    }
}

#[test]
fn repeated_gpu_evaluations_are_bit_identical() {
    let gpu = gpu();
    let mut rng = Rng::new(23);
    let (team, states) = batch_of(&mut rng, 2, 41, 2);
    let layout = BatchLayout::new(&team, &states).unwrap();
    let batch = GpuBatch::new(&gpu, &layout).unwrap();
    for framework in [Framework::Decentralized, Framework::Centralized] {
        batch.set_params(&gpu, &Params::new(&layout, framework, 0.3));
        let mut results = Vec::new();
        for _ in 0..3 {
            batch.evaluate(&gpu);
            results.push(batch.read_accelerations(&gpu).unwrap().0.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        }
        assert!(results.windows(2).all(|w| w[0] == w[1]), "{framework}");
    }
}

#[test]
fn a_robot_without_metric_raises_its_flag() {
    let gpu = gpu();
    let mut team = Team::new(2, 3).unwrap();
    let damper = swarm_rmp::leaves::Damper { dim: 2, c: 1.0, eta: 1.0 };
    team.push(swarm_rmp::Subtask::Damper { robot: 0, leaf: damper }).unwrap();
    team.push(swarm_rmp::Subtask::Damper { robot: 2, leaf: damper }).unwrap();
    let q = DVector::from_vec(vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0]);
    let layout = BatchLayout::new(&team, &[(q.clone(), DVector::zeros(6))]).unwrap();
    let batch = GpuBatch::new(&gpu, &layout).unwrap();
    batch.set_params(&gpu, &Params::new(&layout, Framework::Decentralized, 0.0));
    batch.evaluate(&gpu);
    let (a, flags) = batch.read_accelerations(&gpu).unwrap();
    assert_eq!(flags, vec![0, 1, 0]);
    assert!(a.iter().all(|v| v.is_finite()));
}

fn step_params(layout: &BatchLayout, integrator: Integrator, framework: Framework) -> Params {
    Params {
        integrator: (integrator == Integrator::Rk4) as u32,
        dt: 0.01,
        // Limits low enough to clip some robots of the random batch.
        max_speed: 0.6,
        max_accel: 3.0,
        ..Params::new(layout, framework, 0.4)
    }
}

#[test]
fn stepping_matches_the_cpu_twin_pass_for_pass() {
    // Seven steps of f32 arithmetic on both sides; the states agree to 1e-4 relative, and the
    // discrete outcomes (limit flags, cycle points, clock) exactly.
    let gpu = gpu();
    let mut rng = Rng::new(24);
    for (d, framework) in [
        (2, Framework::Decentralized),
        (3, Framework::Decentralized),
        (2, Framework::Centralized),
        (3, Framework::Centralized),
    ] {
        for integrator in [Integrator::Euler, Integrator::Rk4] {
            let (team, states) = batch_of(&mut rng, d, 29, 2);
            let mut layout = BatchLayout::new(&team, &states).unwrap();
            // Wide tolerances make every cycling goal arrive, so the cycles advance each step.
            layout.unaries.iter_mut().for_each(|u| u.tolerance = 100.0);
            let batch = GpuBatch::new(&gpu, &layout).unwrap();
            let params = step_params(&layout, integrator, framework);
            batch.set_params(&gpu, &params);
            batch.step(&gpu, integrator, 7);
            let mut twin = TwinState::new(&layout);
            step_cpu(&mut layout, &params, &mut twin, &Pass::step(integrator, &batch.evaluation()), 7);
            let (x, v) = batch.read_states(&gpu).unwrap();
            let (limited, cycles, clock) = batch.read_run_state(&gpu).unwrap();
            let what = format!("d = {d}, {framework}, {integrator}");
            assert!(worst(&x, &layout.positions) < 1e-4, "{what}: positions {}", worst(&x, &layout.positions));
            assert!(worst(&v, &layout.velocities) < 1e-4, "{what}: velocities {}", worst(&v, &layout.velocities));
            assert_eq!(limited, twin.limited, "{what}");
            assert!(limited.contains(&1) && limited.contains(&0), "{what}: the limits should clip some robots only");
            assert_eq!(cycles, layout.cycle_current, "{what}");
            assert_eq!(clock, twin.clock, "{what}");
            // The metrics accumulated on the device, against the twin's.
            let (run, collided, jerk) = batch.read_metrics(&gpu).unwrap();
            assert_eq!(collided, twin.collided, "{what}");
            assert_eq!(batch.read_advances(&gpu).unwrap(), twin.advances, "{what}");
            assert!(twin.advances.iter().any(|&a| a > 0), "{what}: the cycles should advance");
            for (g, c) in run.iter().zip(&twin.run) {
                assert_eq!(g.observations, c.observations, "{what}");
                let close = |a: f32, b: f32| (a - b).abs() <= 1e-4 * (1.0 + b.abs());
                assert!(
                    close(g.min_distance, c.min_distance)
                        && close(g.edge_max, c.edge_max)
                        && close(g.edge_sum, c.edge_sum),
                    "{what}: {g:?} vs {c:?}"
                );
            }
            // The jerk differences accelerations of consecutive steps: f32 cancellation there
            // costs about three digits.
            assert!(worst(&jerk, &twin.jerk) < 1e-2, "{what}: jerk {}", worst(&jerk, &twin.jerk));
        }
    }
}

#[test]
fn a_run_split_into_chunks_equals_one_long_run() {
    let gpu = gpu();
    let mut rng = Rng::new(25);
    let (team, states) = batch_of(&mut rng, 2, 33, 2);
    let layout = BatchLayout::new(&team, &states).unwrap();
    let results: Vec<Vec<u32>> = [vec![60], vec![10, 20, 30]]
        .iter()
        .map(|chunks| {
            let batch = GpuBatch::new(&gpu, &layout).unwrap();
            batch.set_params(&gpu, &step_params(&layout, Integrator::Rk4, Framework::Decentralized));
            for &c in chunks {
                batch.step(&gpu, Integrator::Rk4, c);
                batch.evaluate(&gpu); // what a run does between chunks
            }
            batch.read_states(&gpu).unwrap().0.iter().map(|v| v.to_bits()).collect()
        })
        .collect();
    assert_eq!(results[0], results[1]);
}

#[test]
fn every_builtin_ends_within_a_millimetre_of_the_reference_after_500_steps() {
    // The end-to-end check: 500 steps on both backends, positions within 1e-3 m, each
    // built-in in its own framework.
    use swarm_rmp::scenario::{RunOptions, BUILTINS};
    use swarm_rmp::sim::Backend;
    // The potential-based baseline runs on the GPU as the RMPb team that reproduces it.
    for (name, _) in BUILTINS {
        let s = swarm_rmp::Scenario::builtin(name).unwrap();
        let options = RunOptions {
            framework: Some(Framework::Decentralized),
            duration: Some(500.0 * s.dt),
            every: Some(500),
            ..Default::default()
        };
        let cpu = s.run(&options, |_| {}).unwrap();
        let gpu = s.run(&RunOptions { backend: Backend::Gpu, ..options }, |_| {}).unwrap();
        let (a, b) = (&cpu.samples.last().unwrap().q, &gpu.samples.last().unwrap().q);
        let worst =
            (0..s.robots()).map(|r| (a.rows(r * s.dim, s.dim) - b.rows(r * s.dim, s.dim)).norm()).fold(0.0, f64::max);
        assert!(worst < 1e-3, "{name}: GPU ends {worst} m from the reference");
    }
}

#[test]
fn conjugate_gradients_report_their_rounds_and_whether_they_converged() {
    // A coupled team needs several rounds: with one round CG stops short and says so (the
    // host turns that into an error naming the residual); with the default rounds it converges.
    let gpu = gpu();
    let mut rng = Rng::new(26);
    let (team, states) = batch_of(&mut rng, 2, 20, 2);
    let layout = BatchLayout::new(&team, &states).unwrap();
    let batch = GpuBatch::new(&gpu, &layout).unwrap();
    let mut params = Params::new(&layout, Framework::Centralized, 0.0);
    batch.set_params(&gpu, &params);
    batch.evaluate(&gpu);
    for s in batch.read_cg(&gpu).unwrap() {
        assert_eq!(s.converged, 1, "{s:?}");
        assert!(s.iterations > 1 && s.iterations <= params.cg_max_rounds, "{s:?}");
        assert!(s.rr <= (1e-5f32).powi(2) * s.ff, "{s:?}");
    }
    params.cg_max_rounds = 1;
    batch.set_params(&gpu, &params);
    batch.evaluate(&gpu);
    assert!(batch.read_cg(&gpu).unwrap().iter().all(|s| s.converged == 0 && s.iterations == 1));
}

#[test]
fn coincident_robots_and_collided_pairs_stay_finite_on_the_gpu() {
    // The CPU path's documented rules (n = first axis for coincident robots, z floored at
    // 0.01 inside the safety distance) hold on the GPU too: never inf or NaN. The forest's
    // per-robot solves stay close to the reference; the centralized system here has metrics
    // from 1e-2 to 1e10 coupled along one axis (condition ~1e12), beyond what f32 conjugate
    // gradients can resolve, so only finiteness is asked of it.
    let gpu = gpu();
    let s = swarm_rmp::Scenario::builtin("goal-swap-rmpa").unwrap();
    let team = s.team().unwrap();
    let mut q = s.positions.clone();
    (q[2], q[3]) = (q[0], q[1]); // robots 0 and 1 coincide
    q[4] = q[0] + 0.05; // robot 2 inside robot 0's safety distance
    q[5] = q[1];
    let qd = DVector::from_vec(vec![0.3, 0.0, -0.3, 0.0, 0.0, 0.1]);
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let a = swarm_rmp::batch::accelerations_gpu(&gpu, team, framework, &q, &qd, 0.0).unwrap();
        assert!(a.iter().all(|v| v.is_finite()), "{framework}: {a}");
        if framework == Framework::Decentralized {
            let reference = team.resolve(framework, &q, &qd, 0.0).unwrap();
            assert!((&a - &reference).norm() <= 1e-3 * (1.0 + reference.norm()), "{framework}: {a} vs {reference}");
        }
    }
}
