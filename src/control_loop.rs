//! A scenario's policy for a user's own control loop (a Robotarium script, a simulator of
//! their own): the accelerations at any state and time on any backend, with the backend opened
//! once and its buffers reused at every call. It sits above the exact reference (`sim`), the
//! batched pipelines (`batch`) and the scenarios, which it opens.

use nalgebra::DVector;

use crate::batch::{self, BatchBackend, BatchLayout, Precision};
use crate::error::{Error, Result};
use crate::run::{Backend, Integrator};
use crate::sim::Policy;
use crate::team::Framework;
use crate::Scenario;

/// Where a [`LoopPolicy`] evaluates.
enum Evaluator {
    /// The exact reference, which holds no buffers.
    Reference(Box<dyn Policy + Send>),
    /// A batched backend on one copy of the team, its states replaced at each call.
    Batched(Box<dyn BatchBackend>),
}

/// A scenario's policy `q̈ = π(q, q̇, t)`, opened once on a backend.
///
/// ```
/// use swarm_rmp::sim::Backend;
/// use swarm_rmp::{Framework, LoopPolicy, Scenario};
///
/// let s = Scenario::builtin("goal-swap-decentralized")?;
/// let mut policy = LoopPolicy::new(&s, Framework::Decentralized, Backend::Cpu, None)?;
/// let mut a = vec![0.0; s.positions.len()];
/// policy.accel(s.positions.as_slice(), s.velocities.as_slice(), 0.0, &mut a)?;
/// let exact = s.initial_acceleration(Framework::Decentralized)?;
/// assert!(a.iter().zip(exact.iter()).all(|(x, y)| (x - y).abs() < 1e-12));
/// # Ok::<(), swarm_rmp::Error>(())
/// ```
pub struct LoopPolicy {
    framework: Framework,
    len: usize,
    dim: usize,
    evaluator: Evaluator,
}

impl LoopPolicy {
    /// `scenario`'s policy in `framework` on `backend` (in `precision`, batched backends only;
    /// see [`crate::batch::open`]).
    pub fn new(
        scenario: &Scenario,
        framework: Framework,
        backend: Backend,
        precision: Option<Precision>,
    ) -> Result<Self> {
        // A look-ahead robot's acceleration depends on its heading and turn rate, which a
        // loop's state (positions and velocities) does not carry.
        if let Some(r) = scenario.kinds().iter().position(|k| k.look_ahead().is_some()) {
            return Err(crate::Error::Invalid {
                what: format!("robot {r}"),
                message: "a look-ahead robot's acceleration depends on its heading and turn rate, which a policy's \
                          state (positions and velocities) does not carry: run the scenario instead"
                    .into(),
            });
        }
        let evaluator = match backend {
            Backend::Reference => {
                crate::scenario::reference_precision(precision)?;
                Evaluator::Reference(scenario.policy(framework))
            }
            batched => {
                let state = (scenario.positions.clone(), scenario.velocities.clone());
                let layout = BatchLayout::new(&scenario.batched_team()?, &[state])?;
                Evaluator::Batched(batch::open(batched, layout, framework, Integrator::Euler, precision)?)
            }
        };
        Ok(Self { framework, len: scenario.positions.len(), dim: scenario.dim, evaluator })
    }

    /// The accelerations at positions `x` and velocities `v` (flat, robot by robot, `N d`
    /// each) and time `t`, into `out`. A state of the wrong length or with a value that is not
    /// finite is an error naming it, its robot and its coordinate.
    pub fn accel(&mut self, x: &[f64], v: &[f64], t: f64, out: &mut [f64]) -> Result<()> {
        for (what, values) in [("x", x), ("v", v), ("out", &*out)] {
            if values.len() != self.len {
                return Err(Error::Dimension { what: what.into(), expected: self.len, got: values.len() });
            }
        }
        for (what, values) in [("x", x), ("v", v)] {
            if let Some(k) = values.iter().position(|c| !c.is_finite()) {
                return Err(Error::Invalid {
                    what: what.into(),
                    message: format!("robot {}, coordinate {} is {}", k / self.dim, k % self.dim, values[k]),
                });
            }
        }
        if !t.is_finite() {
            return Err(Error::Invalid { what: "t".into(), message: format!("is {t}") });
        }
        match &mut self.evaluator {
            Evaluator::Reference(policy) => {
                let a = policy.acceleration(&DVector::from_column_slice(x), &DVector::from_column_slice(v), t)?;
                out.copy_from_slice(a.as_slice());
            }
            Evaluator::Batched(backend) => {
                backend.set_states(x, v)?;
                let a = batch::accelerations(backend.as_mut(), self.framework, t)?;
                out.copy_from_slice(&a);
            }
        }
        Ok(())
    }
}
