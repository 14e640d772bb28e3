//! The viewer of a run directory written earlier: its states from `trajectory.csv`, its
//! figures and scenario from `summary.json` (a built-in is rebuilt from its name and the
//! sizes the summary records; a scenario file must be given).

use std::path::Path;

use nalgebra::DVector;
use serde_json::Value;

use crate::sim::Sample;
use crate::{Error, Result, Scenario};

/// The viewer of run directory `dir`, for `scenario` (read from the summary's name when
/// `None`).
pub fn html_for_run_dir(dir: &Path, scenario: Option<&Path>) -> Result<String> {
    let summary_path = dir.join("summary.json");
    let text =
        std::fs::read_to_string(&summary_path).map_err(|source| Error::Io { path: summary_path.clone(), source })?;
    let malformed = |message: String| Error::Scenario { source_name: summary_path.display().to_string(), message };
    let summary: Value = serde_json::from_str(&text).map_err(|e| malformed(format!("not JSON: {e}")))?;
    let scenario = match scenario {
        Some(path) => Scenario::load(path)?,
        None => {
            let name = summary
                .get("scenario")
                .and_then(Value::as_str)
                .ok_or_else(|| malformed("no \"scenario\" name".into()))?;
            let given = |key: &str| summary.get("overrides").and_then(|o| o.get(key));
            let size = |key: &str| given(key).and_then(Value::as_u64);
            let builtin = crate::scenario::BUILTINS.iter().any(|b| b.0 == name)
                || crate::scenario::SIZED.iter().any(|b| b.0 == name);
            if !builtin {
                return Err(Error::Invalid {
                    what: "run directory".into(),
                    message: format!(
                        "{} names scenario `{name}`, which is no built-in: the viewer needs the scenario file the run used",
                        summary_path.display()
                    ),
                });
            }
            let paper_leaves = given("paper_leaves").and_then(Value::as_bool).unwrap_or(false);
            let size =
                crate::scenario::Size { robots: size("robots").map(|r| r as usize), seed: size("seed"), paper_leaves };
            Scenario::find_sized(name, &size)?
        }
    };
    let recorded = summary.get("robots").and_then(Value::as_u64);
    if recorded.is_some_and(|r| r as usize != scenario.robots()) {
        return Err(Error::Dimension {
            what: format!("robots of scenario `{}` and of {}", scenario.name, summary_path.display()),
            expected: recorded.unwrap_or(0) as usize,
            got: scenario.robots(),
        });
    }
    let samples = read_trajectory(&dir.join("trajectory.csv"), scenario.dim, scenario.robots())?;
    let framework = summary.get("framework").and_then(Value::as_str).unwrap_or("?");
    let title = format!("{} ({framework})", scenario.name);
    Ok(super::html(&scenario, &title, &samples, &summary))
}

/// The states of a `trajectory.csv` (`t,robot,x,y[,z],vx,vy[,vz]`, and `heading,v,omega` in a
/// team with headings) of `robots` robots in `R^dim`: every time's rows in robot order.
pub fn read_trajectory(path: &Path, dim: usize, robots: usize) -> Result<Vec<Sample>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    let name = path.display().to_string();
    let bad = |line: usize, message: String| Error::Scenario {
        source_name: name.clone(),
        message: format!("line {line}: {message}"),
    };
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, h)| h).unwrap_or("");
    let headed = header.ends_with(",heading,v,omega");
    let columns = 2 + 2 * dim + if headed { 3 } else { 0 };
    if header.split(',').count() != columns {
        return Err(bad(1, format!("expected {columns} columns for {dim}-D robots, found the header `{header}`")));
    }
    let mut samples: Vec<Sample> = Vec::new();
    let mut expected = 0;
    for (k, line) in lines {
        let line_number = k + 1;
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != columns {
            return Err(bad(line_number, format!("expected {columns} values, found {}", fields.len())));
        }
        let number = |s: &str| s.parse::<f64>().map_err(|_| bad(line_number, format!("`{s}` is not a number")));
        let t = number(fields[0])?;
        let robot: usize =
            fields[1].parse().map_err(|_| bad(line_number, format!("`{}` is not a robot index", fields[1])))?;
        if robot != expected {
            return Err(bad(line_number, format!("robot {robot} where robot {expected} of {robots} was expected")));
        }
        if robot == 0 {
            let headings = if headed { vec![[0.0; 3]; robots] } else { Vec::new() };
            samples.push(Sample { t, q: DVector::zeros(dim * robots), qd: DVector::zeros(dim * robots), headings });
        }
        let sample = samples.last_mut().expect("robot 0 starts a state");
        for a in 0..dim {
            sample.q[robot * dim + a] = number(fields[2 + a])?;
            sample.qd[robot * dim + a] = number(fields[2 + dim + a])?;
        }
        if headed {
            for k in 0..3 {
                sample.headings[robot][k] = number(fields[2 + 2 * dim + k])?;
            }
        }
        expected = (robot + 1) % robots;
    }
    if expected != 0 {
        return Err(bad(text.lines().count(), format!("the last state stops at robot {} of {robots}", expected - 1)));
    }
    if samples.is_empty() {
        return Err(bad(2, "no states".into()));
    }
    Ok(samples)
}
