//! One rollout's result, as a row of `rollouts.csv`: its index, its varied parameters and its
//! metrics, every number written in the shortest form that reads back to the same bits (so
//! shards merged are rows identical to one run's), an empty cell for "none".

use std::io::{Read, Write};

use crate::error::{Error, Result};

/// One rollout's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The rollout's index in the study, from 0.
    pub index: u32,
    /// Its varied parameters, one per `[[montecarlo.vary]]` entry.
    pub parameters: Vec<f64>,
    /// The closest approach of two robots sharing a pair leaf (or within a cutoff), metres.
    pub min_pair_distance: Option<f64>,
    /// The time of the first state with a pair (or a robot and an obstacle) inside its safety
    /// distance, s.
    pub first_collision_time: Option<f64>,
    /// Distinct pairs (and robot–obstacle leaves) that came inside their safety distance.
    pub collisions: Option<usize>,
    /// The worst relative formation edge error over the run.
    pub max_edge_error: Option<f64>,
    /// The worst relative edge error at the end.
    pub final_edge_error: Option<f64>,
    /// The largest distance of a goal robot from its goal at the end, metres.
    pub final_goal_error: Option<f64>,
    /// The fraction of goal robots within 0.05 m of their goal at the end.
    pub goals_reached: Option<f64>,
    /// The first time at which every goal robot was within 0.05 m of its goal, s.
    pub time_to_goals: Option<f64>,
    /// The largest rise of the Lyapunov function between steps, where it applies.
    pub lyapunov_max_increase: Option<f64>,
    /// Why the rollout failed (divergence, a singular metric, an untrusted solve); its metrics
    /// after that are not kept.
    pub failure: Option<String>,
}

/// The metric columns after the index and the parameters.
const METRICS: [&str; 10] = [
    "min_pair_distance",
    "first_collision_time",
    "collisions",
    "max_edge_error",
    "final_edge_error",
    "final_goal_error",
    "goals_reached",
    "time_to_goals",
    "lyapunov_max_increase",
    "failure",
];

/// The header of a study whose varied parameters are named `parameters`.
pub fn header(parameters: &[String]) -> Vec<String> {
    let metrics = METRICS.iter().map(|m| m.to_string());
    std::iter::once("index".to_string()).chain(parameters.iter().cloned()).chain(metrics).collect()
}

fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

impl Row {
    fn cells(&self) -> Vec<String> {
        let mut cells = vec![self.index.to_string()];
        cells.extend(self.parameters.iter().map(|p| p.to_string()));
        cells.extend([
            cell(self.min_pair_distance),
            cell(self.first_collision_time),
            self.collisions.map_or(String::new(), |c| c.to_string()),
            cell(self.max_edge_error),
            cell(self.final_edge_error),
            cell(self.final_goal_error),
            cell(self.goals_reached),
            cell(self.time_to_goals),
            cell(self.lyapunov_max_increase),
            self.failure.clone().unwrap_or_default(),
        ]);
        cells
    }

    /// Whether a collision was seen before the end (or the failure).
    pub fn collided(&self) -> bool {
        self.first_collision_time.is_some() || self.collisions.unwrap_or(0) > 0
    }

    /// A success: no failure, no collision, and every goal robot at its goal at the end.
    pub fn succeeded(&self) -> bool {
        self.failure.is_none() && !self.collided() && self.goals_reached.is_none_or(|g| g == 1.0)
    }
}

/// Writes `rows` under `header` as CSV.
pub fn write(out: impl Write, header: &[String], rows: &[Row]) -> Result<()> {
    let mut csv = csv::Writer::from_writer(out);
    let io = |e: csv::Error| Error::Invalid { what: "rollouts.csv".into(), message: e.to_string() };
    csv.write_record(header).map_err(io)?;
    for row in rows {
        csv.write_record(row.cells()).map_err(io)?;
    }
    csv.flush().map_err(|e| io(e.into()))
}

/// Reads a `rollouts.csv`: its varied parameters' names and its rows. `source` names it in
/// errors.
pub fn read(input: impl Read, source: &str) -> Result<(Vec<String>, Vec<Row>)> {
    let bad = |line: usize, message: String| Error::Invalid { what: format!("{source}, line {line}"), message };
    let mut csv = csv::Reader::from_reader(input);
    let head: Vec<String> = csv.headers().map_err(|e| bad(1, e.to_string()))?.iter().map(String::from).collect();
    let parameters = head.len().checked_sub(1 + METRICS.len()).ok_or_else(|| bad(1, "too few columns".into()))?;
    let names: Vec<String> = head[1..1 + parameters].to_vec();
    if head != header(&names) {
        return Err(bad(1, format!("not a rollouts.csv header: {}", head.join(","))));
    }
    let mut rows = Vec::new();
    for (k, record) in csv.records().enumerate() {
        let line = k + 2;
        let record = record.map_err(|e| bad(line, e.to_string()))?;
        let field = |c: usize| record.get(c).unwrap_or("");
        let number = |c: usize| -> Result<Option<f64>> {
            match field(c) {
                "" => Ok(None),
                text => text.parse().map(Some).map_err(|_| bad(line, format!("`{}` is not a number: {text}", head[c]))),
            }
        };
        let index = field(0).parse().map_err(|_| bad(line, format!("`index` is not a rollout index: {}", field(0))))?;
        let parameters = (1..=parameters)
            .map(|c| number(c)?.ok_or_else(|| bad(line, format!("`{}` is empty", head[c]))))
            .collect::<Result<_>>()?;
        let m = 1 + names.len();
        let collisions = match number(m + 2)? {
            Some(c) if c >= 0.0 && c.fract() == 0.0 => Some(c as usize),
            Some(c) => return Err(bad(line, format!("`collisions` is not a count: {c}"))),
            None => None,
        };
        rows.push(Row {
            index,
            parameters,
            min_pair_distance: number(m)?,
            first_collision_time: number(m + 1)?,
            collisions,
            max_edge_error: number(m + 3)?,
            final_edge_error: number(m + 4)?,
            final_goal_error: number(m + 5)?,
            goals_reached: number(m + 6)?,
            time_to_goals: number(m + 7)?,
            lyapunov_max_increase: number(m + 8)?,
            failure: Some(field(m + 9).to_string()).filter(|f| !f.is_empty()),
        });
    }
    Ok((names, rows))
}
