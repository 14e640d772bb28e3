//! The passes of the batched pipeline by name, and the order in which one evaluation and one
//! step run them: the same schedule drives every backend (a GPU kernel, or a CPU stage).

use crate::run::Integrator;
use crate::team::Framework;

/// One pass of the batched pipeline.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Pass {
    /// Stage 1: every leaf evaluated and pulled back into its slot.
    Evaluate,
    /// Stage 2: each robot gathers its slots.
    Reduce,
    /// Stage 3, forest: one `d×d` solve per robot.
    Resolve,
    /// Stage 3, centralized: conjugate gradients on the root system of each copy.
    CgSolve,
    /// Semi-implicit Euler.
    Euler,
    /// Saves the step's start for RK4.
    Rk4Begin,
    /// RK4 after its first evaluation.
    Rk4K1,
    /// RK4 after its second evaluation.
    Rk4K2,
    /// RK4 after its third evaluation.
    Rk4K3,
    /// RK4 after its fourth evaluation.
    Rk4Finish,
    /// Which cycling goals have arrived.
    GoalsArrived,
    /// Cycling goals advance by group.
    GoalsAdvance,
    /// The run's metrics at the current state.
    Observe,
    /// The jerk of the accelerations at a step's start.
    ObserveJerk,
    /// The Lyapunov function at a step's start, from the energies of its first evaluation.
    Monitor,
}

impl Pass {
    /// Whether the pass moves the robots (writes their positions).
    pub fn moves_robots(self) -> bool {
        matches!(self, Pass::Euler | Pass::Rk4K1 | Pass::Rk4K2 | Pass::Rk4K3 | Pass::Rk4Finish)
    }

    /// The passes that resolve accelerations at the current state: the forest's per-robot
    /// solves, or the centralized system by conjugate gradients.
    pub fn evaluation(framework: Framework) -> [Pass; 3] {
        match framework {
            Framework::Decentralized => [Pass::Evaluate, Pass::Reduce, Pass::Resolve],
            Framework::Centralized => [Pass::Evaluate, Pass::Reduce, Pass::CgSolve],
        }
    }

    /// The passes of one step with `integrator` and `framework`: after the first evaluation
    /// (the step's start) the jerk and, with `monitor`, the Lyapunov function; after the goals,
    /// the metrics.
    pub fn step(integrator: Integrator, framework: Framework, monitor: bool) -> Vec<Pass> {
        let evaluation = Self::evaluation(framework);
        let at_start: &[Pass] = if monitor { &[Pass::ObserveJerk, Pass::Monitor] } else { &[Pass::ObserveJerk] };
        let mut passes = Vec::new();
        match integrator {
            Integrator::Euler => {
                passes.extend(evaluation);
                passes.extend(at_start);
                passes.push(Pass::Euler);
            }
            Integrator::Rk4 => {
                passes.push(Pass::Rk4Begin);
                for after in [Pass::Rk4K1, Pass::Rk4K2, Pass::Rk4K3, Pass::Rk4Finish] {
                    passes.extend(evaluation);
                    if after == Pass::Rk4K1 {
                        passes.extend(at_start);
                    }
                    passes.push(after);
                }
            }
        }
        passes.extend([Pass::GoalsArrived, Pass::GoalsAdvance, Pass::Observe]);
        passes
    }
}
