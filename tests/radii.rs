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

/// Twelve robots of three sizes on a 4 × 3 grid 0.5 m apart, each going to the grid point
/// opposite, with one collision table `collision` (its pairs and safety distance given).
fn grid(collision: &str) -> String {
    let mut text = HEAD.to_string();
    let sizes = [0.05, 0.1, 0.15];
    let at = |r: usize| [0.5 * (r % 4) as f64, 0.5 * (r / 4) as f64 + 0.01 * (r % 3) as f64];
    for r in 0..12 {
        let p = at(r);
        text += &format!("\n[[robot]]\nposition = [{:?}, {:?}]\nradius = {:?}\n", p[0], p[1], sizes[r % 3]);
    }
    for r in 0..12 {
        let g = at(11 - r);
        text += &format!("\n[[goal]]\nkind = \"a\"\nrobot = {r}\ntarget = [{:?}, {:?}]\n{GOAL}", g[0], g[1]);
    }
    text + "\n[[damper]]\nrobots = \"all\"\nmetric = 0.01\neta = 0.5\n" + collision
}

#[test]
fn a_neighbour_search_with_radii_is_the_same_policy_as_every_pair_listed_with_its_radii() {
    // SPEC §3.2.1: a tapered leaf is zero beyond its cutoff, so the neighbour search finds
    // exactly the pairs that act. With radii each pair has its own scale r_i + r_j and its own
    // taper (the same cutoff, 0.8 m, and width, 0.2 m): the search's team and the team that
    // lists all 66 pairs with "radii" and the same cutoff are one policy, summed in another
    // order, so they agree to rounding (1e-9 m after 300 RK4 steps) on every backend; the
    // float32 GPU to its own rounding (1e-4 m).
    let table =
        |pairs: &str| format!("\n[[collision]]\npairs = {pairs}\nsafety_distance = \"radii\"\ncutoff = 0.8\n{LEAF}");
    let searched = Scenario::parse(&grid(&table("\"all\"")), "searched.toml", "searched").unwrap();
    let list: Vec<String> = (0..12).flat_map(|i| (i + 1..12).map(move |j| format!("[{i}, {j}]"))).collect();
    let listed = Scenario::parse(&grid(&table(&format!("[{}]", list.join(", ")))), "listed.toml", "listed").unwrap();
    let nc = searched.team().unwrap().neighbour_collision().unwrap().clone();
    assert_eq!(nc.pair(0, 2).0, 0.05 + 0.15);
    assert_eq!(
        nc.pair(0, 2).1,
        listed
            .team()
            .unwrap()
            .subtasks()
            .iter()
            .find_map(|s| match s {
                swarm_rmp::Subtask::Collision { pair: [0, 2], leaf, .. } => Some(*leaf),
                _ => None,
            })
            .unwrap()
    );
    let reference = listed.run(&Default::default(), |_| {}).unwrap();
    let end = |r: &swarm_rmp::sim::Run| r.samples.last().unwrap().q.clone();
    let moved = (&reference.samples[0].q - end(&reference)).amax();
    assert!(moved > 0.3, "the robots barely moved ({moved} m)");
    for (backend, tolerance) in [(Backend::Reference, 1e-9), (Backend::Cpu, 1e-9), (Backend::Gpu, 1e-4)] {
        let options = RunOptions { backend, ..Default::default() };
        let run = searched.run(&options, |_| {}).unwrap_or_else(|e| panic!("{backend}: {e}"));
        let e = (end(&run) - end(&reference)).amax();
        assert!(e < tolerance, "{backend}: the search's run ends {e} m from the listed pairs'");
        let closest = (run.metrics.min_pair_distance.unwrap() - reference.metrics.min_pair_distance.unwrap()).abs();
        assert!(closest < tolerance, "{backend}: closest approach {:?}", run.metrics.min_pair_distance);
        assert_eq!(run.metrics.collisions, Some(0), "{backend}");
    }
}

#[test]
fn a_start_inside_a_pairs_own_safety_distance_is_refused_with_a_neighbour_search() {
    // Robots 0 (r = 0.05) and 1 (r = 0.1) start 0.12 m apart, inside their 0.15 m: refused on
    // every backend, naming the pair. 0.25 m apart they run, though inside twice the largest
    // radius (0.3 m), which is not their safety distance.
    let team = |gap: f64| {
        let mut text = HEAD.to_string();
        for (p, r) in [([0.0, 0.0], 0.05), ([gap, 0.0], 0.1), ([3.0, 0.0], 0.15)] {
            text += &format!("\n[[robot]]\nposition = [{:?}, {:?}]\nradius = {r:?}\n", p[0], p[1]);
        }
        text += "\n[[damper]]\nrobots = \"all\"\nmetric = 0.01\neta = 0.5\n";
        text += &format!("\n[[collision]]\npairs = \"all\"\nsafety_distance = \"radii\"\ncutoff = 0.8\n{LEAF}");
        Scenario::parse(&text, "gap.toml", "gap").unwrap()
    };
    for backend in [Backend::Reference, Backend::Cpu, Backend::Gpu] {
        let options = RunOptions { backend, ..Default::default() };
        let message = team(0.12).run(&options, |_| {}).map(|_| ()).unwrap_err().to_string();
        assert!(message.contains("robots 0 and 1") && message.contains("0.15"), "{backend}: {message}");
        if let Err(e) = team(0.25).run(&options, |_| {}) {
            panic!("{backend}: {e}");
        }
    }
}
