//! The batched pipeline on the GPU against its CPU twin (the CPU pipeline in f32), stage by
//! stage and pass for pass, and the GPU-only parts (shaders, plain-data layouts, conjugate
//! gradients' rounds, degenerate inputs). The comparisons with the f64 reference, written once
//! for every batched backend, are in `tests/batched.rs`. These tests need an adapter (CI
//! installs lavapipe) and fail, not skip, without one.

mod common;

use common::{random_team, Rng};
use nalgebra::DVector;
use swarm_rmp::batch::gpu::{
    Access, CgScalars, GpuBatch, GpuReal, Monitor, PairLeaf, Params, RunMetrics, UnaryEntry, UnaryParams,
    REFINEMENT_BYTES, STAGE_BINDINGS,
};
use swarm_rmp::batch::{
    self, shader_source, BatchBackend, BatchLayout, Clock, GoalPath, InspectableBackend, Pass, RunParams, StageBuffers,
    STAGES,
};
use swarm_rmp::gpu::Gpu;
use swarm_rmp::sim::{Integrator, Limits};
use swarm_rmp::{Framework, Team};

fn gpu() -> Gpu {
    Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"))
}

fn parse_in<T: GpuReal>(index: usize) -> naga::Module {
    naga::front::wgsl::parse_str(&shader_source::<T>(index)).unwrap_or_else(|e| {
        panic!("{} in {}: {}", STAGES[index].0, T::PRECISION, e.emit_to_string(&shader_source::<T>(index)))
    })
}

fn parse(index: usize) -> naga::Module {
    parse_in::<f32>(index)
}

fn validate<T: GpuReal>(float64: bool) {
    for (index, (name, _)) in STAGES.iter().enumerate() {
        let module = parse_in::<T>(index);
        let capabilities =
            if float64 { naga::valid::Capabilities::FLOAT64 } else { naga::valid::Capabilities::empty() };
        let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities);
        validator.validate(&module).unwrap_or_else(|e| panic!("{name} in {}: {e:?}", T::PRECISION));
    }
}

#[test]
fn every_shader_is_valid_wgsl_in_both_scalars() {
    // In f32 only the float64 refinement may use float64 (it is built only where the adapter
    // has it); the double-single one must not.
    for (index, (name, _)) in STAGES.iter().enumerate() {
        let module = parse(index);
        let capabilities =
            if *name == "cg_refine" { naga::valid::Capabilities::FLOAT64 } else { naga::valid::Capabilities::empty() };
        let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities);
        validator.validate(&module).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    }
    validate::<f64>(true);
}

#[test]
fn every_stage_binds_the_buffers_its_shader_declares() {
    // The host's table of bindings (names, order, access) against each shader's own
    // declarations, read by naga: a renamed, reordered or re-qualified binding fails here.
    use naga::{AddressSpace, StorageAccess};
    for (index, (name, _)) in STAGES.iter().enumerate() {
        let module = parse(index);
        let mut declared: Vec<(u32, String, Access)> = module
            .global_variables
            .iter()
            .filter_map(|(_, var)| {
                let binding = var.binding.as_ref()?;
                let access = match var.space {
                    AddressSpace::Uniform => Access::Uniform,
                    AddressSpace::Storage { access } if access.contains(StorageAccess::STORE) => Access::Write,
                    AddressSpace::Storage { .. } => Access::Read,
                    other => panic!("{name}: unexpected address space {other:?}"),
                };
                Some((binding.binding, var.name.clone().unwrap_or_default(), access))
            })
            .collect();
        declared.sort_by_key(|d| d.0);
        let expected: Vec<(u32, String, Access)> =
            STAGE_BINDINGS[index].iter().enumerate().map(|(k, (n, a))| (k as u32, n.name().to_string(), *a)).collect();
        assert_eq!(declared, expected, "{name}");
    }
}

fn sizes_match<T: GpuReal>() {
    let size_in = |module: &naga::Module, name: &str| {
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        let (handle, _) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL struct {name}"));
        layouter[handle].size as usize
    };
    let stage = |name: &str| STAGES.iter().position(|s| s.0 == name).unwrap_or_else(|| panic!("no stage {name}"));
    let (evaluate, metrics) = (parse_in::<T>(stage("evaluate")), parse_in::<T>(stage("metrics")));
    let t = T::PRECISION;
    assert_eq!(size_in(&evaluate, "PairLeaf"), std::mem::size_of::<PairLeaf<T>>(), "{t}");
    assert_eq!(size_in(&evaluate, "UnaryEntry"), std::mem::size_of::<UnaryEntry>(), "{t}");
    assert_eq!(size_in(&evaluate, "UnaryParams"), std::mem::size_of::<UnaryParams<T>>(), "{t}");
    assert_eq!(size_in(&evaluate, "Params"), std::mem::size_of::<Params<T>>(), "{t}");
    assert_eq!(size_in(&evaluate, "Clock"), std::mem::size_of::<Clock>(), "{t}");
    assert_eq!(size_in(&evaluate, "CgScalars"), std::mem::size_of::<CgScalars<T>>(), "{t}");
    assert_eq!(size_in(&metrics, "RunMetrics"), std::mem::size_of::<RunMetrics<T>>(), "{t}");
    assert_eq!(size_in(&metrics, "Monitor"), std::mem::size_of::<Monitor<T>>(), "{t}");
    for refine in [stage("cg_refine"), stage("cg_refine_ds")] {
        assert_eq!(size_in(&parse_in::<T>(refine), "Refinement"), REFINEMENT_BYTES, "{t}, {}", STAGES[refine].0);
    }
}

#[test]
fn plain_data_structs_match_their_wgsl_twins_in_size_in_both_scalars() {
    sizes_match::<f32>();
    sizes_match::<f64>();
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
fn worst(gpu: &[f64], cpu: &[f64]) -> f64 {
    assert_eq!(gpu.len(), cpu.len());
    gpu.iter().zip(cpu).map(|(g, c)| (g - c).abs() / (1.0 + c.abs())).fold(0.0, f64::max)
}

/// Flat robot RMPs with the entries outside `d` dimensions zeroed (the shader keeps 3-vectors
/// and a 3×3 block whatever `d`; the twin has only `d`).
fn in_dim(d: usize, mut rmps: Vec<f64>) -> Vec<f64> {
    const UPPER: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    for rmp in rmps.chunks_exact_mut(batch::ROBOT_RMP) {
        (d..3).for_each(|c| rmp[c] = 0.0);
        for (k, (i, j)) in UPPER.iter().enumerate() {
            if *i >= d || *j >= d {
                rmp[3 + k] = 0.0;
            }
        }
    }
    rmps
}

/// The GPU and its twin on the same layout.
fn pair(gpu: &Gpu, layout: &BatchLayout) -> (GpuBatch<f32>, Box<dyn InspectableBackend>) {
    (GpuBatch::new(gpu, layout.clone()).unwrap(), batch::cpu::open_inspectable::<f32>(layout.clone()).unwrap())
}

/// `run` as the device runs it: without float64 the centralized solve is not refined, so
/// the twin solves once too.
fn as_device(gpu: &Gpu, run: RunParams) -> RunParams {
    RunParams { refinements: if gpu.f64 { run.refinements } else { 1 }, ..run }
}

#[test]
fn every_stage_matches_its_cpu_twin_on_ragged_random_batches() {
    // Tolerances: f32 carries ~6e-8 relative; the shader's exp, tanh and sqrt may differ from
    // Rust's by a few ulp and the collision metric z⁻⁴ multiplies relative errors by 4, so a
    // stage's values agree to well under 1e-5 relative; the Cholesky solve of a metric with
    // condition number up to ~1e3 loses three more digits. Each stage runs on the twin's
    // output of the stage before, so a difference is caught where it arises.
    let gpu = gpu();
    let mut rng = Rng::new(21);
    for d in [2, 3] {
        // 37 robots and 3 copies: no count is a multiple of the workgroup size (64).
        let (team, states) = batch_of(&mut rng, d, 37, 3);
        let layout = BatchLayout::new(&team, &states).unwrap();
        let (mut device, mut twin) = pair(&gpu, &layout);
        for framework in [Framework::Centralized, Framework::Decentralized] {
            let run = as_device(&gpu, RunParams::at(&layout, framework, 1.7));
            device.configure(&run).unwrap();
            twin.configure(&run).unwrap();
            let stages = [Pass::Evaluate, Pass::Reduce, Pass::evaluation(framework)[2]];
            for stage in stages {
                device.run_passes(&[stage]).unwrap();
                twin.run_passes(&[stage]).unwrap();
                let e = match stage {
                    Pass::Evaluate => worst(&device.slots().unwrap(), &twin.slots().unwrap()),
                    Pass::Reduce => worst(&in_dim(d, device.rmps().unwrap()), &in_dim(d, twin.rmps().unwrap())),
                    _ => worst(&device.accelerations().unwrap(), &twin.accelerations().unwrap()),
                };
                let bound = if matches!(stage, Pass::Evaluate | Pass::Reduce) { 1e-5 } else { 1e-3 };
                assert!(e < bound, "{stage:?} (d = {d}, {framework}): {e}");
                device.set_slots(&twin.slots().unwrap()).unwrap();
                device.set_rmps(&twin.rmps().unwrap()).unwrap();
            }
            assert_eq!(device.singular().unwrap(), twin.singular().unwrap());
            if framework == Framework::Centralized {
                for (g, c) in device.cg().unwrap().iter().zip(twin.cg().unwrap()) {
                    assert!(g.converged && c.converged, "d = {d}: CG did not converge: {g:?} {c:?}");
                    // Rounding may move each correction's stopping round by one or two.
                    let slack = 2 + c.iterations / 10;
                    assert!(g.iterations.abs_diff(c.iterations) <= slack, "d = {d}: CG rounds {g:?} vs {c:?}");
                    // The condition estimates from the same rounds (in f32 on both, summed in
                    // different orders) agree to a few percent.
                    assert!((g.condition / c.condition - 1.0).abs() < 0.05, "d = {d}: κ̂ {g:?} vs {c:?}");
                }
            }
        }
    }
}

fn step_params(layout: &BatchLayout, integrator: Integrator, framework: Framework) -> RunParams {
    RunParams {
        integrator,
        dt: 0.01,
        // Limits low enough to clip some robots of the random batch.
        limits: Limits { max_speed: Some(0.6), max_accel: Some(3.0) },
        // The monitor's arithmetic, compared here too (the goals move, so V is only a sum).
        monitor: true,
        ..RunParams::at(layout, framework, 0.4)
    }
}

#[test]
fn stepping_matches_the_cpu_twin_pass_for_pass() {
    // Seven steps of f32 arithmetic on both sides; the states agree to 1e-4 relative, and the
    // discrete outcomes (limit flags, cycle points, clock, collisions) exactly.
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
            for u in &mut layout.unaries {
                if let GoalPath::Cycle { tolerance, .. } = &mut u.goal {
                    *tolerance = 100.0;
                }
            }
            let (mut device, mut twin) = pair(&gpu, &layout);
            let run = as_device(&gpu, step_params(&layout, integrator, framework));
            for backend in [&mut device as &mut dyn BatchBackend, twin.as_mut()] {
                backend.configure(&run).unwrap();
                backend.run_passes(&[Pass::Observe]).unwrap();
                backend.step(7).unwrap();
            }
            let ((x, v), (tx, tv)) = (device.states().unwrap(), twin.states().unwrap());
            let what = format!("d = {d}, {framework}, {integrator}");
            assert!(worst(&x, &tx) < 1e-4, "{what}: positions {}", worst(&x, &tx));
            assert!(worst(&v, &tv) < 1e-4, "{what}: velocities {}", worst(&v, &tv));
            assert_eq!(device.clock().unwrap(), twin.clock().unwrap(), "{what}");
            let reports = device.report().unwrap();
            assert!(reports.iter().any(|r| r.limited), "{what}: the limits should clip some robots");
            for (g, c) in reports.iter().zip(twin.report().unwrap()) {
                assert_eq!(g.limited, c.limited, "{what}");
                assert_eq!(g.cycles, c.cycles, "{what}");
                assert_eq!(g.advances, c.advances, "{what}");
                assert!(g.advances.iter().any(|&a| a > 0), "{what}: the cycles should advance");
                assert_eq!(g.collided, c.collided, "{what}");
                assert_eq!(g.observations, c.observations, "{what}");
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-4 * (1.0 + b.abs());
                let (gv, cv) = (g.lyapunov_initial.unwrap(), c.lyapunov_initial.unwrap());
                assert!((gv - cv).abs() <= 1e-4 * cv.abs(), "{what}: V {gv} vs {cv}");
                let (gm, cm) = (g.min_distance.unwrap(), c.min_distance.unwrap());
                assert!(
                    close(gm, cm) && close(g.edge_max, c.edge_max) && close(g.edge_sum, c.edge_sum),
                    "{what}: {g:?} vs {c:?}"
                );
                // The jerk differences accelerations of consecutive steps: f32 cancellation there
                // costs about three digits.
                assert!(
                    (g.jerk - c.jerk).abs() <= 1e-2 * (1.0 + c.jerk.abs()),
                    "{what}: jerk {} vs {}",
                    g.jerk,
                    c.jerk
                );
            }
        }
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
    let mut device = GpuBatch::<f32>::new(&gpu, layout.clone()).unwrap();
    let mut run = RunParams::at(&layout, Framework::Centralized, 0.0);
    device.configure(&run).unwrap();
    device.run_passes(&Pass::evaluation(Framework::Centralized)).unwrap();
    for s in device.cg().unwrap() {
        assert!(s.converged, "{s:?}");
        assert!(s.iterations > 1 && s.iterations as usize <= run.cg_max_rounds, "{s:?}");
        assert!(s.residual <= 1e-5, "{s:?}");
    }
    // One round and no further correction (corrections of one round each could still reach
    // the tolerance together).
    (run.cg_max_rounds, run.refinements) = (1, 1);
    device.configure(&run).unwrap();
    device.run_passes(&Pass::evaluation(Framework::Centralized)).unwrap();
    assert!(device.cg().unwrap().iter().all(|s| !s.converged && s.iterations == 1));
    let err = batch::check(&mut device, Framework::Centralized).unwrap_err().to_string();
    assert!(err.contains("stopped at relative residual") && err.contains("⟨backend=cpu⟩"), "{err}");
}

#[test]
fn coincident_robots_and_collided_pairs_stay_finite_on_the_gpu() {
    // The reference's documented rules (n = first axis for coincident robots, z floored at
    // 0.01 inside the safety distance) hold on the GPU too: never inf or NaN. The forest's
    // per-robot solves stay close to the reference; the centralized system here has metrics
    // from 1e-2 to 1e10 coupled along one axis (condition ~1e12), beyond what f32 conjugate
    // gradients can resolve, so only finiteness is asked of it.
    let s = swarm_rmp::Scenario::builtin("goal-swap-rmpa").unwrap();
    let team = s.team().unwrap();
    let mut q = s.positions.clone();
    (q[2], q[3]) = (q[0], q[1]); // robots 0 and 1 coincide
    q[4] = q[0] + 0.05; // robot 2 inside robot 0's safety distance
    q[5] = q[1];
    let qd = DVector::from_vec(vec![0.3, 0.0, -0.3, 0.0, 0.0, 0.1]);
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let mut device =
            GpuBatch::<f32>::new(&gpu(), BatchLayout::new(team, &[(q.clone(), qd.clone())]).unwrap()).unwrap();
        device.configure(&RunParams::at(device.layout(), framework, 0.0)).unwrap();
        device.run_passes(&Pass::evaluation(framework)).unwrap();
        let a = DVector::from_vec(device.accelerations().unwrap());
        assert!(a.iter().all(|v| v.is_finite()), "{framework}: {a}");
        if framework == Framework::Decentralized {
            let reference = team.resolve(framework, &q, &qd, 0.0).unwrap();
            assert!((&a - &reference).norm() <= 1e-3 * (1.0 + reference.norm()), "{framework}: {a} vs {reference}");
        }
    }
}

#[test]
fn a_pipeline_for_one_framework_and_integrator_leaves_the_rest_out_and_steps_the_same() {
    // The forest's RK4 pipeline has no centralized vectors (five f32 and two 8-byte wide
    // scalars per coordinate: 36 bytes) and refuses a centralized run; the forest's Euler
    // pipeline has no RK4 start and sums either (four f32 per coordinate: 16 bytes more) and
    // refuses an RK4 run. Each steps the runs it can bit for bit as the full pipeline does.
    let gpu = gpu();
    let (team, states) = batch_of(&mut Rng::new(25), 2, 29, 2);
    let layout = BatchLayout::new(&team, &states).unwrap();
    let only = |integrator| GpuBatch::<f32>::only(&gpu, layout.clone(), Framework::Decentralized, integrator).unwrap();
    let (mut full, mut forest, mut euler) =
        (GpuBatch::<f32>::new(&gpu, layout.clone()).unwrap(), only(Integrator::Rk4), only(Integrator::Euler));
    let coordinates = layout.batch * layout.robots * layout.dim;
    // (Less the one placeholder element each buffer keeps: wgpu binds no empty buffer.)
    let saved = full.memory_bytes() - forest.memory_bytes();
    assert!(saved + 12 >= 36 * coordinates, "{saved} bytes saved for {coordinates} coordinates");
    let saved = forest.memory_bytes() - euler.memory_bytes();
    assert!(saved + 8 >= 16 * coordinates, "Euler: {saved} bytes saved for {coordinates} coordinates");
    let centralized = step_params(&layout, Integrator::Rk4, Framework::Centralized);
    let refused = forest.configure(&as_device(&gpu, centralized)).unwrap_err().to_string();
    assert!(refused.contains("opened for the RMP-forest only"), "{refused}");
    for integrator in [Integrator::Rk4, Integrator::Euler] {
        let run = as_device(&gpu, step_params(&layout, integrator, Framework::Decentralized));
        let (mut full, mut lean) = (GpuBatch::<f32>::new(&gpu, layout.clone()).unwrap(), only(integrator));
        for backend in [&mut full as &mut dyn BatchBackend, &mut lean] {
            backend.configure(&run).unwrap();
            backend.step(5).unwrap();
        }
        assert!(
            full.states().unwrap() == lean.states().unwrap(),
            "{integrator:?}: the lean pipeline steps differently"
        );
    }
    let rk4 = step_params(&layout, Integrator::Rk4, Framework::Decentralized);
    let refused = euler.configure(&as_device(&gpu, rk4)).unwrap_err().to_string();
    assert!(refused.contains("opened for semi-implicit Euler only"), "{refused}");
    full.configure(&as_device(&gpu, rk4)).unwrap();
}
