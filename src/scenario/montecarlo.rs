//! A scenario's `[montecarlo]` table, checked: the Gaussian perturbations of each rollout's
//! initial state, goals and sensed positions, and the leaf parameters drawn per rollout
//! (`[[montecarlo.vary]]`). A varied rollout is the scenario file with its parameters
//! replaced, rebuilt through the same checks as any file.

use toml::Spanned;

use super::context::Context;
use super::schema::{File, MonteCarloSpec, Selection, VaryTable};
use super::Scenario;
use crate::error::{Error, Result};

/// The randomization of a scenario's Monte Carlo study (all sigmas 0 and no `vary`: every
/// rollout is the plain run).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MonteCarlo {
    /// `σ` of the Gaussian perturbation of every initial position coordinate, metres.
    pub position_sigma: f64,
    /// `σ` of the perturbation of every initial velocity coordinate, m/s.
    pub velocity_sigma: f64,
    /// `σ` of the jitter of every fixed goal target's coordinates, metres.
    pub goal_sigma: f64,
    /// `σ` of the noise on every position the leaves see, drawn per step (the integrator moves
    /// the true state), metres.
    pub sensing_sigma: f64,
    /// The leaf parameters drawn uniformly per rollout.
    pub vary: Vec<Vary>,
    /// The scenario file without its `[montecarlo]` table, which varied rollouts are rebuilt
    /// from, and where it came from.
    template: Option<(toml::Table, String)>,
}

/// One leaf parameter drawn uniformly from `range` per rollout: `key` of entry `index` of
/// the scenario's `[[table]]`s.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// `collision`, `distance`, `goal`, `damper` or `obstacle`.
    pub table: &'static str,
    /// Which `[[table]]` entry, from 0.
    pub index: usize,
    /// The parameter.
    pub key: String,
    /// `[lo, hi]`, `lo < hi`.
    pub range: [f64; 2],
}

impl Vary {
    /// Its column in a Monte Carlo's results: `table[index].key`.
    pub fn name(&self) -> String {
        format!("{}[{}].{}", self.table, self.index, self.key)
    }

    /// The parameter at `u` in (0, 1) of its range.
    pub fn at(&self, u: f64) -> f64 {
        self.range[0] + (self.range[1] - self.range[0]) * u
    }
}

/// Each table's name and scalar parameters (the keys `vary` accepts).
const KEYS: [(VaryTable, &str, &[&str]); 5] = [
    (
        VaryTable::Collision,
        "collision",
        &[
            "safety_distance",
            "alpha",
            "epsilon",
            "eta",
            "closing_weight",
            "gyroscopic",
            "anticipation",
            "anticipation_reach",
            "frequency_bound",
            "cutoff",
            "taper",
        ],
    ),
    (VaryTable::Distance, "distance", &["metric", "alpha", "eta"]),
    (VaryTable::Goal, "goal", &["w_u", "w_l", "sigma", "beta", "alpha", "eta", "metric"]),
    (VaryTable::Damper, "damper", &["metric", "eta"]),
    (VaryTable::Obstacle, "obstacle", &["radius", "alpha", "epsilon", "eta", "closing_weight", "cutoff", "taper"]),
];

/// The keys of a collision on all pairs within a cutoff that set its neighbour search's radius,
/// which is one per batch.
const SEARCH_KEYS: [&str; 4] = ["safety_distance", "cutoff", "taper", "anticipation_reach"];

fn entries(file: &File, table: VaryTable) -> usize {
    match table {
        VaryTable::Collision => file.collision.len(),
        VaryTable::Distance => file.distance.len(),
        VaryTable::Goal => file.goal.len(),
        VaryTable::Damper => file.damper.len(),
        VaryTable::Obstacle => file.obstacle.len(),
    }
}

/// Sigmas given for a study in place of (or over) its file's `[montecarlo]` table; `None`
/// keeps the table's value (0 without a table).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Noise {
    /// [`MonteCarlo::position_sigma`], metres.
    pub position_sigma: Option<f64>,
    /// [`MonteCarlo::velocity_sigma`], m/s.
    pub velocity_sigma: Option<f64>,
    /// [`MonteCarlo::goal_sigma`], metres.
    pub goal_sigma: Option<f64>,
    /// [`MonteCarlo::sensing_sigma`], metres.
    pub sensing_sigma: Option<f64>,
}

/// The `[montecarlo]` table a refusal of a study without randomization shows.
pub const TEMPLATE: &str = "[montecarlo]
position_sigma = 0.01  # m, every initial position coordinate
velocity_sigma = 0.0   # m/s, every initial velocity coordinate
goal_sigma = 0.0       # m, every fixed goal's coordinates
sensing_sigma = 0.0    # m, every position the leaves see, drawn each step";

impl Scenario {
    /// Sets the study's sigmas that `noise` gives (creating the `[montecarlo]` table if the
    /// file has none); each must be a finite number of at least 0, and sensing noise is refused
    /// where the file's would be (a collision on all pairs within a cutoff).
    pub fn set_noise(&mut self, noise: &Noise) -> Result<()> {
        let Noise { position_sigma, velocity_sigma, goal_sigma, sensing_sigma } = *noise;
        let given = [
            ("position_sigma", position_sigma),
            ("velocity_sigma", velocity_sigma),
            ("goal_sigma", goal_sigma),
            ("sensing_sigma", sensing_sigma),
        ];
        for (what, sigma) in given {
            if let Some(s) = sigma.filter(|s| !(s.is_finite() && *s >= 0.0)) {
                return Err(Error::Invalid {
                    what: crate::frontend::param(what),
                    message: format!("must be a number of at least 0, got {s}"),
                });
            }
        }
        let neighbours = self.team().and_then(|t| t.neighbour_collision()).is_some();
        if neighbours && sensing_sigma.is_some_and(|s| s > 0.0) {
            return Err(Error::Invalid {
                what: crate::frontend::param("sensing_sigma"),
                message: "sensing noise with a collision on all pairs within a cutoff is not supported (its neighbour search runs on the true positions)".into(),
            });
        }
        if given.iter().all(|(_, s)| s.is_none()) {
            return Ok(());
        }
        let table = self.montecarlo.get_or_insert_with(MonteCarlo::default);
        for (field, sigma) in [
            (&mut table.position_sigma, position_sigma),
            (&mut table.velocity_sigma, velocity_sigma),
            (&mut table.goal_sigma, goal_sigma),
            (&mut table.sensing_sigma, sensing_sigma),
        ] {
            if let Some(s) = sigma {
                *field = s;
            }
        }
        Ok(())
    }
}

/// Checks the `[montecarlo]` table of `file` (whose scenario, without it, is `scenario`):
/// every error names its key and line.
pub(super) fn check(ctx: &Context, file: &File, scenario: &Scenario) -> Result<Option<MonteCarlo>> {
    let Some(spec) = &file.montecarlo else { return Ok(None) };
    let MonteCarloSpec { position_sigma, velocity_sigma, goal_sigma, sensing_sigma, vary } = spec.get_ref();
    let neighbours = scenario.team().and_then(|t| t.neighbour_collision()).is_some();
    if let (Some(s), true) = (sensing_sigma, neighbours) {
        if s.get_ref().0 > 0.0 {
            return Err(ctx.error(
                &s.span(),
                "sensing_sigma",
                "sensing noise with a collision on all pairs within a cutoff is not supported (its neighbour search runs on the true positions)",
            ));
        }
    }
    let mut montecarlo = MonteCarlo {
        position_sigma: position_sigma.map_or(0.0, |s| s.0),
        velocity_sigma: velocity_sigma.map_or(0.0, |s| s.0),
        goal_sigma: goal_sigma.map_or(0.0, |s| s.0),
        sensing_sigma: sensing_sigma.as_ref().map_or(0.0, |s| s.get_ref().0),
        vary: Vec::new(),
        template: None,
    };
    for v in vary {
        montecarlo.vary.push(vary_of(ctx, file, v)?);
    }
    if montecarlo.vary.is_empty() {
        return Ok(Some(montecarlo));
    }
    let mut doc: toml::Table = ctx.text.parse().map_err(|e: toml::de::Error| Error::Scenario {
        source_name: ctx.source_name.to_string(),
        message: e.to_string(),
    })?;
    doc.remove("montecarlo");
    montecarlo.template = Some((doc, ctx.source_name.to_string()));
    // Both ends of every range must give a valid scenario (the constraints between keys, such
    // as a taper within its cutoff, hold in between where they hold at both ends).
    for (k, (v, spec)) in montecarlo.vary.iter().zip(vary).enumerate() {
        for end in v.range {
            let mut values: Vec<f64> = montecarlo.vary.iter().map(|w| w.range[0]).collect();
            values[k] = end;
            if let Err(e) = montecarlo.rollout_scenario(scenario, &values) {
                return Err(ctx.error(
                    &spec.get_ref().range.span(),
                    "range",
                    format!("{} = {end} makes the scenario invalid: {}", v.name(), bare(&e)),
                ));
            }
        }
    }
    Ok(Some(montecarlo))
}

/// One `[[montecarlo.vary]]` entry, checked against the file's tables.
fn vary_of(ctx: &Context, file: &File, spec: &Spanned<super::schema::VarySpec>) -> Result<Vary> {
    let v = spec.get_ref();
    let (_, table, keys) = KEYS.iter().find(|(t, _, _)| *t == v.table).expect("every table has its keys");
    let index = v.index.as_ref().map_or(0, |i| *i.get_ref());
    let count = entries(file, v.table);
    if index >= count {
        let span = v.index.as_ref().map_or(spec.span(), |i| i.span());
        return Err(ctx.error(
            &span,
            "index",
            format!("the file has {count} [[{table}]] table(s), so index {index} is out of range"),
        ));
    }
    let key = v.key.get_ref();
    if !keys.contains(&key.as_str()) {
        return Err(ctx.error(
            &v.key.span(),
            "key",
            format!("[[{table}]] has no scalar parameter `{key}`; it has: {}", keys.join(", ")),
        ));
    }
    if v.table == VaryTable::Collision && SEARCH_KEYS.contains(&key.as_str()) {
        let c = file.collision[index].get_ref();
        if matches!(c.pairs.get_ref(), Selection::All) && c.cutoff.is_some() {
            return Err(ctx.error(
                &v.key.span(),
                "key",
                format!("`{key}` of a collision on all pairs within a cutoff sets its neighbour search, which is one per batch: vary `alpha`, `epsilon`, `eta`, `closing_weight`, `gyroscopic` or `anticipation` instead"),
            ));
        }
    }
    let [lo, hi] = [v.range.get_ref()[0].0, v.range.get_ref()[1].0];
    if lo >= hi {
        return Err(ctx.error(&v.range.span(), "range", format!("must be [lo, hi] with lo < hi, got [{lo}, {hi}]")));
    }
    Ok(Vary { table, index, key: key.clone(), range: [lo, hi] })
}

/// An error's message without the source and line of the rebuilt text it came from (which
/// are not the user's file).
fn bare(e: &Error) -> String {
    match e {
        Error::Scenario { message, .. } => {
            let last = message.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or(message);
            match last.strip_prefix("line ").and_then(|rest| rest.split_once(": ")) {
                Some((_, rest)) => rest.to_string(),
                None => last.to_string(),
            }
        }
        other => other.to_string(),
    }
}

impl MonteCarlo {
    /// The scenario of a rollout whose varied parameters are `values` (one per `vary`, in
    /// order): `base` itself without `vary`, else its file with those parameters, rebuilt.
    pub fn rollout_scenario(&self, base: &Scenario, values: &[f64]) -> Result<Scenario> {
        let Some((doc, source_name)) = &self.template else { return Ok(base.clone()) };
        let mut doc = doc.clone();
        for (v, &value) in self.vary.iter().zip(values) {
            let entry = doc
                .get_mut(v.table)
                .and_then(|t| t.as_array_mut())
                .and_then(|a| a.get_mut(v.index))
                .and_then(|e| e.as_table_mut())
                .expect("checked: the file has the entry");
            entry.insert(v.key.clone(), toml::Value::Float(value));
        }
        let text = toml::to_string(&doc).expect("a parsed table serializes");
        let mut scenario = Scenario::parse(&text, source_name, &base.name)?;
        scenario.montecarlo = base.montecarlo.clone();
        Ok(scenario)
    }
}
