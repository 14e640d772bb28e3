//! The block-Jacobi groups of the centralized solve's preconditioner (SPEC §4.1): runs of
//! consecutive robots of one formation (a connected component of the distance leaves) of at
//! most [`GROUP_MAX`] robots, never across a multiple of the CPU pipeline's chunk of robots.
//! A group's block of the root metric — its robots' own blocks and the pair couplings among
//! them — is factored once per solve. A robot in no formation, or in one larger than
//! [`GROUP_MAX`] (a lattice, where runs of a few robots barely cut the rounds but cost dense
//! solves), is a group of one: its own `d×d` block.

use super::layout::{Pair, PairKind};

/// The most robots of one group: its dense block is at most `8d × 8d`.
pub const GROUP_MAX: usize = 8;

/// Robots the CPU pipeline hands one task (`cpu::CHUNK`): no group straddles a multiple of it.
const ALIGN: usize = 256;

/// Group starts `[G + 1]` (group `g` is robots `groups[g]..groups[g + 1]`) for `robots` robots
/// joined by the distance leaves among `pairs`.
pub fn formation_groups(robots: usize, pairs: &[Pair]) -> Vec<u32> {
    let mut parent: Vec<usize> = (0..robots).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for p in pairs {
        if matches!(p.kind, PairKind::DistanceA(_) | PairKind::DistanceB(_)) {
            let (a, b) = (root(&mut parent, p.i as usize), root(&mut parent, p.j as usize));
            parent[a.max(b)] = a.min(b);
        }
    }
    let roots: Vec<usize> = (0..robots).map(|i| root(&mut parent, i)).collect();
    let mut sizes = vec![0usize; robots];
    roots.iter().for_each(|&r| sizes[r] += 1);
    let grouped = |i: usize| sizes[roots[i]] > 1 && sizes[roots[i]] <= GROUP_MAX;
    let mut starts = vec![0u32];
    for i in 1..robots {
        let apart = roots[i] != roots[i - 1] || !grouped(i);
        if apart || i % ALIGN == 0 {
            starts.push(i as u32);
        }
    }
    starts.push(robots as u32);
    if robots == 0 {
        starts.truncate(1);
    }
    starts
}

/// Where each group's factor starts in a copy's table of factors, `[G + 1]`: its block is
/// `k d × k d` for `k` robots.
pub fn factor_offsets(groups: &[u32], dim: usize) -> Vec<u32> {
    let mut offsets = vec![0u32];
    for w in groups.windows(2) {
        let n = (w[1] - w[0]) as usize * dim;
        offsets.push(offsets.last().unwrap() + (n * n) as u32);
    }
    offsets
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::leaves::{Collision, DistanceA};

    fn pair(i: u32, j: u32, distance: bool) -> Pair {
        let kind = if distance {
            PairKind::DistanceA(DistanceA { c: 1.0, alpha: 1.0, eta: 1.0 })
        } else {
            PairKind::Collision(Collision::new(1.0, 1e-8, 1.0))
        };
        Pair { i, j, scale: 1.0, offset: 0.0, kind }
    }

    #[test]
    fn groups_follow_formations_and_their_limits() {
        // Formations {0, 1, 2} (a chain), {4, 5} and {3} alone; collisions join nothing.
        let pairs = [pair(0, 1, true), pair(1, 2, true), pair(4, 5, true), pair(2, 3, false), pair(3, 4, false)];
        assert_eq!(formation_groups(6, &pairs), vec![0, 3, 4, 6]);
        // A formation of more than GROUP_MAX robots keeps a block per robot.
        let chain: Vec<Pair> = (0..19).map(|i| pair(i, i + 1, true)).collect();
        assert_eq!(formation_groups(20, &chain), (0..=20).collect::<Vec<u32>>());
        // Robots of one formation apart from each other make separate runs.
        assert_eq!(formation_groups(4, &[pair(0, 2, true)]), vec![0, 1, 2, 3, 4]);
        // No group crosses a multiple of the CPU's chunk, and the last ends at the team.
        let chain: Vec<Pair> = (252..259).map(|i| pair(i, i + 1, true)).collect();
        let groups = formation_groups(300, &chain);
        assert!(groups.windows(2).all(|w| w[0] / 256 == (w[1] - 1) / 256 && w[1] > w[0]));
        assert!([252, 256, 260].iter().all(|s| groups.contains(s)) && !groups.contains(&253));
        assert_eq!(*groups.last().unwrap(), 300);
        assert_eq!(factor_offsets(&[0, 3, 4, 6], 2), vec![0, 36, 40, 56]);
    }
}
