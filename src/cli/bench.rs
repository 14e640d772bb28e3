//! `swarm-rmp bench`: the cost of one full step (evaluate, reduce, resolve, integrate, metrics,
//! monitor) of a synthetic swarm on each backend, measured in the same run, one JSON object per
//! line.

use std::path::PathBuf;
use std::time::Instant;

use swarm_rmp::batch::{self, BatchLayout, Precision, RunParams, SolveQuality};
use swarm_rmp::plot::Series;
use swarm_rmp::sim::{advance, Backend, Integrator, SimConfig, TeamPolicy};
use swarm_rmp::workload::{grid_swarm, peer_swarm, Swarm};
use swarm_rmp::{Error, Framework, Result};

use super::{BackendArg, FrameworkChoice, IntegratorArg, PrecisionArg, WorkloadArg};

/// The `bench` command's arguments.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Team sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "100,1000,10000")]
    robots: Vec<usize>,
    /// Which swarm: `swarm` (collision and distance leaves with grid neighbours, goal RMPa,
    /// damper) or `peer` (collision with the 20 nearest grid neighbours, goal RMPa, damper).
    #[arg(long, value_enum, default_value = "swarm")]
    workload: WorkloadArg,
    /// Time a sized built-in instead (random-goals or circle-swap, with the search of
    /// SPEC §3.2.1), at each of --robots.
    #[arg(long, conflicts_with_all = ["workload", "pairs_per_robot"])]
    scenario: Option<String>,
    /// `swarm`: pair leaves per robot (a collision and a distance leaf with each of half as
    /// many neighbours); `peer`: neighbours per robot.
    #[arg(long)]
    pairs_per_robot: Option<usize>,
    /// Which framework to time.
    #[arg(long, value_enum, default_value = "both")]
    framework: FrameworkChoice,
    /// Which backends to time, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "cpu,gpu")]
    backend: Vec<BackendArg>,
    /// The integrator of the timed step [default: rk4 for `swarm`, euler for `peer` and
    /// --scenario].
    #[arg(long, value_enum)]
    integrator: Option<IntegratorArg>,
    /// The batched backends' scalar [default: f64 on the CPU; on the GPU f64 for centralized
    /// runs where the adapter has it, f32 otherwise].
    #[arg(long, value_enum)]
    precision: Option<PrecisionArg>,
    /// Also draw step time against robots on log-log axes, with fitted slopes, into this
    /// SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// Times what `args` asks for, one JSON line each to `stdout`, with the defaults that depend
/// on the workload (pairs per robot: 20 neighbours for `peer`, 16 leaves for `swarm`; the
/// integrator: Euler for `peer` and a scenario, RK4 for `swarm`).
pub fn command(args: BenchArgs, stdout: &mut impl std::io::Write) -> Result<()> {
    let BenchArgs { robots, workload, scenario, pairs_per_robot, framework, backend, integrator, precision, plot } =
        args;
    let frameworks = match framework {
        FrameworkChoice::Centralized => vec![Framework::Centralized],
        FrameworkChoice::Decentralized => vec![Framework::Decentralized],
        FrameworkChoice::Both => vec![Framework::Decentralized, Framework::Centralized],
    };
    let backends: Vec<Backend> = backend.into_iter().map(Into::into).collect();
    let plan = Plan {
        workload,
        scenario: scenario.clone(),
        pairs_per_robot: pairs_per_robot.unwrap_or(if workload == WorkloadArg::Peer { 20 } else { 16 }),
        integrator: integrator.map_or(
            if workload == WorkloadArg::Peer || scenario.is_some() { Integrator::Euler } else { Integrator::Rk4 },
            Into::into,
        ),
        frameworks,
        backends,
        precision: precision.map(Into::into),
        plot,
    };
    run(&robots, &plan, stdout)
}

/// What to time.
pub struct Plan {
    /// Which swarm.
    pub workload: WorkloadArg,
    /// A sized built-in to time instead of the workload (`random-goals`, `circle-swap`).
    pub scenario: Option<String>,
    /// Pair leaves (`swarm`) or neighbours (`peer`) per robot.
    pub pairs_per_robot: usize,
    /// The integrator of the timed step.
    pub integrator: Integrator,
    /// The frameworks.
    pub frameworks: Vec<Framework>,
    /// The backends.
    pub backends: Vec<Backend>,
    /// The batched backends' scalar (`None`: their default).
    pub precision: Option<Precision>,
    /// Where to draw step time against size (SVG), if anywhere.
    pub plot: Option<std::path::PathBuf>,
}

/// The largest swarm whose cutoff collision is also timed with every pair listed, on the CPU
/// (its `N(N−1)/2` slots: 2·10⁶ pairs at 2,000 robots).
const ALL_PAIRS_MAX: usize = 2000;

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

fn reference_step(swarm: &Swarm, framework: Framework, config: &SimConfig, budget: f64) -> Result<f64> {
    let policy = TeamPolicy { team: swarm.team.clone(), framework };
    let (mut q, mut qd) = (swarm.positions.clone(), swarm.velocities.clone());
    per_step(budget, |n| {
        for _ in 0..n {
            (q, qd) = advance(&policy, config, &q, &qd, 0.0)?;
        }
        Ok(())
    })
}

/// What timing a batched backend found: seconds per step, bytes per robot, (CPU) the
/// monitor's share of a step, and (centralized) the quality of its solves.
struct Timed {
    device: String,
    seconds: f64,
    bytes: f64,
    monitor_share: Option<f64>,
    solves: SolveQuality,
}

/// Times a step of a batched backend.
fn batched_step(
    backend: Backend,
    layout: BatchLayout,
    framework: Framework,
    config: &SimConfig,
    precision: Option<Precision>,
    budget: f64,
) -> Result<Timed> {
    let robots = layout.robots;
    let mut batch = batch::open(backend, layout, framework, config.integrator, precision)?;
    let device = batch.describe();
    let run = RunParams::for_run(batch.layout(), framework, config);
    let mut solves = SolveQuality::default();
    let mut time = |run: &RunParams, budget: f64| -> Result<f64> {
        batch.configure(run)?;
        let seconds = per_step(budget, |n| {
            batch.step(n)?;
            batch.clock().map(|_| ()) // waits for the device
        })?;
        solves = solves.max(batch::check(batch.as_mut(), framework)?);
        Ok(seconds)
    };
    let (seconds, share) = match (backend, run.monitor) {
        (Backend::Cpu, true) => {
            // The monitor's share: steps with and without it, interleaved three times on the
            // same batch, the fastest of each (a shared machine's noise is one-sided).
            let (mut with, mut without) = (f64::INFINITY, f64::INFINITY);
            for _ in 0..3 {
                without = without.min(time(&RunParams { monitor: false, ..run }, budget / 3.0)?);
                with = with.min(time(&run, budget / 3.0)?);
            }
            (with, Some(((with - without) / with).max(0.0)))
        }
        _ => (time(&run, budget)?, None),
    };
    let bytes = batch.memory_bytes() as f64 / robots.max(1) as f64;
    Ok(Timed { device, seconds, bytes, monitor_share: share, solves })
}

/// Sized built-in `name` with `robots` robots as a swarm to time.
fn scenario_swarm(name: &str, robots: usize) -> Result<Swarm> {
    let size = swarm_rmp::scenario::Size { robots: Some(robots), ..Default::default() };
    let scenario = swarm_rmp::Scenario::find_sized(name, &size)?;
    let team = scenario.team().cloned().ok_or_else(|| Error::Invalid {
        what: "--scenario".into(),
        message: format!("`{name}` has no RMP team to time"),
    })?;
    Ok(Swarm { team, positions: scenario.positions.clone(), velocities: scenario.velocities.clone() })
}

/// Runs the benchmark and prints one JSON line per size and framework.
pub fn run(robots: &[usize], plan: &Plan, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(&n) = robots.iter().find(|&&n| n < 2) {
        return Err(Error::Invalid {
            what: "--robots".into(),
            message: format!("a swarm needs at least 2 robots, got {n}"),
        });
    }
    if plan.backends.contains(&Backend::Gpu) {
        swarm_rmp::gpu::Gpu::new()?; // no adapter fails at once
    }
    let config = SimConfig {
        dim: 2,
        dt: 0.01,
        steps: 1,
        integrator: plan.integrator,
        limits: Default::default(),
        every: 1,
        plot_every: 1,
        divergence_bound: None,
    };
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for &n in robots {
        let swarm = match (&plan.scenario, plan.workload) {
            (Some(name), _) => scenario_swarm(name, n)?,
            (None, WorkloadArg::Swarm) => grid_swarm(n, plan.pairs_per_robot, 7)?,
            (None, WorkloadArg::Peer) => peer_swarm(n, plan.pairs_per_robot, 7)?,
        };
        let layout = BatchLayout::new(&swarm.team, &[(swarm.positions.clone(), swarm.velocities.clone())])?;
        for &framework in &plan.frameworks {
            let (line, seconds) = measure(plan, &swarm, &layout, framework, &config)?;
            for (name, s) in &seconds {
                let key = format!("{name}, {framework}");
                match series.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, points)) => points.push((n as f64, *s)),
                    None => series.push((key, vec![(n as f64, *s)])),
                }
            }
            writeln!(out, "{line}").map_err(|source| Error::Io { path: "standard output".into(), source })?;
        }
    }
    if let Some(path) = &plan.plot {
        let title = format!(
            "{}: one {} step ({} threads)",
            plan.workload_name(),
            plan.integrator,
            rayon::current_num_threads()
        );
        let series: Vec<Series> = series.into_iter().map(|(name, points)| Series { name, points }).collect();
        swarm_rmp::outputs::files::write_file(
            path,
            swarm_rmp::plot::scaling_svg(&title, &series, (1e3, 1e5)).as_bytes(),
        )?;
    }
    Ok(())
}

impl Plan {
    /// The workload's name in the JSON lines and the plot: the scenario's, or the synthetic one's.
    fn workload_name(&self) -> &str {
        match (&self.scenario, self.workload) {
            (Some(name), _) => name.as_str(),
            (None, WorkloadArg::Swarm) => "swarm",
            (None, WorkloadArg::Peer) => "peer",
        }
    }
}

/// One JSON line of `swarm` in `framework`: the workload, then each backend's step time
/// (and its error where it failed); the seconds of each backend that ran, by name.
fn measure(
    plan: &Plan,
    swarm: &Swarm,
    layout: &BatchLayout,
    framework: Framework,
    config: &SimConfig,
) -> Result<(serde_json::Value, std::collections::BTreeMap<String, f64>)> {
    let n = swarm.team.robots();
    let mut line = serde_json::json!({
        "workload": plan.workload_name(),
        "robots": n,
        "framework": framework.to_string(),
        "integrator": plan.integrator.to_string(),
        "threads": rayon::current_num_threads(),
    });
    match swarm.team.neighbour_collision() {
        // Pairs found by the search: how many are within the cutoff at the start.
        Some(nc) => {
            let counts = nc.counts_within(&nc.lists(&swarm.positions, 2), &swarm.positions, 2);
            line["cutoff"] = nc.cutoff().into();
            line["neighbours_max"] = counts.iter().max().copied().unwrap_or(0).into();
            line["neighbours_mean"] = (counts.iter().sum::<usize>() as f64 / n as f64).into();
        }
        None => {
            let pair_leaves = swarm.team.subtasks().iter().filter(|s| s.robots().len() == 2).count();
            line["pairs_per_robot"] = plan.pairs_per_robot.into();
            line["pair_leaves"] = pair_leaves.into();
            line["pair_leaves_per_robot"] = (2.0 * pair_leaves as f64 / n as f64).into();
        }
    }
    let mut seconds = std::collections::BTreeMap::new();
    for &backend in &plan.backends {
        if let Some(s) = time_backend(&mut line, backend, swarm, layout, framework, config, plan.precision) {
            seconds.insert(backend.to_string(), s);
        }
    }
    if let (Some(c), Some(g)) = (seconds.get("cpu"), seconds.get("gpu")) {
        line["gpu_cpu_ratio"] = (g / c).into();
    }
    // The same policy with every pair listed, where that still fits, in the same run.
    if layout.neighbours.is_some() && n <= ALL_PAIRS_MAX && plan.backends.contains(&Backend::Cpu) {
        let all = batched_step(Backend::Cpu, layout.clone().with_all_pairs(), framework, config, plan.precision, 2.0)?;
        line["cpu_all_pairs_step_seconds"] = all.seconds.into();
        line["cpu_all_pairs_bytes_per_robot"] = all.bytes.round().into();
        seconds.insert("cpu all pairs".into(), all.seconds);
    }
    Ok((line, seconds))
}

/// Times one step on `backend` and writes its figures into `line`: its seconds (returned),
/// and for a batched backend its bytes a robot, its adapter and its solves; a backend that
/// fails (a centralized f32 solve that cannot converge, say) is reported on the line instead,
/// and the others still run.
fn time_backend(
    line: &mut serde_json::Value,
    backend: Backend,
    swarm: &Swarm,
    layout: &BatchLayout,
    framework: Framework,
    config: &SimConfig,
    precision: Option<Precision>,
) -> Option<f64> {
    let name = backend.to_string();
    let timed = if backend == Backend::Reference {
        reference_step(swarm, framework, config, 2.0).map(|s| (s, None))
    } else {
        batched_step(backend, layout.clone(), framework, config, precision, 2.0).map(|t| (t.seconds, Some(t)))
    };
    match timed {
        Ok((s, batched)) => {
            line[format!("{name}_step_seconds")] = s.into();
            if let Some(t) = batched {
                if backend == Backend::Gpu {
                    line["adapter"] = t.device.clone().into();
                }
                line[format!("{name}_bytes_per_robot")] = t.bytes.round().into();
                if let Some(share) = t.monitor_share {
                    line["cpu_monitor_share"] = share.into();
                }
                if framework == Framework::Centralized {
                    line[format!("{name}_cg_rounds_max")] = t.solves.rounds.into();
                    line[format!("{name}_cg_error_bound_max")] = t.solves.error_bound.into();
                    line[format!("{name}_cg_residual_max")] = t.solves.residual.into();
                }
            }
            Some(s)
        }
        Err(e) => {
            line[format!("{name}_step_seconds")] = serde_json::Value::Null;
            line[format!("{name}_error")] = e.to_string().into();
            None
        }
    }
}
