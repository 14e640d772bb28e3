//! Command-line parsing and the commands.

mod bench;
mod montecarlo;
mod run;

use bench::BenchArgs;
use montecarlo::MontecarloArgs;
use run::RunArgs;

use std::io::Write;
use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};
use swarm_rmp::batch::Precision;
use swarm_rmp::outputs::{files, text};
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
    Run(RunArgs),
    /// Run a scenario's randomized rollouts (its [montecarlo] table) in batches and write
    /// rollouts.csv, summary.json and histograms.svg.
    Montecarlo(MontecarloArgs),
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
    Bench(BenchArgs),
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
    /// Robots of a sized built-in (circle-swap, random-goals, sphere-swap, crossing-flows,
    /// facing-lines, mixed-densities) [default: its own].
    #[arg(long)]
    robots: Option<usize>,
    /// Seed of a sized built-in's random layout (random-goals) [default: 1].
    #[arg(long)]
    seed: Option<u64>,
    /// A sized built-in with the paper's goal-swap leaves, not the crowd leaves (they jam a
    /// crowd: the comparison's baseline).
    #[arg(long)]
    paper_leaves: bool,
}

impl SizeArgs {
    fn size(&self) -> swarm_rmp::scenario::Size {
        swarm_rmp::scenario::Size { robots: self.robots, seed: self.seed, paper_leaves: self.paper_leaves }
    }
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
        Command::List => list(&mut stdout),
        Command::Show { name, size } => {
            let text = Scenario::builtin_text(&name, &size.size())?;
            write!(stdout, "{text}").map_err(io_error)
        }
        Command::Run(args) => run::command(args, &mut stdout),
        Command::Montecarlo(args) => montecarlo::command(args, &mut stdout),
        Command::Merge { dirs, out } => writeln!(stdout, "{}", montecarlo::merge(&dirs, &out)?).map_err(io_error),
        Command::Devices => devices(&mut stdout),
        Command::View { dir, scenario, open } => view(&dir, scenario.as_deref(), open),
        Command::Bench(args) => bench::command(args, &mut stdout),
        Command::Accel { scenario, size, framework, backend, precision } => {
            accel(&scenario, size, framework, backend, precision, &mut stdout)
        }
    }
}

/// `list`: every built-in with its description.
fn list(stdout: &mut impl Write) -> Result<()> {
    for (name, _) in BUILTINS {
        let description = Scenario::builtin(name)?.description.unwrap_or_default();
        writeln!(stdout, "{name:32} {description}").map_err(io_error)?;
    }
    for (name, description, _) in SIZED {
        let description = swarm_rmp::frontend::render(description, swarm_rmp::frontend::Frontend::Command);
        writeln!(stdout, "{name:32} {description}").map_err(io_error)?;
    }
    Ok(())
}

/// `devices`: the adapters wgpu sees, or why there is none.
fn devices(stdout: &mut impl Write) -> Result<()> {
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
    Ok(())
}

/// `view`: the viewer of a run directory written earlier, opened on request.
fn view(dir: &std::path::Path, scenario: Option<&std::path::Path>, open: bool) -> Result<()> {
    let html = swarm_rmp::viewer::html_for_run_dir(dir, scenario).map_err(|e| match e {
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
    Ok(())
}

/// `accel`: the resolved accelerations at the start, as CSV, and the centralized solve's quality.
fn accel(
    scenario: &str,
    size: SizeArgs,
    framework: Option<FrameworkArg>,
    backend: BackendArg,
    precision: Option<PrecisionArg>,
    stdout: &mut impl Write,
) -> Result<()> {
    let scenario = Scenario::find_sized(scenario, &size.size())?;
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
