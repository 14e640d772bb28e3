//! The RMP-algebra on small trees worked by hand (SPEC §1), and the simulator's limits.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use swarm_rmp::leaves::{Damper, GoalB};
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::taskmap::{Identity, Stack, TaskMap};
use swarm_rmp::{Error, Rmp, RmpTree, Scenario};

#[test]
fn pullback_and_resolve_combine_two_leaves_by_their_metrics() {
    // Two PD goals on the same point, metrics 1 and 3, targets 0 and 4, no velocity:
    // f = −1·(x − 0) − 3·(x − 4) = 12 − 4x, M = 4, so a = 3 − x; at x = 1, a = 2.
    let mut tree = RmpTree::new(1);
    let id: Arc<dyn TaskMap> = Arc::new(Identity(1));
    tree.add_leaf(tree.root(), "near", id.clone(), Arc::new(GoalB { dim: 1, c: 1.0, alpha: 1.0, eta: 0.0 })).unwrap();
    let far = Stack::new(1, vec![(0, id.clone())]).unwrap();
    let node = tree.add_node(tree.root(), "far node", Arc::new(far)).unwrap();
    // The far goal sees x − 4 through a second identity: pullback composes maps.
    struct Shift;
    impl TaskMap for Shift {
        fn parent_dim(&self) -> usize {
            1
        }
        fn child_dim(&self) -> usize {
            1
        }
        fn psi(&self, x: &DVector<f64>, _t: f64) -> DVector<f64> {
            x.add_scalar(-4.0)
        }
        fn jacobian(&self, _x: &DVector<f64>, _t: f64) -> DMatrix<f64> {
            DMatrix::identity(1, 1)
        }
        fn curvature(&self, _x: &DVector<f64>, _xd: &DVector<f64>, _t: f64) -> DVector<f64> {
            DVector::zeros(1)
        }
    }
    tree.add_leaf(node, "far", Arc::new(Shift), Arc::new(GoalB { dim: 1, c: 3.0, alpha: 3.0, eta: 0.0 })).unwrap();
    let x = DVector::from_element(1, 1.0);
    let state = tree.pushforward(&x, &DVector::zeros(1), 0.0).unwrap();
    assert_eq!(state.x[3], DVector::from_element(1, -3.0));
    let root = tree.pullback(&state, 0.0).unwrap();
    assert_eq!(root, Rmp { f: DVector::from_element(1, 8.0), m: DMatrix::from_element(1, 1, 4.0) });
    assert_eq!(tree.resolve(&x, &DVector::zeros(1), 0.0).unwrap(), DVector::from_element(1, 2.0));
}

#[test]
fn a_singular_root_is_an_error_unless_the_pseudo_inverse_is_asked_for() {
    // A damper on the first coordinate only leaves the second without metric.
    let mut tree = RmpTree::new(2);
    let first = Stack::new(2, vec![(0, Arc::new(Identity(1)) as Arc<dyn TaskMap>)]).unwrap();
    tree.add_leaf(tree.root(), "damper", Arc::new(first), Arc::new(Damper { dim: 1, c: 2.0, eta: 4.0 })).unwrap();
    let (x, xd) = (DVector::zeros(2), DVector::from_vec(vec![1.0, 1.0]));
    assert!(matches!(tree.resolve(&x, &xd, 0.0), Err(Error::SingularMetric { .. })));
    // M⁺ f: the minimum-norm acceleration, −η/c on the damped axis and 0 on the free one.
    assert_eq!(tree.resolve_pseudo_inverse(&x, &xd, 0.0, 1e-12).unwrap(), DVector::from_vec(vec![-2.0, 0.0]));
}

#[test]
fn malformed_trees_are_rejected() {
    let mut tree = RmpTree::new(2);
    let leaf = tree
        .add_leaf(tree.root(), "goal", Arc::new(Identity(2)), Arc::new(GoalB { dim: 2, c: 1.0, alpha: 1.0, eta: 1.0 }))
        .unwrap();
    assert!(tree.add_node(leaf, "below a leaf", Arc::new(Identity(2))).is_err());
    assert!(matches!(tree.add_node(tree.root(), "wrong size", Arc::new(Identity(3))), Err(Error::Dimension { .. })));
    let err = tree
        .add_leaf(
            tree.root(),
            "mismatch",
            Arc::new(Identity(2)),
            Arc::new(GoalB { dim: 3, c: 1.0, alpha: 1.0, eta: 1.0 }),
        )
        .unwrap_err();
    assert!(err.to_string().contains("mismatch"), "{err}");
    let nan = DVector::from_vec(vec![f64::NAN, 0.0]);
    assert!(matches!(tree.resolve(&nan, &DVector::zeros(2), 0.0), Err(Error::NonFinite { .. })));
}

#[test]
fn speed_limits_clip_and_are_reported() {
    let s = Scenario::builtin("goal-swap-rmpb").unwrap();
    let free = s.run(&RunOptions { duration: Some(3.0), ..Default::default() }, |_| {}).unwrap();
    assert!(!free.metrics.limits_active);
    let fastest = |run: &swarm_rmp::sim::Run| {
        run.samples.iter().flat_map(|x| (0..3).map(move |r| x.qd.rows(2 * r, 2).norm())).fold(0.0, f64::max)
    };
    assert!(fastest(&free) > 0.3, "the free run should exceed the limit used below");
    let mut limited = s.clone();
    limited.limits.max_speed = Some(0.3);
    let run = limited.run(&RunOptions { duration: Some(3.0), ..Default::default() }, |_| {}).unwrap();
    assert!(run.metrics.limits_active);
    // Clipping scales each robot's velocity to the limit; round-off may add an ulp.
    assert!(fastest(&run) <= 0.3 * (1.0 + 1e-12), "fastest robot {} m/s", fastest(&run));
}
