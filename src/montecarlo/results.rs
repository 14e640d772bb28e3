//! A study's results as files (`rollouts.csv`, `summary.json`, `histograms.svg`), read back
//! from a directory, and merged from shards: the rows of every shard, checked to be of one
//! study and to cover it once, and the statistics recomputed from them (so merged shards equal
//! one run).

use std::path::Path;

use super::row::{self, Row};
use super::summary::{Identity, Summary};
use crate::error::{Error, Result};
use crate::plot::{histograms_svg, sensitivity_svg, Histogram, Scatter};
use crate::run::GOAL_REACHED;

/// A study's rows and summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    /// Its summary.
    pub summary: Summary,
    /// Its rows, by index.
    pub rows: Vec<Row>,
}

impl Results {
    /// The files of a results directory: `rollouts.csv`, `summary.json`, `histograms.svg`,
    /// `study.html` with the rollouts `kept` to be watched ([`super::page`]), and where
    /// parameters are varied `parameters.svg` ([`Results::sensitivity`]).
    pub fn files_with(&self, kept: &[super::page::Kept]) -> Result<Vec<(&'static str, Vec<u8>)>> {
        Ok([
            ("rollouts.csv", self.csv()?),
            ("summary.json", self.summary_json().into_bytes()),
            ("histograms.svg", self.histograms().into_bytes()),
            ("study.html", super::page::study_html(self, kept).into_bytes()),
        ]
        .into_iter()
        .chain(self.sensitivity().map(|svg| ("parameters.svg", svg.into_bytes())))
        .collect())
    }

    /// The files of a results directory with no rollout kept.
    pub fn files(&self) -> Result<Vec<(&'static str, Vec<u8>)>> {
        self.files_with(&[])
    }

    /// `rollouts.csv`: its header and one row per rollout.
    pub fn csv(&self) -> Result<Vec<u8>> {
        let mut csv = Vec::new();
        row::write(&mut csv, &row::header(&self.summary.identity.parameters), &self.rows)?;
        Ok(csv)
    }

    /// What a user would otherwise miss about the results: that they hold only part of the
    /// study (a shard, an interrupted run, or shards that do not cover it).
    pub fn warnings(&self) -> Vec<String> {
        let s = &self.summary;
        let part = s.statistics.rollouts < s.identity.study_rollouts as usize;
        let partial = format!(
            "the results hold {} of the study's {} rollouts (ranges {:?}){}",
            s.statistics.rollouts,
            s.identity.study_rollouts,
            s.rollout_ranges,
            if s.complete { "" } else { ": \"complete\": false" }
        );
        (part || !s.complete).then_some(partial).into_iter().collect()
    }

    /// `summary.json`.
    pub fn summary_json(&self) -> String {
        let mut json = serde_json::to_string_pretty(&self.summary).expect("a summary serializes");
        json.push('\n');
        json
    }

    /// Each varied parameter against the outcome ([`sensitivity_svg`]): the rollouts that did
    /// not fail at (drawn value, closest approach), by success; `None` where nothing is varied.
    pub fn sensitivity(&self) -> Option<String> {
        let s = &self.summary;
        if s.identity.parameters.is_empty() {
            return None;
        }
        let panels: Vec<Scatter> = s
            .identity
            .parameters
            .iter()
            .enumerate()
            .map(|(k, name)| Scatter {
                name: name.clone(),
                points: self
                    .rows
                    .iter()
                    .filter_map(|r| Some((*r.parameters.get(k)?, r.min_pair_distance?, r.succeeded())))
                    .collect(),
            })
            .collect();
        let title = format!("{}: varied parameters against the closest approach", s.identity.scenario);
        Some(sensitivity_svg(&title, &panels, s.identity.safety_distance))
    }

    /// The histograms of the closest approach (the safety distance marked), the final goal
    /// error (the 0.05 m of "reached" marked) and the time to the goals, over the rollouts that
    /// did not fail.
    pub fn histograms(&self) -> String {
        let kept = || self.rows.iter().filter(|r| r.failure.is_none());
        let panel = |name: &str, values: Vec<f64>, mark| Histogram { name: name.into(), values, mark };
        let s = &self.summary;
        let title = format!(
            "{}: {} rollouts on {} (seed {}), {:.1}% collided, {:.1}% succeeded",
            s.identity.scenario,
            s.statistics.rollouts,
            s.identity.backend,
            s.identity.seed,
            100.0 * s.statistics.collision_probability,
            100.0 * s.statistics.success_probability
        );
        histograms_svg(
            &title,
            &[
                panel(
                    "closest approach (m)",
                    kept().filter_map(|r| r.min_pair_distance).collect(),
                    s.identity.safety_distance.map(|d| (d, format!("safety distance {d} m"))),
                ),
                panel(
                    "final goal error (m)",
                    kept().filter_map(|r| r.final_goal_error).collect(),
                    Some((GOAL_REACHED, format!("reached: {GOAL_REACHED} m"))),
                ),
                panel("time to goals (s)", kept().filter_map(|r| r.time_to_goals).collect(), None),
            ],
        )
    }

    /// The results in directory `dir`, as [`Results::files`] wrote them.
    pub fn read(dir: &Path) -> Result<Self> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| Error::Io { path, source }
        };
        let (csv_path, json_path) = (dir.join("rollouts.csv"), dir.join("summary.json"));
        let summary = std::fs::read_to_string(&json_path).map_err(io(&json_path))?;
        let rows = std::fs::read(&csv_path).map_err(io(&csv_path))?;
        Self::parse(&rows, &summary, dir)
    }

    /// The results whose `rollouts.csv` and `summary.json` are `rows` and `summary` (as
    /// [`Results::files`] gives them), errors naming them as files of `dir`.
    pub fn parse(rows: &[u8], summary: &str, dir: &Path) -> Result<Self> {
        let (csv_path, json_path) = (dir.join("rollouts.csv"), dir.join("summary.json"));
        let summary: Summary = serde_json::from_str(summary).map_err(|e| Error::Invalid {
            what: json_path.display().to_string(),
            message: format!("not a Monte Carlo summary: {e}"),
        })?;
        let (names, rows) = row::read(rows, &csv_path.display().to_string())?;
        if names != summary.identity.parameters {
            return Err(Error::Invalid {
                what: csv_path.display().to_string(),
                message: format!("its parameters {names:?} are not its summary's {:?}", summary.identity.parameters),
            });
        }
        Ok(Self { summary, rows })
    }

    /// Shards of one study merged: their rows by index, which must not repeat; the statistics
    /// of the rows; wall time summed. Each part comes with the name errors give it.
    pub fn merge(parts: Vec<(String, Results)>) -> Result<Self> {
        let Some((first_name, first)) = parts.first() else {
            return Err(Error::Invalid { what: "merge".into(), message: "no results to merge".into() });
        };
        let identity: Identity = first.summary.identity.clone();
        let mut rows: Vec<Row> = Vec::new();
        let (mut wall, mut batch, mut complete) = (0.0, 0, true);
        for (name, part) in &parts {
            if part.summary.identity != identity {
                return Err(Error::Invalid {
                    what: name.clone(),
                    message: format!(
                        "not a shard of the same study as {first_name} (scenario, backend, framework, seed, rollouts, robots, steps, dt and varied parameters must all agree): {:?} against {:?}",
                        part.summary.identity, identity
                    ),
                });
            }
            rows.extend(part.rows.iter().cloned());
            wall += part.summary.wall_seconds;
            batch = batch.max(part.summary.batch);
            complete &= part.summary.complete;
        }
        rows.sort_by_key(|r| r.index);
        if let Some(w) = rows.windows(2).find(|w| w[0].index == w[1].index) {
            return Err(Error::Invalid {
                what: "merge".into(),
                message: format!("rollout {} is in more than one of the results (a shard merged twice?)", w[0].index),
            });
        }
        let covered = rows.len() == identity.study_rollouts as usize;
        let summary = Summary::new(identity, &rows, complete && covered, batch, first.summary.device.clone(), wall)?;
        Ok(Self { summary, rows })
    }
}
