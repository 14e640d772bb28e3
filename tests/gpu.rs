//! The batched evaluator on the GPU against its CPU twins, stage by stage, and end to end
//! against the exact f64 reference. These tests need an adapter (CI installs lavapipe) and
//! fail, not skip, without one.

mod common;

use common::{random_team, Rng};
use nalgebra::DVector;
use swarm_rmp::batch::evaluate::evaluate_cpu;
use swarm_rmp::batch::reduce::reduce_cpu;
use swarm_rmp::batch::resolve::resolve_cpu;
use swarm_rmp::batch::{shader_source, BatchLayout, GpuBatch, PairLeaf, Params, UnaryLeaf, STAGES};
use swarm_rmp::gpu::Gpu;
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
            batch.run(&gpu, 0..1);
            let slots = evaluate_cpu(&layout, &params);
            let e = worst(&batch.read_slots(&gpu).unwrap(), &slots);
            assert!(e < 1e-5, "evaluate (d = {d}, {framework}): {e}");

            batch.write_slots(&gpu, &slots);
            batch.run(&gpu, 1..2);
            let rmps = reduce_cpu(&layout, &slots);
            let e = worst(&batch.read_rmps(&gpu).unwrap(), &rmps);
            assert!(e < 1e-5, "reduce (d = {d}, {framework}): {e}");

            batch.write_rmps(&gpu, &rmps);
            batch.run(&gpu, 2..3);
            let (a_cpu, flags_cpu) = resolve_cpu(&layout, &rmps);
            let (a_gpu, flags_gpu) = batch.read_accelerations(&gpu).unwrap();
            assert_eq!(flags_gpu, flags_cpu);
            let e = worst(&a_gpu, &a_cpu);
            assert!(e < 1e-3, "resolve (d = {d}, {framework}): {e}");
        }
    }
}

#[test]
fn the_forest_on_the_gpu_matches_the_f64_reference() {
    // SPEC/issue: worst per-robot |a_gpu − a_ref| / (1 + |a_ref|) at most 1e-3 on random valid
    // states (every pair beyond 1.25 d_S, speeds at most 1 m/s).
    let gpu = gpu();
    let mut rng = Rng::new(22);
    for d in [2, 3] {
        let (team, states) = batch_of(&mut rng, d, 50, 4);
        let layout = BatchLayout::new(&team, &states).unwrap();
        let batch = GpuBatch::new(&gpu, &layout).unwrap();
        let t = 0.9;
        batch.set_params(&gpu, &Params::new(&layout, Framework::Decentralized, t));
        batch.run(&gpu, 0..3);
        let (a, flags) = batch.read_accelerations(&gpu).unwrap();
        assert!(flags.iter().all(|&f| f == 0));
        for (b, (q, qd)) in states.iter().enumerate() {
            let reference = team.resolve(Framework::Decentralized, q, qd, t).unwrap();
            for r in 0..team.robots() {
                let a_ref = reference.rows(r * d, d);
                let a_gpu = DVector::from_fn(d, |k, _| a[(k * layout.batch + b) * layout.robots + r] as f64);
                let e = (&a_gpu - a_ref).norm() / (1.0 + a_ref.norm());
                assert!(e <= 1e-3, "d = {d}, copy {b}, robot {r}: {a_gpu} vs {a_ref} ({e})");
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
    batch.set_params(&gpu, &Params::new(&layout, Framework::Decentralized, 0.3));
    let mut results = Vec::new();
    for _ in 0..3 {
        batch.run(&gpu, 0..3);
        results.push(batch.read_accelerations(&gpu).unwrap().0.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    }
    assert!(results.windows(2).all(|w| w[0] == w[1]));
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
    batch.run(&gpu, 0..3);
    let (a, flags) = batch.read_accelerations(&gpu).unwrap();
    assert_eq!(flags, vec![0, 1, 0]);
    assert!(a.iter().all(|v| v.is_finite()));
}
