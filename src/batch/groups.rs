//! The block-Jacobi groups of the centralized solve's preconditioner (SPEC §4.1): runs of
//! consecutive robots of one formation (a connected component of the distance leaves) of at
//! most [`GROUP_MAX`] robots, never across a multiple of the CPU pipeline's chunk of robots.
//! A group's block of the root metric — its robots' own blocks and the pair couplings among
//! them — is factored once per solve. A robot in no formation, or in one larger than
//! [`GROUP_MAX`] (a lattice, where runs of a few robots barely cut the rounds but cost dense
//! solves), is a group of one: its own `d×d` block.

/// The most robots of one group: its dense block is at most `8d × 8d`.
pub const GROUP_MAX: usize = 8;

/// Robots the CPU pipeline hands one task (`cpu::CHUNK`): no group straddles a multiple of it.
const ALIGN: usize = 256;

/// Group starts `[G + 1]` (group `g` is robots `groups[g]..groups[g + 1]`) for `robots` robots
/// joined by the formation `edges` (the robot pairs of the distance leaves).
pub fn formation_groups(robots: usize, edges: impl IntoIterator<Item = (usize, usize)>) -> Vec<u32> {
    let mut parent: Vec<usize> = (0..robots).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, j) in edges {
        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
        parent[a.max(b)] = a.min(b);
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

    #[test]
    fn groups_follow_formations_and_their_limits() {
        // Formations {0, 1, 2} (a chain), {4, 5} and {3} alone.
        assert_eq!(formation_groups(6, [(0, 1), (1, 2), (4, 5)]), vec![0, 3, 4, 6]);
        // A formation of more than GROUP_MAX robots keeps a block per robot.
        assert_eq!(formation_groups(20, (0..19).map(|i| (i, i + 1))), (0..=20).collect::<Vec<u32>>());
        // Robots of one formation apart from each other make separate runs.
        assert_eq!(formation_groups(4, [(0, 2)]), vec![0, 1, 2, 3, 4]);
        // No group crosses a multiple of the CPU's chunk, and the last ends at the team.
        let groups = formation_groups(300, (252..259).map(|i| (i, i + 1)));
        assert!(groups.windows(2).all(|w| w[0] / 256 == (w[1] - 1) / 256 && w[1] > w[0]));
        assert!([252, 256, 260].iter().all(|s| groups.contains(s)) && !groups.contains(&253));
        assert_eq!(*groups.last().unwrap(), 300);
        assert_eq!(factor_offsets(&[0, 3, 4, 6], 2), vec![0, 36, 40, 56]);
    }
}
