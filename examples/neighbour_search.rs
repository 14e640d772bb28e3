//! What one build of the neighbour lists costs: `N` robots at `random-goals`' density (one per
//! 0.25 m², uniform in a square, numbered row by row of 1 m strips as that built-in numbers
//! them) searched within 1.8 m, the reach of the crowd leaves' Verlet lists (the anticipation's
//! 1.5 m and the skin), with the near lists filtered within 0.86 m as the CPU backend keeps
//! them; the time of each of `--rounds` builds.
//!
//! ```text
//! cargo run --release --example neighbour_search -- --robots 1000000 --rounds 3
//! ```

use std::time::Instant;

use nalgebra::Vector2;
use swarm_rmp::neighbours::{NeighbourLists, NeighbourSearch};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let robots: usize = value("--robots").map_or(Ok(1_000_000), |s| s.parse())?;
    let rounds: usize = value("--rounds").map_or(Ok(3), |s| s.parse())?;
    let side = (0.25 * robots as f64).sqrt();
    // SplitMix64's uniform numbers in [0, 1): any fixed sequence will do.
    let mut state = 1u64;
    let mut uniform = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut x: Vec<Vector2<f64>> = (0..robots).map(|_| Vector2::new(uniform(), uniform()) * side).collect();
    x.sort_by(|a, b| (a[1].floor(), a[0]).partial_cmp(&(b[1].floor(), b[0])).expect("finite"));
    let mut search = NeighbourSearch::new(1.8);
    let (mut lists, mut near) = (NeighbourLists::default(), NeighbourLists::default());
    for round in 0..rounds {
        let started = Instant::now();
        search.search_with_near(&x, &mut lists, Some((0.86 * 0.86, &mut near)));
        let seconds = started.elapsed().as_secs_f64();
        println!("round {round}: {seconds:.3} s, {:.1} entries per robot, {:.1} near", lists.mean(), near.mean());
    }
    Ok(())
}
