//! Command-line parsing and the commands.

mod bench;
mod montecarlo;

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use swarm_rmp::batch::Precision;
use swarm_rmp::frontend::param;
use swarm_rmp::outputs::{files, text, RunOutputs};
use swarm_rmp::scenario::{RunOptions, BUILTINS, SIZED};
use swarm_rmp::sim::{Backend, Integrator};
use swarm_rmp::{Error, Framework, Result, Scenario};

/// Multi-robot Riemannian Motion Policies: run the paper's scenarios or your own.
#[derive(Parser)]
#[command(name = "swarm-rmp", version, about)]
struct Cli {
    /// Threads of the CPU backend [default: RAYON_NUM_THREADS, or all cores].
    #[arg(long, global = true, allow_negative_numbers = true)]
    threads: Option<std::num::NonZeroUsize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum FrameworkArg {
    Centralized,
    Decentralized,
}

/// Which frameworks a benchmark times.
#[derive(Clone, Copy, ValueEnum)]
enum FrameworkChoice {
    Centralized,
    Decentralized,
    Both,
}

/// Where a team is resolved.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum BackendArg {
    /// The exact f64 RMP-tree (the oracle; slow on large teams).
    Reference,
    /// The batched pipeline on the CPU, f64, multi-threaded.
    Cpu,
    /// The batched pipeline on a GPU (f64 for centralized runs where the adapter has it, else f32).
    Gpu,
}

/// The batched pipeline's scalar.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PrecisionArg {
    /// Float32 in every stage (the centralized solve refined in float64, or double-single).
    F32,
    /// Float64 in every stage.
    F64,
}

impl From<PrecisionArg> for Precision {
    fn from(p: PrecisionArg) -> Self {
        match p {
            PrecisionArg::F32 => Precision::F32,
            PrecisionArg::F64 => Precision::F64,
        }
    }
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Reference => Backend::Reference,
            BackendArg::Cpu => Backend::Cpu,
            BackendArg::Gpu => Backend::Gpu,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Euler,
    Rk4,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in scenarios.
    List,
    /// Print a built-in scenario's TOML, to copy and edit.
    Show {
        /// Built-in name (see `swarm-rmp list`).
        name: String,
        #[command(flatten)]
        size: SizeArgs,
    },
    /// Simulate a scenario and write trajectory.csv, summary.json, plot.svg, plot.png and viewer.html.
    Run {
        /// Built-in name or path to a scenario file.
        scenario: String,
        #[command(flatten)]
        size: SizeArgs,
        /// Output directory [default: out/NAME].
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        settings: SettingsArgs,
        /// Write every K-th state to trajectory.csv and trajectory.npz (the last state is
        /// always written) [default: every state, or for a swarm every K-th, keeping about
        /// 200,000 robot-states (about 20 MB of CSV in 2-D)].
        #[arg(long, allow_negative_numbers = true)]
        every: Option<usize>,
        /// Draw every K-th state in the plot [default: at most 4,000 states per robot];
        /// the plot's paths are thinned by their geometry, whatever --every is.
        #[arg(long, allow_negative_numbers = true)]
        plot_every: Option<usize>,
        /// Where to run.
        #[arg(long, value_enum, default_value = "cpu")]
        backend: BackendArg,
        /// Metres from the origin beyond which a robot means the integration diverged
        /// [default: 1000 × the scenario's extent].
        #[arg(long, allow_negative_numbers = true)]
        divergence_bound: Option<f64>,
        /// Also write an animated GIF of the run (for slides and READMEs) to FILE.
        #[arg(long, value_name = "FILE")]
        gif: Option<PathBuf>,
        /// Also write the paper's figure style, one panel per instant (N of them, 2 to 12,
        /// evenly spread over the run), as snapshots.svg and snapshots.png in the output folder.
        #[arg(long, value_name = "N")]
        snapshots: Option<usize>,
    },
    /// Run a scenario's randomized rollouts (its [montecarlo] table) in batches and write
    /// rollouts.csv, summary.json and histograms.svg.
    Montecarlo {
        /// Built-in name or path to a scenario file.
        scenario: String,
        /// Rollouts of the whole study (all shards).
        #[arg(long)]
        rollouts: u32,
        /// The study's seed: rollout r of seed S is the same run whatever the batch, shard,
        /// threads or backend.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Where to run.
        #[arg(long, value_enum, default_value = "cpu")]
        backend: BackendArg,
        /// Rollouts stepped together [default: all of them, within 2^18 robots on the GPU and
        /// 2^15 on the CPU].
        #[arg(long)]
        batch: Option<usize>,
        /// Output directory [default: out/NAME-montecarlo].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard K of N: rollouts [K·R/N, (K+1)·R/N), to merge with the others'.
        #[arg(long, value_parser = montecarlo::parse_shard)]
        shard: Option<(u32, u32)>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Robots of a sized built-in (circle-swap, random-goals) [default: its own].
        #[arg(long)]
        robots: Option<usize>,
        /// Seed of a sized built-in's random layout (random-goals) [default: 1].
        #[arg(long)]
        layout_seed: Option<u64>,
        /// Keep the K worst rollouts (failures, then the closest approaches, then the largest
        /// goal errors), each rerun into its own directory with its viewer, linked from
        /// study.html.
        #[arg(long, value_name = "K", default_value_t = 0)]
        keep: usize,
        /// Rerun only rollout R of the study, the same bit for bit, into a run directory
        /// [default: out/NAME-rollout-R].
        #[arg(long, value_name = "R", conflicts_with_all = ["shard", "keep"])]
        replay: Option<u32>,
        #[command(flatten)]
        noise: NoiseArgs,
        #[command(flatten)]
        settings: SettingsArgs,
    },
    /// Merge the results of a study's shards (`montecarlo --shard K/N`) into one.
    Merge {
        /// The shards' output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write the merged results.
        #[arg(long)]
        out: PathBuf,
    },
    /// List the GPU adapters wgpu sees (`WGPU_BACKEND` narrows the backends).
    Devices,
    /// Write the viewer (viewer.html) of a run directory from its trajectory.csv and summary.json.
    View {
        /// The run's directory (as `run` wrote it).
        dir: PathBuf,
        /// The scenario file the run used [default: the built-in the summary names].
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Open the viewer in the default browser.
        #[arg(long)]
        open: bool,
    },
    /// Time one full step of synthetic swarms on each backend; one JSON object per line.
    Bench {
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
    },
    /// Print the resolved accelerations at the initial state as CSV (17 significant digits).
    Accel {
        /// Built-in name or path to a scenario file.
        scenario: String,
        #[command(flatten)]
        size: SizeArgs,
        /// Framework instead of the scenario's.
        #[arg(long, value_enum)]
        framework: Option<FrameworkArg>,
        /// Where to resolve.
        #[arg(long, value_enum, default_value = "cpu")]
        backend: BackendArg,
        /// The batched backends' scalar [default: f64 on the CPU; on the GPU f64 for centralized
        /// runs where the adapter has it, f32 otherwise].
        #[arg(long, value_enum)]
        precision: Option<PrecisionArg>,
    },
}

/// How a run steps, where it differs from the scenario's file.
#[derive(clap::Args, Clone, Copy)]
struct SettingsArgs {
    /// Duration in seconds instead of the scenario's.
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Time step in seconds instead of the scenario's.
    #[arg(long, allow_negative_numbers = true)]
    dt: Option<f64>,
    /// Integrator instead of the scenario's.
    #[arg(long, value_enum)]
    integrator: Option<IntegratorArg>,
    /// Framework instead of the scenario's.
    #[arg(long, value_enum)]
    framework: Option<FrameworkArg>,
    /// The batched backends' scalar [default: f64 on the CPU; on the GPU f64 for centralized
    /// runs where the adapter has it, f32 otherwise].
    #[arg(long, value_enum)]
    precision: Option<PrecisionArg>,
}

impl SettingsArgs {
    /// The run options these settings give on `backend`.
    fn options(self, backend: Backend) -> RunOptions {
        RunOptions {
            framework: self.framework.map(Into::into),
            integrator: self.integrator.map(Into::into),
            dt: self.dt,
            duration: self.duration,
            backend,
            precision: self.precision.map(Into::into),
            ..Default::default()
        }
    }
}

/// A study's sigmas from the command line, over its file's `[montecarlo]` table.
#[derive(clap::Args, Clone, Copy)]
struct NoiseArgs {
    /// σ of every initial position coordinate, m [default: the file's, else 0].
    #[arg(long, value_name = "M")]
    position_sigma: Option<f64>,
    /// σ of every initial velocity coordinate, m/s [default: the file's, else 0].
    #[arg(long, value_name = "M/S")]
    velocity_sigma: Option<f64>,
    /// σ of every fixed goal's coordinates, m [default: the file's, else 0].
    #[arg(long, value_name = "M")]
    goal_sigma: Option<f64>,
    /// σ of the noise on every position the leaves see, drawn each step, m [default: the
    /// file's, else 0].
    #[arg(long, value_name = "M")]
    sensing_sigma: Option<f64>,
}

impl NoiseArgs {
    fn noise(&self) -> swarm_rmp::scenario::Noise {
        let Self { position_sigma, velocity_sigma, goal_sigma, sensing_sigma } = *self;
        swarm_rmp::scenario::Noise { position_sigma, velocity_sigma, goal_sigma, sensing_sigma }
    }
}

/// The size of a sized built-in (`circle-swap`, `random-goals`).
#[derive(clap::Args, Clone, Copy)]
struct SizeArgs {
    /// Robots of a sized built-in (circle-swap, random-goals) [default: its own].
    #[arg(long)]
    robots: Option<usize>,
    /// Seed of a sized built-in's random layout (random-goals) [default: 1].
    #[arg(long)]
    seed: Option<u64>,
}

/// The benchmark's swarm.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WorkloadArg {
    /// `workload::grid_swarm`.
    Swarm,
    /// `workload::peer_swarm`.
    Peer,
}

impl From<FrameworkArg> for Framework {
    fn from(f: FrameworkArg) -> Self {
        match f {
            FrameworkArg::Centralized => Framework::Centralized,
            FrameworkArg::Decentralized => Framework::Decentralized,
        }
    }
}

impl From<IntegratorArg> for Integrator {
    fn from(i: IntegratorArg) -> Self {
        match i {
            IntegratorArg::Euler => Integrator::Euler,
            IntegratorArg::Rk4 => Integrator::Rk4,
        }
    }
}

fn io_error(source: std::io::Error) -> Error {
    Error::Io { path: "standard output".into(), source }
}

pub fn main() -> Result<()> {
    let cli = Cli::parse();
    // `SWARM_RMP_PARSE_ONLY=1`: check a command line (a script's, the manual's) and stop.
    if std::env::var_os("SWARM_RMP_PARSE_ONLY").is_some_and(|v| v == "1") {
        return Ok(());
    }
    if let Some(threads) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads.get())
            .build_global()
            .map_err(|e| Error::Invalid { what: "--threads".into(), message: e.to_string() })?;
    }
    let mut stdout = std::io::stdout().lock();
    match cli.command {
        Command::View { dir, scenario, open } => {
            let html = swarm_rmp::viewer::html_for_run_dir(&dir, scenario.as_deref()).map_err(|e| match e {
                Error::Invalid { what, message } if what == "run directory" => {
                    Error::Invalid { what, message: format!("{message} (give it with --scenario FILE)") }
                }
                e => e,
            })?;
            let path = dir.join("viewer.html");
            files::write_file(&path, html.as_bytes())?;
            eprintln!("wrote {}", path.display());
            if open {
                open_in_browser(&path);
            }
        }
        Command::List => {
            for (name, _) in BUILTINS {
                let description = Scenario::builtin(name)?.description.unwrap_or_default();
                writeln!(stdout, "{name:32} {description}").map_err(io_error)?;
            }
            for (name, description, _) in SIZED {
                let description = swarm_rmp::frontend::render(description, swarm_rmp::frontend::Frontend::Command);
                writeln!(stdout, "{name:32} {description}").map_err(io_error)?;
            }
        }
        Command::Montecarlo {
            scenario,
            rollouts,
            seed,
            backend,
            batch,
            out,
            shard,
            quiet,
            robots,
            layout_seed,
            keep,
            replay,
            noise,
            settings,
        } => {
            let mut scenario = Scenario::find_sized(&scenario, robots, layout_seed).map_err(|e| match e {
                // Here the layout's seed is --layout-seed (--seed is the study's).
                Error::Invalid { what, message } if what == param("seed") => Error::Invalid {
                    what: param("layout_seed"),
                    message: message.replace(&param("seed"), &param("layout_seed")),
                },
                other => other,
            })?;
            scenario.set_noise(&noise.noise())?;
            let request = montecarlo::Request {
                scenario,
                seed,
                rollouts,
                shard: shard.unwrap_or((0, 1)),
                options: settings.options(backend.into()),
                batch,
                out,
                quiet,
                keep,
                replay,
                sizes: (robots, layout_seed),
            };
            writeln!(stdout, "{}", montecarlo::run(request)?).map_err(io_error)?;
        }
        Command::Merge { dirs, out } => {
            writeln!(stdout, "{}", montecarlo::merge(&dirs, &out)?).map_err(io_error)?;
        }
        Command::Devices => {
            let adapters = swarm_rmp::gpu::adapters()?;
            if adapters.is_empty() {
                let message = match std::env::var("WGPU_ADAPTER_NAME") {
                    Ok(name) => format!("WGPU_ADAPTER_NAME={name:?} matches no adapter"),
                    Err(_) => "wgpu found no adapter".into(),
                };
                return Err(Error::NoAdapter { message });
            }
            for (a, f64) in adapters {
                let solve = if f64 { "float64" } else { "float32 only, no float64" };
                writeln!(
                    stdout,
                    "{} ({:?}, {:?}; driver {} {}; {solve})",
                    a.name, a.backend, a.device_type, a.driver, a.driver_info
                )
                .map_err(io_error)?;
            }
        }
        Command::Bench {
            robots,
            workload,
            scenario,
            pairs_per_robot,
            framework,
            backend,
            integrator,
            precision,
            plot,
        } => {
            let frameworks = match framework {
                FrameworkChoice::Centralized => vec![Framework::Centralized],
                FrameworkChoice::Decentralized => vec![Framework::Decentralized],
                FrameworkChoice::Both => vec![Framework::Decentralized, Framework::Centralized],
            };
            let backends: Vec<Backend> = backend.into_iter().map(Into::into).collect();
            let plan = bench::Plan {
                workload,
                scenario: scenario.clone(),
                pairs_per_robot: pairs_per_robot.unwrap_or(if workload == WorkloadArg::Peer { 20 } else { 16 }),
                integrator: integrator.map_or(
                    if workload == WorkloadArg::Peer || scenario.is_some() {
                        Integrator::Euler
                    } else {
                        Integrator::Rk4
                    },
                    Into::into,
                ),
                frameworks,
                backends,
                precision: precision.map(Into::into),
                plot,
            };
            bench::run(&robots, &plan, &mut stdout)?;
        }
        Command::Show { name, size } => {
            let text = Scenario::builtin_text(&name, size.robots, size.seed)?;
            write!(stdout, "{text}").map_err(io_error)?;
        }
        Command::Accel { scenario, size, framework, backend, precision } => {
            let scenario = Scenario::find_sized(&scenario, size.robots, size.seed)?;
            let framework =
                scenario.run_framework(&RunOptions { framework: framework.map(Into::into), ..Default::default() })?;
            let (a, quality) = scenario.initial_solve_on(framework, backend.into(), precision.map(Into::into))?;
            write!(stdout, "{}", text::acceleration_csv(&a, scenario.dim)).map_err(io_error)?;
            if let (Some(q), Framework::Centralized) = (quality, framework) {
                eprintln!(
                    "centralized solve: {} rounds, relative residual {:.3e}, condition estimate {:.3e}, error bound {:.3e} (SPEC §4.2)",
                    q.rounds, q.residual, q.condition, q.error_bound
                );
            }
        }
        Command::Run {
            scenario,
            size,
            out,
            settings,
            every,
            plot_every,
            backend,
            divergence_bound,
            gif,
            snapshots,
        } => {
            let scenario = Scenario::find_sized(&scenario, size.robots, size.seed)?;
            let options = RunOptions { every, plot_every, divergence_bound, ..settings.options(backend.into()) };
            let config = scenario.sim_config(&options)?;
            let overrides = swarm_rmp::outputs::overrides(&options, size.robots, size.seed);
            let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
            if let Some(n) = snapshots.filter(|n| !swarm_rmp::plot::PANELS.contains(n)) {
                return Err(Error::Invalid {
                    what: param("snapshots"),
                    message: format!("{n} panels: a snapshots figure has 2 to 12"),
                });
            }
            let made = files::check_writable(&dir)?;
            let bar = indicatif::ProgressBar::new(config.steps as u64).with_message(scenario.name.clone());
            bar.set_style(
                indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} steps {elapsed}<{eta}")
                    .expect("valid template"),
            );
            let started = Instant::now();
            let run = scenario.run_keeping(&options, |k| {
                if k % 100 == 0 {
                    bar.set_position(k as u64)
                }
            });
            bar.finish_and_clear();
            let wall = started.elapsed().as_secs_f64();
            // A run that fails after keeping states beyond its start writes them, with the
            // failure, so that what led to it can be watched; the error is then the command's.
            let (run, outputs, failure) = match run {
                Ok(run) => {
                    let outputs = made.unless_failed(RunOutputs::new(&scenario, &options, overrides, &run, wall))?;
                    (run, outputs, None)
                }
                Err(stopped) => match scenario.partial_run(&stopped, config.dt).filter(|r| r.track.len() > 1) {
                    None => return made.unless_failed(Err(*stopped.error)),
                    Some(run) => {
                        let failure = stopped.error.render(swarm_rmp::frontend::Frontend::Plain);
                        let outputs = made
                            .unless_failed(RunOutputs::stopped(&scenario, &options, overrides, &run, wall, &failure))?;
                        (run, outputs, Some(*stopped.error))
                    }
                },
            };
            for w in &outputs.warnings {
                eprintln!("warning: {w}");
            }
            made.unless_failed(files::write_all(&dir, &outputs.files))?;
            let summary = outputs.summary;
            writeln!(stdout, "{summary}").map_err(io_error)?;
            eprintln!("{}", outputs.outcome);
            eprintln!(
                "wrote {}/{{trajectory.csv,trajectory.npz,summary.json,plot.svg,plot.png,viewer.html}}",
                dir.display()
            );
            if let Some(path) = gif {
                let framework = scenario.framework_name(scenario.run_framework(&options)?);
                let bytes = swarm_rmp::plot::gif(&scenario, &framework, &run.track)
                    .map_err(|message| Error::Invalid { what: "animation".into(), message })?;
                files::write_file(&path, &bytes)?;
                eprintln!("wrote {}", path.display());
            }
            if let Some(panels) = snapshots {
                let framework = scenario.framework_name(scenario.run_framework(&options)?);
                let svg = swarm_rmp::plot::snapshots_svg(&scenario, &framework, &run.track, panels);
                let png = swarm_rmp::plot::png(&svg)
                    .map_err(|message| Error::Invalid { what: "snapshots".into(), message })?;
                files::write_all(&dir, &[("snapshots.svg", svg.into_bytes()), ("snapshots.png", png.bytes)])?;
                eprintln!("wrote {}/{{snapshots.svg,snapshots.png}}", dir.display());
            }
            if let Some(error) = failure {
                return Err(error);
            }
        }
    }
    Ok(())
}

/// Opens `path` in the default browser, or says why it could not.
fn open_in_browser(path: &std::path::Path) {
    let opener = if cfg!(target_os = "macos") {
        ("open", vec![])
    } else if cfg!(windows) {
        ("cmd", vec!["/C", "start", ""])
    } else {
        ("xdg-open", vec![])
    };
    let status = std::process::Command::new(opener.0).args(&opener.1).arg(path).status();
    match status {
        Ok(s) if s.success() => {}
        Ok(s) => eprintln!("warning: {} {} exited with {s}; open the file yourself", opener.0, path.display()),
        Err(e) => eprintln!("warning: could not run {} ({e}); open {} yourself", opener.0, path.display()),
    }
}
