//! The pair leaves as the CPU's sweeps read them: each pair's two robots and the index of its
//! leaf among the copy's distinct leaves. The layout keeps a whole leaf per pair (about a
//! hundred bytes), and a team's pairs mostly share a few leaves; the passes that visit every
//! pair (the evaluation and the observation) then read twelve bytes per pair from memory
//! instead, and the distinct leaves stay in cache.

use crate::batch::layout::Pair;

/// How many of the most recently found distinct leaves a pair's leaf is compared with: a
/// layout lists its leaves in runs (a collision table's pairs, then a distance table's), so a
/// short window finds the repeats at a cost linear in the pairs.
const WINDOW: usize = 8;

/// `leaf`'s index among `leaves`, the distinct leaves found so far: one of the last [`WINDOW`]
/// where it equals one of them, else a new one pushed at the end.
pub(super) fn distinct<L: PartialEq>(leaves: &mut Vec<L>, leaf: L) -> u32 {
    let recent = leaves.len().saturating_sub(WINDOW);
    let found = leaves[recent..].iter().rposition(|l| *l == leaf).map(|k| recent + k);
    found.unwrap_or_else(|| {
        leaves.push(leaf);
        leaves.len() - 1
    }) as u32
}

/// One copy's pair leaves in compact form.
#[derive(Debug, Clone, Default)]
pub(super) struct PairTable {
    /// Each pair's robots `(i, j)`.
    ends: Vec<[u32; 2]>,
    /// Each pair's leaf in `leaves`.
    leaf: Vec<u32>,
    /// The distinct leaves, their robots zeroed (the robots are in `ends`).
    leaves: Vec<Pair>,
}

/// Copy `b`'s table among `tables` (pair or unary): one shared by every copy, or one per copy.
pub(super) fn of<X>(tables: &[X], b: usize) -> &X {
    tables.get(b).unwrap_or(&tables[0])
}

impl PairTable {
    /// The table of `pairs`, in their order.
    pub fn new(pairs: &[Pair]) -> Self {
        let mut table = Self::default();
        for pair in pairs {
            table.ends.push([pair.i, pair.j]);
            table.leaf.push(distinct(&mut table.leaves, Pair { i: 0, j: 0, ..*pair }));
        }
        table
    }

    /// Pair `p`'s robots and its leaf (whose own `i`, `j` are zero).
    #[inline]
    pub fn get(&self, p: usize) -> ([usize; 2], &Pair) {
        let [i, j] = self.ends[p];
        ([i as usize, j as usize], &self.leaves[self.leaf[p] as usize])
    }

    /// Whether pairs `p .. p + count` all have one leaf.
    #[inline]
    pub fn shares_leaf(&self, p: usize, count: usize) -> bool {
        let run = &self.leaf[p..p + count];
        run.iter().all(|&k| k == run[0])
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.ends.capacity() * 8 + self.leaf.capacity() * 4 + self.leaves.capacity() * std::mem::size_of::<Pair>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::layout::BatchLayout;
    use crate::workload::{grid_swarm, peer_swarm};

    /// Every pair reads back as the layout holds it, and the peer swarm's ten thousand-odd
    /// collision pairs share one leaf; the grid swarm's distance leaves, each with its own
    /// length, stay distinct.
    #[test]
    fn pairs_read_back_as_listed_and_share_their_leaves() {
        for (swarm, distinct) in [(peer_swarm(400, 20, 3).unwrap(), Some(1)), (grid_swarm(100, 16, 3).unwrap(), None)] {
            let layout = BatchLayout::new(&swarm.team, &[(swarm.positions, swarm.velocities)]).unwrap();
            let table = PairTable::new(&layout.pairs);
            for (p, pair) in layout.pairs.iter().enumerate() {
                let ([i, j], leaf) = table.get(p);
                assert_eq!(Pair { i: i as u32, j: j as u32, ..*leaf }, *pair, "pair {p}");
            }
            match distinct {
                Some(d) => assert_eq!(table.leaves.len(), d),
                None => assert!(table.leaves.len() > layout.pairs.len() / 3 && table.leaves.len() < layout.pairs.len()),
            }
        }
    }
}
