//! The neighbour search (SPEC §3.2.1) against brute force: random swarms in 2-D and 3-D, and
//! the cases a grid gets wrong when it is wrong (one crowded cell, robots on cell edges, robots
//! far outside everyone else, empty cells, coincident robots), in f64 and f32, with the same
//! lists whatever the thread count; and the near lists a search keeps beside them against its
//! lists filtered by distance.

mod common;

use common::Rng;
use nalgebra::SVector;
use swarm_rmp::neighbours::{brute_force, NeighbourLists, NeighbourSearch};

fn search<T: swarm_rmp::Real, const D: usize>(x: &[SVector<T, D>], cutoff: f64) -> NeighbourLists {
    let mut lists = NeighbourLists::default();
    NeighbourSearch::new(cutoff).search(x, &mut lists);
    lists
}

/// The lists and the near lists within `ρ² < below2` of one search.
fn search_with_near<T: swarm_rmp::Real, const D: usize>(
    x: &[SVector<T, D>],
    cutoff: f64,
    below2: T,
) -> (NeighbourLists, NeighbourLists) {
    let (mut lists, mut near) = (NeighbourLists::default(), NeighbourLists::default());
    NeighbourSearch::new(cutoff).search_with_near(x, &mut lists, Some((below2, &mut near)));
    (lists, near)
}

/// Each list's entries with `|x_i − x_j|² < below2`, in order.
fn filtered<T: swarm_rmp::Real, const D: usize>(
    lists: &NeighbourLists,
    x: &[SVector<T, D>],
    below2: T,
) -> NeighbourLists {
    let mut out = NeighbourLists { offsets: vec![0], indices: Vec::new() };
    for i in 0..lists.robots() {
        out.indices.extend(lists.of(i).iter().filter(|&&j| (x[i] - x[j as usize]).norm_squared() < below2));
        out.offsets.push(out.indices.len() as u32);
    }
    out
}

fn check<const D: usize>(name: &str, x: &[SVector<f64, D>], cutoff: f64) {
    let lists = search(x, cutoff);
    assert_eq!(lists, brute_force(x, cutoff), "{name}: f64");
    let x32: Vec<SVector<f32, D>> = x.iter().map(|v| v.map(|c| c as f32)).collect();
    assert_eq!(search(&x32, cutoff), brute_force(&x32, cutoff), "{name}: f32");
    // Near lists within 0.6 of the cutoff (and none, and all): the same lists beside them.
    for fraction in [0.0, 0.6, 2.0] {
        let below2 = (fraction * cutoff) * (fraction * cutoff);
        let (same, near) = search_with_near(x, cutoff, below2);
        assert_eq!(same, lists, "{name}: lists beside near lists {fraction}");
        assert_eq!(near, filtered(&lists, x, below2), "{name}: near lists {fraction}, f64");
        let (lists32, near32) = search_with_near(&x32, cutoff, below2 as f32);
        assert_eq!(near32, filtered(&lists32, &x32, below2 as f32), "{name}: near lists {fraction}, f32");
    }
    for i in 0..lists.robots() {
        assert!(lists.of(i).windows(2).all(|w| w[0] < w[1]), "{name}: robot {i}'s list is not ascending");
    }
}

fn random<const D: usize>(rng: &mut Rng, n: usize, side: f64) -> Vec<SVector<f64, D>> {
    (0..n).map(|_| SVector::from_fn(|_, _| rng.range(-side / 2.0, side / 2.0))).collect()
}

#[test]
fn random_swarms_match_brute_force_in_2d_and_3d() {
    let mut rng = Rng::new(91);
    for (n, side, cutoff) in [(500, 10.0, 1.0), (800, 3.0, 0.5), (300, 50.0, 2.0), (400, 1.0, 1.0)] {
        check::<2>(&format!("2-D n {n}"), &random::<2>(&mut rng, n, side), cutoff);
        check::<3>(&format!("3-D n {n}"), &random::<3>(&mut rng, n, side), cutoff);
    }
}

#[test]
fn edge_cases_match_brute_force() {
    let mut rng = Rng::new(92);
    let cutoff = 1.0;
    // Every robot in one cell: each robot's list is every other robot.
    let crowded = random::<2>(&mut rng, 200, 0.05);
    check("one cell", &crowded, cutoff);
    assert!(search(&crowded, cutoff).offsets.windows(2).all(|w| w[1] - w[0] == 199));
    // Robots exactly on cell edges: a lattice of spacing cutoff (pairs exactly at the cutoff
    // are inside the search radius) and of half the cutoff.
    for spacing in [cutoff, 0.5 * cutoff, 0.25] {
        let lattice: Vec<SVector<f64, 2>> =
            (0..400).map(|k| SVector::from([(k % 20) as f64 * spacing, (k / 20) as f64 * spacing])).collect();
        check(&format!("lattice {spacing}"), &lattice, cutoff);
        let lattice3: Vec<SVector<f64, 3>> = (0..343)
            .map(|k| SVector::from([(k % 7) as f64 * spacing, (k / 7 % 7) as f64 * spacing, (k / 49) as f64 * spacing]))
            .collect();
        check(&format!("3-D lattice {spacing}"), &lattice3, cutoff);
    }
    // Far outside everyone else, including beyond i64 cells, and negative coordinates.
    let mut far = random::<2>(&mut rng, 100, 5.0);
    far.extend(
        [[1e9, 1e9], [1e9 + 0.5, 1e9], [-1e12, 3.0], [1e300, -1e300], [1e300, -1e300], [-7.3, -1e15]]
            .map(SVector::from),
    );
    check("far outside", &far, cutoff);
    // Clusters with empty cells between them, and coincident robots.
    let mut clusters: Vec<SVector<f64, 3>> = Vec::new();
    for c in 0..6 {
        let centre = c as f64 * 7.5;
        clusters.extend(random::<3>(&mut rng, 30, 1.5).into_iter().map(|v| v.add_scalar(centre)));
    }
    clusters.extend([SVector::from([0.1, 0.1, 0.1]); 3]);
    check("clusters", &clusters, cutoff);
    // No robot and one robot.
    check::<2>("empty", &[], cutoff);
    check("one robot", &[SVector::from([0.3, 0.4])], cutoff);
}

#[test]
fn a_search_reused_on_other_swarms_matches_brute_force() {
    let mut rng = Rng::new(93);
    let mut searcher = NeighbourSearch::new(0.8);
    let mut lists = NeighbourLists::default();
    for n in [1000, 10, 500, 0, 2000] {
        let x = random::<2>(&mut rng, n, 12.0);
        searcher.search(&x, &mut lists);
        assert_eq!(lists, brute_force(&x, 0.8), "n {n}");
    }
}

#[test]
fn the_lists_do_not_depend_on_the_thread_count() {
    let mut rng = Rng::new(94);
    let x = random::<2>(&mut rng, 20_000, 70.0);
    fn on<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
    }
    let one = on(1, || search(&x, 1.0));
    assert_eq!(one, on(4, || search(&x, 1.0)));
    assert_eq!(on(1, || search_with_near(&x, 1.0, 0.36)), on(3, || search_with_near(&x, 1.0, 0.36)));
    assert!(one.mean() > 10.0 && one.max() < 40, "mean {}, max {}", one.mean(), one.max());
    let pairs: Vec<[usize; 2]> = one.pairs().collect();
    assert_eq!(pairs.len() * 2, one.indices.len());
    assert!(pairs.iter().all(|p| p[0] < p[1] && one.of(p[1]).contains(&(p[0] as u32))));
}
