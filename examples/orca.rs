//! ORCA beside the RMP policy on the same robots and goals: the yardstick for crowds.
//!
//! Runs a 2-D sized built-in's policy with the paper's leaves, with the crowd leaves
//! (`docs/math.md` §3.2.2–4; on the CPU backend), with the crowd leaves less their
//! gyroscopic force, with it weighted by the cutoff's taper alone (§3.2.3's κ 1, the crowd
//! leaves' force before its anticipation) and with neither change to the goal (the paper's goal
//! gains `β = η = 1` at `dt` 0.01, the crowd leaves before their goal was critically damped;
//! the two ablations start from these too), and ORCA (van den Berg
//! et al., through the `dodgy_2d` crate, an independent implementation of RVO2's algorithm) from
//! the same starts to the same fixed goals for the same time, and prints one table: robots
//! home (within `GOAL_REACHED` of their goals at the end), the times at which half, 90 % and
//! all were home (and, on stderr beside the table, 99 %: the issue's share for large swarms),
//! the closest approach of any two robots, the mean path length over the straight-line
//! distance, and `∫ Σ|jerk|² dt`.
//!
//! ORCA's agents follow RVO2's `Circle` example scaled to the scenario: radius `d_S/2`, top
//! speed 1 m/s, the 16 nearest neighbours within 1.5 m, a time horizon of 2 s (`--horizon`),
//! the preferred velocity towards the goal (its full length within 1 m of it) with RVO2's
//! perturbation of up to 1e-4 m/s (drawn from the robot and the step, so runs repeat), and
//! positions advanced by `x += v dt` at `dt` 0.01 s (`--orca-dt`; the RMP policy runs at the
//! scenario's own `dt`).
//!
//! ```text
//! cargo run --release --example orca -- circle-swap --robots 250 --duration 60
//! cargo run --release --example orca -- random-goals --robots 1000 --duration 60
//! cargo run --release --example orca -- facing-lines --robots 250 --pictures docs/crowds
//! ```
//!
//! `--orca-only` runs ORCA alone (a large swarm's RMP runs take long; `swarm-rmp run` gives
//! their outcome), `--crowd-only` the crowd leaves and ORCA. `--pictures DIR` also draws each controller's crossing as `swarm-rmp run` draws a run
//! (`DIR/NAME-CONTROLLER.png`).

#[path = "common/orca.rs"]
mod common;

use common::Orca;
use nalgebra::{DVector, SVector};
use swarm_rmp::neighbours::{NeighbourLists, NeighbourSearch};
use swarm_rmp::scenario::{RunOptions, Size};
use swarm_rmp::sim::Sample;
use swarm_rmp::sim::GOAL_REACHED;
use swarm_rmp::{Goal, Scenario};

/// What one controller did on the crossing.
struct Outcome {
    /// Every [`PICTURE_EVERY`]-th state and the last, for its picture.
    track: Vec<Sample>,
    home: usize,
    arrivals: Arrivals,
    closest: f64,
    path_ratio: f64,
    jerk: f64,
}

/// The first times at which half, nine tenths, 99 % and all of the robots were home.
#[derive(Clone, Copy, Default)]
struct Arrivals {
    half: Option<f64>,
    most: Option<f64>,
    nearly_all: Option<f64>,
    all: Option<f64>,
}

/// Path lengths and homecomings accumulated over a run's states.
struct Tally {
    starts: Vec<[f64; 2]>,
    goals: Vec<[f64; 2]>,
    last: Vec<[f64; 2]>,
    path: Vec<f64>,
    arrivals: Arrivals,
}

impl Tally {
    fn new(starts: Vec<[f64; 2]>, goals: Vec<[f64; 2]>) -> Self {
        let n = starts.len();
        Self { last: starts.clone(), starts, goals, path: vec![0.0; n], arrivals: Arrivals::default() }
    }

    fn observe(&mut self, t: f64, x: &[[f64; 2]]) {
        for (k, p) in x.iter().enumerate() {
            self.path[k] += distance(*p, self.last[k]);
            self.last[k] = *p;
        }
        let home = self.home();
        let a = &mut self.arrivals;
        let shares = [(&mut a.half, 0.5), (&mut a.most, 0.9), (&mut a.nearly_all, 0.99), (&mut a.all, 1.0)];
        for (time, share) in shares {
            if time.is_none() && home as f64 >= share * x.len() as f64 {
                *time = Some(t);
            }
        }
    }

    fn home(&self) -> usize {
        self.last.iter().zip(&self.goals).filter(|(p, g)| distance(**p, **g) <= GOAL_REACHED).count()
    }

    fn path_ratio(&self) -> f64 {
        let ratios = self.path.iter().enumerate().map(|(k, l)| l / distance(self.starts[k], self.goals[k]).max(1e-9));
        ratios.sum::<f64>() / self.path.len() as f64
    }
}

/// The steps between the states a picture draws.
const PICTURE_EVERY: usize = 10;

fn sample(t: f64, x: &[[f64; 2]], v: &[[f64; 2]]) -> Sample {
    let flat = |p: &[[f64; 2]]| DVector::from_iterator(2 * p.len(), p.iter().flatten().copied());
    Sample { t, q: flat(x), qd: flat(v), headings: Vec::new() }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn points(q: &DVector<f64>) -> Vec<[f64; 2]> {
    q.as_slice().chunks_exact(2).map(|c| [c[0], c[1]]).collect()
}

/// ORCA from `starts` to `goals` for `steps` steps of `dt`.
fn run_orca(orca: &Orca, starts: &[[f64; 2]], goals: &[[f64; 2]], dt: f64, steps: usize) -> Outcome {
    let n = starts.len();
    let mut x = starts.to_vec();
    let mut v = vec![[0.0; 2]; n];
    let mut a_last: Option<Vec<[f64; 2]>> = None;
    let (mut jerk, mut closest) = (0.0, f64::INFINITY);
    let mut tally = Tally::new(starts.to_vec(), goals.to_vec());
    let mut search = NeighbourSearch::new(orca.range);
    let mut lists = NeighbourLists::default();
    let mut track = vec![sample(0.0, &x, &v)];
    for step in 0..steps {
        let positions: Vec<SVector<f64, 2>> = x.iter().map(|p| SVector::from(*p)).collect();
        search.search(&positions, &mut lists);
        let next = orca.velocities(&x, &v, goals, &lists, dt, step);
        let a: Vec<[f64; 2]> = (0..n).map(|k| [(next[k][0] - v[k][0]) / dt, (next[k][1] - v[k][1]) / dt]).collect();
        if let Some(last) = &a_last {
            jerk += (0..n)
                .map(|k| ((a[k][0] - last[k][0]) / dt).powi(2) + ((a[k][1] - last[k][1]) / dt).powi(2))
                .sum::<f64>()
                * dt;
        }
        a_last = Some(a);
        v = next;
        for k in 0..n {
            x[k] = [x[k][0] + v[k][0] * dt, x[k][1] + v[k][1] * dt];
        }
        for (i, j) in lists.pairs().map(|[i, j]| (i, j)) {
            closest = closest.min(distance(x[i], x[j]));
        }
        tally.observe((step + 1) as f64 * dt, &x);
        if (step + 1) % PICTURE_EVERY == 0 || step + 1 == steps {
            track.push(sample((step + 1) as f64 * dt, &x, &v));
        }
    }
    Outcome { track, home: tally.home(), arrivals: tally.arrivals, closest, path_ratio: tally.path_ratio(), jerk }
}

/// The scenario's own policy on the CPU backend.
fn run_rmp(scenario: &Scenario, duration: f64, goals: &[[f64; 2]]) -> swarm_rmp::Result<Outcome> {
    let options = RunOptions { duration: Some(duration), every: Some(1), ..Default::default() };
    let run = scenario.run(&options, |_| ())?;
    let mut tally = Tally::new(points(&scenario.positions), goals.to_vec());
    for sample in &run.samples[1..] {
        tally.observe(sample.t, &points(&sample.q));
    }
    let last = run.samples.len() - 1;
    let track = run.samples.iter().enumerate().filter(|(k, _)| k % PICTURE_EVERY == 0 || *k == last);
    Ok(Outcome {
        track: track.map(|(_, s)| s.clone()).collect(),
        home: tally.home(),
        arrivals: tally.arrivals,
        closest: run.metrics.min_pair_distance.unwrap_or(f64::INFINITY),
        path_ratio: tally.path_ratio(),
        jerk: run.metrics.jerk_integral,
    })
}

/// `png` (RGBA) again with a palette of 128 colours (NeuQuant, the `color_quant` crate): a
/// fifth of the bytes for a README, the plot's few colours and their antialiasing kept.
fn indexed(png: &[u8]) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let mut reader = png::Decoder::new(png).read_info()?;
    let mut rgba = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut rgba)?;
    if info.color_type != png::ColorType::Rgba {
        return Err(format!("expected an RGBA image, got {:?}", info.color_type).into());
    }
    let quant = color_quant::NeuQuant::new(10, 128, &rgba[..info.buffer_size()]);
    let indices: Vec<u8> = rgba[..info.buffer_size()].chunks_exact(4).map(|p| quant.index_of(p) as u8).collect();
    let map = quant.color_map_rgba();
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, info.width, info.height);
    encoder.set_color(png::ColorType::Indexed);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_palette(map.chunks_exact(4).flat_map(|c| [c[0], c[1], c[2]]).collect::<Vec<u8>>());
    encoder.set_trns(map.chunks_exact(4).map(|c| c[3]).collect::<Vec<u8>>());
    encoder.set_compression(png::Compression::Best);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&indices)?;
    writer.finish()?;
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let name = args.first().cloned().unwrap_or_else(|| "circle-swap".into());
    let robots = value("--robots").map(|s| s.parse()).transpose()?;
    let seed = value("--seed").map(|s| s.parse()).transpose()?;
    let scenario = Scenario::find_sized(&name, &Size::of(robots, seed))?;
    let paper = Scenario::find_sized(&name, &Size { robots, seed, paper_leaves: true })?;
    // The ablations start from the crowd leaves as they were before their goal was critically
    // damped (docs/math.md §3.2.2): the paper's goal gains `β = η = 1` and the bare metric floor
    // (no frequency bound, §3.2.5), stepped at 0.01 s. From there, the crowd leaves without
    // their gyroscopic pair force (§3.2.3), and with it weighted by the cutoff's taper alone
    // (κ 1, no anticipation, §3.2.4): what each adds.
    let text = Scenario::builtin_text(&name, &Size::of(robots, seed))?;
    if !text.contains("\nfrequency_bound = 200.0\n")
        || !text.contains("\ndt = 0.005\n")
        || !text.contains("\nbeta = 4.0\n")
    {
        return Err(format!(
            "{name}'s crowd leaves no longer step at 0.005 s bounding the barrier to 200 rad/s with β = η = 4"
        )
        .into());
    }
    let before: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("frequency_bound = "))
        .map(|l| match l {
            "beta = 4.0" => "beta = 1.0",
            "eta = 4.0" => "eta = 1.0",
            "dt = 0.005" => "dt = 0.01",
            _ => l,
        })
        .collect();
    let reparse = |lines: Vec<&str>, file: &str| Scenario::parse(&lines.join("\n"), file, &name);
    let paper_gains = reparse(before.clone(), "paper-goal-gains.toml")?;
    let keep = |line: &&&str| !line.starts_with("gyroscopic = ") && !line.starts_with("anticipation");
    let straight = reparse(before.iter().filter(keep).copied().collect(), "no-gyroscopic.toml")?;
    let tapered = before.iter().filter(|l| !l.starts_with("anticipation")).map(|l| {
        if l.starts_with("gyroscopic = ") {
            "gyroscopic = 1.0"
        } else {
            l
        }
    });
    let tapered = reparse(tapered.collect(), "tapered-gyroscopic.toml")?;
    if scenario.dim != 2 {
        return Err(format!("{name} is {}-D; this comparison runs 2-D ORCA", scenario.dim).into());
    }
    let duration = value("--duration").map(|s| s.parse()).transpose()?.unwrap_or(scenario.duration);
    let horizon = value("--horizon").map(|s| s.parse()).transpose()?.unwrap_or(2.0);
    let mut goals = vec![[f64::NAN; 2]; scenario.robots()];
    for (robot, goal) in scenario.goals() {
        let Goal::Fixed(g) = goal else {
            return Err(format!("robot {robot}'s goal moves; ORCA here needs fixed goals").into());
        };
        goals[robot] = [g[0], g[1]];
    }
    if let Some(robot) = goals.iter().position(|g| g[0].is_nan()) {
        return Err(format!("robot {robot} has no goal").into());
    }
    let safety = scenario.safety_distance().ok_or("the scenario has no collision avoidance")?;
    let orca = Orca { radius: safety / 2.0, max_speed: 1.0, neighbours: 16, range: 1.5, horizon };
    // ORCA steps at 0.01 s (`--orca-dt`) whatever the RMP policy's step: RVO2's own velocity
    // update depends on its step, and 0.01 s is where the comparison was first measured (at the
    // crowd leaves' 0.005 s ORCA is slower: all of facing-lines 250 home at 13.2 s, not 7.7 s).
    let orca_dt = value("--orca-dt").map(|s| s.parse()).transpose()?.unwrap_or(0.01);
    let steps = (duration / orca_dt).round() as usize;

    // `--orca-only`: ORCA's row alone (for swarms whose RMP runs take long).
    // A policy whose run fails (an explicit integrator can diverge on a stiff crowd) keeps its
    // row, with the failure said in place of its figures.
    // The crowd leaves' row names their κ as the built-in has it.
    let kappa = scenario.team().and_then(|t| t.neighbour_collision()).map_or(0.0, |nc| nc.leaf.gyroscopic);
    let crowd_label = format!("RMP, the crowd leaves (κ {kappa}, anticipating)");
    let mut rows: Vec<(&str, &str, Result<Outcome, String>)> = Vec::new();
    if !args.iter().any(|a| a == "--orca-only") {
        let policies = [
            ("RMP, the paper's leaves", "paper-leaves", &paper),
            (
                "RMP, the crowd leaves without κ (β = η = 1, dt 0.01, bare floor)",
                "crowd-leaves-without-gyroscopic",
                &straight,
            ),
            (
                "RMP, κ 1 within the cutoff (§3.2.3; β = η = 1, dt 0.01, bare floor)",
                "crowd-leaves-tapered-gyroscopic",
                &tapered,
            ),
            (
                "RMP, the crowd leaves with the paper's goal gains (β = η = 1, dt 0.01, bare floor)",
                "crowd-leaves-paper-goal-gains",
                &paper_gains,
            ),
            (crowd_label.as_str(), "crowd-leaves", &scenario),
        ];
        // `--crowd-only`: the crowd leaves' row and ORCA's (the others take long and do not
        // change with the crowd leaves' defaults).
        let crowd_only = args.iter().any(|a| a == "--crowd-only");
        for (label, file, s) in policies.into_iter().filter(|p| !crowd_only || p.1 == "crowd-leaves") {
            rows.push((label, file, run_rmp(s, duration, &goals).map_err(|e| e.to_string())));
        }
    }
    rows.push(("ORCA (dodgy_2d)", "orca", Ok(run_orca(&orca, &points(&scenario.positions), &goals, orca_dt, steps))));
    println!(
        "{} robots, {duration} s, RMP at dt {}; d_S {safety} m; ORCA at dt {orca_dt}: radius {} m, {} m/s, {} neighbours within {} m, horizon {} s",
        scenario.robots(),
        scenario.dt,
        orca.radius,
        orca.max_speed,
        orca.neighbours,
        orca.range,
        orca.horizon
    );
    println!("| controller | robots home | half home at | 90 % home at | all home at | closest approach | path / straight line | ∫Σ|jerk|² dt |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    if let Some(dir) = value("--pictures") {
        // Each controller's crossing drawn as `swarm-rmp run` draws a run, as a PNG thumbnail
        // (0.6 pixels per unit, a tenth of the plot's pixels, in 128 colours: for a README).
        std::fs::create_dir_all(&dir)?;
        for (label, file, o) in rows.iter().filter_map(|(l, f, o)| Some((l, f, o.as_ref().ok()?))) {
            let png = swarm_rmp::plot::png_at(&swarm_rmp::plot::svg(&scenario, label, &o.track), 0.6)?;
            let path = std::path::Path::new(&dir).join(format!("{name}-{file}.png"));
            std::fs::write(&path, indexed(&png.bytes)?)?;
            eprintln!("wrote {}", path.display());
        }
    }
    for (label, _, o) in rows {
        let o = match o {
            Ok(o) => o,
            Err(e) => {
                println!("| {label} | failed: {e} | | | | | | |");
                continue;
            }
        };
        let at = |time: Option<f64>| time.map_or_else(|| "never".into(), |t| format!("{t:.2} s"));
        println!(
            "| {label} | {} / {} | {} | {} | {} | {:.4} m | {:.3} | {:.3e} |",
            o.home,
            scenario.robots(),
            at(o.arrivals.half),
            at(o.arrivals.most),
            at(o.arrivals.all),
            o.closest,
            o.path_ratio,
            o.jerk
        );
        // The issue's share for large swarms (99 % home), beside the table.
        eprintln!("{label}: 99 % home at {}", at(o.arrivals.nearly_all));
    }
    Ok(())
}
