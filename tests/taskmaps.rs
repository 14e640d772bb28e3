//! Every task map's `J`, `ẏ` and curvature term against finite differences of `ψ` (SPEC §1).

mod common;

use std::sync::Arc;

use common::{jacobian, rel_err, Rng};
use nalgebra::DVector;
use swarm_rmp::taskmap::{GoalOffset, Identity, LookAhead, PairDistance, Plane, PointDistance, Stack, TaskMap};
use swarm_rmp::Goal;

/// Step for the differences: central differences err by O(h²|ψ'''|) ≈ 1e-8 and round-off by
/// O(ε|ψ|/h²) ≈ 1e-8 for the second difference, so 1e-6 leaves two orders of margin.
const H: f64 = 1e-4;
const TOL: f64 = 1e-6;

fn maps(d: usize) -> Vec<(&'static str, Arc<dyn TaskMap>)> {
    let circle = Goal::Circle { center: DVector::from_element(d, 0.3), radius: 1.2, omega: 0.7, phase: 0.4 };
    let look: Arc<dyn TaskMap> = Arc::new(LookAhead { distance: 0.15 });
    let mut maps: Vec<(&'static str, Arc<dyn TaskMap>)> = vec![
        ("collision distance", Arc::new(PairDistance { dim: d, scale: 0.18, offset: 1.0 })),
        ("preservation distance", Arc::new(PairDistance { dim: d, scale: 1.0, offset: 0.4 })),
        ("obstacle distance", Arc::new(PointDistance { center: DVector::from_element(d, -0.2), radius: 0.3 })),
        ("fixed goal", Arc::new(GoalOffset(Goal::Fixed(DVector::from_element(d, 1.0))))),
        ("circling goal", Arc::new(GoalOffset(circle))),
        ("identity", Arc::new(Identity(d))),
    ];
    if d == 2 {
        // A ground robot's map leaves its plane (parent R², child R³): listed once, here.
        maps.push(("ground robot's plane", Arc::new(Plane { height: 0.4 })));
        maps.push(("look-ahead", look.clone()));
        let stack = Stack::new(5, vec![(0, look), (3, Arc::new(Identity(2)))]).unwrap();
        maps.push(("stack of look-ahead and identity", Arc::new(stack)));
    }
    maps
}

#[test]
fn jacobian_velocity_and_curvature_match_finite_differences() {
    let mut rng = Rng::new(1);
    for d in [2, 3] {
        for (name, map) in maps(d) {
            for _ in 0..20 {
                let x = rng.vector(map.parent_dim(), -1.0, 1.0);
                let xd = rng.vector(map.parent_dim(), -1.0, 1.0);
                let t = rng.range(0.0, 5.0);
                // J against central differences of ψ in x.
                let j_fd = jacobian(|y| map.psi(y, t), &x, H);
                let e = rel_err(map.jacobian(&x, t).as_slice(), j_fd.as_slice());
                assert!(e < TOL, "{name} (d = {d}): J off by {e}");
                // Along the path x(τ) = x + τ ẋ at time t + τ: ẏ is the first derivative of
                // ψ, and ÿ − J ẍ (ẍ = 0) the second: the curvature term with time terms.
                let at = |tau: f64| map.psi(&(&x + &xd * tau), t + tau);
                let yd_fd = (at(H) - at(-H)) / (2.0 * H);
                let e = rel_err(map.velocity(&x, &xd, t).as_slice(), yd_fd.as_slice());
                assert!(e < TOL, "{name} (d = {d}): ẏ off by {e}");
                let ydd_fd = (at(H) - at(0.0) * 2.0 + at(-H)) / (H * H);
                let e = rel_err(map.curvature(&x, &xd, t).as_slice(), ydd_fd.as_slice());
                assert!(e < TOL, "{name} (d = {d}): curvature off by {e}");
            }
        }
    }
}

#[test]
fn curvature_of_time_invariant_maps_is_the_derivative_of_j_along_xd() {
    // SPEC §1: J̇ẋ against (J(x + hẋ) ẋ − J(x − hẋ) ẋ)/(2h).
    let mut rng = Rng::new(2);
    for d in [2, 3] {
        for (name, map) in maps(d).into_iter().filter(|(n, _)| !n.contains("circling")) {
            for _ in 0..20 {
                let x = rng.vector(map.parent_dim(), -1.0, 1.0);
                let xd = rng.vector(map.parent_dim(), -1.0, 1.0);
                let jdot =
                    (map.jacobian(&(&x + &xd * H), 0.0) * &xd - map.jacobian(&(&x - &xd * H), 0.0) * &xd) / (2.0 * H);
                let e = rel_err(map.curvature(&x, &xd, 0.0).as_slice(), jdot.as_slice());
                assert!(e < TOL, "{name} (d = {d}): J̇ẋ off by {e}");
            }
        }
    }
}
