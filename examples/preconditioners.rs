//! Which preconditioner pays for the centralized solve (issue 8, item 3)? For the paper's
//! two-teams at its start and for realistic random teams of 10 to 150 robots (formations of
//! five, collision avoidance between all pairs, speeds up to 0.6 m/s; three draws per size),
//! the root metric `M = Σ Jᵀ M_leaf J` is assembled densely from the reference's task points,
//! and for each preconditioner the exact condition number of the preconditioned metric and
//! the rounds of preconditioned conjugate gradients to a relative residual of 1e-13 are
//! printed:
//!
//! - block-Jacobi per robot (what both batched backends used before): each robot's own `d×d`
//!   block;
//! - block-Jacobi per formation: the block of each connected component of the formation
//!   edges (robots in no formation alone), factorized densely. The batched backends now use
//!   this, in groups of at most 8 consecutive robots (`batch::groups`).
//!
//! Run with `cargo run --release --example preconditioners`.

#[path = "../tests/common/mod.rs"]
mod common;

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use swarm_rmp::{Scenario, Subtask, Team};

/// The dense root metric and force of `team` at `(q, q̇)`, time 0.
fn root(team: &Team, q: &DVector<f64>, qd: &DVector<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let (d, n) = (team.dim(), team.robots());
    let (mut m, mut f) = (DMatrix::zeros(d * n, d * n), DVector::zeros(d * n));
    for s in team.subtasks() {
        let p = team.task_point(s, q, qd, 0.0);
        let rmp = s.leaf().rmp(&p.z, &p.zd);
        let jt = p.jacobian.transpose();
        let (pulled, force) = (&jt * &rmp.m * &p.jacobian, &jt * (&rmp.f - &rmp.m * &p.curvature));
        for (a, &ra) in s.robots().iter().enumerate() {
            let mut fa = f.rows_mut(ra * d, d);
            fa += force.rows(a * d, d);
            for (b, &rb) in s.robots().iter().enumerate() {
                let mut block = m.view_mut((ra * d, rb * d), (d, d));
                block += pulled.view((a * d, b * d), (d, d));
            }
        }
    }
    (m, f)
}

/// The robots of each connected component of the formation edges.
fn formations(team: &Team) -> Vec<Vec<usize>> {
    let n = team.robots();
    let mut label: Vec<usize> = (0..n).collect();
    let mut changed = true;
    while changed {
        changed = false;
        for s in team.subtasks() {
            if let Subtask::DistanceA { pair, .. } | Subtask::DistanceB { pair, .. } = s {
                let low = label[pair[0]].min(label[pair[1]]);
                for &r in pair {
                    changed |= label[r] != low;
                    label[r] = low;
                }
            }
        }
    }
    (0..n).filter(|&r| label[r] == r).map(|root| (0..n).filter(|&r| label[r] == root).collect()).collect()
}

/// `P⁻¹` for the block-diagonal preconditioner over `blocks` (robot index sets), dense.
fn inverse_blocks(m: &DMatrix<f64>, d: usize, blocks: &[Vec<usize>]) -> DMatrix<f64> {
    let mut inverse = DMatrix::zeros(m.nrows(), m.ncols());
    for block in blocks {
        let index: Vec<usize> = block.iter().flat_map(|&r| r * d..r * d + d).collect();
        let sub = DMatrix::from_fn(index.len(), index.len(), |a, b| m[(index[a], index[b])]);
        let inv = sub.cholesky().expect("a formation's block is positive definite").inverse();
        for (a, &ia) in index.iter().enumerate() {
            for (b, &ib) in index.iter().enumerate() {
                inverse[(ia, ib)] = inv[(a, b)];
            }
        }
    }
    inverse
}

/// The condition number of `P⁻¹M` (its eigenvalues are those of `L⁻¹ M L⁻ᵀ`, `P⁻¹ = L⁻ᵀ L⁻¹`).
fn condition(m: &DMatrix<f64>, inverse: &DMatrix<f64>) -> f64 {
    let l = inverse.clone().cholesky().expect("P⁻¹ is positive definite").l();
    let e = SymmetricEigen::new(l.transpose() * m * &l).eigenvalues;
    e.max() / e.min()
}

/// Rounds of preconditioned CG from 0 to `|r| ≤ 1e-13 |f|` (at most 10 dN).
fn rounds(m: &DMatrix<f64>, f: &DVector<f64>, inverse: &DMatrix<f64>) -> usize {
    let (mut x, mut r) = (DVector::zeros(f.len()), f.clone());
    let mut z = inverse * &r;
    let mut p = z.clone();
    let mut rz = r.dot(&z);
    for k in 0..10 * f.len() {
        if r.norm() <= 1e-13 * f.norm() {
            return k;
        }
        let q = m * &p;
        let alpha = rz / p.dot(&q);
        x += &p * alpha;
        r -= &q * alpha;
        z = inverse * &r;
        let next = r.dot(&z);
        p = &z + &p * (next / rz);
        rz = next;
    }
    10 * f.len()
}

fn main() -> swarm_rmp::Result<()> {
    println!("| team | robots | κ, per robot | rounds | κ, per formation | rounds |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let two_teams = Scenario::builtin("two-teams")?;
    let team = two_teams.team().expect("two-teams is an RMP team").clone();
    let mut cases = vec![("two-teams".to_string(), team, two_teams.positions.clone(), two_teams.velocities.clone())];
    let mut rng = common::Rng::new(8);
    for n in [10, 20, 40, 80, 150] {
        for draw in 0..3 {
            let (team, q, qd) = common::realistic_team(&mut rng, n);
            cases.push((format!("random {draw}"), team, q, qd));
        }
    }
    for (name, team, q, qd) in cases {
        let (m, f) = root(&team, &q, &qd);
        let d = team.dim();
        let robots: Vec<Vec<usize>> = (0..team.robots()).map(|r| vec![r]).collect();
        let per_robot = inverse_blocks(&m, d, &robots);
        let per_formation = inverse_blocks(&m, d, &formations(&team));
        println!(
            "| {name} | {} | {:.2e} | {} | {:.2e} | {} |",
            team.robots(),
            condition(&m, &per_robot),
            rounds(&m, &f, &per_robot),
            condition(&m, &per_formation),
            rounds(&m, &f, &per_formation)
        );
    }
    Ok(())
}
