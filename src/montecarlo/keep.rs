//! The worst rollouts of a study kept to be watched: each rerun alone ([`Study::replay`]) into
//! a run's outputs, and all of them written beside the study as `rollout-R/` run directories
//! that `study.html` links — the same for the command (`--keep K`) and Python (`keep=K`).

use std::path::Path;

use super::page::Kept;
use super::{worst, Results, Row, Study};
use crate::frontend::Frontend;
use crate::outputs::{files, RunOutputs};
use crate::run::Run;
use crate::scenario::Scenario;

/// A kept rollout: its row, and its rerun (the drawn scenario, the run and its outputs, up to
/// its failure for one that failed), or why it has none (its replay could not begin).
pub struct KeptRun {
    /// Its row in the study.
    pub row: Row,
    /// The rerun, or why there is none.
    pub rerun: std::result::Result<(Scenario, Run, RunOutputs), String>,
}

impl KeptRun {
    /// Its run directory's name beside the study: `rollout-R`.
    pub fn dir(&self) -> String {
        format!("rollout-{}", self.row.index)
    }

    /// The warning a rollout that could not be kept gives: `rollout R was not kept: why`.
    pub fn warning(&self) -> Option<String> {
        self.rerun.as_ref().err().map(|why| format!("rollout {} was not kept: {why}", self.row.index))
    }

    /// What the study's page says of it.
    pub fn kept(&self) -> Kept {
        Kept { row: self.row.clone(), dir: self.rerun.as_ref().map(|_| self.dir()).map_err(Clone::clone) }
    }
}

impl Study<'_> {
    /// Rollout `r` rerun alone with the outputs of a run (`overrides` as a run's summary
    /// records them, [`crate::outputs::overrides`]), kept up to its failure where it fails (it
    /// failed in the study too): its outputs then are those of [`RunOutputs::stopped`], with
    /// the failure, and the error is returned beside them. An error before the run began has
    /// no outputs.
    pub fn replay_to_failure(
        &self,
        r: u32,
        overrides: serde_json::Value,
    ) -> crate::Result<((Scenario, Run, RunOutputs), Option<crate::Error>)> {
        let started = std::time::Instant::now();
        let (scenario, run) = self.replay_keeping(r)?;
        let wall = started.elapsed().as_secs_f64();
        let (run, outputs, failure) = RunOutputs::ended(&scenario, &self.options, overrides, run, wall, 1)?;
        Ok(((scenario, run, outputs), failure))
    }

    /// The `k` worst rollouts of `results` ([`worst`]), each rerun with its outputs; one that
    /// failed in the study is rerun up to its failure ([`Study::replay_to_failure`]).
    pub fn keep(&self, results: &Results, k: usize, overrides: &serde_json::Value) -> Vec<KeptRun> {
        // A rollout that failed in the study is rerun up to its failure, so that what led to it
        // can be watched.
        let rerun = |row: &Row| {
            self.replay_to_failure(row.index, overrides.clone())
                .map(|(rerun, _)| rerun)
                .map_err(|e| e.render(Frontend::Plain))
        };
        worst(&results.rows, k).into_iter().map(|row| KeptRun { row: row.clone(), rerun: rerun(row) }).collect()
    }
}

/// Writes `results` into `dir` with its `kept` rollouts: each kept rollout's run files into
/// `dir/rollout-R/`, then the study's own files, its `study.html` linking them; each
/// directory whole or not at all ([`files::write_all`]).
pub fn write(dir: &Path, results: &Results, kept: &[KeptRun]) -> crate::Result<()> {
    for k in kept {
        if let Ok((_, _, outputs)) = &k.rerun {
            files::write_all(&dir.join(k.dir()), &outputs.files)?;
        }
    }
    let pages: Vec<Kept> = kept.iter().map(KeptRun::kept).collect();
    files::write_all(dir, &results.files_with(&pages)?)
}
