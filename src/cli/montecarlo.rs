//! The `montecarlo` and `merge` commands: a study's rollouts with a progress bar, stopped
//! cleanly by Ctrl-C (the finished batches are written, marked incomplete), and shards merged.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use swarm_rmp::frontend::param;
use swarm_rmp::montecarlo::{KeptRun, Results, Study};
use swarm_rmp::outputs::{self, files as output};
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::{Error, Result, Scenario};

use super::{io_error, BackendArg, NoiseArgs, SettingsArgs};

/// `K/N` of `--shard`.
pub fn parse_shard(text: &str) -> std::result::Result<(u32, u32), String> {
    let (k, n) = text.split_once('/').ok_or_else(|| format!("expected K/N (as 0/4), got `{text}`"))?;
    let (k, n): (u32, u32) = (
        k.trim().parse().map_err(|_| format!("K of K/N is not a number: `{k}`"))?,
        n.trim().parse().map_err(|_| format!("N of K/N is not a number: `{n}`"))?,
    );
    if n == 0 || k >= n {
        return Err(format!("K/N needs 0 <= K < N, got {k}/{n}"));
    }
    Ok((k, n))
}

/// The `montecarlo` command's arguments.
#[derive(clap::Args)]
pub struct MontecarloArgs {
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
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(u32, u32)>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Robots of a sized built-in (circle-swap, random-goals, sphere-swap, crossing-flows,
    /// facing-lines, mixed-densities) [default: its own].
    #[arg(long)]
    robots: Option<usize>,
    /// Seed of a sized built-in's random layout (random-goals) [default: 1].
    #[arg(long)]
    layout_seed: Option<u64>,
    /// A sized built-in with the paper's goal-swap leaves, not the crowd leaves (they jam a
    /// crowd: the comparison's baseline).
    #[arg(long)]
    paper_leaves: bool,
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
}

/// Runs the study (or the replay) `args` asks for, its summary to `stdout`.
pub fn command(args: MontecarloArgs, stdout: &mut impl std::io::Write) -> Result<()> {
    let MontecarloArgs {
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
        paper_leaves,
        keep,
        replay,
        noise,
        settings,
    } = args;
    let size = swarm_rmp::scenario::Size { robots, seed: layout_seed, paper_leaves };
    let mut scenario = Scenario::find_sized(&scenario, &size).map_err(|e| match e {
        // Here the layout's seed is --layout-seed (--seed is the study's).
        Error::Invalid { what, message } if what == param("seed") => Error::Invalid {
            what: param("layout_seed"),
            message: message.replace(&param("seed"), &param("layout_seed")),
        },
        other => other,
    })?;
    scenario.set_noise(&noise.noise())?;
    let request = Request {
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
        size,
    };
    writeln!(stdout, "{}", run(request)?).map_err(io_error)?;
    Ok(())
}

/// A study to run from the command line.
pub struct Request {
    pub scenario: Scenario,
    pub seed: u64,
    pub rollouts: u32,
    pub shard: (u32, u32),
    pub options: RunOptions,
    pub batch: Option<usize>,
    pub out: Option<PathBuf>,
    pub quiet: bool,
    /// Keep the trajectories of this many of the worst rollouts ([`worst`]).
    pub keep: usize,
    /// Rerun only this rollout, writing its run directory.
    pub replay: Option<u32>,
    /// The sized built-in's robots, layout seed and leaves, as a run's summary records them.
    pub size: swarm_rmp::scenario::Size,
}

/// Runs `request`, writes its results and returns its summary as JSON.
pub fn run(request: Request) -> Result<String> {
    let scenario = &request.scenario;
    if request.rollouts == 0 {
        return Err(Error::Invalid { what: "--rollouts".into(), message: "must be at least 1".into() });
    }
    let study = Study {
        scenario,
        seed: request.seed,
        rollouts: request.rollouts,
        shard: request.shard,
        options: request.options,
        batch: request.batch,
    };
    if let Some(r) = request.replay {
        let dir =
            request.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("{}-rollout-{r}", scenario.name)));
        let made = output::check_writable(&dir)?;
        // A rollout that fails is written up to its failure, then its error is the command's.
        let ((_, _, outputs), failure) =
            made.unless_failed(study.replay_to_failure(r, overrides(&study, &request.size)))?;
        made.unless_failed(output::write_all(&dir, &outputs.files))?;
        eprintln!("rollout {r}: {}", outputs.outcome);
        eprintln!(
            "wrote {}/{{trajectory.csv,trajectory.npz,summary.json,plot.svg,plot.png,viewer.html}}",
            dir.display()
        );
        return match failure {
            Some(error) => Err(error),
            None => Ok(outputs.summary),
        };
    }
    let dir = request.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("{}-montecarlo", scenario.name)));
    let made = output::check_writable(&dir)?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // A second handler cannot be set (tests run commands in one process): then Ctrl-C ends
    // the process as it would without one.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    let shard = study.range();
    let bar =
        if request.quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(shard.len() as u64) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} rollouts {per_sec} {elapsed}<{eta}")
            .expect("valid template"),
    );
    bar.set_message(scenario.name.clone());
    let results = study.run(|done| bar.set_position(done as u64), &stop);
    bar.finish_and_clear();
    let results = made.unless_failed(results)?;
    if !results.summary.complete {
        eprintln!(
            "interrupted: writing the {} of {} rollouts that finished (\"complete\": false)",
            results.rows.len(),
            shard.len()
        );
    }
    let kept = study.keep(&results, request.keep, &overrides(&study, &request.size));
    for warning in kept.iter().filter_map(KeptRun::warning) {
        eprintln!("warning: {warning}");
    }
    made.unless_failed(write(&dir, &results, &kept))
}

/// What a kept or replayed rollout's summary records of the study's flags.
fn overrides(study: &Study, size: &swarm_rmp::scenario::Size) -> serde_json::Value {
    outputs::overrides(&study.options, size)
}

/// Merges the results in `dirs` into `out`; returns the merged summary as JSON.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<String> {
    let parts = dirs.iter().map(|d| Ok((d.display().to_string(), Results::read(d)?))).collect::<Result<Vec<_>>>()?;
    let merged = Results::merge(parts)?;
    for w in merged.warnings() {
        eprintln!("warning: {w}");
    }
    let made = output::check_writable(out)?;
    made.unless_failed(write(out, &merged, &[]))
}

/// The study's files and its `study.html` with its `kept` rollouts, each in its directory.
fn write(dir: &Path, results: &Results, kept: &[KeptRun]) -> Result<String> {
    swarm_rmp::montecarlo::keep::write(dir, results, kept)?;
    let st = &results.summary.statistics;
    eprintln!(
        "{} rollouts: {:.1} % succeeded (95 % Wilson {:.1}\u{2013}{:.1} %), {:.1} % collided, {} failed",
        st.rollouts,
        100.0 * st.success_probability,
        100.0 * st.success_ci95[0],
        100.0 * st.success_ci95[1],
        100.0 * st.collision_probability,
        st.failures
    );
    eprintln!("wrote {}/{{rollouts.csv,summary.json,histograms.svg,study.html}}", dir.display());
    Ok(serde_json::to_string(&results.summary).expect("a summary serializes"))
}
