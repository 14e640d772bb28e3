//! Collision avoidance on every pair within a cutoff (SPEC §3.2.1), found by a neighbour search,
//! against the same leaf listed on every pair: the exact reference, the CPU pipeline (whose
//! Verlet lists must give what a fresh search gives) and the GPU, in both frameworks; runs of
//! 500 steps; bit-identical repeats whatever the thread count.

mod common;

use common::{swarm_at_rest, swarm_team, Rng};
use nalgebra::DVector;
use swarm_rmp::batch::{self, BatchLayout, Pass, RunParams};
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

#[test]
fn the_gpu_gives_the_all_pairs_policy() {
    // 1e-3: the float32 pipeline's tolerance against the reference (tests/batched.rs).
    let gpu = swarm_rmp::gpu::Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"));
    let mut rng = Rng::new(72);
    for framework in [Framework::Decentralized, Framework::Centralized] {
        let seed = (rng.uniform() * 1e9) as u64;
        let (searched, q, qd) = swarm_team(&mut Rng::new(seed), 2, 60, 4.0, false);
        let (listed, _, _) = swarm_team(&mut Rng::new(seed), 2, 60, 4.0, true);
        let exact = listed.resolve(framework, &q, &qd, 0.0).unwrap();
        let layout = BatchLayout::new(&searched, &[(q.clone(), qd.clone())]).unwrap();
        let precision = batch::Precision::default_for(framework, gpu.f64);
        let mut backend = batch::gpu::open(&gpu, layout, precision).unwrap();
        let a = batch::accelerations(backend.as_mut(), framework, 0.0).unwrap();
        let e = worst(&a, &exact, 2);
        assert!(e < 1e-3, "{framework}: GPU off by {e}");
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
