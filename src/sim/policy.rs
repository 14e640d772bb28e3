//! What the simulator steps: anything that maps a team state to accelerations.

use nalgebra::DVector;

use crate::error::Result;
use crate::team::{Framework, PotentialController, RobotKind, Team};
use crate::tree::RmpTree;

/// A control policy `q̈ = π(q, q̇, t)` over flat team states.
pub trait Policy {
    /// The acceleration of every robot.
    fn acceleration(&self, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> Result<DVector<f64>>;
    /// The Lyapunov function of SPEC §6, where one applies (static goals).
    fn lyapunov(&self, _q: &DVector<f64>, _qd: &DVector<f64>, _t: f64) -> Option<f64> {
        None
    }
    /// Called after each completed step (cycling goals advance here); returns how many goals
    /// moved on to their next point.
    fn after_step(&mut self, _q: &DVector<f64>) -> usize {
        0
    }
    /// The distance of each goal robot from its goal at time `t`.
    fn goal_errors(&self, _q: &DVector<f64>, _t: f64) -> Vec<f64> {
        Vec::new()
    }
    /// Each robot's kind, where the policy knows them (a unicycle is driven after each step).
    fn kinds(&self) -> &[RobotKind] {
        &[]
    }
    /// [`Policy::acceleration`] with each robot's `(θ, v, ω)` (empty where none has a heading).
    fn acceleration_with(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        _headings: &[[f64; 3]],
        t: f64,
    ) -> Result<DVector<f64>> {
        self.acceleration(q, qd, t)
    }
    /// [`Policy::lyapunov`] with each robot's `(θ, v, ω)`.
    fn lyapunov_with(&self, q: &DVector<f64>, qd: &DVector<f64>, _headings: &[[f64; 3]], t: f64) -> Option<f64> {
        self.lyapunov(q, qd, t)
    }
}

/// A team resolved by centralized RMPflow or by the RMP-forest.
#[derive(Debug, Clone)]
pub struct TeamPolicy {
    /// The team and its subtasks.
    pub team: Team,
    /// Which RMPflow.
    pub framework: Framework,
}

impl Policy for TeamPolicy {
    fn acceleration(&self, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> Result<DVector<f64>> {
        self.team.resolve(self.framework, q, qd, t)
    }
    fn lyapunov(&self, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> Option<f64> {
        self.team.goals_static().then(|| self.team.lyapunov(self.framework, q, qd, t))
    }
    fn after_step(&mut self, q: &DVector<f64>) -> usize {
        self.team.advance_goals(q)
    }
    fn goal_errors(&self, q: &DVector<f64>, t: f64) -> Vec<f64> {
        self.team.goal_errors(q, t)
    }
    fn kinds(&self) -> &[RobotKind] {
        self.team.kinds()
    }
    fn acceleration_with(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        headings: &[[f64; 3]],
        t: f64,
    ) -> Result<DVector<f64>> {
        self.team.resolve_with(self.framework, q, qd, headings, t)
    }
    fn lyapunov_with(&self, q: &DVector<f64>, qd: &DVector<f64>, headings: &[[f64; 3]], t: f64) -> Option<f64> {
        self.team.goals_static().then(|| self.team.lyapunov_with(self.framework, q, qd, headings, t))
    }
}

impl Policy for PotentialController {
    fn acceleration(&self, q: &DVector<f64>, qd: &DVector<f64>, _t: f64) -> Result<DVector<f64>> {
        Ok(PotentialController::acceleration(self, q, qd))
    }
}

impl Policy for RmpTree {
    fn acceleration(&self, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> Result<DVector<f64>> {
        self.resolve(q, qd, t)
    }
}
