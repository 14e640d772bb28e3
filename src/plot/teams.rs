//! Teams as a figure tells them apart: the connected components of the distance graph (the
//! formation edges), each with its own colour and a legend label naming its robots.

use super::canvas::Colour;

/// Tableau's ten categorical colours, distinguishable in print and for most colour-blind readers.
pub(super) const PALETTE: [Colour; 10] = [
    Colour(0x4e, 0x79, 0xa7),
    Colour(0xf2, 0x8e, 0x2b),
    Colour(0xe1, 0x57, 0x59),
    Colour(0x59, 0xa1, 0x4f),
    Colour(0xb0, 0x7a, 0xa1),
    Colour(0x76, 0xb7, 0xb2),
    Colour(0xed, 0xc9, 0x48),
    Colour(0x9c, 0x75, 0x5f),
    Colour(0xff, 0x9d, 0xa7),
    Colour(0xba, 0xb0, 0xac),
];

/// One team: its robots (ascending) and its colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Team {
    pub robots: Vec<usize>,
    pub colour: Colour,
    /// The kind of its one robot, where a team mixes kinds (`"ground"`), for the legend.
    pub kind: Option<&'static str>,
}

impl Team {
    /// "formation: robots 5–7", or "robot 3" for a robot in no formation ("robot 3 (ground)"
    /// where the team mixes kinds).
    pub fn label(&self) -> String {
        match (self.robots.as_slice(), self.kind) {
            ([r], Some(kind)) => format!("robot {r} ({kind})"),
            ([r], None) => format!("robot {r}"),
            (robots, _) => format!("formation: robots {}", ranges(robots)),
        }
    }
}

/// The teams of `robots` robots joined by `edges`, ordered by their first robot; colours
/// follow that order.
pub fn teams(robots: usize, edges: impl Iterator<Item = (usize, usize)>) -> Vec<Team> {
    let mut parent: Vec<usize> = (0..robots).collect();
    fn root(parent: &mut [usize], mut r: usize) -> usize {
        while parent[r] != r {
            parent[r] = parent[parent[r]];
            r = parent[r];
        }
        r
    }
    for (i, j) in edges {
        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
        parent[a.max(b)] = a.min(b);
    }
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); robots];
    for r in 0..robots {
        let top = root(&mut parent, r);
        members[top].push(r);
    }
    members
        .into_iter()
        .filter(|m| !m.is_empty())
        .enumerate()
        .map(|(k, robots)| Team { robots, colour: PALETTE[k % PALETTE.len()], kind: None })
        .collect()
}

/// "0–4, 7, 9–10".
fn ranges(sorted: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut k = 0;
    while k < sorted.len() {
        let start = k;
        while k + 1 < sorted.len() && sorted[k + 1] == sorted[k] + 1 {
            k += 1;
        }
        parts.push(if k > start { format!("{}\u{2013}{}", sorted[start], sorted[k]) } else { sorted[k].to_string() });
        k += 1;
    }
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_of_the_distance_graph_are_teams() {
        // Two triangles (0, 3, 4) and (1, 2, 5) given out of order, and a lone robot 6.
        let t = teams(7, [(4, 3), (0, 4), (2, 5), (5, 1)].into_iter());
        let robots: Vec<&[usize]> = t.iter().map(|t| t.robots.as_slice()).collect();
        assert_eq!(robots, [&[0, 3, 4][..], &[1, 2, 5], &[6]]);
        assert_eq!(t[0].label(), "formation: robots 0, 3\u{2013}4");
        assert_eq!(t[2].label(), "robot 6");
        assert!(t[0].colour != t[1].colour && t[1].colour != t[2].colour);
    }
}
