//! The `run` command: one simulation with a progress bar, its files written whole, its
//! outcome said; a run that fails after its first kept state writes the states before the
//! failure; on request its animation and its snapshots figure.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use swarm_rmp::frontend::param;
use swarm_rmp::outputs::{files, RunOutputs};
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::{Error, Result, Scenario};

use super::{io_error, BackendArg, SettingsArgs, SizeArgs};

/// The `run` command's arguments.
#[derive(clap::Args)]
pub struct RunArgs {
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
}

/// Runs `args`, the summary to `stdout`.
pub fn command(args: RunArgs, stdout: &mut impl Write) -> Result<()> {
    let RunArgs { scenario, size, out, settings, every, plot_every, backend, divergence_bound, gif, snapshots } = args;
    let scenario = Scenario::find_sized(&scenario, &size.size())?;
    let options = RunOptions { every, plot_every, divergence_bound, ..settings.options(backend.into()) };
    let config = scenario.sim_config(&options)?;
    let overrides = swarm_rmp::outputs::overrides(&options, &size.size());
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
    let (run, outputs, failure) =
        made.unless_failed(RunOutputs::ended(&scenario, &options, overrides, run, wall, 2))?;
    for w in &outputs.warnings {
        eprintln!("warning: {w}");
    }
    made.unless_failed(files::write_all(&dir, &outputs.files))?;
    let summary = outputs.summary;
    writeln!(stdout, "{summary}").map_err(io_error)?;
    eprintln!("{}", outputs.outcome);
    eprintln!("wrote {}/{{trajectory.csv,trajectory.npz,summary.json,plot.svg,plot.png,viewer.html}}", dir.display());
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
        let png = swarm_rmp::plot::png(&svg).map_err(|message| Error::Invalid { what: "snapshots".into(), message })?;
        files::write_all(&dir, &[("snapshots.svg", svg.into_bytes()), ("snapshots.png", png.bytes)])?;
        eprintln!("wrote {}/{{snapshots.svg,snapshots.png}}", dir.display());
    }
    if let Some(error) = failure {
        return Err(error);
    }
    Ok(())
}
