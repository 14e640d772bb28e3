//! Robots of different sizes: a collision table that takes each pair's safety distance from
//! its robots' radii (`safety_distance = "radii"`) is, on every backend and bit for bit, the
//! team whose tables give each pair `r_i + r_j` by hand.

use swarm_rmp::scenario::RunOptions;
use swarm_rmp::sim::Backend;
use swarm_rmp::Scenario;

const HEAD: &str = "framework = \"decentralized\"\ndim = 2\ndt = 0.01\nduration = 3.0\n";
const LEAF: &str = "alpha = 1e-5\nepsilon = 1e-5\neta = 0.2\n";
const GOAL: &str = "w_u = 10.0\nw_l = 1.0\nsigma = 0.1\nbeta = 1.0\nalpha = 1.0\neta = 1.0\n";
const RADII: [f64; 3] = [0.05, 0.1, 0.2];

/// Three robots of `RADII` crossing to each other's starts, `collisions` their tables.
fn team(collisions: &str) -> Scenario {
    let starts = [[0.0, 0.0], [1.5, 0.1], [0.7, 1.2]];
    let mut text = HEAD.to_string();
    for (r, p) in starts.iter().enumerate() {
        text += &format!("\n[[robot]]\nposition = [{:?}, {:?}]\nradius = {:?}\n", p[0], p[1], RADII[r]);
    }
    for (r, _) in starts.iter().enumerate() {
        let goal = starts[(r + 1) % 3];
        text += &format!("\n[[goal]]\nkind = \"a\"\nrobot = {r}\ntarget = [{:?}, {:?}]\n{GOAL}", goal[0], goal[1]);
    }
    text += "\n[[damper]]\nrobots = \"all\"\nmetric = 0.01\neta = 0.5\n";
    text += collisions;
    Scenario::parse(&text, "radii.toml", "radii").unwrap()
}

#[test]
fn radii_give_each_pair_the_sum_of_its_robots_radii_on_every_backend() {
    let by_radii = team(&format!("\n[[collision]]\npairs = \"all\"\nsafety_distance = \"radii\"\n{LEAF}"));
    let by_hand: String = [[0, 1], [0, 2], [1, 2]]
        .iter()
        .map(|&[i, j]| {
            let d = RADII[i] + RADII[j];
            format!("\n[[collision]]\npairs = [[{i}, {j}]]\nsafety_distance = {d:?}\n{LEAF}")
        })
        .collect();
    let by_hand = team(&by_hand);
    let pairs = |s: &Scenario| s.metric_spec().collision_pairs;
    assert_eq!(pairs(&by_radii), pairs(&by_hand));
    assert_eq!(
        pairs(&by_radii).iter().map(|p| p.2).collect::<Vec<_>>(),
        vec![RADII[0] + RADII[1], RADII[0] + RADII[2], RADII[1] + RADII[2]]
    );
    for backend in [Backend::Reference, Backend::Cpu, Backend::Gpu] {
        let options = RunOptions { backend, ..Default::default() };
        let run = |s: &Scenario| s.run(&options, |_| {}).unwrap_or_else(|e| panic!("{backend}: {e}"));
        let (a, b) = (run(&by_radii), run(&by_hand));
        let last = |r: &swarm_rmp::sim::Run| r.samples.last().unwrap().q.clone();
        assert_eq!(last(&a), last(&b), "{backend}");
        assert_eq!(a.metrics.min_pair_distance, b.metrics.min_pair_distance, "{backend}");
        assert_eq!(a.metrics.collisions, Some(0), "{backend}: {:?}", a.metrics.min_pair_distance);
    }
}
