//! Decentralized partial RMPflow on the RMP-forest (SPEC §5): each robot resolves its own
//! one-level tree holding a copy of every subtask it takes part in.

use nalgebra::{DMatrix, DVector};

use super::{Subtask, Team};
use crate::error::Result;
use crate::rmp::Rmp;
use crate::taskmap::PairGeometry;

/// One robot's copy of a subtask, pulled back to that robot's space.
struct Copy {
    robot: usize,
    rmp: Rmp,
    /// `½ ż^iᵀ G(z, ż^i) ż^i`, this copy's share of `½ v_iᵀ G_i v_i` (SPEC §5).
    kinetic: f64,
}

impl Team {
    /// `a_i = M_i⁻¹ f_i` for every robot, each from its own tree (SPEC §5).
    pub(crate) fn resolve_forest(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        headings: &[[f64; 3]],
        t: f64,
    ) -> Result<DVector<f64>> {
        let d = self.dim;
        let mut rmps = vec![Rmp::zeros(d); self.robots];
        for subtask in self.subtasks_at(q).iter() {
            for copy in self.copies(subtask, q, qd, t) {
                copy.rmp.ensure_finite(|| format!("robot {}'s copy of {}", copy.robot, subtask.name()))?;
                rmps[copy.robot] += &copy.rmp;
            }
            // The workless gyroscopic pair force (§3.2.3): both copies see the pair's true ṙ.
            if let Some(([i, j], f)) = subtask.gyroscopic(d, q, qd) {
                rmps[i].f += &f;
                rmps[j].f -= &f;
            }
        }
        for (rmp, kind) in rmps.iter_mut().zip(&self.kinds) {
            if let Some(c) = kind.held() {
                super::kind::hold(&mut rmp.m, rmp.f.as_mut_slice(), c);
            }
        }
        for (r, own) in self.own_rmps(qd, headings) {
            rmps[r].m += nalgebra::Matrix2::from(own.m).transpose();
            rmps[r].f += nalgebra::Vector2::from(own.f);
        }
        let mut a = DVector::zeros(d * self.robots);
        for (r, rmp) in rmps.iter().enumerate() {
            a.rows_mut(r * d, d).copy_from(&rmp.resolve(&format!("robot {r}"))?);
        }
        Ok(a)
    }

    /// `V = Σ_i ½ v_iᵀ G_i v_i + Σ_k Φ_k` with the forest's metrics (SPEC §5, §6).
    pub(crate) fn lyapunov_forest(&self, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> f64 {
        self.subtasks_at(q)
            .iter()
            .map(|s| {
                let kinetic: f64 = self.copies(s, q, qd, t).iter().map(|c| c.kinetic).sum();
                kinetic + s.leaf().potential(&self.task_point(s, q, qd, t).z)
            })
            .sum()
    }

    fn copies(&self, subtask: &Subtask, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> Vec<Copy> {
        match subtask.scalar_distance() {
            Some(sd) => {
                let (xi, vi) = (self.block(q, sd.robots[0]), self.block(qd, sd.robots[0]));
                let geometry = match (sd.anchor, sd.robots) {
                    (Some(center), _) => PairGeometry::new(xi - center, vi, sd.scale, sd.offset),
                    (None, [_, j]) => {
                        PairGeometry::new(xi - self.block(q, *j), vi - self.block(qd, *j), sd.scale, sd.offset)
                    }
                    (None, _) => unreachable!("a distance subtask has an anchor or two robots"),
                };
                let views = [geometry.clone(), geometry.mirrored()];
                sd.robots
                    .iter()
                    .zip(views)
                    .map(|(&r, g)| {
                        let v = self.block(qd, r);
                        let (zd_own, curvature) = (g.own_rate(&v), g.own_curvature(&v));
                        let terms = sd.gds.terms(g.z, zd_own);
                        let (f, m) = terms.force_and_metric(zd_own, g.zd);
                        let s = g.scale;
                        let rmp =
                            Rmp { f: &g.n * ((f - m * curvature) / s), m: &g.n * g.n.transpose() * (m / (s * s)) };
                        Copy { robot: r, rmp, kinetic: 0.5 * terms.g * zd_own * zd_own }
                    })
                    .collect()
            }
            None => self.linear_copies(subtask, q, qd, t),
        }
    }

    /// Copies of a subtask whose metric does not depend on `ż` (RMPb, goals, damper): robot
    /// `i`'s copy sees its neighbours held still, `ż^i = J_i v_i` (SPEC §5).
    fn linear_copies(&self, subtask: &Subtask, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> Vec<Copy> {
        let d = self.dim;
        let x = self.stacked(subtask, q);
        let xd = self.stacked(subtask, qd);
        subtask
            .robots()
            .iter()
            .enumerate()
            .map(|(k, &r)| {
                let mut own = DVector::zeros(xd.len());
                own.rows_mut(k * d, d).copy_from(&xd.rows(k * d, d));
                let p = Self::task_point_stacked(subtask, d, &x, &own, t);
                let leaf_rmp = subtask.leaf().rmp(&p.z, &p.zd);
                let jk: DMatrix<f64> = p.jacobian.columns(k * d, d).into_owned();
                let rmp = Rmp {
                    f: jk.transpose() * (&leaf_rmp.f - &leaf_rmp.m * &p.curvature),
                    m: jk.transpose() * &leaf_rmp.m * &jk,
                };
                let kinetic = 0.5 * p.zd.dot(&(subtask.leaf().metric(&p.z, &p.zd) * &p.zd));
                Copy { robot: r, rmp, kinetic }
            })
            .collect()
    }
}
