//! The unary leaves as the CPU's passes read them: each leaf's robot, its point (the goal, the
//! circle's or the obstacle's centre) and the index of its leaf among the copy's distinct
//! leaves. The layout keeps a whole leaf per robot (about two hundred bytes: an obstacle's
//! collision leaf sets the enum's size), and a team's robots mostly share a few leaves that
//! differ in their points alone; the passes that visit every unary leaf at every step (the
//! reduction and the observation) then read 32 bytes per leaf from memory instead, and the
//! distinct leaves stay in cache.

use super::pair_table::distinct;
pub(super) use super::pair_table::of;
use crate::batch::layout::Unary;

/// One unary leaf's own part.
#[derive(Debug, Clone, Copy)]
struct Row {
    robot: u32,
    leaf: u32,
    center: [f64; 3],
}

/// One copy's unary leaves in compact form.
#[derive(Debug, Clone, Default)]
pub(super) struct UnaryTable {
    rows: Vec<Row>,
    /// The distinct leaves, their robots and points zeroed (those are in `rows`).
    leaves: Vec<Unary>,
}

impl UnaryTable {
    /// The table of `unaries`, in their order.
    pub fn new(unaries: &[Unary]) -> Self {
        let mut table = Self::default();
        for u in unaries {
            let leaf = distinct(&mut table.leaves, Unary { robot: 0, center: [0.0; 3], ..*u });
            table.rows.push(Row { robot: u.robot, leaf, center: u.center });
        }
        table
    }

    /// Unary leaf `u`, as the layout holds it.
    #[inline]
    pub fn get(&self, u: usize) -> Unary {
        let Row { robot, leaf, center } = self.rows[u];
        Unary { robot, center, ..self.leaves[leaf as usize] }
    }

    /// The leaves `start .. start + count`, in order.
    pub fn range(&self, start: usize, count: usize) -> impl Iterator<Item = Unary> + '_ {
        (start..start + count).map(|u| self.get(u))
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.rows.capacity() * std::mem::size_of::<Row>() + self.leaves.capacity() * std::mem::size_of::<Unary>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::layout::BatchLayout;
    use crate::workload::peer_swarm;

    /// Every unary leaf reads back as the layout holds it, and a team whose robots share their
    /// goal and damper leaves keeps two distinct leaves, each row 32 bytes.
    #[test]
    fn unaries_read_back_as_listed_and_share_their_leaves() {
        let swarm = peer_swarm(400, 20, 3).unwrap();
        let layout = BatchLayout::new(&swarm.team, &[(swarm.positions, swarm.velocities)]).unwrap();
        let table = UnaryTable::new(&layout.unaries);
        assert_eq!(table.rows.len(), layout.unaries.len());
        for (u, unary) in layout.unaries.iter().enumerate() {
            assert_eq!(table.get(u), *unary, "unary leaf {u}");
        }
        assert_eq!(table.range(5, 3).collect::<Vec<_>>(), layout.unaries[5..8].to_vec());
        assert_eq!(table.leaves.len(), 2);
        assert_eq!(std::mem::size_of::<Row>(), 32);
    }
}
