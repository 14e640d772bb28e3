//! Stage 3 for the RMP-forest (`shaders/resolve.wgsl`): one `d×d` Cholesky solve per robot
//! (SPEC §5). A metric that is not positive definite gives zero and a raised flag.

use nalgebra::{DMatrix, DVector};

use super::layout::*;

/// A block is positive definite when every Cholesky pivot keeps more than this fraction of its
/// diagonal entry (the shaders' `PIVOT_MIN` in `shaders/common.wgsl`): below it f32
/// cancellation cannot tell the pivot from zero.
pub const PIVOT_MIN: f32 = 1e-6;

/// Solves one robot's `d×d` block `[xx, xy, xz, yy, yz, zz]` against `f` by Cholesky, as
/// the shaders' `solve_block` does; `None` when the block is not positive definite.
pub fn solve_block(m: [f32; 6], f: [f32; 3], d: usize) -> Option<[f32; 3]> {
    let full = DMatrix::from_row_slice(3, 3, &[m[0], m[1], m[2], m[1], m[3], m[4], m[2], m[4], m[5]]);
    let block = full.view((0, 0), (d, d)).into_owned();
    let scale = block.diagonal().amax();
    let chol =
        block.cholesky().filter(|c| scale > 0.0 && c.l_dirty().diagonal().iter().all(|l| l * l > PIVOT_MIN * scale))?;
    let a = chol.solve(&DVector::from_fn(d, |c, _| f[c]));
    Some([0, 1, 2].map(|c| if c < d { a[c] } else { 0.0 }))
}

/// The CPU twin of `shaders/resolve.wgsl`: accelerations `[d][B][N]` and one flag per robot.
pub fn resolve_cpu(layout: &BatchLayout, rmps: &[f32]) -> (Vec<f32>, Vec<u32>) {
    let (d, b_count, n) = (layout.dim, layout.batch, layout.robots);
    let mut accelerations = vec![0.0; d * b_count * n];
    let mut singular = vec![0; b_count * n];
    for k in 0..b_count * n {
        let r = &rmps[k * ROBOT_RMP..(k + 1) * ROBOT_RMP];
        match solve_block([r[3], r[4], r[5], r[6], r[7], r[8]], [r[0], r[1], r[2]], d) {
            Some(a) => (0..d).for_each(|c| accelerations[(c * b_count + k / n) * n + k % n] = a[c]),
            None => singular[k] = 1,
        }
    }
    (accelerations, singular)
}
