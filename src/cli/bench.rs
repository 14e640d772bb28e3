//! `swarm-rmp bench`: the cost of one full step (evaluate, reduce, resolve, integrate) of a
//! synthetic swarm on each backend, measured in the same run, one JSON object per line.

use std::time::Instant;

use swarm_rmp::batch::{BatchLayout, GpuBatch, Params};
use swarm_rmp::gpu::Gpu;
use swarm_rmp::sim::{advance, Integrator, SimConfig, TeamPolicy};
use swarm_rmp::workload::{grid_swarm, Swarm};
use swarm_rmp::{Framework, Result};

/// Seconds per step: repeat until at least `budget` seconds or 1,000 steps have run.
fn per_step(budget: f64, mut step: impl FnMut(usize) -> Result<()>) -> Result<f64> {
    step(1)?; // warm-up: pipelines, caches, first allocation
    let (mut steps, mut batch) = (0usize, 1usize);
    let started = Instant::now();
    while started.elapsed().as_secs_f64() < budget && steps < 1000 {
        step(batch)?;
        steps += batch;
        batch = (batch * 2).min(64);
    }
    Ok(started.elapsed().as_secs_f64() / steps as f64)
}

fn cpu_step(swarm: &Swarm, framework: Framework, config: &SimConfig, budget: f64) -> Result<f64> {
    let policy = TeamPolicy { team: swarm.team.clone(), framework };
    let (mut q, mut qd) = (swarm.positions.clone(), swarm.velocities.clone());
    per_step(budget, |n| {
        for _ in 0..n {
            (q, qd) = advance(&policy, config, &q, &qd, 0.0)?;
        }
        Ok(())
    })
}

fn gpu_step(gpu: &Gpu, swarm: &Swarm, framework: Framework, config: &SimConfig, budget: f64) -> Result<f64> {
    let layout = BatchLayout::new(&swarm.team, &[(swarm.positions.clone(), swarm.velocities.clone())])?;
    let batch = GpuBatch::new(gpu, &layout)?;
    batch.set_params(
        gpu,
        &Params {
            integrator: (config.integrator == Integrator::Rk4) as u32,
            dt: config.dt as f32,
            ..Params::new(&layout, framework, 0.0)
        },
    );
    per_step(budget, |n| {
        batch.step(gpu, config.integrator, n);
        batch.read_run_state(gpu).map(|_| ()) // waits for the device
    })
}

/// Runs the benchmark and prints one JSON line per size and framework.
pub fn run(
    robots: &[usize],
    pairs_per_robot: usize,
    frameworks: &[Framework],
    cpu: bool,
    gpu: bool,
    integrator: Integrator,
    out: &mut dyn std::io::Write,
) -> Result<()> {
    let device = if gpu { Some(Gpu::new()?) } else { None };
    let adapter = device.as_ref().map(Gpu::describe);
    let config = SimConfig { dim: 2, dt: 0.01, steps: 1, integrator, limits: Default::default(), every: 1 };
    for &n in robots {
        let swarm = grid_swarm(n, pairs_per_robot, 7)?;
        for &framework in frameworks {
            let cpu_seconds = if cpu { Some(cpu_step(&swarm, framework, &config, 2.0)?) } else { None };
            let gpu_seconds = match &device {
                Some(d) => Some(gpu_step(d, &swarm, framework, &config, 2.0)?),
                None => None,
            };
            let line = serde_json::json!({
                "robots": n,
                "pairs_per_robot": pairs_per_robot,
                "pair_leaves": swarm.team.subtasks().iter().filter(|s| s.robots().len() == 2).count(),
                "framework": framework.to_string(),
                "integrator": integrator.to_string(),
                "cpu_step_seconds": cpu_seconds,
                "gpu_step_seconds": gpu_seconds,
                "gpu_cpu_ratio": cpu_seconds.zip(gpu_seconds).map(|(c, g)| g / c),
                "adapter": adapter,
            });
            writeln!(out, "{line}")
                .map_err(|source| swarm_rmp::Error::Io { path: "standard output".into(), source })?;
        }
    }
    Ok(())
}
