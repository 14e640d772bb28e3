//! Stage 3 for centralized RMPflow (`shaders/cg.wgsl`): the coupled root system of each copy
//! by block-Jacobi preconditioned conjugate gradients, matrix-free. The CPU twin runs the same
//! rounds in `f32` with the same stopping rule.

use super::layout::*;
use super::pipeline::CgScalars;
use super::resolve::solve_block;

/// Robot `i`'s own block `[xx, xy, xz, yy, yz, zz]` and force.
fn own(rmps: &[f32], k: usize) -> ([f32; 6], [f32; 3]) {
    let r = &rmps[k * ROBOT_RMP..(k + 1) * ROBOT_RMP];
    ([r[3], r[4], r[5], r[6], r[7], r[8]], [r[0], r[1], r[2]])
}

fn dot(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `q = M p` for copy `b`: own blocks plus the pair couplings `−μ n nᵀ p_other`.
fn matvec(layout: &BatchLayout, slots: &[f32], rmps: &[f32], b: usize, p: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let n = layout.robots;
    (0..n)
        .map(|i| {
            let (m, _) = own(rmps, b * n + i);
            let v = p[i];
            let mut q = [
                m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
                m[1] * v[0] + m[3] * v[1] + m[4] * v[2],
                m[2] * v[0] + m[4] * v[1] + m[5] * v[2],
            ];
            for &entry in &layout.entries[layout.offsets[i] as usize..layout.offsets[i + 1] as usize] {
                if entry & ENTRY_UNARY != 0 {
                    continue;
                }
                let leaf = &layout.pairs[entry as usize / 2];
                let other = if entry % 2 == 0 { leaf.j } else { leaf.i } as usize;
                let s = &slots[(b * layout.pairs.len() + entry as usize / 2) * SLOT..][..SLOT];
                let nn = [s[9], s[10], s[11]];
                let w = s[6] * dot(&nn, &p[other]);
                (0..3).for_each(|c| q[c] -= nn[c] * w);
            }
            q
        })
        .collect()
}

/// The CPU twin of `shaders/cg.wgsl`: the solution `[d][B][N]`, each copy's scalars, and the
/// singular flags of robots whose own block is not positive definite. Each copy stops once
/// `|r| ≤ tolerance |f|` or after `params.cg_max_rounds` rounds, as on the device.
pub fn cg_cpu(
    layout: &BatchLayout,
    slots: &[f32],
    rmps: &[f32],
    params: &Params,
) -> (Vec<f32>, Vec<CgScalars>, Vec<u32>) {
    let (d, n, batch) = (layout.dim, layout.robots, layout.batch);
    let tolerance2 = params.cg_tolerance * params.cg_tolerance;
    let mut x_out = vec![0.0; d * batch * n];
    let mut singular = vec![0; batch * n];
    let mut scalars = Vec::new();
    for b in 0..batch {
        let mut x = vec![[0.0f32; 3]; n];
        let mut r: Vec<[f32; 3]> = (0..n).map(|i| own(rmps, b * n + i).1).collect();
        let mut z: Vec<[f32; 3]> = (0..n)
            .map(|i| {
                let solved = solve_block(own(rmps, b * n + i).0, r[i], d);
                if solved.is_none() {
                    singular[b * n + i] = 1;
                }
                solved.unwrap_or([0.0; 3])
            })
            .collect();
        let mut p = z.clone();
        let ff: f32 = r.iter().map(|v| dot(v, v)).sum();
        let mut s = CgScalars { rz: (0..n).map(|i| dot(&r[i], &z[i])).sum(), rr: ff, ff, ..Default::default() };
        let mut converged = ff <= tolerance2 * ff;
        while !converged && s.iterations < params.cg_max_rounds {
            let q = matvec(layout, slots, rmps, b, &p);
            s.pq = (0..n).map(|i| dot(&p[i], &q[i])).sum();
            s.alpha = if s.pq <= 0.0 { 0.0 } else { s.rz / s.pq };
            for i in 0..n {
                (0..3).for_each(|c| {
                    x[i][c] += p[i][c] * s.alpha;
                    r[i][c] -= q[i][c] * s.alpha;
                });
                z[i] = solve_block(own(rmps, b * n + i).0, r[i], d).unwrap_or([0.0; 3]);
            }
            let rz: f32 = (0..n).map(|i| dot(&r[i], &z[i])).sum();
            s.rr = r.iter().map(|v| dot(v, v)).sum();
            s.iterations += 1;
            s.beta = if s.rz == 0.0 { 0.0 } else { rz / s.rz };
            s.rz = rz;
            converged = s.rr <= tolerance2 * s.ff;
            for i in 0..n {
                (0..3).for_each(|c| p[i][c] = z[i][c] + p[i][c] * s.beta);
            }
        }
        s.converged = converged as u32;
        for i in 0..n {
            for c in 0..d {
                x_out[(c * batch + b) * n + i] = x[i][c];
            }
        }
        scalars.push(s);
    }
    (x_out, scalars, singular)
}
