//! The paper's RMP-tree for a team (SPEC §4, paper Fig. 2): root → robot nodes → unary
//! leaves, root → pair nodes → pair leaves; robots may reach the shared space through their
//! own maps (paper appendix, heterogeneous teams).

use std::collections::BTreeMap;
use std::sync::Arc;

use super::{Subtask, Team};
use crate::error::{Error, Result};
use crate::leaves::GyroscopicPair;
use crate::taskmap::{Identity, Stack, TaskMap};
use crate::tree::RmpTree;

impl Team {
    /// The paper's tree for a team of double integrators in `R^d`; a team with robots of other
    /// kinds needs their maps ([`Team::tree_with_robot_maps`], a ground robot's
    /// [`crate::taskmap::Plane`]) and is refused, naming the first.
    pub fn paper_tree(&self) -> Result<RmpTree> {
        if let Some(r) = self.kinds.iter().position(|k| *k != super::RobotKind::Point) {
            return Err(Error::Invalid {
                what: format!("robot {r}"),
                message: format!(
                    "is a {} robot, with a configuration space of its own: build the tree with tree_with_robot_maps and its map",
                    self.kinds[r].name()
                ),
            });
        }
        let identity: Arc<dyn TaskMap> = Arc::new(Identity(self.dim));
        self.tree_with_robot_maps(&vec![identity; self.robots])
    }

    /// The paper's tree for a heterogeneous team: robot `i` has its own configuration space and
    /// reaches the shared `R^d` through `robot_maps[i]`; the root stacks the configurations.
    pub fn tree_with_robot_maps(&self, robot_maps: &[Arc<dyn TaskMap>]) -> Result<RmpTree> {
        if robot_maps.len() != self.robots {
            return Err(Error::Dimension { what: "robot maps".into(), expected: self.robots, got: robot_maps.len() });
        }
        if let Some(r) = robot_maps.iter().position(|m| m.child_dim() != self.dim) {
            return Err(Error::Dimension {
                what: format!("map of robot {r} into the shared space"),
                expected: self.dim,
                got: robot_maps[r].child_dim(),
            });
        }
        let offsets: Vec<usize> =
            robot_maps.iter().scan(0, |o, m| Some(std::mem::replace(o, *o + m.parent_dim()))).collect();
        let root_dim = robot_maps.iter().map(|m| m.parent_dim()).sum();
        let stack = |robots: &[usize]| -> Arc<dyn TaskMap> {
            let parts = robots.iter().map(|&r| (offsets[r], robot_maps[r].clone())).collect();
            Arc::new(Stack::new(root_dim, parts).expect("offsets lie inside the root"))
        };
        let mut tree = RmpTree::new(root_dim);
        let mut nodes = BTreeMap::new();
        for subtask in self.subtasks_all_pairs().iter() {
            let robots = subtask.robots().to_vec();
            let parent = match nodes.get(&robots) {
                Some(&node) => node,
                None => {
                    let name = format!("robots {robots:?}");
                    let node = tree.add_node(tree.root(), name, stack(&robots))?;
                    nodes.insert(robots, node);
                    node
                }
            };
            tree.add_leaf(parent, subtask.name(), subtask.task_map(self.dim), subtask.leaf_arc())?;
            // A collision's gyroscopic pair force (docs/math.md §3.2.3): an RMP without a metric
            // on the pair's stacked positions, beside the collision's leaf.
            if let Subtask::Collision { leaf, safety_distance, .. } = subtask {
                if leaf.has_gyroscopic() {
                    let gyroscopic = GyroscopicPair { dim: self.dim, scale: *safety_distance, leaf: *leaf };
                    let name = format!("gyroscopic force of {}", subtask.name());
                    tree.add_leaf(parent, name, Arc::new(Identity(2 * self.dim)), Arc::new(gyroscopic))?;
                }
            }
        }
        Ok(tree)
    }
}
