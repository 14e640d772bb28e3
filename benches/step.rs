//! Cost of one resolve of a synthetic swarm (SPEC §4 and §5) as the team grows: the
//! centralized root solve must stay well under a second at 1,000 robots × ~10 pair leaves.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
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

criterion_group!(benches, resolve);
criterion_main!(benches);
