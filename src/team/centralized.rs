//! Centralized RMPflow over the whole team (SPEC §4) as one flat sum over leaves into the
//! block-sparse root metric, solved exactly.

use nalgebra::DVector;

use super::sparse::BlockSparse;
use super::Team;
use crate::error::Result;

impl Team {
    /// `a = M_root⁻¹ f_root` with `f_root = Σ Jᵀ(f − M J̇ẋ)`, `M_root = Σ Jᵀ M J` over all
    /// leaves (SPEC §4: the paper's tree has linear selection maps, so it is this flat sum).
    pub(crate) fn resolve_centralized(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        headings: &[[f64; 3]],
        t: f64,
    ) -> Result<DVector<f64>> {
        let d = self.dim;
        let mut metric = BlockSparse::new(d, self.robots);
        let mut f_root = DVector::zeros(d * self.robots);
        for subtask in self.subtasks_at(q).iter() {
            let p = self.task_point(subtask, q, qd, t);
            let rmp = subtask.leaf().rmp(&p.z, &p.zd);
            rmp.ensure_finite(|| subtask.name())?;
            let jt = p.jacobian.transpose();
            let f = &jt * (&rmp.f - &rmp.m * &p.curvature);
            let m = &jt * &rmp.m * &p.jacobian;
            let robots = subtask.robots();
            for (a, &ra) in robots.iter().enumerate() {
                let mut fa = f_root.rows_mut(ra * d, d);
                fa += f.rows(a * d, d);
                for (b, &rb) in robots.iter().enumerate().skip(a) {
                    metric.add(ra, rb, &m.view((a * d, b * d), (d, d)).into_owned());
                }
            }
            // The workless gyroscopic pair force (§3.2.3), a force on the root with no metric.
            if let Some(([i, j], f)) = subtask.gyroscopic(d, q, qd) {
                let mut fi = f_root.rows_mut(i * d, d);
                fi += &f;
                let mut fj = f_root.rows_mut(j * d, d);
                fj -= &f;
            }
        }
        for (r, kind) in self.kinds.iter().enumerate() {
            if let Some(c) = kind.held() {
                metric.hold(r, c, f_root.rows_mut(r * d, d).as_mut_slice());
            }
        }
        for (r, own) in self.own_rmps(qd, headings) {
            metric.add(r, r, &nalgebra::DMatrix::from_fn(2, 2, |a, b| own.m[a][b]));
            f_root[2 * r] += own.f[0];
            f_root[2 * r + 1] += own.f[1];
        }
        metric.solve(&f_root)
    }

    /// `V = ½ q̇ᵀ G_root q̇ + Σ_k Φ_k = Σ_k (½ żᵀ G_k ż + Φ_k)` (SPEC §6).
    pub(crate) fn lyapunov_centralized(&self, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> f64 {
        self.subtasks_at(q)
            .iter()
            .map(|s| {
                let p = self.task_point(s, q, qd, t);
                0.5 * p.zd.dot(&(s.leaf().metric(&p.z, &p.zd) * &p.zd)) + s.leaf().potential(&p.z)
            })
            .sum()
    }
}
