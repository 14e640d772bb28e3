//! The general RMP-tree (SPEC §1): nodes joined by task maps, leaves carrying RMPs, and the
//! three operators `pushforward`, `pullback` and `resolve`.

use std::sync::Arc;

use nalgebra::DVector;

use crate::error::{ensure_finite, Error, Result};
use crate::leaves::Leaf;
use crate::rmp::Rmp;
use crate::taskmap::TaskMap;

/// A handle to a node of an [`RmpTree`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct NodeId(usize);

struct Node {
    name: String,
    dim: usize,
    parent: Option<(usize, Arc<dyn TaskMap>)>,
    leaf: Option<Arc<dyn Leaf>>,
}

/// An RMP-tree: the root is the configuration space; each other node hangs from its parent
/// through a [`TaskMap`]; leaves hold a [`Leaf`] RMP.
///
/// ```
/// use std::sync::Arc;
/// use nalgebra::DVector;
/// use swarm_rmp::{leaves::GoalB, taskmap::Identity, RmpTree};
/// let mut tree = RmpTree::new(2);
/// let leaf = GoalB { dim: 2, c: 1.0, alpha: 2.0, eta: 0.0 };
/// tree.add_leaf(tree.root(), "goal", Arc::new(Identity(2)), Arc::new(leaf)).unwrap();
/// let a = tree.resolve(&DVector::from_vec(vec![1.0, 0.0]), &DVector::zeros(2), 0.0).unwrap();
/// assert_eq!(a, DVector::from_vec(vec![-2.0, 0.0]));
/// ```
pub struct RmpTree {
    nodes: Vec<Node>,
}

/// The state `(x, ẋ)` of every node after a pushforward, indexed like the tree's nodes.
#[derive(Debug, Clone)]
pub struct TreeState {
    /// Positions, one per node.
    pub x: Vec<DVector<f64>>,
    /// Velocities, one per node.
    pub xd: Vec<DVector<f64>>,
}

impl RmpTree {
    /// A tree whose root is a configuration space of dimension `root_dim`.
    pub fn new(root_dim: usize) -> Self {
        Self { nodes: vec![Node { name: "root".into(), dim: root_dim, parent: None, leaf: None }] }
    }

    /// The root node.
    pub fn root(&self) -> NodeId {
        NodeId(0)
    }

    /// The dimension of the root, the configuration space.
    pub fn root_dim(&self) -> usize {
        self.nodes[0].dim
    }

    /// The name a node was given.
    pub fn name(&self, node: NodeId) -> &str {
        &self.nodes[node.0].name
    }

    /// Adds an inner node under `parent`, reached through `map`.
    pub fn add_node(&mut self, parent: NodeId, name: impl Into<String>, map: Arc<dyn TaskMap>) -> Result<NodeId> {
        self.push(parent, name.into(), map, None)
    }

    /// Adds a leaf under `parent`, reached through `map`, carrying `leaf`.
    pub fn add_leaf(
        &mut self,
        parent: NodeId,
        name: impl Into<String>,
        map: Arc<dyn TaskMap>,
        leaf: Arc<dyn Leaf>,
    ) -> Result<NodeId> {
        if leaf.dim() != map.child_dim() {
            return Err(Error::Dimension {
                what: format!("leaf `{}`", name.into()),
                expected: map.child_dim(),
                got: leaf.dim(),
            });
        }
        self.push(parent, name.into(), map, Some(leaf))
    }

    fn push(
        &mut self,
        parent: NodeId,
        name: String,
        map: Arc<dyn TaskMap>,
        leaf: Option<Arc<dyn Leaf>>,
    ) -> Result<NodeId> {
        let p = self.nodes.get(parent.0).ok_or_else(|| Error::Invalid {
            what: "RMP-tree".into(),
            message: format!("no parent node {} for `{name}`", parent.0),
        })?;
        if p.leaf.is_some() {
            return Err(Error::Invalid {
                what: "RMP-tree".into(),
                message: format!("`{name}` cannot hang from leaf `{}`", p.name),
            });
        }
        if map.parent_dim() != p.dim {
            return Err(Error::Dimension {
                what: format!("map into `{name}` from `{}`", p.name),
                expected: p.dim,
                got: map.parent_dim(),
            });
        }
        self.nodes.push(Node { name, dim: map.child_dim(), parent: Some((parent.0, map)), leaf });
        Ok(NodeId(self.nodes.len() - 1))
    }

    /// pushforward (SPEC §1): every node's `(ψ(x), J ẋ)` from the root state, top-down.
    pub fn pushforward(&self, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> Result<TreeState> {
        for (what, v) in [("position", x), ("velocity", xd)] {
            if v.len() != self.root_dim() {
                return Err(Error::Dimension { what: format!("root {what}"), expected: self.root_dim(), got: v.len() });
            }
            ensure_finite(v.as_slice(), || format!("root {what}"))?;
        }
        let mut state = TreeState { x: vec![x.clone()], xd: vec![xd.clone()] };
        for node in &self.nodes[1..] {
            let (p, map) = node.parent.as_ref().expect("only the root has no parent");
            let (y, yd) = crate::taskmap::pushforward(map.as_ref(), &state.x[*p], &state.xd[*p], t);
            state.x.push(y);
            state.xd.push(yd);
        }
        Ok(state)
    }

    /// pullback (SPEC §1): `f = Σ Jᵀ(f_c − M_c J̇ẋ)`, `M = Σ Jᵀ M_c J`, bottom-up; returns
    /// the root's RMP. A leaf that yields a non-finite value is an error naming it.
    pub fn pullback(&self, state: &TreeState, t: f64) -> Result<Rmp> {
        let mut rmps: Vec<Rmp> = self.nodes.iter().map(|n| Rmp::zeros(n.dim)).collect();
        for k in (1..self.nodes.len()).rev() {
            let node = &self.nodes[k];
            if let Some(leaf) = &node.leaf {
                rmps[k] = leaf.rmp(&state.x[k], &state.xd[k]);
                rmps[k].ensure_finite(|| format!("leaf `{}`", node.name))?;
            }
            let (p, map) = node.parent.as_ref().expect("only the root has no parent");
            let (xp, xdp) = (&state.x[*p], &state.xd[*p]);
            let j = map.jacobian(xp, t);
            let child = &rmps[k];
            let f = j.transpose() * (&child.f - &child.m * map.curvature(xp, xdp, t));
            let m = j.transpose() * &child.m * &j;
            rmps[*p] += &Rmp { f, m };
        }
        Ok(rmps.swap_remove(0))
    }

    /// resolve (SPEC §1): `a = M⁻¹ f` at the root after pushforward and pullback.
    pub fn resolve(&self, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> Result<DVector<f64>> {
        self.pullback(&self.pushforward(x, xd, t)?, t)?.resolve("root")
    }

    /// resolve with the Moore–Penrose pseudo-inverse, `a = M⁺ f` (SPEC §1), for trees whose
    /// root metric is singular on purpose; `tolerance` is relative to the largest singular value.
    pub fn resolve_pseudo_inverse(
        &self,
        x: &DVector<f64>,
        xd: &DVector<f64>,
        t: f64,
        tolerance: f64,
    ) -> Result<DVector<f64>> {
        self.pullback(&self.pushforward(x, xd, t)?, t)?.resolve_pseudo_inverse(tolerance)
    }
}
