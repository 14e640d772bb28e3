//! What each pass of a CPU step costs: the peer swarm of `swarm-rmp bench --workload peer`
//! (or `--scenario NAME`, a sized built-in, as `bench --scenario` times it), stepped with
//! semi-implicit Euler and the monitor on, each pass of the step timed on its own, the fastest
//! of `--rounds` rounds.
//!
//! ```text
//! cargo run --release --example pass_times -- --robots 10000 --threads 1
//! cargo run --release --example pass_times -- --scenario random-goals --robots 100000 --rounds 5
//! ```

use std::time::Instant;

use swarm_rmp::batch::{self, BatchLayout, Pass, RunParams};
use swarm_rmp::sim::{Backend, Integrator, SimConfig};
use swarm_rmp::Framework;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let robots: usize = value("--robots").map_or(Ok(10_000), |s| s.parse())?;
    let rounds: usize = value("--rounds").map_or(Ok(50), |s| s.parse())?;
    if let Some(threads) = value("--threads") {
        rayon::ThreadPoolBuilder::new().num_threads(threads.parse()?).build_global()?;
    }
    let (team, positions, velocities) = match value("--scenario") {
        Some(name) => {
            let size = swarm_rmp::scenario::Size { robots: Some(robots), ..Default::default() };
            let scenario = swarm_rmp::Scenario::find_sized(&name, &size)?;
            let team = scenario.team().cloned().ok_or("a scenario without an RMP team")?;
            (team, scenario.positions.clone(), scenario.velocities.clone())
        }
        None => {
            let swarm = swarm_rmp::workload::peer_swarm(robots, 20, 7)?;
            (swarm.team, swarm.positions, swarm.velocities)
        }
    };
    let layout = BatchLayout::new(&team, &[(positions, velocities)])?;
    let framework = Framework::Decentralized;
    let mut cpu = batch::open(Backend::Cpu, layout, framework, Integrator::Euler, None)?;
    let config = SimConfig {
        dim: 2,
        dt: 0.01,
        steps: 1,
        integrator: Integrator::Euler,
        limits: Default::default(),
        every: 1,
        plot_every: 1,
        divergence_bound: None,
    };
    let run = RunParams::for_run(cpu.layout(), framework, &config);
    cpu.configure(&run)?;
    let passes = Pass::step(Integrator::Euler, framework, run.monitor);
    let mut best = vec![f64::INFINITY; passes.len()];
    for _ in 0..rounds {
        for (k, pass) in passes.iter().enumerate() {
            let start = Instant::now();
            cpu.run_passes(&[*pass])?;
            best[k] = best[k].min(start.elapsed().as_secs_f64());
        }
    }
    println!("{robots} robots, {} pair leaves; fastest of {rounds} rounds", cpu.layout().pairs.len());
    for (pass, seconds) in passes.iter().zip(&best) {
        println!("{:>14} {:9.3} ms", format!("{pass:?}"), seconds * 1e3);
    }
    println!("{:>14} {:9.3} ms", "sum", best.iter().sum::<f64>() * 1e3);
    Ok(())
}
