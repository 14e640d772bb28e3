//! The batched run loop, written once for a run (one copy; any error stops it) and a Monte
//! Carlo batch (its copies in parts, a backend each; a failure ends only its copy): configure
//! and observe every part, step them together from readback to readback, read each copy's
//! flags and state at each, and finish with the Lyapunov function's last evaluation and each
//! copy's report.

use nalgebra::DVector;
use rayon::prelude::*;

use super::backend::{failures, BatchBackend, SolveQuality};
use super::params::RunParams;
use super::report::CopyReport;
use super::schedule::Pass;
use crate::error::{Error, Result};
use crate::run::{check_divergence, SimConfig};
use crate::team::Framework;

/// A batched run in progress over its parts, each a backend for some of its copies.
pub struct BatchRun<'a> {
    parts: Vec<&'a mut dyn BatchBackend>,
    framework: Framework,
    config: SimConfig,
    /// Whether the run monitors the Lyapunov function (so it ends with one more evaluation).
    monitor: bool,
    done: usize,
    quality: SolveQuality,
}

/// One copy at a readback: what its flags say and where it is.
pub struct CopyAt {
    /// Its flags' error (a centralized solve not trusted, a singular metric), if any.
    pub flag: Option<Error>,
    /// Its positions, flat.
    pub q: DVector<f64>,
    /// Its velocities, flat.
    pub qd: DVector<f64>,
    /// Each robot's heading and commands, where the team has headings (`Sample::headings`).
    pub headings: Vec<[f64; 3]>,
}

/// Every copy of every part at a readback, in order.
pub struct Readback {
    /// The steps since the last readback as a message says them ("in steps 11–20 (…)").
    pub when: String,
    /// Each copy, in the order of the parts and of their copies.
    pub copies: Vec<CopyAt>,
}

/// A copy at the end of a run: what its backend accumulated, and its final positions.
pub struct Finished {
    /// Its metrics as the backend accumulated them.
    pub report: CopyReport,
    /// Its final positions, flat.
    pub q: DVector<f64>,
}

impl CopyAt {
    /// Its failure at a readback after `step` steps: its flags' error in `context` (the
    /// readback's steps, and its copy where that matters), else a diverging state.
    pub fn failure(&mut self, context: &str, config: &SimConfig, step: usize) -> Option<Error> {
        match self.flag.take() {
            Some(e) => Some(e.during(context)),
            None => check_divergence(config, &self.q, &self.qd, step).err(),
        }
    }
}

impl<'a> BatchRun<'a> {
    /// Configures every part for `framework` and `config` and observes its first state.
    pub fn begin(mut parts: Vec<&'a mut dyn BatchBackend>, framework: Framework, config: &SimConfig) -> Result<Self> {
        let mut monitor = false;
        for backend in parts.iter_mut() {
            let run = RunParams::for_run(backend.layout(), framework, config);
            backend.configure(&run)?;
            backend.run_passes(&[Pass::Observe])?;
            monitor = run.monitor;
        }
        Ok(Self { parts, framework, config: *config, monitor, done: 0, quality: SolveQuality::default() })
    }

    /// The steps done.
    pub fn done(&self) -> usize {
        self.done
    }

    /// The worst centralized solve so far (zero for the forest).
    pub fn quality(&self) -> SolveQuality {
        self.quality
    }

    /// Steps every part to step `next` (in parallel where there are several) and reads each
    /// copy back; `reading` says when the flags are read ("every 100 steps"), for messages. An
    /// error where a backend's neighbour lists ran out of room.
    pub fn advance(&mut self, next: usize, reading: &str) -> Result<Readback> {
        let steps = next - self.done;
        match self.parts.as_mut_slice() {
            [one] => one.step(steps)?,
            parts => parts.par_iter_mut().try_for_each(|backend| backend.step(steps))?,
        }
        let when = steps_words(self.done, next, self.config.dt, reading);
        let mut copies = Vec::new();
        for backend in self.parts.iter_mut() {
            let (flags, worst) = failures(&mut **backend, self.framework)?;
            self.quality = self.quality.max(worst);
            let (x, v) = backend.states()?;
            let headings = backend.headings()?;
            let layout = backend.layout();
            let n = layout.robots;
            copies.extend(flags.into_iter().enumerate().map(|(b, flag)| CopyAt {
                flag,
                q: layout.copy_of(&x, b),
                qd: layout.copy_of(&v, b),
                headings: headings.get(b * n..(b + 1) * n).map_or(Vec::new(), <[_]>::to_vec),
            }));
        }
        self.done = next;
        Ok(Readback { when, copies })
    }

    /// Ends the run: where it monitors the Lyapunov function, one more evaluation and monitor
    /// pass at the final state; then each part's copies, in order.
    pub fn finish(self) -> Result<Vec<Vec<Finished>>> {
        let mut finished = Vec::with_capacity(self.parts.len());
        for backend in self.parts {
            if self.monitor {
                let mut last = Pass::evaluation(self.framework).to_vec();
                last.push(Pass::Monitor);
                backend.run_passes(&last)?;
            }
            let reports = backend.report()?;
            let (x, _) = backend.states()?;
            let layout = backend.layout();
            let copies =
                reports.into_iter().enumerate().map(|(b, report)| Finished { report, q: layout.copy_of(&x, b) });
            finished.push(copies.collect());
        }
        Ok(finished)
    }
}

/// Steps `done + 1` to `next` of `dt` as a message says them, where flags are read `reading`:
/// "in step 5 (t = 0.04 s)" for one, else "in steps 1–100 (t = 0–0.99 s; flags are read …)".
fn steps_words(done: usize, next: usize, dt: f64, reading: &str) -> String {
    let t = |k: usize| k as f64 * dt;
    match next - done {
        1 => format!("in step {next} (t = {} s)", t(done)),
        _ => format!(
            "in steps {}\u{2013}{next} (t = {}\u{2013}{} s; flags are read {reading})",
            done + 1,
            t(done),
            t(next - 1)
        ),
    }
}
