//! Cost of one resolve and of one RK4 step of a synthetic swarm (SPEC §4 and §5) as the team
//! grows, on the CPU reference and on the GPU's batched evaluator (whatever adapter wgpu
//! opens: lavapipe where there is no GPU). The centralized root solve must stay well under a
//! second at 1,000 robots × ~10 pair leaves.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use swarm_rmp::batch::{BatchLayout, GpuBatch, Params};
use swarm_rmp::gpu::Gpu;
use swarm_rmp::sim::Integrator;
use swarm_rmp::workload::grid_swarm;
use swarm_rmp::Framework;

fn resolve(c: &mut Criterion) {
    let mut group = c.benchmark_group("resolve");
    group.sample_size(10);
    for robots in [100, 1_000, 10_000] {
        let swarm = grid_swarm(robots, 10, 7).unwrap();
        for framework in [Framework::Centralized, Framework::Decentralized] {
            group.bench_with_input(BenchmarkId::new(framework.to_string(), robots), &swarm, |b, s| {
                b.iter(|| s.team.resolve(framework, &s.positions, &s.velocities, 0.0).unwrap())
            });
        }
    }
    group.finish();
}

fn gpu_step(c: &mut Criterion) {
    let gpu = Gpu::new().expect("the GPU benchmark needs an adapter (apt-get install mesa-vulkan-drivers)");
    let mut group = c.benchmark_group(format!("gpu rk4 step, decentralized ({})", gpu.info.name));
    group.sample_size(10);
    for robots in [100, 1_000, 10_000] {
        let swarm = grid_swarm(robots, 16, 7).unwrap();
        let layout = BatchLayout::new(&swarm.team, &[(swarm.positions.clone(), swarm.velocities.clone())]).unwrap();
        let batch = GpuBatch::new(&gpu, &layout).unwrap();
        batch.set_params(
            &gpu,
            &Params { integrator: 1, dt: 0.01, ..Params::new(&layout, Framework::Decentralized, 0.0) },
        );
        group.bench_function(BenchmarkId::from_parameter(robots), |b| {
            b.iter(|| {
                batch.step(&gpu, Integrator::Rk4, 1);
                batch.read_run_state(&gpu).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, resolve, gpu_step);
criterion_main!(benches);
