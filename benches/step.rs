//! Cost of one step of a synthetic swarm (SPEC §4 and §5) as the team grows, on every backend
//! and the same inputs: the exact reference, the fast CPU pipeline (f64, all cores) and the GPU
//! pipeline (whatever adapter wgpu opens: lavapipe where there is no GPU). Semi-implicit Euler
//! on the peer swarm (collision with 20 grid neighbours, goal RMPa, damper; the Lyapunov
//! monitor on), both frameworks.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use swarm_rmp::batch::{self, BatchLayout, RunParams};
use swarm_rmp::sim::{advance, Backend, Integrator, SimConfig, TeamPolicy};
use swarm_rmp::workload::peer_swarm;
use swarm_rmp::Framework;

const CONFIG: SimConfig = SimConfig {
    dim: 2,
    dt: 0.01,
    steps: 1,
    integrator: Integrator::Euler,
    limits: swarm_rmp::sim::Limits { max_speed: None, max_accel: None },
    every: 1,
    plot_every: 1,
    divergence_bound: None,
};

fn reference(c: &mut Criterion) {
    let mut group = c.benchmark_group("reference step");
    group.sample_size(10);
    for robots in [100, 1_000] {
        let swarm = peer_swarm(robots, 20, 7).unwrap();
        for framework in [Framework::Decentralized, Framework::Centralized] {
            let policy = TeamPolicy { team: swarm.team.clone(), framework };
            group.bench_function(BenchmarkId::new(framework.to_string(), robots), |b| {
                b.iter(|| advance(&policy, &CONFIG, &swarm.positions, &swarm.velocities, 0.0).unwrap())
            });
        }
    }
    group.finish();
}

fn batched(c: &mut Criterion, backend: Backend) {
    let mut group = c.benchmark_group(format!("{backend} step"));
    group.sample_size(10);
    for robots in [100, 1_000, 10_000] {
        let swarm = peer_swarm(robots, 20, 7).unwrap();
        let layout = BatchLayout::new(&swarm.team, &[(swarm.positions.clone(), swarm.velocities.clone())]).unwrap();
        for framework in [Framework::Decentralized, Framework::Centralized] {
            let mut pipeline = batch::open(backend, layout.clone(), framework, CONFIG.integrator, None)
                .expect("the GPU benchmark needs an adapter");
            pipeline.configure(&RunParams::for_run(&layout, framework, &CONFIG)).unwrap();
            group.bench_function(BenchmarkId::new(framework.to_string(), robots), |b| {
                b.iter(|| {
                    pipeline.step(1).unwrap();
                    pipeline.clock().unwrap() // waits for the device
                })
            });
        }
    }
    group.finish();
}

fn cpu(c: &mut Criterion) {
    batched(c, Backend::Cpu);
}

fn gpu(c: &mut Criterion) {
    batched(c, Backend::Gpu);
}

criterion_group!(benches, reference, cpu, gpu);
criterion_main!(benches);
