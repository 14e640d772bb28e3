//! The batched backends against the exact reference, through the one interface they share:
//! each test body is written once and instantiated per backend (the fast CPU pipeline in f64,
//! the GPU in f32 and in f64), with the tolerance its scalar allows. The GPU instances need an adapter
//! (CI installs lavapipe) and fail, not skip, without one.

mod common;

use common::{random_team, Rng};
use nalgebra::DVector;
use swarm_rmp::batch::{self, BatchBackend, BatchLayout, Pass, Precision, RunParams};
use swarm_rmp::scenario::{RunOptions, BUILTINS, SIZED};
use swarm_rmp::sim::Backend;
use swarm_rmp::{Framework, Scenario, Team};

type Open = fn(BatchLayout) -> Box<dyn BatchBackend>;

fn open_cpu(layout: BatchLayout) -> Box<dyn BatchBackend> {
    batch::cpu::open::<f64>(layout).unwrap()
}

fn open_gpu(layout: BatchLayout) -> Box<dyn BatchBackend> {
    let gpu = swarm_rmp::gpu::Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"));
    Box::new(batch::gpu::GpuBatch::<f32>::new(&gpu, layout).unwrap())
}

/// The GPU in float64 (lavapipe has it; an adapter without it fails these tests).
fn open_gpu64(layout: BatchLayout) -> Box<dyn BatchBackend> {
    let gpu = swarm_rmp::gpu::Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"));
    Box::new(batch::gpu::GpuBatch::<f64>::new(&gpu, layout).unwrap())
}

type States = Vec<(DVector<f64>, DVector<f64>)>;

/// `B` random states of a random team (every leaf kind, moving goals), robots apart.
fn batch_of(rng: &mut Rng, d: usize, n: usize, copies: usize) -> (Team, States) {
    let (team, q, _) = random_team(rng, d, n, true);
    let states = (0..copies).map(|_| (&q + rng.vector(q.len(), -0.05, 0.05), rng.vector(q.len(), -0.5, 0.5))).collect();
    (team, states)
}

/// Worst per-robot `|a − a_ref| / (1 + |a_ref|)` over the copies of a batched result.
fn worst_per_robot(layout: &BatchLayout, got: &[f64], reference: &[DVector<f64>]) -> f64 {
    let d = layout.dim;
    let mut worst = 0.0f64;
    for (b, a_ref) in reference.iter().enumerate() {
        let a = layout.copy_of(got, b);
        for r in 0..layout.robots {
            let (x, y) = (a.rows(r * d, d), a_ref.rows(r * d, d));
            worst = worst.max((x - y).norm() / (1.0 + y.norm()));
        }
    }
    worst
}

fn accelerations_match_the_reference(open: Open, tolerance: f64) {
    let mut rng = Rng::new(31);
    for d in [2, 3] {
        for framework in [Framework::Decentralized, Framework::Centralized] {
            // 37 robots, 3 copies: ragged against every chunk and workgroup size.
            let (team, states) = batch_of(&mut rng, d, 37, 3);
            let mut backend = open(BatchLayout::new(&team, &states).unwrap());
            let a = batch::accelerations(backend.as_mut(), framework, 0.9).unwrap();
            let reference: Vec<_> = states.iter().map(|(q, qd)| team.resolve(framework, q, qd, 0.9).unwrap()).collect();
            let e = worst_per_robot(backend.layout(), &a, &reference);
            assert!(e <= tolerance, "d = {d}, {framework}: {e} > {tolerance}");
        }
    }
}

fn every_builtin_matches_the_reference_over_500_steps(
    (backend, precision): (Backend, Option<Precision>),
    tolerance: f64,
    monitor_tolerance: f64,
) {
    // Each built-in in both frameworks where it is well posed (cyclic-pursuit's centralized
    // root metric is numerically singular: it is a decentralized scenario).
    // The sized built-ins at 30 robots (their pairs within the cutoff found by each backend's
    // search), over 200 steps: a crowd jammed by its goals
    // is chaotic (the centralized CPU's rounding grows from 1e-15 to 1e-13 over 200 steps of
    // circle-swap, and to 5e-7 over 500), so longer runs would compare two butterflies.
    // sphere-swap's 30 robots start on a sphere of radius 0.43 m and pile up in its centre in
    // 3-D within a second, where f32 rounding grows to 0.5 m by step 200: it is compared over
    // its first 60 steps, before the pile-up. circle-swap's 30 robots, on a ring of radius
    // 1.43 m, press their ring neighbours into the barrier from about step 120 (closest 0.213 m
    // at step 140), where the crowd leaves' gyroscopic weight κ 30 amplifies f32 rounding about
    // twentyfold every 50 steps (the GPU in f32 against the reference: 1e-6 m at step 100,
    // 8e-5 at 150, 1.8e-3 at 200, measured): in f32 it is compared over its first 120 steps,
    // in f64 over 200 like the others.
    let in_f32 = precision == Some(Precision::F32);
    let steps_of = |name: &str| match name {
        "sphere-swap" => 60.0,
        "circle-swap" if in_f32 => 120.0,
        _ => 200.0,
    };
    let sized = SIZED.iter().map(|s| {
        (s.0, Scenario::find_sized(s.0, &swarm_rmp::scenario::Size::of(Some(30), None)).unwrap(), steps_of(s.0))
    });
    let paper = BUILTINS.iter().map(|b| (b.0, Scenario::builtin(b.0).unwrap(), 500.0));
    for (name, s, steps) in paper.chain(sized) {
        let name = &name;
        // The potential-based baseline has no framework to choose.
        let frameworks =
            if s.team().is_some() { vec![Framework::Decentralized, Framework::Centralized] } else { vec![s.framework] };
        for framework in frameworks {
            if *name == "cyclic-pursuit" && framework == Framework::Centralized {
                continue;
            }
            let options = RunOptions {
                framework: s.team().map(|_| framework),
                duration: Some(steps * s.dt),
                every: Some(steps as usize),
                ..Default::default()
            };
            let reference = s.run(&RunOptions { backend: Backend::Reference, ..options }, |_| {}).unwrap();
            let batched = s.run(&RunOptions { backend, precision, ..options }, |_| {}).unwrap();
            let (a, b) = (&reference.samples.last().unwrap().q, &batched.samples.last().unwrap().q);
            let worst = (0..s.robots())
                .map(|r| (a.rows(r * s.dim, s.dim) - b.rows(r * s.dim, s.dim)).norm())
                .fold(0.0, f64::max);
            assert!(worst <= tolerance, "{name} ({framework}): {backend} ends {worst} m from the reference");
            let (m, r) = (&batched.metrics, &reference.metrics);
            assert_eq!(m.collisions, r.collisions, "{name} ({framework})");
            assert_eq!(m.goal_advances, r.goal_advances, "{name} ({framework})");
            assert_eq!(m.limits_active, r.limits_active, "{name} ({framework})");
            // The Lyapunov monitor (static goals only): V at the start and its largest rise,
            // relative to V at the start.
            // (The potential-based baseline has none on the reference; the batched backends run
            // its exact RMPb team, which has one.)
            assert!(m.lyapunov_initial.is_some() || r.lyapunov_initial.is_none(), "{name} ({framework})");
            if let (Some(v), Some(v_ref)) = (m.lyapunov_initial, r.lyapunov_initial) {
                let rise = (m.lyapunov_max_increase.unwrap() - r.lyapunov_max_increase.unwrap()).abs();
                assert!((v - v_ref).abs() <= monitor_tolerance * v_ref, "{name} ({framework}): V {v} vs {v_ref}");
                assert!(rise <= monitor_tolerance * v_ref, "{name} ({framework}): rises differ by {rise}");
            }
        }
    }
}

fn repeated_runs_are_bit_identical(open: Open) {
    let mut rng = Rng::new(32);
    let (team, states) = batch_of(&mut rng, 2, 41, 2);
    let layout = BatchLayout::new(&team, &states).unwrap();
    for framework in [Framework::Decentralized, Framework::Centralized] {
        let runs: Vec<Vec<u64>> = (0..2)
            .map(|_| {
                let mut backend = open(layout.clone());
                let config = common::rk4_config(2, 20, 20);
                backend.configure(&RunParams::for_run(&layout, framework, &config)).unwrap();
                backend.step(20).unwrap();
                backend.states().unwrap().0.iter().map(|v| v.to_bits()).collect()
            })
            .collect();
        assert_eq!(runs[0], runs[1], "{framework}");
    }
}

fn a_run_in_chunks_equals_one_long_run(open: Open) {
    let mut rng = Rng::new(33);
    let (team, states) = batch_of(&mut rng, 2, 33, 2);
    let layout = BatchLayout::new(&team, &states).unwrap();
    let config = common::rk4_config(2, 60, 1);
    let run = RunParams::for_run(&layout, Framework::Decentralized, &config);
    let results: Vec<Vec<u64>> = [vec![60], vec![10, 20, 30]]
        .iter()
        .map(|chunks| {
            let mut backend = open(layout.clone());
            backend.configure(&run).unwrap();
            for &c in chunks {
                backend.step(c).unwrap();
                backend.run_passes(&Pass::evaluation(Framework::Decentralized)).unwrap();
                // as a run does
            }
            backend.states().unwrap().0.iter().map(|v| v.to_bits()).collect()
        })
        .collect();
    assert_eq!(results[0], results[1]);
}

fn a_copy_runs_the_same_alone_and_in_a_batch(open: Open) {
    // Copies never share a sum: copy 1 of a batch of three ends with the same bits as the same
    // state run alone, in both frameworks.
    let mut rng = Rng::new(36);
    let (team, states) = batch_of(&mut rng, 2, 23, 3);
    for framework in [Framework::Decentralized, Framework::Centralized] {
        let config = common::rk4_config(2, 15, 15);
        let run = |states: &[(DVector<f64>, DVector<f64>)], copy: usize| -> Vec<u64> {
            let layout = BatchLayout::new(&team, states).unwrap();
            let mut backend = open(layout.clone());
            backend.configure(&RunParams::for_run(&layout, framework, &config)).unwrap();
            backend.step(15).unwrap();
            let (x, v) = backend.states().unwrap();
            let (q, qd) = (layout.copy_of(&x, copy), layout.copy_of(&v, copy));
            q.iter().chain(qd.iter()).map(|c| c.to_bits()).collect()
        };
        assert_eq!(run(&states, 1), run(&states[1..2], 0), "{framework}");
    }
}

fn a_robot_without_metric_is_at_rest_and_a_singular_one_is_flagged(open: Open) {
    // Robot 1 has no leaf: the zero-metric rule gives a = 0, with no flag (SPEC §3.2.1).
    // Robot 2's only leaf is a distance leaf: a rank-one metric, singular and flagged.
    let mut team = Team::new(2, 4).unwrap();
    let damper = swarm_rmp::leaves::Damper { dim: 2, c: 1.0, eta: 1.0 };
    let leaf = swarm_rmp::leaves::DistanceA { c: 1.0, alpha: 1.0, eta: 1.0 };
    team.push(swarm_rmp::Subtask::Damper { robot: 0, leaf: damper }).unwrap();
    team.push(swarm_rmp::Subtask::Damper { robot: 3, leaf: damper }).unwrap();
    team.push(swarm_rmp::Subtask::DistanceA { pair: [3, 2], length: 0.5, leaf }).unwrap();
    let q = DVector::from_vec(vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 3.0, 0.2]);
    let qd = DVector::from_vec(vec![0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    for framework in [Framework::Decentralized, Framework::Centralized] {
        let mut backend = open(BatchLayout::new(&team, &[(q.clone(), qd.clone())]).unwrap());
        let err = batch::accelerations(backend.as_mut(), framework, 0.0).unwrap_err().to_string();
        // The centralized solve cannot converge on a singular system and says so first.
        let named = err.contains("singular metric at robot 2")
            || (framework == Framework::Centralized && err.contains("ill-conditioned"));
        assert!(named, "{framework}: {err}");
        assert_eq!(backend.singular().unwrap(), vec![false, false, true, false], "{framework}");
        let a = backend.accelerations().unwrap();
        assert!(a.iter().all(|v| v.is_finite()), "{framework}");
        assert_eq!(&a[2..4], &[0.0, 0.0], "{framework}: robot 1 has no metric");
    }
    let mut at_rest = Team::new(2, 2).unwrap();
    at_rest.push(swarm_rmp::Subtask::Damper { robot: 0, leaf: damper }).unwrap();
    for framework in [Framework::Decentralized, Framework::Centralized] {
        let reference = at_rest.resolve(framework, &q.rows(0, 4).into_owned(), &qd.rows(0, 4).into_owned(), 0.0);
        let mut backend =
            open(BatchLayout::new(&at_rest, &[(q.rows(0, 4).into_owned(), qd.rows(0, 4).into_owned())]).unwrap());
        let a = batch::accelerations(backend.as_mut(), framework, 0.0).unwrap();
        let expected = reference.unwrap();
        for (k, (x, y)) in a.iter().zip(expected.iter()).enumerate() {
            assert!((x - y).abs() <= 1e-6 * (1.0 + y.abs()), "{framework}: component {k}: {x} vs {y}");
        }
        assert_eq!(&a[2..4], &[0.0, 0.0], "{framework}");
    }
}

macro_rules! backend_tests {
    ($name:ident, $open:expr, $backend:expr, $accel_tolerance:expr, $run_tolerance:expr, $monitor_tolerance:expr) => {
        mod $name {
            use super::*;

            #[test]
            fn accelerations_match_the_reference_on_random_teams() {
                super::accelerations_match_the_reference($open, $accel_tolerance);
            }

            #[test]
            fn every_builtin_matches_the_reference_over_500_steps() {
                super::every_builtin_matches_the_reference_over_500_steps($backend, $run_tolerance, $monitor_tolerance);
            }

            #[test]
            fn repeated_runs_are_bit_identical() {
                super::repeated_runs_are_bit_identical($open);
            }

            #[test]
            fn a_run_in_chunks_equals_one_long_run() {
                super::a_run_in_chunks_equals_one_long_run($open);
            }

            #[test]
            fn a_copy_runs_the_same_alone_and_in_a_batch() {
                super::a_copy_runs_the_same_alone_and_in_a_batch($open);
            }

            #[test]
            fn a_robot_without_metric_is_at_rest_and_a_singular_one_is_flagged() {
                super::a_robot_without_metric_is_at_rest_and_a_singular_one_is_flagged($open);
            }
        }
    };
}

// The fast CPU backend computes the reference's formulas in f64: per-robot accelerations agree
// to rounding (1e-12 relative; the centralized conjugate gradients stop at a relative residual
// of 1e-13 on these well-conditioned teams), 500-step runs to 1e-9 m, the Lyapunov monitor to
// 1e-6 of V (the bound; the same formulas, so in fact to rounding).
backend_tests!(cpu, open_cpu, (Backend::Cpu, None), 1e-12, 1e-9, 1e-6);

// The GPU in f32 (7 digits): per-robot accelerations within 1e-3 relative (a Cholesky or CG
// solve of a metric with condition up to ~1e3 loses three digits), runs within 1 mm, the
// monitor within 1e-3 of V (f32 sums of a few thousand terms, differences of V's).
backend_tests!(gpu, open_gpu, (Backend::Gpu, Some(Precision::F32)), 1e-3, 1e-3, 1e-3);

// The GPU in f64: the CPU backend's classes, but 1e-11 on accelerations, ten times the CPU's:
// its own exp/tanh/sin/cos (a few ulp, tests/gpu_f64.rs) and sums the driver may contract
// into fused multiply-adds differ from the CPU's by rounding, which a CG stopping at 1e-13
// on metrics of condition up to ~1e3 amplifies.
backend_tests!(gpu64, open_gpu64, (Backend::Gpu, Some(Precision::F64)), 1e-11, 1e-9, 1e-6);

/// The team without its cycling goals, so that every goal is static and the monitor applies.
fn static_goals((team, q, qd): (Team, DVector<f64>, DVector<f64>)) -> (Team, DVector<f64>, DVector<f64>) {
    let mut fixed = Team::new(team.dim(), team.robots()).unwrap();
    for s in team.subtasks().iter().filter(|s| s.goal().is_none_or(|g| g.is_static())) {
        fixed.push(s.clone()).unwrap();
    }
    (fixed, q, qd)
}

/// A random team's run on the fast CPU backend, from a state with static goals.
fn cpu_run(
    team: &Team,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    framework: Framework,
    steps: usize,
) -> (Vec<u64>, Option<f64>, Option<f64>) {
    let mut backend = open_cpu(BatchLayout::new(team, &[(q.clone(), qd.clone())]).unwrap());
    let config = common::rk4_config(team.dim(), steps, steps);
    let spec = swarm_rmp::sim::MetricSpec { dim: team.dim(), robots: team.robots(), ..Default::default() };
    let run = batch::simulate(backend.as_mut(), team, framework, &config, &spec, |_| {}).unwrap();
    let last = run.samples.last().unwrap();
    let bits = last.q.iter().chain(last.qd.iter()).map(|v| v.to_bits()).collect();
    (bits, run.metrics.lyapunov_initial, run.metrics.lyapunov_max_increase)
}

#[test]
fn cpu_runs_are_bit_identical_whatever_the_thread_count() {
    // Every sum of the CPU pipeline has a fixed order (per-robot CSR ranges, fixed chunks of
    // the dot products and energies), so 1, 2 and 3 threads give the same bits.
    let mut rng = Rng::new(34);
    for (d, framework) in [(2, Framework::Decentralized), (3, Framework::Centralized)] {
        let (team, q, qd) = random_team(&mut rng, d, 700, false);
        let runs: Vec<_> = [1, 2, 3]
            .iter()
            .map(|&threads| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                pool.install(|| cpu_run(&team, &q, &qd, framework, 30))
            })
            .collect();
        assert!(runs.windows(2).all(|w| w[0] == w[1]), "d = {d}, {framework}");
    }
}

#[test]
fn cpu_runs_of_random_teams_match_the_reference_over_500_steps() {
    // Random 2-D and 3-D teams with every leaf kind (static goals), both frameworks: the fast
    // backend's 500 RK4 steps end within 1e-9 m of the reference's, and its Lyapunov monitor
    // (V at the start and its largest rise) agrees with the reference's to 1e-6 relative.
    let mut rng = Rng::new(35);
    for d in [2, 3] {
        for framework in [Framework::Decentralized, Framework::Centralized] {
            let (team, q, qd) = static_goals(random_team(&mut rng, d, 12, false));
            let qd = qd * 0.3;
            let mut backend = open_cpu(BatchLayout::new(&team, &[(q.clone(), qd.clone())]).unwrap());
            let config = common::rk4_config(d, 500, 500);
            let spec = swarm_rmp::sim::MetricSpec { dim: d, robots: team.robots(), ..Default::default() };
            let fast = batch::simulate(backend.as_mut(), &team, framework, &config, &spec, |_| {}).unwrap();
            let mut policy = swarm_rmp::sim::TeamPolicy { team: team.clone(), framework };
            let reference =
                swarm_rmp::sim::simulate(&mut policy, &config, &spec, q.clone(), qd.clone(), |_| {}).unwrap();
            let (a, b) = (&fast.samples.last().unwrap().q, &reference.samples.last().unwrap().q);
            let worst = (0..team.robots()).map(|r| (a.rows(r * d, d) - b.rows(r * d, d)).norm()).fold(0.0, f64::max);
            assert!(worst <= 1e-9, "d = {d}, {framework}: {worst} m");
            let (fm, rm) = (&fast.metrics, &reference.metrics);
            let v0 = rm.lyapunov_initial.unwrap();
            assert!(
                (fm.lyapunov_initial.unwrap() - v0).abs() <= 1e-6 * v0.abs(),
                "d = {d}, {framework}: {fm:?} vs {rm:?}"
            );
            let (rise, rise_ref) = (fm.lyapunov_max_increase.unwrap(), rm.lyapunov_max_increase.unwrap());
            assert!((rise - rise_ref).abs() <= 1e-6 * v0.abs(), "d = {d}, {framework}: rises {rise} vs {rise_ref}");
        }
    }
}

/// The CPU backend's condition estimate (SPEC §4.2) against an independent computation: the
/// dense root metric `M = Σ Jᵀ M_leaf J` assembled from the reference's task points and
/// leaves, and the exact eigenvalues of the block-Jacobi-preconditioned `L⁻¹ M L⁻ᵀ` (`L Lᵀ`
/// the Cholesky factors of `M`'s diagonal blocks over the preconditioner's groups: a
/// formation's consecutive robots, or one robot). Lanczos approaches the extremes from
/// inside, so `κ̂ ≤ κ` (up to rounding, 1e-9); on these small teams (at most 24 unknowns,
/// CG run to 1e-13) the extremes have converged, so `κ̂` is within 1% of `κ`.
#[test]
fn the_condition_estimate_matches_the_preconditioned_root_metric() {
    use nalgebra::{DMatrix, SymmetricEigen};
    let mut rng = Rng::new(41);
    for d in [2, 3] {
        for _ in 0..3 {
            let (team, states) = batch_of(&mut rng, d, 8, 1);
            let (q, qd) = &states[0];
            let n = team.robots();
            let mut m = DMatrix::zeros(d * n, d * n);
            for s in team.subtasks() {
                let p = team.task_point(s, q, qd, 0.9);
                let rmp = s.leaf().rmp(&p.z, &p.zd);
                let pulled = p.jacobian.transpose() * &rmp.m * &p.jacobian;
                for (a, &ra) in s.robots().iter().enumerate() {
                    for (b, &rb) in s.robots().iter().enumerate() {
                        let mut block = m.view_mut((ra * d, rb * d), (d, d));
                        block += pulled.view((a * d, b * d), (d, d));
                    }
                }
            }
            // The preconditioner's blocks: M's diagonal blocks over the layout's groups (a
            // formation's consecutive robots; one robot where it is in none).
            let layout = BatchLayout::new(&team, &states).unwrap();
            assert!(layout.groups.len() - 1 < n, "the random team has formations");
            let mut scale = DMatrix::zeros(d * n, d * n);
            for w in layout.groups.windows(2) {
                let (start, size) = (w[0] as usize * d, (w[1] - w[0]) as usize * d);
                let l = m.view((start, start), (size, size)).into_owned().cholesky().unwrap().l();
                scale.view_mut((start, start), (size, size)).copy_from(&l.try_inverse().unwrap());
            }
            let eigenvalues = SymmetricEigen::new(&scale * &m * scale.transpose()).eigenvalues;
            let kappa = eigenvalues.max() / eigenvalues.min();

            let mut backend = open_cpu(layout);
            batch::accelerations(backend.as_mut(), Framework::Centralized, 0.9).unwrap();
            let estimate = backend.cg().unwrap()[0].condition;
            assert!(
                estimate <= kappa * (1.0 + 1e-9) && estimate >= 0.99 * kappa,
                "d = {d}: κ̂ = {estimate:e}, κ = {kappa:e}"
            );
        }
    }
}

/// A block per formation (SPEC §4.1): two-teams' robots are coupled mostly inside their two
/// formations, so preconditioned by its formations' blocks the root metric is almost the
/// identity — two rounds of conjugate gradients, against 24 with a block per robot — on the
/// CPU and on the GPU in both scalars, with the answer unchanged (within each scalar's
/// tolerance of the reference: 1e-10 in f64, the f32 refinement's 1e-4).
#[test]
fn formation_blocks_solve_two_teams_in_a_few_rounds_on_every_backend() {
    let s = Scenario::builtin("two-teams").unwrap();
    let reference = s.initial_acceleration(Framework::Centralized).unwrap();
    for (backend, precision, rounds, tolerance) in [
        (Backend::Cpu, None, 3, 1e-10),
        (Backend::Gpu, Some(Precision::F64), 3, 1e-10),
        (Backend::Gpu, Some(Precision::F32), 12, 1e-4),
    ] {
        let (a, quality) = s.initial_solve_on(Framework::Centralized, backend, precision).unwrap();
        let quality = quality.unwrap();
        let error = (&a - &reference).norm() / reference.norm();
        assert!(quality.rounds <= rounds, "{backend} {precision:?}: {quality:?}");
        assert!(error <= tolerance, "{backend} {precision:?}: error {error:e}");
    }
}

/// The error bound is checked for every solve of a run, not only the last before states
/// come back: a run read back once, at its end, still fails in the step range where the
/// solve could not be trusted, on both batched backends (from step 1,541 of cyclic pursuit
/// run centralized).
#[test]
fn an_untrusted_solve_inside_a_chunk_stops_the_run() {
    let scenario = Scenario::builtin("cyclic-pursuit").unwrap();
    for backend in [Backend::Cpu, Backend::Gpu] {
        let options = RunOptions {
            framework: Some(Framework::Centralized),
            duration: Some(20.0),
            every: Some(2000),
            plot_every: Some(2000),
            backend,
            ..Default::default()
        };
        let err = scenario.run(&options, |_| {}).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, swarm_rmp::Error::IllConditioned { .. }), "{backend:?}: {text}");
        assert!(text.contains("in steps 1\u{2013}2000") && text.contains("robot "), "{backend:?}: {text}");
    }
}

/// The CPU pipeline's error bound (SPEC §4.2) holds on realistic crowded teams (issue 8's
/// draw: formations of five, collision avoidance between all pairs, speeds up to 0.6 m/s) of
/// 10 to 150 robots: its answer is within the bound of the reference's direct solve
/// (`|a − a_ref| / |a_ref|`), and within 1e-6 per robot — the class the reference holds.
#[test]
fn the_cpu_error_bound_holds_on_crowded_random_teams() {
    let mut rng = Rng::new(8);
    for n in [10, 20, 40, 80, 150] {
        let (team, q, qd) = common::realistic_team(&mut rng, n);
        let reference = team.resolve(Framework::Centralized, &q, &qd, 0.0).unwrap();
        let (a, quality) = batch::solve_on(Backend::Cpu, None, &team, Framework::Centralized, &q, &qd, 0.0).unwrap();
        let error = (&a - &reference).norm() / reference.norm();
        assert!(error <= quality.error_bound, "{n} robots: error {error:e} above the bound {quality:?}");
        let layout = BatchLayout::new(&team, &[(q.clone(), qd.clone())]).unwrap();
        let per_robot = worst_per_robot(&layout, a.as_slice(), &[reference]);
        assert!(per_robot <= 1e-6, "{n} robots: {per_robot:e}");
    }
}

/// The GPU's centralized answer in its default precision is as accurate as the reference
/// (issue 8): on crowded random teams of 10 to 150 robots, within 1e-6 per robot
/// (`|a − a_ref| / (1 + |a_ref|)`, the reference's accuracy class) and within its own error
/// bound. On an adapter with float64 (lavapipe has it) the default is a float64 pipeline; one
/// without it computes in f32 and must then refuse what it cannot hold.
#[test]
fn the_gpu_centralized_solve_is_within_1e_6_of_the_reference_on_crowded_teams() {
    let float64 = swarm_rmp::gpu::Gpu::new().unwrap().f64;
    let mut rng = Rng::new(8);
    for n in [10, 20, 40, 80, 150] {
        let (team, q, qd) = common::realistic_team(&mut rng, n);
        let reference = team.resolve(Framework::Centralized, &q, &qd, 0.0).unwrap();
        match batch::solve_on(Backend::Gpu, None, &team, Framework::Centralized, &q, &qd, 0.0) {
            Ok((a, quality)) => {
                let layout = BatchLayout::new(&team, &[(q.clone(), qd.clone())]).unwrap();
                let per_robot = worst_per_robot(&layout, a.as_slice(), std::slice::from_ref(&reference));
                let error = (&a - &reference).norm() / reference.norm();
                assert!(error <= quality.error_bound, "{n} robots: error {error:e} above the bound {quality:?}");
                assert!(per_robot <= 1e-6 || !float64, "{n} robots: {per_robot:e} ({quality:?})");
            }
            Err(e) => {
                assert!(!float64, "{n} robots: a float64 GPU refused: {e}");
                assert!(matches!(e, swarm_rmp::Error::IllConditioned { .. }), "{n} robots: {e}");
            }
        }
    }
}

/// The double-single refinement (pairs of f32, for adapters without float64), forced on an
/// adapter that has float64, gives the float64 refinement's accuracy class on crowded teams of
/// 10 to 150 robots: within its own bound, within twice the float64-refined error (plus 1e-6
/// where that is rounding-small), its residual within 10× float64's (48 bits against 53).
/// Its arithmetic is exact on the adapter (`double_single_works`), and the check is not a
/// formality: where the adapter reassociates plain f32 sums (llvmpipe: `(a + b) − a` = `b`),
/// the same functions without `opaque` fail it.
#[test]
fn double_single_refinement_matches_float64_refinement() {
    use swarm_rmp::batch::gpu::{double_single_works, double_single_works_in, GpuBatch, Refinement, WIDE_DS};
    let gpu = swarm_rmp::gpu::Gpu::new().unwrap();
    assert!(gpu.f64, "{}: this test compares with float64", gpu.info.name);
    assert!(double_single_works(&gpu).unwrap(), "{}: double-single is not exact", gpu.info.name);
    let probe = "@group(0) @binding(0) var<storage, read_write> v: array<f32>;
        @compute @workgroup_size(1) fn main() { v[2] = (v[0] + v[1]) - v[0]; }";
    if gpu.run_once(probe, &[1e8, 1.0, 0.0]).unwrap()[2] != 0.0 {
        let opaque = "return bitcast<f32>(bitcast<u32>(x) ^ (bitcast<u32>(runtime_one()) ^ 0x3f800000u));";
        assert!(WIDE_DS.contains(opaque));
        let unprotected = WIDE_DS.replace(opaque, "return x;");
        assert!(!double_single_works_in(&gpu, &unprotected).unwrap(), "{}: reassociated sums passed", gpu.info.name);
    }
    let mut rng = Rng::new(8);
    for n in [10, 20, 40, 80, 150] {
        let (team, q, qd) = common::realistic_team(&mut rng, n);
        let reference = team.resolve(Framework::Centralized, &q, &qd, 0.0).unwrap();
        let layout = BatchLayout::new(&team, &[(q.clone(), qd.clone())]).unwrap();
        let solve = |refinement| {
            let mut backend = GpuBatch::<f32>::with_refinement(&gpu, layout.clone(), refinement).unwrap();
            let (a, quality) = batch::solve(&mut backend, Framework::Centralized, 0.0).unwrap();
            ((&DVector::from_vec(a) - &reference).norm() / reference.norm(), quality)
        };
        let ((double, q64), (ds, qds)) = (solve(Refinement::Float64), solve(Refinement::DoubleSingle));
        assert!(ds <= qds.error_bound, "{n} robots: double-single error {ds:e} above its bound {qds:?}");
        assert!(ds <= 2.0 * double + 1e-6, "{n} robots: double-single {ds:e}, float64 {double:e}");
        assert!(qds.residual <= 10.0 * q64.residual + 1e-13, "{n} robots: residuals {qds:?} {q64:?}");
    }
}

/// Never a silently wrong centralized answer on the GPU in f32 (issue 8): on crowded random
/// teams of 10 to 150 robots its accelerations are within the error bound it reports of the
/// reference's direct solve (`|a − a_ref| / |a_ref|`), or the solve stops with the
/// documented error. On lavapipe the refined f32 solve holds 2e-5 to 1e-2.
#[test]
fn the_gpu_in_f32_is_within_its_error_bound_or_says_it_cannot_be() {
    let mut rng = Rng::new(8);
    for n in [10, 20, 40, 80, 150] {
        let (team, q, qd) = common::realistic_team(&mut rng, n);
        let reference = team.resolve(Framework::Centralized, &q, &qd, 0.0).unwrap();
        match batch::solve_on(Backend::Gpu, Some(Precision::F32), &team, Framework::Centralized, &q, &qd, 0.0) {
            Ok((a, quality)) => {
                let error = (&a - &reference).norm() / reference.norm();
                assert!(error <= quality.error_bound, "{n} robots: error {error:e} above the bound {quality:?}");
            }
            Err(e) => assert!(matches!(e, swarm_rmp::Error::IllConditioned { .. }), "{n} robots: {e}"),
        }
    }
}

/// `n` robots in `R^d` with one tapered collision leaf with a gyroscopic force listed on every
/// pair (the runs of one leaf that the CPU's vector path takes), distance RMPa of one length
/// along a chain (runs too), the chain's closing pair with a length of its own and distance
/// RMPb on every fifth robot (pairs the scalar path takes), goals and dampers.
fn listed_team(rng: &mut Rng, d: usize, n: usize) -> (Team, DVector<f64>, DVector<f64>) {
    use swarm_rmp::leaves::{Collision, DistanceA, DistanceB, Energy, Taper};
    use swarm_rmp::Subtask;
    let (swarm, q, qd) = common::swarm_team(rng, d, n, 2.0, false);
    let mut team = Team::new(d, n).unwrap();
    let leaf =
        Collision { taper: Some(Taper::new(1.0, 0.25, 0.18)), gyroscopic: 0.7, ..Collision::new(1e-5, 1e-8, 0.5) };
    for i in 0..n {
        for j in i + 1..n {
            team.push(Subtask::Collision { pair: [i, j], safety_distance: 0.18, leaf }).unwrap();
        }
    }
    let chain = DistanceA { c: 1.0, alpha: 1.0, eta: 2.0 };
    for i in 0..n - 1 {
        team.push(Subtask::DistanceA { pair: [i, i + 1], length: 0.6, leaf: chain }).unwrap();
    }
    team.push(Subtask::DistanceA { pair: [n - 1, 0], length: 1.3, leaf: chain }).unwrap();
    for i in (0..n - 5).step_by(5) {
        let leaf = DistanceB { dim: d, c: 0.5, alpha: 1.0, eta: 1.0, length: 0.8, energy: Energy::Linear };
        team.push(Subtask::DistanceB { pair: [i, i + 5], leaf }).unwrap();
    }
    for subtask in swarm.subtasks() {
        if !matches!(subtask, Subtask::Collision { .. }) {
            team.push(subtask.clone()).unwrap();
        }
    }
    (team, q, qd)
}

/// `n` robots in `R^d` under a neighbour collision (a tapered leaf with a gyroscopic force,
/// within a 1 m cutoff: the lists the vector path sweeps four at a time), goals and dampers;
/// with `anticipating`, the force's anticipatory weight (docs/math.md §3.2.4) within 1.5 m.
fn neighbour_team(rng: &mut Rng, d: usize, n: usize, anticipating: bool) -> (Team, DVector<f64>, DVector<f64>) {
    use swarm_rmp::leaves::{Anticipation, Collision, Taper};
    let (swarm, q, qd) = common::swarm_team(rng, d, n, 2.0, true);
    let mut team = Team::new(d, n).unwrap();
    let anticipation = anticipating.then_some(Anticipation { horizon: 2.0, reach: 1.5 });
    let leaf = Collision {
        taper: Some(Taper::new(1.0, 0.25, 0.18)),
        gyroscopic: 0.7,
        anticipation,
        ..Collision::new(1e-5, 1e-8, 0.5)
    };
    team.set_neighbour_collision(swarm_rmp::NeighbourCollision::new(0.18, leaf).unwrap()).unwrap();
    for subtask in swarm.subtasks() {
        if !matches!(subtask, swarm_rmp::Subtask::Collision { .. }) {
            team.push(subtask.clone()).unwrap();
        }
    }
    (team, q, qd)
}

/// The CPU's vector path (`SWARM_RMP_SIMD` on: four pairs of one 1-D leaf at a time, in
/// `f64x4` lanes) gives the very bits of its scalar path: states, metrics and the Lyapunov
/// monitor after 40 RK4 steps of both frameworks, in 2-D and 3-D, on 1 and 2 threads, on two
/// copies of a team whose listed pairs take both paths (and chunks that end inside a run of
/// four), and of a team under a neighbour collision (lists whose lengths are not multiples of
/// four), with and without the gyroscopic force's anticipation.
#[test]
fn the_cpu_vector_path_gives_the_scalar_paths_bits() {
    let mut rng = Rng::new(43);
    let cases =
        [(2, true, false), (3, true, false), (2, false, false), (3, false, false), (2, false, true), (3, false, true)];
    for (d, listed, anticipating) in cases {
        let (team, q, qd) =
            if listed { listed_team(&mut rng, d, 29) } else { neighbour_team(&mut rng, d, 60, anticipating) };
        let states = vec![(q.clone(), qd.clone()), (&q + rng.vector(q.len(), -0.02, 0.02), qd * 0.5)];
        let layout = BatchLayout::new(&team, &states).unwrap();
        assert!(!listed || layout.pairs.len() > 400, "runs of one leaf across several chunks");
        for framework in [Framework::Decentralized, Framework::Centralized] {
            let run = RunParams {
                integrator: swarm_rmp::sim::Integrator::Rk4,
                dt: 0.01,
                monitor: true,
                ..RunParams::at(&layout, framework, 0.0)
            };
            let outcome = |vector: bool, threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                pool.install(|| {
                    let mut cpu = batch::cpu::open_with_vector_path::<f64>(layout.clone(), vector).unwrap();
                    cpu.configure(&run).unwrap();
                    cpu.step(40).unwrap();
                    let (x, v) = cpu.states().unwrap();
                    let bits: Vec<u64> = x.iter().chain(&v).map(|c| c.to_bits()).collect();
                    (bits, format!("{:?}", cpu.tallies().unwrap()))
                })
            };
            let off = outcome(false, 2);
            for (vector, threads) in [(true, 1), (true, 2), (false, 1)] {
                let got = outcome(vector, threads);
                assert_eq!(got.0, off.0, "d = {d}, {framework}, vector {vector}, {threads} threads: states");
                assert_eq!(got.1, off.1, "d = {d}, {framework}, vector {vector}, {threads} threads: tallies");
            }
        }
    }
}
