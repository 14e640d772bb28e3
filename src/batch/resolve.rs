//! Stage 3 for the RMP-forest (`shaders/resolve.wgsl`): one `d×d` Cholesky solve per robot
//! (SPEC §5). A metric that is not positive definite gives zero and a raised flag.

use nalgebra::{DMatrix, DVector};

use super::layout::*;

/// Pivots below this fraction of the largest diagonal entry count as zero (the shader's
/// `PIVOT_MIN`).
pub const PIVOT_MIN: f32 = 1e-10;

/// The CPU twin of `shaders/resolve.wgsl`: accelerations `[d][B][N]` and one flag per robot.
pub fn resolve_cpu(layout: &BatchLayout, rmps: &[f32]) -> (Vec<f32>, Vec<u32>) {
    let (d, b_count, n) = (layout.dim, layout.batch, layout.robots);
    let mut accelerations = vec![0.0; d * b_count * n];
    let mut singular = vec![0; b_count * n];
    for k in 0..b_count * n {
        let r = &rmps[k * ROBOT_RMP..(k + 1) * ROBOT_RMP];
        let full = DMatrix::from_row_slice(3, 3, &[r[3], r[4], r[5], r[4], r[6], r[7], r[5], r[7], r[8]]);
        let m = full.view((0, 0), (d, d)).into_owned();
        let f = DVector::from_fn(d, |c, _| r[c]);
        let scale = m.diagonal().amax();
        let solved = m
            .cholesky()
            .filter(|c| c.l_dirty().diagonal().iter().all(|l| l * l > PIVOT_MIN * scale))
            .map(|c| c.solve(&f));
        match solved {
            Some(a) if scale > 0.0 => {
                for c in 0..d {
                    accelerations[(c * b_count + k / n) * n + k % n] = a[c];
                }
            }
            _ => singular[k] = 1,
        }
    }
    (accelerations, singular)
}
