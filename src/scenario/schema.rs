//! The TOML schema of a scenario file, exactly as users write it (a public contract: extend
//! it, never rename it). Numbers are checked as they are read, so errors carry their line.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

use crate::sim::Integrator;
use crate::team::Framework;

/// A finite number (NaN and infinities are rejected where they are read).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Real(pub f64);

/// A finite number greater than zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Positive(pub f64);

/// A finite number not less than zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonNegative(pub f64);

fn finite<'de, D: Deserializer<'de>>(d: D, ok: fn(f64) -> bool, rule: &str) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if !v.is_finite() {
        return Err(de::Error::custom(format!("expected a finite number, got {v}")));
    }
    if !ok(v) {
        return Err(de::Error::custom(format!("expected a number {rule}, got {v}")));
    }
    Ok(v)
}

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        finite(d, |_| true, "").map(Real)
    }
}

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        finite(d, |v| v > 0.0, "greater than 0").map(Positive)
    }
}

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        finite(d, |v| v >= 0.0, "not less than 0").map(NonNegative)
    }
}

/// A collision table's safety distance: a number, or `"radii"`, each pair's `r_i + r_j` from
/// its robots' `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SafetyDistance {
    /// The same for every pair, m.
    Given(f64),
    /// Each pair's from its robots' radii.
    Radii,
}

impl<'de> Deserialize<'de> for SafetyDistance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        const RULE: &str = "expected a number greater than 0 or \"radii\"";
        impl<'de> Visitor<'de> for V {
            type Value = SafetyDistance;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number greater than 0 or \"radii\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                match v.is_finite() && v > 0.0 {
                    true => Ok(SafetyDistance::Given(v)),
                    false => Err(E::custom(format!("{RULE}, got {v}"))),
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                self.visit_f64(v as f64)
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Self::Value, E> {
                match s {
                    "radii" => Ok(SafetyDistance::Radii),
                    _ => Err(E::custom(format!("{RULE}, got \"{s}\""))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// `"all"` or an explicit list.
#[derive(Debug, Clone, PartialEq)]
pub enum Selection<T> {
    /// Every robot (or every pair).
    All,
    /// These ones.
    List(Vec<T>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Selection<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Selection<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"all\" or a list")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Self::Value, E> {
                if s == "all" {
                    Ok(Selection::All)
                } else {
                    Err(E::custom(format!("expected \"all\" or a list, got \"{s}\"")))
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut items = Vec::new();
                while let Some(item) = seq.next_element()? {
                    items.push(item);
                }
                Ok(Selection::List(items))
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// Which variant of a leaf (`"a"` or `"b"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// RMPa.
    A,
    /// RMPb.
    B,
}

/// The energy of distance RMPb.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PotentialKind {
    /// `E(s) = (s − d)²`.
    Linear,
    /// `E(s) = (s² − d²)²`.
    Squared,
}

/// A scenario file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct File {
    pub description: Option<String>,
    /// Required; optional here so that a missing one gets a message of its own (a missing
    /// key has no line to point at).
    pub framework: Option<Framework>,
    pub dim: Spanned<usize>,
    pub dt: Positive,
    pub duration: Positive,
    #[serde(default)]
    pub integrator: Option<Integrator>,
    pub max_speed: Option<Positive>,
    pub max_accel: Option<Positive>,
    #[serde(default)]
    pub robot: Vec<Spanned<Robot>>,
    #[serde(default)]
    pub collision: Vec<Spanned<CollisionSpec>>,
    #[serde(default)]
    pub obstacle: Vec<Spanned<ObstacleSpec>>,
    #[serde(default)]
    pub distance: Vec<Spanned<DistanceSpec>>,
    #[serde(default)]
    pub goal: Vec<Spanned<GoalSpec>>,
    #[serde(default)]
    pub damper: Vec<Spanned<DamperSpec>>,
    #[serde(default)]
    pub potential_controller: Vec<Spanned<PotentialSpec>>,
    pub montecarlo: Option<Spanned<MonteCarloSpec>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    pub position: Spanned<Vec<Real>>,
    pub velocity: Option<Spanned<Vec<Real>>>,
    /// Its size, m (a collision table may take its pairs' safety distances from the radii).
    pub radius: Option<Positive>,
    /// What it is (`"point"` unless given).
    pub kind: Option<Spanned<RobotKindName>>,
    /// A unicycle's heading at the start, rad (0: facing `+x`).
    pub heading: Option<Spanned<Real>>,
    /// A unicycle's look-ahead distance, m.
    pub look_ahead: Option<Spanned<Positive>>,
    /// A unicycle's largest linear speed `|v|`, m/s.
    pub max_speed: Option<Spanned<Positive>>,
    /// A unicycle's largest turn rate `|ω|`, rad/s.
    pub max_turn: Option<Spanned<Positive>>,
    /// A look-ahead robot's axle damper's metric.
    pub axle_metric: Option<Spanned<Positive>>,
    /// A look-ahead robot's axle damper's damping.
    pub axle_damping: Option<Spanned<NonNegative>>,
    /// A look-ahead robot's heading damper's metric.
    pub turn_metric: Option<Spanned<Positive>>,
    /// A look-ahead robot's heading damper's damping.
    pub turn_damping: Option<Spanned<NonNegative>>,
}

/// A `[[robot]]`'s `kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotKindName {
    /// A double integrator in the team's space.
    Point,
    /// A planar robot of a 3-D team, seen at its start's height.
    Ground,
    /// The Robotarium's unicycle in a 2-D team, seen through its look-ahead point.
    Unicycle,
    /// A robot with a heading in a 2-D team, seen through its look-ahead point.
    #[serde(rename = "look-ahead")]
    LookAhead,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSpec {
    pub pairs: Spanned<Selection<[usize; 2]>>,
    pub safety_distance: Spanned<SafetyDistance>,
    pub alpha: NonNegative,
    pub epsilon: Positive,
    pub eta: NonNegative,
    pub closing_weight: Option<NonNegative>,
    pub gyroscopic: Option<Spanned<Real>>,
    pub anticipation: Option<Spanned<Positive>>,
    pub anticipation_reach: Option<Spanned<Positive>>,
    pub frequency_bound: Option<Positive>,
    pub cutoff: Option<Spanned<Positive>>,
    pub taper: Option<Spanned<Positive>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub center: Spanned<Vec<Real>>,
    pub radius: Positive,
    pub robots: Spanned<Selection<usize>>,
    pub alpha: NonNegative,
    pub epsilon: Positive,
    pub eta: NonNegative,
    pub closing_weight: Option<NonNegative>,
    pub cutoff: Option<Spanned<Positive>>,
    pub taper: Option<Spanned<Positive>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistanceSpec {
    pub kind: Kind,
    pub edges: Spanned<Vec<[usize; 2]>>,
    pub lengths: Option<Spanned<Vec<Positive>>>,
    pub metric: Positive,
    pub alpha: Option<NonNegative>,
    pub eta: NonNegative,
    pub potential: Option<Spanned<PotentialKind>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    pub center: Spanned<Vec<Real>>,
    pub radius: Positive,
    pub omega: Real,
    #[serde(default)]
    pub phase: Option<Real>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CycleSpec {
    pub points: Spanned<Vec<Spanned<Vec<Real>>>>,
    pub tolerance: Positive,
    pub group: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    pub kind: Kind,
    pub robot: Spanned<usize>,
    pub target: Option<Spanned<Vec<Real>>>,
    pub circle: Option<CircleSpec>,
    pub cycle: Option<CycleSpec>,
    pub w_u: Option<Spanned<Positive>>,
    pub w_l: Option<Spanned<Positive>>,
    pub sigma: Option<Spanned<Positive>>,
    pub beta: Option<Spanned<NonNegative>>,
    pub alpha: Option<Spanned<NonNegative>>,
    pub eta: Option<Spanned<NonNegative>>,
    pub metric: Option<Spanned<Positive>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperSpec {
    pub robots: Spanned<Selection<usize>>,
    pub metric: Positive,
    pub eta: NonNegative,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PotentialSpec {
    pub edges: Spanned<Vec<[usize; 2]>>,
    pub lengths: Option<Spanned<Vec<Positive>>>,
    pub eta: NonNegative,
}

/// The randomization of a Monte Carlo study (`swarm-rmp montecarlo`): Gaussian perturbations
/// and uniformly varied leaf parameters, drawn per rollout.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloSpec {
    pub position_sigma: Option<NonNegative>,
    pub velocity_sigma: Option<NonNegative>,
    pub goal_sigma: Option<NonNegative>,
    pub sensing_sigma: Option<Spanned<NonNegative>>,
    #[serde(default)]
    pub vary: Vec<Spanned<VarySpec>>,
}

/// The tables whose scalar parameters a Monte Carlo study may vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VaryTable {
    Collision,
    Distance,
    Goal,
    Damper,
    Obstacle,
}

/// One leaf parameter drawn uniformly from `range` per rollout.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VarySpec {
    pub table: VaryTable,
    pub index: Option<Spanned<usize>>,
    pub key: Spanned<String>,
    pub range: Spanned<[Real; 2]>,
}
