//! The reference's unicycles (`crate::team::Unicycle`, `docs/math.md` §4.4): after the
//! integrator's step, each unicycle is driven from the step's start toward the velocity the
//! step gave its look-ahead point, and its heading and commands are kept.

use nalgebra::DVector;

use crate::team::RobotKind;

/// Drives each unicycle over the step of `dt` from `q_start` (2-D team): its point's new
/// position and velocity replace the integrator's in `(q, q̇)`, and `state` gets its heading
/// and commands. Returns whether a limit clipped a command.
pub(crate) fn step(
    kinds: &[RobotKind],
    dt: f64,
    q_start: &DVector<f64>,
    state: &mut [[f64; 3]],
    q: &mut DVector<f64>,
    qd: &mut DVector<f64>,
) -> bool {
    let mut clipped = false;
    for (r, robot) in kinds.iter().enumerate().filter_map(|(r, k)| Some((r, k.unicycle()?))) {
        let (i, j) = (2 * r, 2 * r + 1);
        let d = robot.drive([q_start[i], q_start[j]], state[r][0], [qd[i], qd[j]], dt);
        (q[i], q[j], qd[i], qd[j]) = (d.point[0], d.point[1], d.velocity[0], d.velocity[1]);
        state[r] = [d.heading, d.commands[0], d.commands[1]];
        clipped |= d.clipped;
    }
    clipped
}
